"""One error shape for the whole API: ``{"error": code, "detail": text}``."""

from __future__ import annotations

import logging

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from pydantic import BaseModel, Field
from sqlalchemy.exc import DataError, IntegrityError, OperationalError
from sqlalchemy.exc import TimeoutError as PoolTimeoutError
from starlette.exceptions import HTTPException as StarletteHTTPException

log = logging.getLogger(__name__)

_CODES = {
    400: "bad_request",
    401: "unauthorized",
    403: "forbidden",
    404: "not_found",
    405: "method_not_allowed",
    409: "conflict",
    413: "payload_too_large",
    415: "unsupported_media_type",
    422: "validation_error",
    429: "too_many_requests",
    503: "service_unavailable",
}


class ErrorOut(BaseModel):
    """The body of every error response."""

    error: str = Field(description="Machine-readable error code", examples=["not_found"])
    detail: str = Field(description="Human-readable explanation", examples=["patient 42 does not exist"])


class ApiError(Exception):
    """An error the API reports to its caller with a status, a code and a clear detail."""

    def __init__(self, status_code: int, error: str, detail: str) -> None:
        super().__init__(detail)
        self.status_code = status_code
        self.error = error
        self.detail = detail
        self.headers: dict[str, str] = {}

    def with_headers(self, headers: dict[str, str]) -> ApiError:
        """The same error, answered with extra response headers (``Retry-After``, ``WWW-Authenticate``)."""
        self.headers = {**self.headers, **headers}
        return self


def status_of(exc: BaseException) -> int:
    """The status the handlers below answer ``exc`` with (the audit trail records the one that was sent)."""
    if isinstance(exc, ApiError | StarletteHTTPException):
        return exc.status_code
    if isinstance(exc, RequestValidationError | DataError):
        return 422
    if isinstance(exc, IntegrityError):
        return 409 if getattr(exc.orig, "sqlstate", None) == "23505" else 422
    if isinstance(exc, PoolTimeoutError | OperationalError):
        return 503
    return 500


def _body(error: str, detail: str) -> dict[str, str]:
    return {"error": error, "detail": detail}


def install_error_handlers(app: FastAPI) -> None:
    """Register handlers so that every error, including unexpected ones, has the one shape."""

    @app.exception_handler(ApiError)
    async def _api_error(_: Request, exc: ApiError) -> JSONResponse:
        return JSONResponse(
            _body(exc.error, exc.detail), status_code=exc.status_code, headers=exc.headers or None
        )

    @app.exception_handler(StarletteHTTPException)
    async def _http_error(_: Request, exc: StarletteHTTPException) -> JSONResponse:
        code = _CODES.get(exc.status_code, "error")
        return JSONResponse(_body(code, str(exc.detail)), status_code=exc.status_code, headers=exc.headers)

    @app.exception_handler(RequestValidationError)
    async def _validation_error(_: Request, exc: RequestValidationError) -> JSONResponse:
        parts = []
        for err in exc.errors():
            where = ".".join(str(p) for p in err.get("loc", ()))
            parts.append(f"{where}: {err.get('msg', 'invalid')}")
        return JSONResponse(_body("validation_error", "; ".join(parts) or "invalid request"), status_code=422)

    @app.exception_handler(IntegrityError)
    async def _integrity_error(_: Request, exc: IntegrityError) -> JSONResponse:
        # Services check what they can first; this is the database's last word (a race, a constraint).
        sqlstate = getattr(exc.orig, "sqlstate", None)
        diag = getattr(exc.orig, "diag", None)
        constraint = getattr(diag, "constraint_name", None) or "a constraint"
        if sqlstate == "23505":
            return JSONResponse(_body("conflict", f"already exists (unique constraint {constraint})"), 409)
        return JSONResponse(_body("validation_error", f"rejected by the database ({constraint})"), 422)

    @app.exception_handler(DataError)
    async def _data_error(_: Request, exc: DataError) -> JSONResponse:
        # A value the request validation let through but PostgreSQL cannot store or compare (a NUL character
        # in a text, a number out of a column's range): the caller's input, so 422 rather than a 500.
        if "NUL" in str(exc.orig):
            detail = "text values must not contain NUL (0x00) characters"
        else:
            detail = f"a value is not valid for the database: {str(exc.orig).splitlines()[0]}"
        return JSONResponse(_body("validation_error", detail), 422)

    @app.exception_handler(PoolTimeoutError)
    async def _pool_timeout(_: Request, exc: PoolTimeoutError) -> JSONResponse:
        log.warning("database connection pool exhausted: %s", exc)
        return JSONResponse(
            _body("service_unavailable", "the database is busy (no free connection); retry in a moment"),
            status_code=503,
            headers={"Retry-After": "2"},
        )

    @app.exception_handler(OperationalError)
    async def _database_unreachable(_: Request, exc: OperationalError) -> JSONResponse:
        # The connection was lost or refused (a database restart, a failover): the client may retry. Logged
        # without the statement and its values (patient data), only the driver's first line.
        reason = str(exc.orig).splitlines()[0] if exc.orig is not None else type(exc).__name__
        log.warning("database unreachable during a request: %s", reason)
        return JSONResponse(
            _body("service_unavailable", "the database is not reachable; retry in a moment"),
            status_code=503,
            headers={"Retry-After": "5"},
        )

    @app.exception_handler(Exception)
    async def _unexpected(_: Request, exc: Exception) -> JSONResponse:
        log.exception("unhandled error", exc_info=exc)
        return JSONResponse(_body("internal_error", "an unexpected error occurred"), status_code=500)
