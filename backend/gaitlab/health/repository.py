"""The health probe's query."""

from __future__ import annotations

from sqlalchemy import Engine, text


def ping(engine: Engine) -> None:
    """Run ``SELECT 1`` on a connection of ``engine`` (raises SQLAlchemyError when the database is unreachable)."""
    with engine.connect() as conn:
        conn.execute(text("SELECT 1"))
