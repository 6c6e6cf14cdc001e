"""OAuth 2 client credentials for EHR integrations: issue and verify short-lived signed JWT access tokens.

Tokens are HS256 JWTs (key: ``JWT_SECRET``) with ``iss``, ``aud``, ``sub`` (the client id), ``clinic``,
``scope``, ``iat``, ``exp`` and ``jti``. Verification allows only HS256 (so ``none`` and key-confusion
tricks fail), and requires a valid signature, ``exp``, ``iat``, the configured ``aud`` and ``iss``.
"""

from __future__ import annotations

import secrets
import uuid
from dataclasses import dataclass
from datetime import UTC, datetime, timedelta
from typing import Any

import jwt

from gaitlab.config import Settings
from gaitlab.errors import ApiError

ALGORITHM = "HS256"
ALLOWED_ALGORITHMS = [ALGORITHM]
READ_SCOPE = "patient/*.read"
KNOWN_SCOPES = frozenset({READ_SCOPE})
_PROCESS_KEY = secrets.token_urlsafe(48)


def signing_key(settings: Settings) -> str:
    return settings.jwt_secret or _PROCESS_KEY


@dataclass(frozen=True)
class AccessToken:
    client_id: str
    clinic_id: uuid.UUID
    scopes: frozenset[str]


def issue(
    settings: Settings, client_id: str, clinic_id: uuid.UUID, scopes: list[str], now: datetime | None = None
) -> tuple[str, int]:
    """A signed access token and its lifetime in seconds."""
    now = now or datetime.now(UTC)
    ttl = int(timedelta(minutes=settings.access_token_minutes).total_seconds())
    claims: dict[str, Any] = {
        "iss": settings.jwt_issuer,
        "aud": settings.jwt_audience,
        "sub": client_id,
        "clinic": str(clinic_id),
        "scope": " ".join(scopes),
        "iat": int(now.timestamp()),
        "exp": int(now.timestamp()) + ttl,
        "jti": uuid.uuid4().hex,
    }
    return jwt.encode(claims, signing_key(settings), algorithm=ALGORITHM), ttl


def _unauthorized(detail: str) -> ApiError:
    return ApiError(401, "invalid_token", detail).with_headers(
        {"WWW-Authenticate": 'Bearer error="invalid_token"'}
    )


def verify(settings: Settings, token: str) -> AccessToken:
    """The claims of a valid access token; 401 ``invalid_token`` otherwise."""
    try:
        claims = jwt.decode(
            token,
            signing_key(settings),
            algorithms=ALLOWED_ALGORITHMS,
            audience=settings.jwt_audience,
            issuer=settings.jwt_issuer,
            options={"require": ["exp", "iat", "aud", "iss", "sub"]},
        )
        clinic_id = uuid.UUID(str(claims["clinic"]))
    except jwt.ExpiredSignatureError:
        raise _unauthorized("the access token has expired; request a new one") from None
    except (jwt.InvalidTokenError, KeyError, ValueError):
        raise _unauthorized("the access token is not valid") from None
    scope = claims.get("scope")
    scopes = frozenset(scope.split()) if isinstance(scope, str) else frozenset()
    return AccessToken(str(claims["sub"]), clinic_id, scopes)
