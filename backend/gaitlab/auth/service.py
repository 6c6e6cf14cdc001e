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
from gaitlab.limits import at_low_priority
from gaitlab.models import ApiClient, User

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
    return at_low_priority(_HASHER.hash, password)


def verify_secret(secret: str, stored_hash: str | None) -> bool:
    """Check ``secret`` against an argon2 hash; the same work when there is no hash (no timing hint)."""
    if stored_hash is None:
        at_low_priority(_HASHER.verify, secret, _DUMMY_HASH)
        return False
    return at_low_priority(_HASHER.verify, secret, stored_hash)


def csrf_token(session_token: str) -> str:
    """The CSRF token of a session: derived from the secret session token, so it cannot be guessed or
    planted by another site, and it changes with every sign-in."""
    return hmac.new(session_token.encode(), b"gaitlab-csrf", hashlib.sha256).hexdigest()


def csrf_ok(session_token: str, sent: str | None) -> bool:
    return bool(sent) and hmac.compare_digest(csrf_token(session_token), sent or "")


def _invalid() -> ApiError:
    return ApiError(
        401,
        "invalid_credentials",
        "invalid e-mail or password (an account with two-step verification also needs its authenticator code)",
    )


def _wrong_code() -> ApiError:
    return ApiError(
        401,
        "invalid_totp",
        "the authenticator code is wrong or was already used: enter the current 6-digit code of your "
        "authenticator app (leave the field empty if this account does not use two-step verification)",
    )


def _totp_step(secret: str | None, last_counter: int | None, code: str, now: datetime) -> int | None:
    """The time step (current, previous or next 30 s) whose code ``code`` is, if not used already.

    Only six ASCII digits can match: ``str.isdigit`` also accepts fullwidth, Arabic-Indic or superscript
    digits, which ``hmac.compare_digest`` refuses with a TypeError."""
    if not secret or len(code) != 6 or not code.isascii() or not code.isdigit():
        return None
    totp = pyotp.TOTP(secret)
    step = totp.timecode(now)
    for counter in (step - 1, step, step + 1):
        if last_counter is not None and counter <= last_counter:
            continue
        if hmac.compare_digest(totp.generate_otp(counter), code):
            return counter
    return None


def check_totp(user: User, code: str, now: datetime) -> bool:
    """Accept a code of the user's confirmed factor, each time step at most once (and mark it used)."""
    if user.totp_confirmed_at is None:
        return False
    counter = _totp_step(user.totp_secret, user.totp_last_counter, code, now)
    if counter is None:
        return False
    user.totp_last_counter = counter
    return True


def login(
    session: Session, email: str, password: str, totp: str | None, ttl: timedelta, now: datetime | None = None
) -> SignIn:
    """Check the e-mail, password and (when enrolled) the TOTP code and open a session.

    No answer tells whether the password alone was right (docs/operations.md, "Sign-in answers"):

    * no code sent: 401 ``invalid_credentials`` for a wrong e-mail or password *and* for the right password
      of an account that needs a code;
    * a code sent: it is judged first, whatever the password — 401 ``invalid_totp`` when it is not a valid,
      unused code of the account's confirmed factor (an unknown e-mail or an account without TOTP has none),
      so "the code was wrong" says nothing about the password; with a right code, a wrong password is
      ``invalid_credentials``. The code is used up only by a successful sign-in."""
    now = now or datetime.now(UTC)
    user = repository.user_by_email(session, email.strip().lower())
    password_ok = verify_secret(password, None if user is None else user.password_hash) and user is not None
    code = (totp or "").strip()
    mfa = False
    if code:
        counter = None
        if user is not None and user.totp_confirmed_at is not None:
            counter = _totp_step(user.totp_secret, user.totp_last_counter, code, now)
        if counter is None:
            raise _wrong_code()
        if not password_ok or user is None:
            raise _invalid()
        user.totp_last_counter = counter
        mfa = True
    elif not password_ok or user is None or user.totp_confirmed_at is not None:
        raise _invalid()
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


