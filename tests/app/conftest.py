"""API test client bound to the rolled-back test session."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from fastapi.testclient import TestClient
from sqlalchemy import Engine
from sqlalchemy.orm import Session

from gaitlab.app import create_app
from gaitlab.config import Settings
from gaitlab.db import get_db_engine, get_session


@pytest.fixture
def client(
    engine: Engine, db_session: Session, tmp_path_factory: pytest.TempPathFactory
) -> Iterator[TestClient]:
    settings = Settings(database_url=str(engine.url), var_dir=tmp_path_factory.mktemp("var"))
    app = create_app(settings)

    def _session() -> Iterator[Session]:
        yield db_session
        db_session.commit()

    app.dependency_overrides[get_db_engine] = lambda: engine
    app.dependency_overrides[get_session] = _session
    with TestClient(app) as test_client:
        yield test_client
