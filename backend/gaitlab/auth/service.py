"""Sign-in logic: argon2 password check, TOTP, server-side sessions with idle and absolute timeouts (never
commits). CSRF: the token of a session is derived from its secret cookie token (signed double submit)."""

from __future__ import annotations

import hashlib
import hmac
import secrets
import uuid
from dataclasses import dataclass, field
from datetime import UTC, datetime, timedelta

import pyotp
from pwdlib import PasswordHash
from sqlalchemy.orm import Session

from gaitlab.auth import repository
from gaitlab.errors import ApiError
from gaitlab.models import User

_HASHER = PasswordHash.recommended()
_DUMMY_HASH = _HASHER.hash("not-a-password-anyone-uses")
TOUCH_EVERY = timedelta(minutes=1)
"""``last_seen_at`` is written at most this often (reads stay cheap)."""
ROLES = ("admin", "clinician", "viewer")
TOTP_ISSUER = "GaitLab"


@dataclass(frozen=True)
class CurrentUser:
    """The caller of a request; ``clinic_id`` scopes every query.

    ``kind`` is ``user`` (a signed-in person, ``role`` admin/clinician/viewer) or ``api_client`` (an EHR
    integration with a bearer token, ``role`` ``api_client`` and its granted ``scopes``)."""

    id: uuid.UUID
    clinic_id: uuid.UUID
    email: str
    display_name: str
    role: str
    mfa: bool = False
    kind: str = "user"
    scopes: frozenset[str] = field(default_factory=frozenset)
    ip: str | None = None

    @property
    def can_write(self) -> bool:
        return self.kind == "user" and self.role in ("admin", "clinician")


@dataclass(frozen=True)
class UnauthenticatedAs:
    """Whose expired (or idle-ended) session the cookie of a refused request names — for the audit trail only;
    such a request is anonymous in every other respect."""

    user_id: uuid.UUID
    clinic_id: uuid.UUID
    email: str


@dataclass(frozen=True)
class SignIn:
    token: str
    user: CurrentUser
    expires_at: datetime


def hash_token(token: str) -> str:
    """The SHA-256 (hex) stored for a session token; the token itself is only in the cookie."""
    return hashlib.sha256(token.encode()).hexdigest()


def hash_password(password: str) -> str:
    """The argon2id hash of ``password`` (pwdlib's recommended parameters)."""
    return _HASHER.hash(password)


def verify_secret(secret: str, stored_hash: str | None) -> bool:
    """Check ``secret`` against an argon2 hash; the same work when there is no hash (no timing hint)."""
    if stored_hash is None:
        _HASHER.verify(secret, _DUMMY_HASH)
        return False
    return _HASHER.verify(secret, stored_hash)


def csrf_token(session_token: str) -> str:
    """The CSRF token of a session: derived from the secret session token, so it cannot be guessed or
    planted by another site, and it changes with every sign-in."""
    return hmac.new(session_token.encode(), b"gaitlab-csrf", hashlib.sha256).hexdigest()


def csrf_ok(session_token: str, sent: str | None) -> bool:
    return bool(sent) and hmac.compare_digest(csrf_token(session_token), sent or "")


def _invalid() -> ApiError:
    return ApiError(401, "invalid_credentials", "invalid e-mail or password")


def check_totp(user: User, code: str, now: datetime) -> bool:
    """Accept a 6-digit code of the current, previous or next 30-s step, each step at most once."""
    if not user.totp_secret or not code.isdigit():
        return False
    totp = pyotp.TOTP(user.totp_secret)
    step = totp.timecode(now)
    for counter in (step - 1, step, step + 1):
        if user.totp_last_counter is not None and counter <= user.totp_last_counter:
            continue
        if hmac.compare_digest(totp.generate_otp(counter), code):
            user.totp_last_counter = counter
            return True
    return False


def login(
    session: Session, email: str, password: str, totp: str | None, ttl: timedelta, now: datetime | None = None
) -> SignIn:
    """Check the e-mail, password and (when enrolled) the TOTP code and open a session.

    401 ``invalid_credentials`` for a wrong e-mail, password or code (one message); 401 ``totp_required``
    when the password is right but the account needs a code and none was sent."""
    now = now or datetime.now(UTC)
    user = repository.user_by_email(session, email.strip().lower())
    if not verify_secret(password, None if user is None else user.password_hash) or user is None:
        raise _invalid()
    mfa = False
    if user.totp_confirmed_at is not None:
        if not totp:
            raise ApiError(
                401, "totp_required", "this account needs the 6-digit code of its authenticator app"
            )
        if not check_totp(user, totp.strip(), now):
            raise _invalid()
        mfa = True
    repository.delete_expired_sessions(session, user.id, now)
    token = secrets.token_urlsafe(32)
    expires = now + ttl
    repository.add_session(session, user.id, hash_token(token), now, expires, mfa)
    return SignIn(token, _current(user, mfa), expires)


def authenticate(
    session: Session, token: str | None, idle: timedelta, now: datetime | None = None
) -> CurrentUser:
    """The user of a session token; 401 when it is absent, unknown, expired or idle too long."""
    if not token:
        raise ApiError(401, "unauthorized", "sign in first: no session cookie (POST /api/v1/auth/login)")
    now = now or datetime.now(UTC)
    found = repository.live_session(session, hash_token(token), now, now - idle)
    if found is None:
        raise ApiError(401, "unauthorized", "the session has expired or was ended; sign in again")
    user_session, user = found
    if now - user_session.last_seen_at >= TOUCH_EVERY:
        user_session.last_seen_at = now
    return _current(user, user_session.mfa)


def expired_session_user(session: Session, token: str) -> UnauthenticatedAs | None:
    """The user of a session token that no longer signs anyone in (None: no such session)."""
    user = repository.session_user(session, hash_token(token))
    return None if user is None else UnauthenticatedAs(user.id, user.clinic_id, user.email)


def logout(session: Session, token: str | None) -> None:
    """End the session of ``token`` (nothing to do when there is none)."""
    if token:
        repository.delete_session(session, hash_token(token))


def start_totp_enrolment(user: User) -> str:
    """Give ``user`` a new (unconfirmed) TOTP secret; returns the ``otpauth://`` provisioning URI."""
    user.totp_secret = pyotp.random_base32()
    user.totp_confirmed_at = None
    user.totp_last_counter = None
    return pyotp.TOTP(user.totp_secret).provisioning_uri(name=user.email, issuer_name=TOTP_ISSUER)


def confirm_totp_enrolment(user: User, code: str, now: datetime | None = None) -> None:
    now = now or datetime.now(UTC)
    if not user.totp_secret:
        raise ApiError(409, "conflict", "no TOTP enrolment in progress: POST /api/v1/auth/totp first")
    if not check_totp(user, code.strip(), now):
        raise ApiError(422, "invalid_totp", "the code does not match; check the authenticator app's clock")
    user.totp_confirmed_at = now


def _current(user: User, mfa: bool) -> CurrentUser:
    return CurrentUser(user.id, user.clinic_id, user.email, user.display_name, user.role, mfa=mfa)