def account(session: Session, user: CurrentUser) -> User:
    """The account row of the signed-in ``user`` (401 if it is gone: sign in again)."""
    found = repository.user_by_id(session, user.id)
    if found is None:  # pragma: no cover - the session's user exists
        raise ApiError(401, "unauthorized", "sign in again")
    return found


def clinic_of_account(session: Session, email: str) -> uuid.UUID | None:
    """The clinic of the account of ``email`` (as typed at sign-in), active or not: whose admin sees a
    failed sign-in to it (None: no such account)."""
    return repository.clinic_of_email(session, email.strip().lower())


def client_for_secret(session: Session, client_id: str, client_secret: str) -> ApiClient | None:
    """The API client of ``client_id`` if ``client_secret`` is its secret and it is not revoked (None
    otherwise: an unknown, revoked or wrong-secret client look alike and cost the same hash check)."""
    client = repository.api_client_by_client_id(session, client_id)
    if client is not None and client.revoked_at is not None:
        client = None
    if not verify_secret(client_secret, None if client is None else client.secret_hash) or client is None:
        return None
    return client


def granted_scopes(client: ApiClient, scope: str | None) -> list[str]:
    """The scopes a token of ``client`` gets for the requested ``scope`` (space-separated; None or empty:
    all the client's scopes), sorted; 400 ``invalid_scope`` when it asks for one it may not have."""
    allowed = set(client.scopes.split())
    wanted = set(scope.split()) if scope else allowed
    if not wanted or not wanted <= allowed:
        raise ApiError(400, "invalid_scope", f"this client may be granted only: {' '.join(sorted(allowed))}")
    return sorted(wanted)


def start_totp_enrolment(user: User, password: str, code: str | None, now: datetime | None = None) -> str:
    """Give ``user`` a new pending TOTP secret; returns its ``otpauth://`` provisioning URI.

    Needs the password (a stolen session cookie cannot enrol a factor of its own) and, when a factor is
    confirmed, a current code of it (a password-only session cannot replace it). The confirmed factor stays
    in use until :func:`confirm_totp_enrolment`. 403 ``reauthentication_failed`` otherwise (one answer)."""
    now = now or datetime.now(UTC)
    password_ok = verify_secret(password, user.password_hash)
    code_ok = password_ok and (user.totp_confirmed_at is None or check_totp(user, (code or "").strip(), now))
    if not (password_ok and code_ok):
        needs = "the password and a current code of the authenticator app in use"
        raise ApiError(
            403,
            "reauthentication_failed",
            f"starting a TOTP enrolment needs {needs if user.totp_confirmed_at else 'the password'}: "
            "one of them is missing or wrong",
        )
    user.totp_pending_secret = pyotp.random_base32()
    return pyotp.TOTP(user.totp_pending_secret).provisioning_uri(name=user.email, issuer_name=TOTP_ISSUER)


def confirm_totp_enrolment(user: User, code: str, now: datetime | None = None) -> None:
    """Make the pending secret the factor in use once a code of it matches (422 ``invalid_totp`` otherwise)."""
    now = now or datetime.now(UTC)
    if not user.totp_pending_secret:
        raise ApiError(409, "conflict", "no TOTP enrolment in progress: POST /api/v1/auth/totp first")
    counter = _totp_step(user.totp_pending_secret, None, code.strip(), now)
    if counter is None:
        raise ApiError(422, "invalid_totp", "the code does not match; check the authenticator app's clock")
    user.totp_secret = user.totp_pending_secret
    user.totp_pending_secret = None
    user.totp_confirmed_at = now
    user.totp_last_counter = counter


def _current(user: User, mfa: bool) -> CurrentUser:
    return CurrentUser(user.id, user.clinic_id, user.email, user.display_name, user.role, mfa=mfa)
