"""`gaitlab run`: the whole app on one machine — embedded database, migrations, demo seed, worker, server."""

from __future__ import annotations

import logging
import os
import signal
import subprocess
import sys

import uvicorn
from fastapi import FastAPI
from sqlalchemy.orm import Session

from gaitlab.config import Settings
from gaitlab.db import get_engine
from gaitlab.platform.access_log import install_access_log_redaction
from gaitlab.platform.embedded_pg import EmbeddedPostgres
from gaitlab.platform.migrations import prepare_database
from gaitlab.platform.seed import seed_demo

log = logging.getLogger("gaitlab.run")

WORKER_ARGV: list[str] | None = ["-m", "gaitlab.analyses.worker"]
"""Command line of the analysis worker started next to the server (``python -m gaitlab.analyses.worker``)."""


def _say(message: str) -> None:
    print(f"[gaitlab] {message}", flush=True)


def _terminate(signum: int, _frame: object) -> None:
    raise SystemExit(128 + signum)


def server_config(settings: Settings, app: FastAPI) -> uvicorn.Config:
    """Uvicorn's configuration for ``app`` (``gaitlab run`` and ``gaitlab serve``).

    Without uvicorn's own X-Forwarded-For handling, which believes 127.0.0.1 by default — the app trusts
    only the proxies of TRUSTED_PROXIES (gaitlab.app.create_app). With uvicorn's h11 protocol and its
    ``h11_max_incomplete_event_size`` = MAX_HEADER_BYTES: h11 buffers at most that many bytes of an
    unfinished request line and headers, then answers 400 and closes (httptools, uvicorn's default, buffers
    them without bound). A complete block over the limit is refused 431 by
    :class:`gaitlab.limits.HeaderLimitMiddleware`. The access log keeps no free text of the query string
    (:mod:`gaitlab.platform.access_log`: an upload's file name often names the patient).
    """
    config = uvicorn.Config(
        app,
        host=settings.host,
        port=settings.port,
        log_level=settings.log_level,
        proxy_headers=False,
        http="h11",
        h11_max_incomplete_event_size=settings.max_header_bytes,
    )
    # after uvicorn.Config, which (re)configures its loggers
    install_access_log_redaction()
    return config


def serve(settings: Settings) -> int:
    """Serve the app only (``gaitlab serve``: the Docker image's server; the database is DATABASE_URL's,
    migrated beforehand; the analysis worker runs elsewhere)."""
    from gaitlab.app import create_app

    uvicorn.Server(server_config(settings, create_app(settings))).run()
    return 0


def run(settings: Settings) -> int:
    """Start everything and serve until Ctrl-C; stop the worker and the embedded database cleanly."""
    embedded: EmbeddedPostgres | None = None
    worker: subprocess.Popen[bytes] | None = None
    # SIGTERM (systemd, `timeout`, `docker stop`) before uvicorn installs its own handlers — during start-up
    # or migrations — must still reach the `finally` below, or the embedded PostgreSQL is left running.
    signal.signal(signal.SIGTERM, _terminate)
    try:
        url = settings.database_url
        migration_url = settings.database_migration_url
        if not url:
            embedded = EmbeddedPostgres(settings.var_dir / "postgres", settings.embedded_pg_port)
            _say(f"starting embedded PostgreSQL in {embedded.data_dir} on 127.0.0.1:{embedded.port}")
            embedded.start()
            roles = embedded.ensure_roles()
            url, migration_url = roles.app, roles.owner
            _say(
                "database roles: gaitlab_owner runs the migrations, the server and worker connect as gaitlab_app"
            )
        else:
            _say("using DATABASE_URL" + (" (migrations: DATABASE_MIGRATION_URL)" if migration_url else ""))
        # The worker inherits the environment: it connects with the application role too.
        os.environ["DATABASE_URL"] = url
        os.environ.pop("DATABASE_MIGRATION_URL", None)
        settings.database_url = url
        _say("applying migrations")
        prepare_database(url, migration_url)
        with Session(get_engine(url)) as session:
            login = seed_demo(session)
            session.commit()
        _say(f"demo login: {login.email} / {login.password}")
        _say(
            f"demo admin: {login.admin_email} / {login.admin_password} / TOTP secret {login.admin_totp_secret} "
            "(add it to an authenticator app; admins sign in with its 6-digit code)"
        )
        if WORKER_ARGV:
            worker = subprocess.Popen([sys.executable, *WORKER_ARGV], env=os.environ.copy())
            _say(f"analysis worker started (pid {worker.pid})")
        _say(f"serving http://{settings.host}:{settings.port}  (Ctrl-C stops)")
        from gaitlab.app import create_app

        uvicorn.Server(server_config(settings, create_app(settings))).run()
        return 0
    finally:
        if worker is not None and worker.poll() is None:
            worker.send_signal(signal.SIGTERM)
            try:
                worker.wait(timeout=15)
            except subprocess.TimeoutExpired:
                worker.kill()
            _say("analysis worker stopped")
        if embedded is not None:
            embedded.stop()
            _say("embedded PostgreSQL stopped")
