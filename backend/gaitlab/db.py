"""Database engine and the request-scoped session.

The request's session commits or rolls back in exactly one place: :func:`get_session`, and — for the record
of a refused request, which must outlive the rollback — :func:`record_after_rollback` beside it. Repositories
only ``add``/``flush``/query; services never commit.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import AbstractContextManager, contextmanager
from functools import lru_cache
from typing import Annotated

from fastapi import Depends
from sqlalchemy import Engine, create_engine
from sqlalchemy.orm import Session, sessionmaker

from gaitlab.config import get_settings

MAX_SQL_OFFSET = 2**63 - 1
"""PostgreSQL's OFFSET is a bigint: a page further than this is past the end anyway (an empty page)."""


def sql_offset(offset: int) -> int:
    """``offset`` for an SQL OFFSET: beyond bigint it would be the database's "bigint out of range" error,
    so it is capped; the page is empty either way (the probe's ``?offset=10000000000000000000``)."""
    return min(offset, MAX_SQL_OFFSET)


def normalise_url(url: str) -> str:
    """Return ``url`` with the psycopg 3 driver selected (``postgresql://`` → ``postgresql+psycopg://``)."""
    for prefix in ("postgresql://", "postgres://"):
        if url.startswith(prefix):
            return "postgresql+psycopg://" + url[len(prefix) :]
    return url


@lru_cache(maxsize=4)
def get_engine(url: str | None = None) -> Engine:
    """Return the engine for ``url`` (default: the configured ``DATABASE_URL``)."""
    resolved = url or get_settings().database_url
    if not resolved:
        raise RuntimeError("DATABASE_URL is not set (use `gaitlab run` to start an embedded PostgreSQL)")
    # hide_parameters: SQLAlchemy's error texts (logged, and kept in a failed analysis's error) would
    # otherwise carry the statement's values — a patient's name, MRN, birth date.
    return create_engine(
        normalise_url(resolved), pool_pre_ping=True, pool_size=10, max_overflow=20, hide_parameters=True
    )


@lru_cache(maxsize=4)
def _session_factory(engine: Engine) -> sessionmaker[Session]:
    return sessionmaker(bind=engine, expire_on_commit=False)


def get_db_engine() -> Engine:
    """FastAPI dependency: the configured engine (overridden in tests)."""
    return get_engine()


def get_session(engine: Annotated[Engine, Depends(get_db_engine)]) -> Iterator[Session]:
    """FastAPI dependency: one session per request, committed on success, rolled back on any error.

    Nothing else commits or rolls it back, with one exception: code that must leave a trace of a refusal
    (an audit entry, a failed-attempt count) rolls the request's work back early with
    :func:`record_after_rollback` and writes the trace in a unit of its own; the rollback here then finds
    nothing left to undo."""
    session = _session_factory(engine)()
    try:
        yield session
        session.commit()
    except BaseException:
        session.rollback()
        raise
    finally:
        session.close()


UnitOfWork = Callable[[], AbstractContextManager[Session]]
"""Opens one short transaction of its own: committed when the block ends, rolled back on an exception."""


def engine_units(engine: Engine) -> UnitOfWork:
    """Units of work on ``engine`` (the worker's progress updates, the sign-in check of each request)."""

    @contextmanager
    def unit() -> Iterator[Session]:
        with _session_factory(engine)() as session, session.begin():
            yield session

    return unit


@contextmanager
def record_after_rollback(session: Session, units: UnitOfWork) -> Iterator[Session]:
    """Roll the request's work back now, then open a unit of its own for the record of the refusal.

    Used where a request fails but its trace must be kept (the audit entry of a refused request, a failed
    sign-in's throttle count): the request's transaction is rolled back *first*, so nothing of its work is
    kept (in the tests both sessions are savepoints of one connection, and the unit's commit would keep it)
    and the locks it holds (rows taken ``FOR UPDATE``, the audit chain's advisory lock) cannot make the unit
    wait on its own request; the unit then commits on its own. The caller re-raises the error afterwards, and
    :func:`get_session` rolls back the now empty request transaction as usual.

    Parameters
    ----------
    session
        The request's session (:func:`get_session`).
    units
        Opens the unit of its own (:func:`get_units`).

    Yields
    ------
    Session
        The unit's session: committed when the block ends, rolled back if it raises.
    """
    session.rollback()
    with units() as own:
        yield own


def get_units(engine: Annotated[Engine, Depends(get_db_engine)]) -> UnitOfWork:
    """FastAPI dependency: short units of work outside the request's session (overridden in tests)."""
    return engine_units(engine)
