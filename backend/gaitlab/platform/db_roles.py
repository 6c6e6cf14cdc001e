"""The two database roles of a deployment: the **owner**, which runs the migrations and owns every table, and the
**application role**, which the server and the workers connect as.

The application role owns nothing and may only read and write rows: ``SELECT, INSERT, UPDATE, DELETE`` on the
tables, ``USAGE, SELECT`` on the sequences — except ``audit_event`` (``SELECT, INSERT`` only: no ``UPDATE``,
``DELETE`` or ``TRUNCATE``, and, not being the owner, it cannot ``ALTER TABLE … DISABLE TRIGGER`` either) and
``alembic_version`` (``SELECT`` only). :func:`grant_app_privileges` sets this up; it runs as the owner after
every migration run (so tables a new migration adds are covered, and the audit trail's revocations are
re-applied), and also sets the owner's default privileges so that a table created later gets the same grants
until the next run.

:func:`app_role_problems` tells whether a connection is *not* such a restricted role (the server logs a
warning at start when it runs with the owner's or a superuser's rights).
"""

from __future__ import annotations

import logging

import psycopg
from psycopg import sql
from sqlalchemy.engine import make_url

log = logging.getLogger("gaitlab.db_roles")

OWNER_ROLE = "gaitlab_owner"
APP_ROLE = "gaitlab_app"
APPEND_ONLY_TABLE = "audit_event"
READ_ONLY_TABLES = ("alembic_version",)
TABLE_RIGHTS = "SELECT, INSERT, UPDATE, DELETE"
SEQUENCE_RIGHTS = "USAGE, SELECT"


def libpq_kwargs(url: str) -> dict[str, object]:
    """psycopg ``connect()`` arguments of a SQLAlchemy/libpq URL (``postgresql[+psycopg]://…``)."""
    parsed = make_url(url)
    kwargs: dict[str, object] = {
        "host": parsed.host,
        "port": parsed.port,
        "user": parsed.username,
        "password": parsed.password,
        "dbname": parsed.database,
    }
    kwargs.update({k: v for k, v in parsed.query.items() if isinstance(v, str)})  # e.g. ?host=/socket/dir
    return {k: v for k, v in kwargs.items() if v is not None}


def role_of(url: str) -> str:
    """The user name of a database URL."""
    user = make_url(url).username
    if not user:
        raise ValueError("the database URL names no user")
    return user


def grant_app_privileges(owner_url: str, app_role: str) -> None:
    """As the owner (``owner_url``): give ``app_role`` row access to every table and sequence of ``public``,
    none that could change or empty the audit trail, and the same for the owner's future tables."""
    with psycopg.connect(**libpq_kwargs(owner_url), autocommit=False) as conn:  # type: ignore[arg-type]
        app = sql.Identifier(app_role)
        database = conn.execute("SELECT current_database()").fetchone()
        assert database is not None
        statements = [
            sql.SQL("GRANT CONNECT ON DATABASE {} TO {}").format(sql.Identifier(database[0]), app),
            sql.SQL("GRANT USAGE ON SCHEMA public TO {}").format(app),
            sql.SQL(f"GRANT {TABLE_RIGHTS} ON ALL TABLES IN SCHEMA public TO {{}}").format(app),
            sql.SQL(f"GRANT {SEQUENCE_RIGHTS} ON ALL SEQUENCES IN SCHEMA public TO {{}}").format(app),
            # Tables the owner creates later (a migration run by hand, before this runs again).
            sql.SQL(
                f"ALTER DEFAULT PRIVILEGES IN SCHEMA public GRANT {TABLE_RIGHTS} ON TABLES TO {{}}"
            ).format(app),
            sql.SQL(
                f"ALTER DEFAULT PRIVILEGES IN SCHEMA public GRANT {SEQUENCE_RIGHTS} ON SEQUENCES TO {{}}"
            ).format(app),
        ]
        for statement in statements:
            conn.execute(statement)
        existing = {
            row[0]
            for row in conn.execute(
                "SELECT tablename FROM pg_tables WHERE schemaname = 'public' AND tablename = ANY(%s)",
                ([APPEND_ONLY_TABLE, *READ_ONLY_TABLES],),
            )
        }
        if APPEND_ONLY_TABLE in existing:
            conn.execute(
                sql.SQL("REVOKE UPDATE, DELETE, TRUNCATE, TRIGGER, REFERENCES ON {} FROM {}").format(
                    sql.Identifier(APPEND_ONLY_TABLE), app
                )
            )
        for table in READ_ONLY_TABLES:
            if table in existing:
                conn.execute(
                    sql.SQL("REVOKE INSERT, UPDATE, DELETE, TRUNCATE ON {} FROM {}").format(
                        sql.Identifier(table), app
                    )
                )
        conn.commit()


def app_role_problems(url: str) -> list[str]:
    """Why the role of ``url`` could change the audit trail (empty: it is a restricted application role)."""
    with psycopg.connect(**libpq_kwargs(url), autocommit=True) as conn:  # type: ignore[arg-type]
        row = conn.execute(
            """
            SELECT r.rolname, r.rolsuper,
                   c.oid IS NOT NULL AND pg_has_role(r.oid, c.relowner, 'USAGE') AS owns,
                   c.oid IS NOT NULL AND has_table_privilege(r.oid, c.oid, 'UPDATE, DELETE, TRUNCATE') AS can_change
              FROM pg_roles r
              LEFT JOIN pg_class c ON c.oid = to_regclass('public.audit_event')
             WHERE r.rolname = current_user
            """
        ).fetchone()
    assert row is not None
    name, superuser, owns, can_change = row
    problems = []
    if superuser:
        problems.append(f"the role {name!r} is a superuser")
    if owns:
        problems.append(f"the role {name!r} owns audit_event (it could disable the append-only trigger)")
    if can_change:
        problems.append(f"the role {name!r} may UPDATE, DELETE or TRUNCATE audit_event")
    return problems


def warn_unless_restricted(url: str, what: str = "the application") -> list[str]:
    """Log a warning for each :func:`app_role_problems` of ``url``; return them."""
    try:
        problems = app_role_problems(url)
    except psycopg.Error as exc:  # pragma: no cover - the caller's own connection will say more
        log.warning("could not check the database role of %s: %s", what, exc)
        return []
    for problem in problems:
        log.warning(
            "%s connects with too many rights: %s; the audit trail is append-only only for a role that owns "
            "nothing — see docs/operations.md (DATABASE_MIGRATION_URL)",
            what,
            problem,
        )
    return problems
