"""``POST /api/v1/oauth/token``: the OAuth 2 client-credentials grant (RFC 6749 §4.4) for EHR systems."""

from __future__ import annotations

import base64
import binascii
from datetime import UTC, datetime
from typing import Annotated
from urllib.parse import unquote_plus

from fastapi import APIRouter, Depends, Form, Request

from gaitlab.auth import service, throttle, tokens
from gaitlab.auth.backoff import back_off
from gaitlab.auth.dependencies import client_ip
from gaitlab.auth.schemas import TokenOut
from gaitlab.db import UnitOfWork, get_units, record_after_rollback
from gaitlab.errors import ApiError, ErrorOut
from gaitlab.web import SessionDep, SettingsDep

router = APIRouter(prefix="/oauth", tags=["oauth"])


def _throttle_key(client_id: str) -> str:
    return f"oauth-client:{client_id}"


def _basic_credentials(request: Request) -> tuple[str, str] | None:
    """``client_id, client_secret`` of an ``Authorization: Basic`` header (RFC 6749 §2.3.1: each
    form-urlencoded, then ``id:secret`` in base64), None without one; 401 ``invalid_client`` if malformed."""
    scheme, _, value = request.headers.get("authorization", "").partition(" ")
    if scheme.lower() != "basic":
        return None
    try:
        decoded = base64.b64decode(value.strip(), validate=True).decode("utf-8")
    except (binascii.Error, UnicodeDecodeError):
        decoded = ""
    client_id, colon, secret = decoded.partition(":")
    if not colon or not client_id:
        raise ApiError(
            401, "invalid_client", "malformed Basic credentials: expected base64 of client_id:client_secret"
        ).with_headers({"WWW-Authenticate": 'Basic realm="gaitlab"'})
    return unquote_plus(client_id), unquote_plus(secret)


async def _client_credentials(
    request: Request,
    settings: SettingsDep,
    units: Annotated[UnitOfWork, Depends(get_units)],
    client_id: Annotated[str | None, Form(max_length=100)] = None,
    client_secret: Annotated[str | None, Form(max_length=200)] = None,
) -> tuple[str, str]:
    """The client's id and secret, from the form (``client_secret_post``) or HTTP Basic
    (``client_secret_basic``, which RFC 6749 §2.3.1 requires a server to support and many EHR engines send);
    then the back-off of that client id (wrong secrets, as for failed sign-ins)."""
    basic = _basic_credentials(request)
    if basic is not None and (client_id is not None or client_secret is not None):
        raise ApiError(
            400, "invalid_request", "send the client credentials once: HTTP Basic or the form, not both"
        )
    if basic is None:
        if not client_id or client_secret is None:
            raise ApiError(
                401,
                "invalid_client",
                "no client credentials: send client_id and client_secret in the form or as HTTP Basic",
            ).with_headers({"WWW-Authenticate": 'Basic realm="gaitlab"'})
        basic = (client_id, client_secret)
    if len(basic[0]) > 100 or len(basic[1]) > 200:
        raise ApiError(401, "invalid_client", "unknown client or wrong secret").with_headers(
            {"WWW-Authenticate": 'Basic realm="gaitlab"'}
        )
    await back_off(request, _throttle_key(basic[0]), settings, units)
    return basic


@router.post(
    "/token",
    response_model=TokenOut,
    summary="Get an access token (OAuth 2 client credentials)",
    description="Form-encoded `grant_type=client_credentials` and optionally `scope` (default: all the "
    f"client's scopes, e.g. `{tokens.READ_SCOPE}`); the client's `client_id` and `client_secret` in the form "
    "or as HTTP Basic (`Authorization: Basic base64(client_id:client_secret)`, RFC 6749 §2.3.1), not both. "
    "The short-lived token is sent "
    "as `Authorization: Bearer <token>` to the read endpoints of patients, visits and their FHIR Bundles.",
    responses={
        400: {"model": ErrorOut, "description": "Unsupported grant type or scope; credentials sent twice"},
        401: {"model": ErrorOut, "description": "No client credentials, an unknown client or a wrong secret"},
        429: {"model": ErrorOut, "description": "Too many wrong secrets from this address"},
    },
)
def token(
    request: Request,
    session: SessionDep,
    settings: SettingsDep,
    units: Annotated[UnitOfWork, Depends(get_units)],
    grant_type: Annotated[str, Form(max_length=50)],
    credentials: Annotated[tuple[str, str], Depends(_client_credentials)],
    scope: Annotated[str | None, Form(max_length=500)] = None,
) -> TokenOut:
    client_id, client_secret = credentials
    if grant_type != "client_credentials":
        raise ApiError(400, "unsupported_grant_type", "only grant_type=client_credentials is supported")
    # Wrong secrets back off like failed sign-ins, keyed by the client id (checked and waited by _back_off).
    ip, now, key = client_ip(request), datetime.now(UTC), _throttle_key(client_id)
    client = service.client_for_secret(session, client_id, client_secret)
    if client is None:
        with record_after_rollback(session, units) as own:
            throttle.failed(own, key, ip, now, throttle.limits(settings))
        raise ApiError(401, "invalid_client", "unknown client or wrong secret").with_headers(
            {"WWW-Authenticate": 'Basic realm="gaitlab"'}
        )
    granted = service.granted_scopes(client, scope)
    throttle.succeeded(session, key, ip)
    access, ttl = tokens.issue(settings, client.client_id, client.clinic_id, granted)
    return TokenOut(access_token=access, expires_in=ttl, scope=" ".join(granted))
