"""Test fixtures shared by the whole suite.

The database tests run against a real, throwaway PostgreSQL cluster created for the run (initdb in a temp
directory, on a free port); its schema is built by running the Alembic migrations as the owner role, the tests
(and the app under test) connect as the restricted application role — as `make run` does — and every test runs
in a transaction that is rolled back afterwards.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest
from sqlalchemy import Engine, create_engine
from sqlalchemy.orm import Session

from gaitlab.platform.embedded_pg import EmbeddedPostgres, RoleUrls, free_port

REPO_ROOT = Path(__file__).resolve().parents[1]
SHARED_DATA = REPO_ROOT.parent / "shared" / "data"


@pytest.fixture(scope="session")
def shared_data() -> Path:
    """The real recordings beside the checkout (``../shared/data``); skips when absent."""
    if not SHARED_DATA.is_dir():
        pytest.skip(f"real recordings not available: {SHARED_DATA} does not exist")
    return SHARED_DATA


@pytest.fixture(scope="session")
def pg_cluster() -> Iterator[EmbeddedPostgres]:
    """A throwaway PostgreSQL cluster for this test run (removed afterwards)."""
    root = Path(tempfile.mkdtemp(prefix="gaitlab-test-pg-"))
    root.chmod(0o755)
    cluster = EmbeddedPostgres(root / "data", free_port())
    cluster.start()
    try:
        yield cluster
    finally:
        cluster.stop()
        shutil.rmtree(root, ignore_errors=True)


@pytest.fixture(scope="session")
def db_roles(pg_cluster: EmbeddedPostgres) -> RoleUrls:
    """The test database's owner (runs the migrations) and application role (what the app connects as)."""
    return pg_cluster.ensure_roles()


@pytest.fixture(scope="session")
def database_url(db_roles: RoleUrls) -> str:
    """URL of the migrated test database as the application role (the schema comes from ``alembic upgrade
    head`` run by the owner, which then grants the application role its row access)."""
    from gaitlab.config import get_settings
    from gaitlab.db import get_engine
    from gaitlab.platform.migrations import prepare_database

    url = db_roles.app
    assert prepare_database(url, db_roles.owner) == []
    os.environ["DATABASE_URL"] = url
    get_settings.cache_clear()
    get_engine.cache_clear()
    return url


@pytest.fixture(scope="session")
def engine(database_url: str) -> Iterator[Engine]:
    eng = create_engine(database_url)
    yield eng
    eng.dispose()


@pytest.fixture
def db_session(engine: Engine) -> Iterator[Session]:
    """A session inside an outer transaction that is rolled back after the test (commits become savepoints)."""
    connection = engine.connect()
    outer = connection.begin()
    session = Session(bind=connection, join_transaction_mode="create_savepoint", expire_on_commit=False)
    try:
        yield session
    finally:
        session.close()
        outer.rollback()
        connection.close()
