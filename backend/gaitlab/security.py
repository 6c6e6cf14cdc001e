"""Security headers on every response; ``Cache-Control: no-store`` on the API's patient data.

The page's Content-Security-Policy allows only this origin: scripts and styles from ``/assets`` (the Vite
build has no inline script). Inline ``style`` attributes are allowed (``'unsafe-inline'`` in ``style-src``
only: React and Plotly set element styles), ``eval`` is not. The Swagger page at ``/api/docs`` loads its
assets from jsDelivr and has one inline script, so it gets its own, looser policy; the printable report
(``/report.html``) sets a policy of its own with the hash of its inline scripts.

:func:`cross_site_refusal`: the Origin / Sec-Fetch-Site check of signed-in state-changing requests, beside the
CSRF token (defence in depth).
"""

from __future__ import annotations

import base64
import hashlib
import re
from collections.abc import Iterable, Mapping
from urllib.parse import urlsplit

from starlette.datastructures import MutableHeaders
from starlette.types import ASGIApp, Message, Receive, Scope, Send

PAGE_CSP = (
    "default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; img-src 'self' data: blob:; "
    "font-src 'self' data:; connect-src 'self'; worker-src 'self' blob:; object-src 'none'; "
    "base-uri 'self'; form-action 'self'; frame-ancestors 'none'"
)
DOCS_CSP = (
    "default-src 'self'; script-src 'self' https://cdn.jsdelivr.net 'unsafe-inline'; "
    "style-src 'self' https://cdn.jsdelivr.net 'unsafe-inline'; img-src 'self' data: https://fastapi.tiangolo.com; "
    "connect-src 'self'; object-src 'none'; base-uri 'self'; frame-ancestors 'none'"
)
_COMMON = {
    "x-content-type-options": "nosniff",
    "referrer-policy": "no-referrer",
    "x-frame-options": "DENY",
    "cross-origin-opener-policy": "same-origin",
    "permissions-policy": "camera=(), microphone=(), geolocation=(), interest-cohort=()",
}


class SecurityHeadersMiddleware:
    """Adds the headers above; a response that sets its own CSP or Cache-Control keeps it."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        path: str = scope.get("path", "")

        async def send_with_headers(message: Message) -> None:
            if message["type"] == "http.response.start":
                headers = MutableHeaders(scope=message)
                for name, value in _COMMON.items():
                    headers.setdefault(name, value)
                headers.setdefault("content-security-policy", DOCS_CSP if path == "/api/docs" else PAGE_CSP)
                if path.startswith("/api/v1/") or path == "/api/v1":
                    headers["cache-control"] = "no-store"
                    headers.setdefault("pragma", "no-cache")
            await send(message)

        await self.app(scope, receive, send_with_headers)


_INLINE_SCRIPT_OPEN = re.compile(r"<script(?![^>]*\bsrc=)[^>]*>", re.IGNORECASE)
_SCRIPT_CLOSE = re.compile(r"</script>", re.IGNORECASE)


def inline_scripts(html: str) -> list[str]:
    """The bodies of ``html``'s inline ``<script>`` elements (those without ``src``).

    The same as ``<script(?![^>]*\\bsrc=)[^>]*>(.*?)</script>`` (DOTALL, IGNORECASE) with ``findall``, in two
    plain searches per script: the one lazy pattern is several times slower over the report's inline
    plotly.js and holds the GIL meanwhile (every other request of the process waits). Timings:
    docs/operations.md, "Measurements behind the code's constants".
    """
    out = []
    pos = 0
    while (start := _INLINE_SCRIPT_OPEN.search(html, pos)) is not None:
        end = _SCRIPT_CLOSE.search(html, start.end())
        if end is None:
            break
        out.append(html[start.end() : end.start()])
        pos = end.end()
    return out


def html_csp(html: str, extra_script_src: str = "") -> str:
    """A CSP for a server-rendered HTML page whose inline scripts are allowed by their SHA-256 only."""
    hashes = sorted(
        {
            "'sha256-" + base64.b64encode(hashlib.sha256(m.encode()).digest()).decode() + "'"
            for m in inline_scripts(html)
        }
    )
    script_src = " ".join(["'self'", *hashes, *([extra_script_src] if extra_script_src else [])])
    return PAGE_CSP.replace("script-src 'self'", f"script-src {script_src}")


def origin_of(url: str) -> str:
    """``scheme://host[:port]`` of a URL, lower case, default ports dropped (how a browser's Origin reads);
    "" for anything that is not one (``null``, a bad port or IPv6 literal, no host)."""
    try:
        parts = urlsplit(url.strip())
        port = parts.port
    except ValueError:
        return ""
    scheme, host = parts.scheme.lower(), (parts.hostname or "").lower()
    if not scheme or not host:
        return ""
    if ":" in host:
        host = f"[{host}]"
    default = {"http": 80, "https": 443}.get(scheme)
    return f"{scheme}://{host}" + ("" if port is None or port == default else f":{port}")


def cross_site_refusal(headers: Mapping[str, str], host: str | None, allowed: Iterable[str]) -> str | None:
    """Why a cookie-authenticated state-changing request looks cross-site (None: it does not).

    The ``Origin`` a browser sends must be this server's own (its host, ``host`` from the Host header, on
    http or https) or one of ``allowed`` (full origins); ``Origin: null`` (sandboxed frames, some redirects)
    is refused. Without an Origin, ``Sec-Fetch-Site`` must be ``same-origin`` or ``none`` (typed by the
    user). A request with neither header is not a browser's cross-site request (it cannot carry the CSRF
    token either): the CSRF check alone decides."""
    origin = headers.get("origin")
    if origin is not None:
        own = {origin_of(f"http://{host}"), origin_of(f"https://{host}")} if host else set()
        seen = origin_of(origin)
        if seen and (seen in own or seen in {origin_of(a) for a in allowed}):
            return None
        return f"the request comes from the page of another site (Origin {origin[:100]})"
    site = (headers.get("sec-fetch-site") or "").strip().lower()
    if site and site not in ("same-origin", "none"):
        return f"the request comes from the page of another site (Sec-Fetch-Site {site[:30]})"
    return None
