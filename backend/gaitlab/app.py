"""The FastAPI application: the API under ``/api`` and the built front end at ``/``.

Reading guide (one upload, request → chart, file by file): ``docs/architecture.md``.
"""

from __future__ import annotations

import gc
import logging
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from pathlib import Path

from fastapi import APIRouter, FastAPI
from fastapi.responses import FileResponse, HTMLResponse, Response
from fastapi.staticfiles import StaticFiles
from uvicorn.middleware.proxy_headers import ProxyHeadersMiddleware

from gaitlab import __version__
from gaitlab.config import PLACEHOLDER_BASE_URL, Settings, get_settings
from gaitlab.errors import ErrorOut, install_error_handlers
from gaitlab.health.endpoints import router as health_router
from gaitlab.idempotency.service import install_replay_handler
from gaitlab.limits import (
    BodyLimitMiddleware,
    ConcurrencyGateMiddleware,
    HeaderLimitMiddleware,
    password_gate,
    report_gate,
)
from gaitlab.platform.access_log import install_access_log_redaction
from gaitlab.security import SecurityHeadersMiddleware
from gaitlab.v1 import router as v1_router

log = logging.getLogger("gaitlab.app")

API_DESCRIPTION = """
GaitLab's REST API. Patients, visits, recordings and analyses live under the versioned prefix `/api/v1`;
`/api/health` reports the service's state. Every error has the body `{"error": code, "detail": text}`.
"""

_NOT_BUILT = """<!doctype html><html lang="en"><head><meta charset="utf-8"><title>GaitLab</title></head>
<body><main><h1>GaitLab</h1><p>The front end is not built. Run <code>make run</code>
(or <code>npm --prefix frontend run build</code>); the API is at <a href="/api/docs">/api/docs</a>.</p>
</main></body></html>"""


def _mount_frontend(app: FastAPI, dist: Path) -> None:
    index = dist / "index.html"
    if (dist / "assets").is_dir():
        app.mount("/assets", StaticFiles(directory=dist / "assets"), name="assets")

    @app.get("/{path:path}", include_in_schema=False)
    def spa(path: str) -> Response:
        if path.startswith("api/") or path == "api":
            return Response(
                content='{"error":"not_found","detail":"no such API route"}',
                status_code=404,
                media_type="application/json",
            )
        candidate = (dist / path).resolve()
        if path and candidate.is_file() and dist.resolve() in candidate.parents:
            return FileResponse(candidate)
        if index.is_file():
            return FileResponse(index, headers={"Cache-Control": "no-cache"})
        return HTMLResponse(_NOT_BUILT)


@asynccontextmanager
async def _lifespan(app: FastAPI) -> AsyncIterator[None]:
    if app.state.settings.public_base_url == PLACEHOLDER_BASE_URL:
        log.warning(
            "PUBLIC_BASE_URL is not set: FHIR exports name their code and identifier systems under the "
            "placeholder %s; set it to this deployment's URL before the first export to an EHR",
            PLACEHOLDER_BASE_URL,
        )
    # Everything loaded at start (FastAPI, SQLAlchemy, pydantic models, the OpenAPI schema: ~250 000
    # objects) lives as long as the process; moved out of the collector's generations, a full collection no
    # longer walks them (full collections were the p95 spikes; timings in docs/operations.md).
    gc.collect()
    gc.freeze()
    yield


def create_app(settings: Settings | None = None) -> FastAPI:
    """Build the application (routers, error handlers, static front end)."""
    settings = settings or get_settings()
    # also when uvicorn is started some other way than gaitlab.platform.runner.server_config
    install_access_log_redaction()
    app = FastAPI(
        title="GaitLab API",
        version=__version__,
        description=API_DESCRIPTION,
        openapi_url="/api/openapi.json",
        docs_url="/api/docs",
        redoc_url=None,
        responses={422: {"model": ErrorOut, "description": "Validation error"}},
        lifespan=_lifespan,
    )
    app.state.settings = settings
    # Innermost first: CPU-heavy routes admitted a few at a time, inside the body limit, inside the header
    # limit, inside the security headers.
    app.add_middleware(
        ConcurrencyGateMiddleware,
        gates=[
            password_gate(settings.password_hash_concurrency, settings.password_hash_queue),
            report_gate(settings.report_concurrency, settings.report_queue),
        ],
    )
    app.add_middleware(BodyLimitMiddleware, max_body_bytes=settings.max_body_bytes)
    app.add_middleware(HeaderLimitMiddleware, max_header_bytes=settings.max_header_bytes)
    app.add_middleware(SecurityHeadersMiddleware)
    if settings.trusted_proxies.strip():
        # The client's address (throttles, audit) from X-Forwarded-For only when a named proxy sent it; the
        # servers are started without uvicorn's own proxy-headers handling (it trusts 127.0.0.1 by default).
        app.add_middleware(ProxyHeadersMiddleware, trusted_hosts=settings.trusted_proxies)
    install_error_handlers(app)
    install_replay_handler(app)
    api = APIRouter(prefix="/api")
    api.include_router(health_router)
    api.include_router(v1_router)
    app.include_router(api)
    _mount_frontend(app, settings.frontend_dist)
    return app
