"""Run and inspect the Alembic migrations (``migrations/``) from code."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from alembic import command
from alembic.config import Config
from alembic.runtime.migration import MigrationContext
from alembic.script import ScriptDirectory
from sqlalchemy import Engine

from gaitlab.config import REPO_ROOT

EXTERNAL_TABLE_PREFIXES = ("procrastinate_",)
"""Tables created by migrations but owned by a library (procrastinate's queue): no model describes them."""


def include_object(obj: Any, name: str | None, type_: str, reflected: bool, compare_to: Any) -> bool:
    """Alembic ``include_object`` hook: leave the library-owned tables out of autogenerate comparisons."""
    table = getattr(obj, "table", None)
    table_name = name if type_ == "table" else getattr(table, "name", None)
    return not (table_name or "").startswith(EXTERNAL_TABLE_PREFIXES)


def _alembic_root() -> Path:
    """The checkout (``alembic.ini`` and ``migrations/`` beside ``backend/``), or — for an installed package, as in
    the docker image — the working directory holding them."""
    for root in (REPO_ROOT, Path.cwd()):
        if (root / "alembic.ini").is_file() and (root / "migrations").is_dir():
            return root
    raise RuntimeError(f"alembic.ini and migrations/ not found in {REPO_ROOT} or {Path.cwd()}")


def alembic_config(url: str | None = None) -> Config:
    """Return the Alembic config of this repository, optionally bound to ``url``."""
    root = _alembic_root()
    cfg = Config(str(root / "alembic.ini"))
    cfg.set_main_option("script_location", str(root / "migrations"))
    if url:
        cfg.set_main_option("sqlalchemy.url", url.replace("%", "%%"))
    return cfg


def upgrade_head(url: str) -> None:
    """Apply every pending migration to the database at ``url``."""
    command.upgrade(alembic_config(url), "head")


def prepare_database(app_url: str, migration_url: str | None = None) -> list[str]:
    """Bring the database up to date before the application connects with ``app_url``.

    With ``migration_url`` (the owner's; another role than ``app_url``'s) the owner applies the migrations and
    then grants the application role its row access (:func:`gaitlab.platform.db_roles.grant_app_privileges`:
    every run, so the tables of new migrations are covered and the audit trail's revocations hold). Without
    it the application's own role migrates. Either way a warning is logged when the application's role could
    change the audit trail; the problems are returned.
    """
    from gaitlab.platform import db_roles

    if migration_url and db_roles.role_of(migration_url) != db_roles.role_of(app_url):
        upgrade_head(migration_url)
        db_roles.grant_app_privileges(migration_url, db_roles.role_of(app_url))
    else:
        upgrade_head(migration_url or app_url)
    return db_roles.warn_unless_restricted(app_url)


def head_revision() -> str | None:
    """The newest revision in ``migrations/versions``."""
    return ScriptDirectory.from_config(alembic_config()).get_current_head()


def current_revision(engine: Engine) -> str | None:
    """The revision the database at ``engine`` is at (None when it has no migrations applied)."""
    with engine.connect() as conn:
        return MigrationContext.configure(conn).get_current_revision()
