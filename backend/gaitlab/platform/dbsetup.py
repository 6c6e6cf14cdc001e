"""``python -m gaitlab.platform.dbsetup``: prepare the database of a deployment before its servers and workers
start (docker compose runs it as the one-shot ``migrate`` service).

Reads ``DATABASE_MIGRATION_URL`` (the owner: runs the migrations) and ``DATABASE_URL`` (the application role).
When the application role does not exist yet and the owner may create roles (compose: the ``db`` service's
superuser), it is created with the password of ``DATABASE_URL`` and no other rights. Then the migrations run
as the owner and the application role gets row access only (:mod:`gaitlab.platform.db_roles`). Exits 2 when
a URL is missing, 1 when the application role would still be able to change the audit trail.
"""

from __future__ import annotations

import logging
import sys

import psycopg
from psycopg import sql
from sqlalchemy.engine import make_url

from gaitlab.config import Settings
from gaitlab.platform import db_roles
from gaitlab.platform.migrations import prepare_database

log = logging.getLogger("gaitlab.dbsetup")


def ensure_app_role(owner_url: str, app_url: str) -> bool:
    """Create the role of ``app_url`` (LOGIN, its password, nothing else) unless it exists; True if created."""
    app = make_url(app_url)
    role = db_roles.role_of(app_url)
    with psycopg.connect(**db_roles.libpq_kwargs(owner_url), autocommit=True) as conn:  # type: ignore[arg-type]
        if conn.execute("SELECT 1 FROM pg_roles WHERE rolname = %s", (role,)).fetchone():
            return False
        if app.password is None:
            raise RuntimeError(f"DATABASE_URL has no password for the role {role!r} to be created with")
        conn.execute(
            sql.SQL(
                "CREATE ROLE {} LOGIN NOSUPERUSER NOCREATEDB NOCREATEROLE NOREPLICATION NOBYPASSRLS PASSWORD {}"
            ).format(sql.Identifier(role), sql.Literal(app.password))
        )
    return True


def main() -> int:
    logging.basicConfig(level=logging.INFO, format="[gaitlab dbsetup] %(message)s")
    try:
        settings = Settings()
    except ValueError as exc:  # a setting refused (pydantic's message names it): one message, no traceback
        print(f"gaitlab dbsetup: invalid configuration: {exc}", file=sys.stderr)
        return 2
    if not settings.database_url or not settings.database_migration_url:
        print(
            "gaitlab dbsetup: set DATABASE_URL (the application role) and DATABASE_MIGRATION_URL (the owner)",
            file=sys.stderr,
        )
        return 2
    if db_roles.role_of(settings.database_url) != db_roles.role_of(settings.database_migration_url):
        try:
            if ensure_app_role(settings.database_migration_url, settings.database_url):
                log.info("created the role %s", db_roles.role_of(settings.database_url))
        except psycopg.errors.InsufficientPrivilege:
            print(
                f"gaitlab dbsetup: the role {db_roles.role_of(settings.database_url)!r} does not exist and "
                "the owner may not create roles: create it (docs/operations.md)",
                file=sys.stderr,
            )
            return 1
    problems = prepare_database(settings.database_url, settings.database_migration_url)
    if problems:
        return 1
    log.info("migrations applied; %s has row access only", db_roles.role_of(settings.database_url))
    return 0


if __name__ == "__main__":  # pragma: no cover - exercised in tests through a subprocess
    sys.exit(main())
