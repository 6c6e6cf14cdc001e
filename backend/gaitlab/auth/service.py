"""Sign-in logic: verify the argon2 hash, create / resolve / end server-side sessions (never commits)."""

from __future__ import annotations

import hashlib
import secrets
import uuid
from dataclasses import dataclass
from datetime import UTC, datetime, timedelta

from pwdlib import PasswordHash
from sqlalchemy.orm import Session

from gaitlab.auth import repository
from gaitlab.errors import ApiError
from gaitlab.models import User

_HASHER = PasswordHash.recommended()
_DUMMY_HASH = _HASHER.hash("not-a-password-anyone-uses")
TOUCH_EVERY = timedelta(minutes=1)
"""``last_seen_at`` is written at most this often (reads stay cheap)."""


@dataclass(frozen=True)
class CurrentUser:
    """The signed-in user of a request; ``clinic_id`` scopes every query."""

    id: uuid.UUID
    clinic_id: uuid.UUID
    email: str
    display_name: str
    role: str


@dataclass(frozen=True)
class SignIn:
    token: str
    user: CurrentUser
    expires_at: datetime


def hash_token(token: str) -> str:
    """The SHA-256 (hex) stored for a session token; the token itself is only in the cookie."""
    return hashlib.sha256(token.encode()).hexdigest()


def login(session: Session, email: str, password: str, ttl: timedelta) -> SignIn:
    """Check the e-mail and password and open a session; 401 with one message for either mistake."""
    user = repository.user_by_email(session, email.strip().lower())
    if user is None:
        _HASHER.verify(password, _DUMMY_HASH)  # same work as a real check: no timing hint
        raise ApiError(401, "invalid_credentials", "invalid e-mail or password")
    if not _HASHER.verify(password, user.password_hash):
        raise ApiError(401, "invalid_credentials", "invalid e-mail or password")
    now = datetime.now(UTC)
    repository.delete_expired_sessions(session, user.id, now)
    token = secrets.token_urlsafe(32)
    expires = now + ttl
    repository.add_session(session, user.id, hash_token(token), now, expires)
    return SignIn(token, _current(user), expires)


def authenticate(session: Session, token: str | None) -> CurrentUser:
    """The user of a session token; 401 when it is absent, unknown or expired."""
    if not token:
        raise ApiError(401, "unauthorized", "sign in first: no session cookie (POST /api/v1/auth/login)")
    now = datetime.now(UTC)
    found = repository.live_session(session, hash_token(token), now)
    if found is None:
        raise ApiError(401, "unauthorized", "the session has expired or was ended; sign in again")
    user_session, user = found
    if now - user_session.last_seen_at >= TOUCH_EVERY:
        user_session.last_seen_at = now
    return _current(user)


def logout(session: Session, token: str | None) -> None:
    """End the session of ``token`` (nothing to do when there is none)."""
    if token:
        repository.delete_session(session, hash_token(token))


def _current(user: User) -> CurrentUser:
    return CurrentUser(user.id, user.clinic_id, user.email, user.display_name, user.role)
