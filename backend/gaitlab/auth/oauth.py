"""``POST /api/v1/oauth/token``: the OAuth 2 client-credentials grant (RFC 6749 §4.4) for EHR systems."""

from __future__ import annotations

from datetime import UTC, datetime
from typing import Annotated

from fastapi import APIRouter, Depends, Form, Request
from pydantic import BaseModel, Field

from gaitlab.auth import repository, throttle, tokens
from gaitlab.auth.backoff import back_off
from gaitlab.auth.dependencies import client_ip
from gaitlab.auth.service import verify_secret
from gaitlab.db import UnitOfWork, get_units
from gaitlab.errors import ApiError, ErrorOut
from gaitlab.web import SessionDep, SettingsDep

router = APIRouter(prefix="/oauth", tags=["oauth"])


def _throttle_key(client_id: str) -> str:
    return f"oauth-client:{client_id}"


async def _client_back_off(
    request: Request, settings: SettingsDep, units: Annotated[UnitOfWork, Depends(get_units)]
) -> None:
    form = await request.form()  # already read by FastAPI; its own validation answers a malformed one
    client_id = form.get("client_id")
    if isinstance(client_id, str) and client_id:
        await back_off(request, _throttle_key(client_id), settings, units)


class TokenOut(BaseModel):
    access_token: str = Field(description="A signed JWT (HS256)")
    token_type: str = Field(default="Bearer", examples=["Bearer"])
    expires_in: int = Field(description="Lifetime, s", examples=[300])
    scope: str = Field(description="Granted scopes, space-separated", examples=[tokens.READ_SCOPE])


@router.post(
    "/token",
    response_model=TokenOut,
    summary="Get an access token (OAuth 2 client credentials)",
    description="Form-encoded `grant_type=client_credentials`, `client_id`, `client_secret` and optionally "
    f"`scope` (default: all the client's scopes, e.g. `{tokens.READ_SCOPE}`). The short-lived token is sent "
    "as `Authorization: Bearer <token>` to the read endpoints of patients, visits and their FHIR Bundles.",
    responses={
        400: {"model": ErrorOut, "description": "Unsupported grant type or scope"},
        401: {"model": ErrorOut, "description": "Unknown client or wrong secret"},
        429: {"model": ErrorOut, "description": "Too many wrong secrets from this address"},
    },
)
def token(
    request: Request,
    session: SessionDep,
    settings: SettingsDep,
    units: Annotated[UnitOfWork, Depends(get_units)],
    grant_type: Annotated[str, Form(max_length=50)],
    client_id: Annotated[str, Form(max_length=100)],
    client_secret: Annotated[str, Form(max_length=200)],
    _back_off: Annotated[None, Depends(_client_back_off)],
    scope: Annotated[str | None, Form(max_length=500)] = None,
) -> TokenOut:
    if grant_type != "client_credentials":
        raise ApiError(400, "unsupported_grant_type", "only grant_type=client_credentials is supported")
    # Wrong secrets back off like failed sign-ins, keyed by the client id (checked and waited by _back_off).
    ip, now, key = client_ip(request), datetime.now(UTC), _throttle_key(client_id)
    client = repository.api_client_by_client_id(session, client_id)
    if client is not None and client.revoked_at is not None:
        client = None  # a revoked client is refused like an unknown one (the same work: the dummy hash)
    if not verify_secret(client_secret, None if client is None else client.secret_hash) or client is None:
        session.rollback()
        with units() as own:
            throttle.failed(own, key, ip, now, throttle.limits(settings))
        raise ApiError(401, "invalid_client", "unknown client or wrong secret").with_headers(
            {"WWW-Authenticate": 'Basic realm="gaitlab"'}
        )
    allowed = set(client.scopes.split())
    wanted = set(scope.split()) if scope else allowed
    if not wanted or not wanted <= allowed:
        raise ApiError(400, "invalid_scope", f"this client may be granted only: {' '.join(sorted(allowed))}")
    throttle.succeeded(session, key, ip)
    granted = sorted(wanted)
    access, ttl = tokens.issue(settings, client.client_id, client.clinic_id, granted)
    return TokenOut(access_token=access, expires_in=ttl, scope=" ".join(granted))
