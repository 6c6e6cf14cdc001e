"""While the database restarts: requests are answered 503 (retry) in the one error shape, not 500, and no
statement's values — patient data — reach the log or an error text."""

from __future__ import annotations

import logging

import pytest
from fastapi.testclient import TestClient
from sqlalchemy import text
from sqlalchemy.exc import OperationalError

from gaitlab.app import create_app
from gaitlab.config import Settings
from gaitlab.db import get_engine
from gaitlab.platform.embedded_pg import free_port

NAME = "Jane Doe"
BIRTH = "1948-11-02"


def test_a_lost_connection_error_carries_no_statement_values(database_url: str) -> None:
    """The app's engine (gaitlab.db.get_engine): a statement on a connection the server dropped (what a
    database restart does to every open connection) fails without the values in its text."""
    engine = get_engine(database_url)
    with engine.connect() as victim, engine.connect() as other:
        pid = victim.execute(text("SELECT pg_backend_pid()")).scalar_one()
        assert other.execute(text("SELECT pg_terminate_backend(:pid)"), {"pid": pid}).scalar_one()
        with pytest.raises(OperationalError) as raised:
            victim.execute(
                text("SELECT CAST(:name AS text), CAST(:birth AS date)"), {"name": NAME, "birth": BIRTH}
            )
    message = str(raised.value)
    assert NAME not in message
    assert BIRTH not in message


def test_requests_while_the_database_is_down_get_503_and_no_patient_data_is_logged(
    caplog: pytest.LogCaptureFixture,
) -> None:
    down = f"postgresql+psycopg://gaitlab_app:secret-password@127.0.0.1:{free_port()}/gaitlab"
    app = create_app(Settings(database_url=down))
    app.dependency_overrides.clear()
    # the app's own engine for the unreachable URL (the tests' overrides are not installed here)
    from gaitlab.db import get_db_engine

    app.dependency_overrides[get_db_engine] = lambda: get_engine(down)
    with caplog.at_level(logging.INFO), TestClient(app, raise_server_exceptions=False) as client:
        response = client.post("/api/v1/auth/login", json={"email": "jane.doe@clinic.test", "password": "pw"})
    assert response.status_code == 503, response.text
    assert response.json()["error"] == "service_unavailable"
    assert "retry" in response.json()["detail"]
    assert response.headers["retry-after"]
    assert "secret-password" not in caplog.text
    assert "jane.doe" not in caplog.text
