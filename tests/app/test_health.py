"""`/api/health` reports version, database reachability and migration state."""

from __future__ import annotations

from fastapi.testclient import TestClient
from sqlalchemy import create_engine

from gaitlab import __version__
from gaitlab.app import create_app
from gaitlab.config import Settings
from gaitlab.db import get_db_engine
from gaitlab.platform.migrations import head_revision


def test_health_reports_up_and_migrated(client: TestClient) -> None:
    response = client.get("/api/health")
    assert response.status_code == 200
    body = response.json()
    assert body["status"] == "ok"
    assert body["version"] == __version__
    assert body["database"]["reachable"] is True
    assert body["database"]["migration_head"] == head_revision()
    assert body["database"]["migration_current"] == head_revision()


def test_health_answers_head_as_monitors_send_it(client: TestClient) -> None:
    """Found by the probe: HEAD /api/health was 405, so a monitor checking with HEAD saw the service down."""
    response = client.head("/api/health")
    assert response.status_code == 200
    assert response.headers["content-type"] == "application/json"
    assert response.content == b""
    assert "head" not in client.get("/api/openapi.json").json()["paths"]["/api/health"]


def test_health_is_degraded_with_503_when_database_unreachable(tmp_path) -> None:  # type: ignore[no-untyped-def]
    # Port 9 (discard) on loopback: nothing listens, so the connection is refused at once.
    dead = create_engine(
        "postgresql+psycopg://nobody:x@127.0.0.1:9/none", connect_args={"connect_timeout": 2}
    )
    app = create_app(Settings(database_url=str(dead.url), var_dir=tmp_path))
    app.dependency_overrides[get_db_engine] = lambda: dead
    with TestClient(app) as client:
        response = client.get("/api/health")
        assert client.head("/api/health").status_code == 503
    assert response.status_code == 503
    body = response.json()
    assert body["status"] == "degraded"
    assert body["database"] == {
        "reachable": False,
        "migration_head": head_revision(),
        "migration_current": None,
    }


def test_unknown_api_route_uses_the_error_shape(client: TestClient) -> None:
    response = client.get("/api/v1/does-not-exist")
    assert response.status_code == 404
    assert response.json()["error"] == "not_found"


def test_front_end_is_served_at_root_with_spa_fallback(engine, tmp_path) -> None:  # type: ignore[no-untyped-def]
    dist = tmp_path / "dist"
    (dist / "assets").mkdir(parents=True)
    (dist / "index.html").write_text("<!doctype html><title>GaitLab</title><div id=root></div>")
    (dist / "assets" / "app.js").write_text("console.log('ok')")
    app = create_app(Settings(database_url=str(engine.url), var_dir=tmp_path, frontend_dist=dist))
    with TestClient(app) as client:
        assert "<div id=root>" in client.get("/").text
        assert "<div id=root>" in client.get("/patients/123").text  # client-side route
        assert client.get("/assets/app.js").text == "console.log('ok')"
        assert client.get("/../pyproject.toml").status_code in (200, 404)
        assert "[project]" not in client.get("/..%2Fpyproject.toml").text
