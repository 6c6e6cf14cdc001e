"""Who is calling: the dependencies every ``/api/v1`` route uses.

* :func:`current_user` (``UserDep``): a signed-in person (session cookie). 401 without a live session; 403
  when a state-changing request comes from another site's page (Origin / Sec-Fetch-Site) or lacks the CSRF
  header; 403 for an admin whose session was opened without TOTP (everything but ``/api/v1/auth/…``).
* ``WriterDep``: a clinician or admin (viewers are read-only: 403).
* ``AdminDep``: an admin whose session was opened with a TOTP code (a password-only session never has admin
  rights).
* ``ReaderDep``: a user, or an EHR client with a bearer token carrying ``patient/*.read`` (the read
  endpoints of patients, visits and their FHIR Bundles).

Who called is kept in ``request.state`` for the audit trail, also when the request is then refused:
``actor`` (the user or client, set before the CSRF, TOTP, role and scope checks) or, for a cookie of an
expired session, ``unauthenticated_as``.

The session check runs in a short transaction of its own, not in the request's session: the request's
database connection is only taken when the endpoint needs it (an upload streams its body first).
"""

from __future__ import annotations

import uuid
from dataclasses import replace
from typing import Annotated

from fastapi import Depends, Request

from gaitlab.auth import repository, tokens
from gaitlab.auth.service import CurrentUser, authenticate, csrf_ok, expired_session_user
from gaitlab.config import Settings
from gaitlab.db import UnitOfWork, get_units
from gaitlab.errors import ApiError
from gaitlab.security import cross_site_refusal
from gaitlab.web import get_app_settings

SESSION_COOKIE = "gaitlab_session"
CSRF_COOKIE = "gaitlab_csrf"
CSRF_HEADER = "X-CSRF-Token"
SAFE_METHODS = frozenset({"GET", "HEAD", "OPTIONS"})
BEARER_CHALLENGE = {"WWW-Authenticate": 'Bearer realm="gaitlab"'}
"""The challenge of a 401 without credentials on a route that also takes bearer tokens (RFC 6750 §3)."""
INVALID_TOKEN_CHALLENGE = {"WWW-Authenticate": 'Bearer realm="gaitlab", error="invalid_token"'}


def client_ip(request: Request) -> str:
    """The peer address — or, from a proxy named in TRUSTED_PROXIES, the client it forwards (gaitlab.app)."""
    return request.client.host if request.client else "unknown"


def allowed_origins(settings: Settings) -> list[str]:
    """The origins besides the server's own whose pages may write: ALLOWED_ORIGINS and PUBLIC_BASE_URL's."""
    return [o for o in (*settings.allowed_origins.split(","), settings.public_base_url) if o.strip()]


def refuse_cross_site(request: Request, settings: Settings) -> None:
    """403 ``cross_site_request`` for a cookie-authenticated write sent by another site's page."""
    reason = cross_site_refusal(request.headers, request.headers.get("host"), allowed_origins(settings))
    if reason:
        raise ApiError(
            403,
            "cross_site_request",
            f"refused: {reason}; only this server's own pages (and ALLOWED_ORIGINS) may change data",
        )


def _bearer(request: Request) -> str | None:
    header = request.headers.get("authorization")
    if not header:
        return None
    scheme, _, value = header.partition(" ")
    if scheme.lower() != "bearer" or not value.strip():
        raise ApiError(
            401, "invalid_token", "the Authorization header must be `Bearer <token>`"
        ).with_headers(INVALID_TOKEN_CHALLENGE)
    return value.strip()


def current_user(
    request: Request,
    units: Annotated[UnitOfWork, Depends(get_units)],
    settings: Annotated[Settings, Depends(get_app_settings)],
) -> CurrentUser:
    """The signed-in user of the request (from the ``gaitlab_session`` cookie)."""
    from datetime import timedelta

    if _bearer(request) is not None:
        raise ApiError(403, "forbidden", "this endpoint needs a signed-in user; bearer tokens may only read")
    token = request.cookies.get(SESSION_COOKIE)
    with units() as session:
        try:
            user = authenticate(session, token, timedelta(minutes=settings.session_idle_minutes))
        except ApiError:
            if token:
                request.state.unauthenticated_as = expired_session_user(session, token)
            raise
    user = replace(user, ip=client_ip(request))
    request.state.actor = user  # known from here on, also if the checks below refuse the request
    if request.method not in SAFE_METHODS:
        refuse_cross_site(request, settings)
    if request.method not in SAFE_METHODS and not csrf_ok(token or "", request.headers.get(CSRF_HEADER)):
        raise ApiError(
            403,
            "csrf_failed",
            f"missing or wrong {CSRF_HEADER} header (send the value of the {CSRF_COOKIE} cookie)",
        )
    if user.role == "admin" and not user.mfa and not request.url.path.startswith("/api/v1/auth/"):
        raise ApiError(
            403,
            "totp_required",
            "admins must sign in with a TOTP code: enrol at POST /api/v1/auth/totp, then sign in again",
        )
    return user


UserDep = Annotated[CurrentUser, Depends(current_user)]


def writer(user: UserDep) -> CurrentUser:
    if not user.can_write:
        raise ApiError(403, "forbidden", f"the role {user.role!r} may only read")
    return user


def admin(user: UserDep) -> CurrentUser:
    if user.role != "admin":
        raise ApiError(403, "forbidden", "only an admin of the clinic may do this")
    if not user.mfa:  # current_user refuses these outside /auth already; an admin route must never rely on it
        raise ApiError(403, "totp_required", "admin rights need a session opened with a TOTP code")
    return user


WriterDep = Annotated[CurrentUser, Depends(writer)]
AdminDep = Annotated[CurrentUser, Depends(admin)]


def reader(
    request: Request,
    units: Annotated[UnitOfWork, Depends(get_units)],
    settings: Annotated[Settings, Depends(get_app_settings)],
) -> CurrentUser:
    """A signed-in user, or an EHR client whose bearer token has the ``patient/*.read`` scope."""
    token = _bearer(request)
    if token is None:
        try:
            return current_user(request, units, settings)
        except ApiError as exc:
            if exc.status_code == 401:  # RFC 6750 §3: a 401 of a route that takes bearer tokens says so
                exc.with_headers(BEARER_CHALLENGE)
            raise
    claims = tokens.verify(settings, token)
    with units() as session:
        client = repository.clinic_api_client(session, claims.client_id, claims.clinic_id)
        if client is None:
            raise ApiError(401, "invalid_token", "the client of this token no longer exists").with_headers(
                INVALID_TOKEN_CHALLENGE
            )
        if client.revoked_at is not None:  # every token of a revoked client stops at once
            raise ApiError(
                401, "invalid_token", "the client of this token was revoked by the clinic"
            ).with_headers(INVALID_TOKEN_CHALLENGE)
        client_uuid: uuid.UUID = client.id
    caller = CurrentUser(
        client_uuid,
        claims.clinic_id,
        claims.client_id,
        client.name,
        "api_client",
        kind="api_client",
        scopes=claims.scopes,
        ip=client_ip(request),
    )
    request.state.actor = caller  # known from here on, also if the scope check refuses the request
    if tokens.READ_SCOPE not in claims.scopes:
        raise ApiError(
            403, "insufficient_scope", f"the token lacks the scope {tokens.READ_SCOPE}"
        ).with_headers(
            {"WWW-Authenticate": f'Bearer error="insufficient_scope", scope="{tokens.READ_SCOPE}"'}
        )
    return caller


ReaderDep = Annotated[CurrentUser, Depends(reader)]
