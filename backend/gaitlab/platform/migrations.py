"""Run and inspect the Alembic migrations (``migrations/``) from code."""

from __future__ import annotations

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


def alembic_config(url: str | None = None) -> Config:
    """Return the Alembic config of this repository, optionally bound to ``url``."""
    cfg = Config(str(REPO_ROOT / "alembic.ini"))
    cfg.set_main_option("script_location", str(REPO_ROOT / "migrations"))
    if url:
        cfg.set_main_option("sqlalchemy.url", url.replace("%", "%%"))
    return cfg


def upgrade_head(url: str) -> None:
    """Apply every pending migration to the database at ``url``."""
    command.upgrade(alembic_config(url), "head")


def head_revision() -> str | None:
    """The newest revision in ``migrations/versions``."""
    return ScriptDirectory.from_config(alembic_config()).get_current_head()


def current_revision(engine: Engine) -> str | None:
    """The revision the database at ``engine`` is at (None when it has no migrations applied)."""
    with engine.connect() as conn:
        return MigrationContext.configure(conn).get_current_revision()
