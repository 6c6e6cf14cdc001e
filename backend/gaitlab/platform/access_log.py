"""The access log without free text from the query string (an upload's file name often names the patient)."""

from __future__ import annotations

import logging
from urllib.parse import parse_qsl, quote, urlsplit

ACCESS_LOGGER = "uvicorn.access"

LOGGED_QUERY_PARAMETERS = frozenset(
    {
        "analyze",
        "column_template_id",
        "limit",
        "method",
        "metric",
        "offset",
        "patient_id",
        "plotly_js",
        "sensors",
        "thigh",
    }
)
"""Query parameters whose values are logged: flags, choices, numbers and ids (no free text). Every other
value — ``filename`` first of all, and whatever a client adds — is logged as ``…``."""

REDACTED = "…"


def redact_query(path: str) -> str:
    """``path`` with the value of every query parameter outside :data:`LOGGED_QUERY_PARAMETERS` replaced.

    Parameters
    ----------
    path : str
        A request's path with its query string, as uvicorn logs it (``/api/v1/…?filename=Doe_Jane.csv``).

    Returns
    -------
    str
        The same path; each query value kept or ``…`` (the names stay, so the log still shows what was sent).
    """
    if "?" not in path:
        return path
    parts = urlsplit(path)
    pairs = parse_qsl(parts.query, keep_blank_values=True)
    kept = [
        f"{quote(name, safe='')}={quote(value, safe=',:-') if name in LOGGED_QUERY_PARAMETERS else REDACTED}"
        for name, value in pairs
    ]
    return f"{parts.path}?{'&'.join(kept)}"


class QueryRedactingFilter(logging.Filter):
    """Rewrites uvicorn's access-log records (``client, method, path?query, http version, status``)."""

    def filter(self, record: logging.LogRecord) -> bool:
        args = record.args
        if isinstance(args, tuple) and len(args) >= 3 and isinstance(args[2], str):
            record.args = (*args[:2], redact_query(args[2]), *args[3:])
        return True


def install_access_log_redaction() -> None:
    """Attach :class:`QueryRedactingFilter` to uvicorn's access logger once (idempotent)."""
    logger = logging.getLogger(ACCESS_LOGGER)
    if not any(isinstance(f, QueryRedactingFilter) for f in logger.filters):
        logger.addFilter(QueryRedactingFilter())
