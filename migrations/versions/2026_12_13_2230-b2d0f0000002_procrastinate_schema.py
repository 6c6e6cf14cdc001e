"""procrastinate schema (the durable job queue of the analysis worker)

Applies procrastinate's own SQL schema, vendored at the version this migration was written for
(``migrations/sql/procrastinate_3.10.0_schema.sql``, copied from ``procrastinate/sql/schema.sql``). Upgrading
procrastinate later means a new migration applying its delta files (``procrastinate/sql/migrations``).

Revision ID: b2d0f0000002
Revises: a1c0f0000001
Create Date: 2026-12-13 22:30:00+00:00
"""

from collections.abc import Sequence
from pathlib import Path

from alembic import op

revision: str = "b2d0f0000002"
down_revision: str | None = "a1c0f0000001"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

SCHEMA_SQL = Path(__file__).resolve().parents[1] / "sql" / "procrastinate_3.10.0_schema.sql"

_DROP_FUNCTIONS = """
DO $$
DECLARE f record;
BEGIN
    FOR f IN
        SELECT p.oid::regprocedure AS signature
          FROM pg_proc p JOIN pg_namespace n ON n.oid = p.pronamespace
         WHERE p.proname LIKE 'procrastinate\\_%' AND n.nspname = current_schema()
    LOOP
        EXECUTE 'DROP FUNCTION ' || f.signature || ' CASCADE';
    END LOOP;
END;
$$;
"""


def _run_script(sql: str) -> None:
    """Run a multi-statement SQL script on the migration's connection (and transaction), unparsed."""
    dbapi = op.get_bind().connection.dbapi_connection
    assert dbapi is not None
    with dbapi.cursor() as cursor:
        cursor.execute(sql)  # no parameters: psycopg leaves '%' in the script alone


def upgrade() -> None:
    _run_script(SCHEMA_SQL.read_text(encoding="utf-8"))


def downgrade() -> None:
    bind = op.get_bind()
    for table in ("procrastinate_events", "procrastinate_periodic_defers", "procrastinate_jobs"):
        bind.exec_driver_sql(f"DROP TABLE IF EXISTS {table} CASCADE")
    bind.exec_driver_sql("DROP TABLE IF EXISTS procrastinate_workers CASCADE")
    _run_script(_DROP_FUNCTIONS)
    for type_name in (
        "procrastinate_job_to_defer_v1",
        "procrastinate_job_event_type",
        "procrastinate_job_status",
    ):
        bind.exec_driver_sql(f"DROP TYPE IF EXISTS {type_name} CASCADE")
