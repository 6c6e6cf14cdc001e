"""A wrong setting stops the server and the worker at start with one message naming the variable and what
is expected (also the migrations' ``dbsetup``) — no traceback, no echo of the value (a password, a key) — instead of a 500 at the first request
(an outside probe: DATABASE_URL=notaurl answered /api/health 500, PUBLIC_BASE_URL without a scheme failed
every FHIR export with a 500, LOG_LEVEL=verbose a KeyError traceback). Runs the real entry points."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from gaitlab.config import Settings

pytestmark = pytest.mark.timeout(120)

SERVE = ["-c", "from gaitlab.cli import entry; entry()", "serve", "--host", "127.0.0.1", "--port", "1"]
WORKER = ["-m", "gaitlab.analyses.worker"]
DBSETUP = ["-m", "gaitlab.platform.dbsetup"]

CASES = {
    "not a URL": ("DATABASE_URL", "notaurl-with-s3cret", "DATABASE_URL is not a database URL"),
    "not PostgreSQL": ("DATABASE_URL", "mysql://u:s3cret@db/gaitlab", "GaitLab needs PostgreSQL"),
    "owner URL": ("DATABASE_MIGRATION_URL", "s3cret", "DATABASE_MIGRATION_URL is not a database URL"),
    "no scheme": (
        "PUBLIC_BASE_URL",
        "gaitlab.s3cret.example",
        "PUBLIC_BASE_URL must be an absolute http(s) URL",
    ),
    "a query": ("PUBLIC_BASE_URL", "https://gl.example/?s3cret=1", "PUBLIC_BASE_URL must not have a query"),
    "ftp EHR": ("EHR_FHIR_BASE_URL", "ftp://s3cret.example", "EHR_FHIR_BASE_URL must be an absolute http(s)"),
    "log level": ("LOG_LEVEL", "s3cret", "LOG_LEVEL must be one of critical, error, warning, info, debug"),
    "short key": ("JWT_SECRET", "s3cret", "jwt_secret"),
}


WORKER_CASES = ("not a URL", "no scheme", "log level", "short key")  # the worker reads the same Settings


@pytest.mark.parametrize(
    ("argv", "case"),
    [(SERVE, c) for c in CASES] + [(WORKER, c) for c in WORKER_CASES] + [(DBSETUP, "owner URL")],
    ids=[f"serve-{c}" for c in CASES] + [f"worker-{c}" for c in WORKER_CASES] + ["dbsetup-owner URL"],
)
def test_a_wrong_setting_stops_the_start_with_a_clear_message(argv: list[str], case: str) -> None:
    variable, value, expected = CASES[case]
    env = {k: v for k, v in os.environ.items() if k not in ("DATABASE_URL", "DATABASE_MIGRATION_URL")}
    env["DATABASE_URL"] = "postgresql+psycopg://gaitlab_app:pw@127.0.0.1:1/gaitlab"
    env[variable] = value
    done = subprocess.run([sys.executable, *argv], env=env, capture_output=True, text=True, timeout=30)
    assert done.returncode == 2, done.stderr
    assert expected in done.stderr, done.stderr
    assert "Traceback" not in done.stderr
    assert "s3cret" not in done.stderr + done.stdout  # the refused value is not echoed


def test_base_urls_are_kept_without_a_trailing_slash() -> None:
    settings = Settings(
        public_base_url="https://gaitlab.clinic.example/", ehr_fhir_base_url="http://127.0.0.1:9/r4/"
    )
    assert settings.public_base_url == "https://gaitlab.clinic.example"
    assert settings.ehr_fhir_base_url == "http://127.0.0.1:9/r4"
    assert Settings(log_level="WARNING", ehr_fhir_base_url="").log_level == "warning"
    assert Settings(ehr_fhir_base_url="").ehr_fhir_base_url is None
