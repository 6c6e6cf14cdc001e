"""docker-compose.yml is checked against the real entry points (no Docker engine runs here)."""

from __future__ import annotations

import importlib
import os
import re
import subprocess
import sys
from pathlib import Path

import yaml
from alembic.config import Config
from sqlalchemy.engine import make_url

from gaitlab.app import create_app
from gaitlab.cli import _cmd_serve, build_parser
from gaitlab.platform.runner import WORKER_ARGV

REPO = Path(__file__).resolve().parents[2]


def _compose() -> dict:  # type: ignore[type-arg]
    return yaml.safe_load((REPO / "docker-compose.yml").read_text())


def test_services_and_volumes() -> None:
    compose = _compose()
    services = compose["services"]
    assert {"db", "api", "worker"} <= set(services)
    assert services["db"]["image"].startswith("postgres:16")
    assert any(v.startswith("pgdata:") for v in services["db"]["volumes"])
    assert "pgdata" in compose["volumes"]
    assert services["api"]["depends_on"]["db"]["condition"] == "service_healthy"


def test_db_healthcheck_uses_pg_isready() -> None:
    check = _compose()["services"]["db"]["healthcheck"]
    assert check["test"][0] == "CMD-SHELL"
    assert "pg_isready" in check["test"][1]


def test_migrate_runs_first_as_the_owner_then_api_and_worker_as_the_app_role() -> None:
    services = _compose()["services"]
    migrate = services["migrate"]
    assert migrate["build"] == services["api"]["build"]
    assert migrate["command"] == ["python", "-m", "gaitlab.platform.dbsetup"]
    assert callable(importlib.import_module(migrate["command"][-1]).main)
    assert migrate["environment"]["DATABASE_MIGRATION_URL"].startswith("${DATABASE_MIGRATION_URL")
    assert migrate["environment"]["DATABASE_URL"].startswith("${DATABASE_URL")
    assert migrate["depends_on"]["db"]["condition"] == "service_healthy"
    for name in ("api", "worker"):
        service = services[name]
        assert service["depends_on"]["migrate"]["condition"] == "service_completed_successfully"
        # env_file brings every variable of .env: the owner's credentials are blanked for the servers
        assert service["environment"]["DATABASE_MIGRATION_URL"] == ""
        assert service["environment"]["POSTGRES_PASSWORD"] == ""
        assert "alembic" not in " ".join(service["command"])
    # the example's application role is not the owner
    example = dict(re.findall(r"^([A-Z_]+)=(.*)$", (REPO / ".env.example").read_text(), flags=re.M))
    assert make_url(example["DATABASE_URL"]).username != make_url(example["DATABASE_MIGRATION_URL"]).username
    assert make_url(example["DATABASE_MIGRATION_URL"]).username == example["POSTGRES_USER"]


def test_api_command_runs_the_real_app_factory() -> None:
    command = _compose()["services"]["api"]["command"]
    assert command[0] == "gaitlab"
    args = build_parser().parse_args(command[1:])
    # `gaitlab serve`: the app of create_app with the uvicorn configuration of `gaitlab run`
    assert args.func is _cmd_serve
    assert (args.host, args.port) == ("0.0.0.0", 8000)
    # The factory it serves really builds the app that serves /api/health.
    assert "/api/health" in create_app().openapi()["paths"]
    # alembic.ini copied into the image points at the migrations folder.
    assert Config(str(REPO / "alembic.ini")).get_main_option("script_location") == "migrations"


def test_api_healthcheck_probes_the_health_endpoint_on_the_served_port() -> None:
    api = _compose()["services"]["api"]
    probe = " ".join(api["healthcheck"]["test"])
    port = re.search(r"--port (\d+)", " ".join(api["command"]))
    assert port is not None
    assert f"127.0.0.1:{port.group(1)}/api/health" in probe
    assert any(p.endswith(f":{port.group(1)}") for p in api["ports"])


def test_environment_comes_from_env_file_and_example_lists_every_variable() -> None:
    compose = _compose()
    example = (REPO / ".env.example").read_text()
    declared = set(re.findall(r"^([A-Z_]+)=", example, flags=re.M))
    used = set(re.findall(r"\$\{([A-Z_]+)", (REPO / "docker-compose.yml").read_text()))
    assert used <= declared, f"variables used by compose but missing from .env.example: {used - declared}"
    for service in compose["services"].values():
        assert service.get("env_file") == ".env"
    assert not (REPO / ".env").exists() or ".env" in (REPO / ".gitignore").read_text()


def test_worker_service_runs_the_real_worker_entry_point() -> None:
    services = _compose()["services"]
    worker = services["worker"]
    assert worker["build"] == services["api"]["build"]  # the same image
    assert worker["command"] == ["python", "-m", "gaitlab.analyses.worker"]
    assert worker["depends_on"]["db"]["condition"] == "service_healthy"
    assert worker["environment"]["DATABASE_URL"].startswith("${DATABASE_URL")
    # It reads the raw files the API stored from the database: no volume shared with the api (or any).
    assert "volumes" not in worker
    assert "volumes" not in services["api"]
    assert set(_compose()["volumes"]) == {"pgdata"}
    # The module named there exists and is the worker `gaitlab run` starts next to the server.
    module = importlib.import_module(worker["command"][-1])
    assert callable(module.main)
    assert worker["command"][1:] == WORKER_ARGV


def test_worker_entry_point_refuses_to_start_without_a_database(tmp_path: Path) -> None:
    env = {k: v for k, v in os.environ.items() if k != "DATABASE_URL"}
    done = subprocess.run(
        [sys.executable, "-m", "gaitlab.analyses.worker"],
        env=env,
        cwd=tmp_path,
        capture_output=True,
        timeout=60,
    )
    assert done.returncode == 2
    assert b"DATABASE_URL is not set" in done.stderr


def test_dockerfile_builds_front_end_and_installs_backend() -> None:
    dockerfile = (REPO / "Dockerfile").read_text()
    assert "npm ci" in dockerfile
    assert "npm run build" in dockerfile
    assert "pip install" in dockerfile
    assert "COPY migrations/" in dockerfile
