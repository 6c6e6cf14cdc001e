"""The clinic's accounts: create and list users and EHR API clients; removing and restoring access (issue 22,
item 8): deactivate and reactivate a user, reset a user's TOTP, revoke an EHR client. Admins only (the
endpoints); each change is audited by the route. Never commits.

* Deactivating keeps the row (the audit trail names it) and ends every session of the user at once; a
  deactivated user cannot sign in (answered like an unknown e-mail). Reactivating lets them sign in again.
* Resetting the TOTP removes the factor, a pending enrolment and every session: the user signs in with the
  password and enrols again (an admin has no admin rights until then).
* Revoking a client refuses its secret at the token endpoint and every token it holds on the next request
  (bearer tokens are checked against the client's row each time), so no live token outlasts it.

An admin may do none of this to their own account (409): it would lock them out, or bypass re-enrolment."""

from __future__ import annotations

import secrets
import uuid
from datetime import UTC, datetime

from sqlalchemy.orm import Session

from gaitlab.auth.service import CurrentUser, hash_password
from gaitlab.auth.tokens import KNOWN_SCOPES
from gaitlab.errors import ApiError
from gaitlab.models import ApiClient, User
from gaitlab.users import repository
from gaitlab.users.schemas import ApiClientIn, UserIn


def create_user(session: Session, admin: CurrentUser, body: UserIn) -> User:
    """A new account in the admin's clinic (the e-mail lower-cased; 409 if any clinic already has it)."""
    email = body.email.strip().lower()
    if repository.email_taken(session, email):
        raise ApiError(409, "conflict", f"a user with the e-mail {email} already exists")
    user = User(
        clinic_id=admin.clinic_id,
        email=email,
        display_name=body.display_name,
        password_hash=hash_password(body.password),
        role=body.role,
    )
    return repository.add_user(session, user)


def list_users(session: Session, admin: CurrentUser) -> list[User]:
    """The users of the admin's clinic, by e-mail."""
    return repository.users(session, admin.clinic_id)


def create_api_client(session: Session, admin: CurrentUser, body: ApiClientIn) -> tuple[ApiClient, str]:
    """A new EHR API client of the admin's clinic and its secret (returned once; only its hash is stored).
    422 for a scope that is not known."""
    unknown = sorted(set(body.scopes) - KNOWN_SCOPES)
    if unknown:
        raise ApiError(422, "validation_error", f"unknown scopes {unknown}; known: {sorted(KNOWN_SCOPES)}")
    secret = secrets.token_urlsafe(32)
    client = ApiClient(
        clinic_id=admin.clinic_id,
        client_id=f"gl_{secrets.token_hex(12)}",
        name=body.name,
        secret_hash=hash_password(secret),
        scopes=" ".join(sorted(set(body.scopes))),
    )
    return repository.add_api_client(session, client), secret


def list_api_clients(session: Session, admin: CurrentUser) -> list[ApiClient]:
    """The EHR API clients of the admin's clinic, oldest first (revoked ones too)."""
    return repository.api_clients(session, admin.clinic_id)


def _other_user(session: Session, admin: CurrentUser, user_id: uuid.UUID, what: str) -> User:
    if user_id == admin.id:
        raise ApiError(
            409, "conflict", f"you cannot {what} your own account; ask another admin of the clinic"
        )
    found = repository.user(session, admin.clinic_id, user_id)
    if found is None:
        raise ApiError(404, "not_found", f"user {user_id} does not exist in your clinic")
    return found


def deactivate_user(session: Session, admin: CurrentUser, user_id: uuid.UUID) -> User:
    """Deactivate (again: no change) and sign out everywhere."""
    user = _other_user(session, admin, user_id, "deactivate")
    if user.deactivated_at is None:
        user.deactivated_at = datetime.now(UTC)
    repository.end_sessions(session, user.id)
    session.flush()
    return user


def reactivate_user(session: Session, admin: CurrentUser, user_id: uuid.UUID) -> User:
    user = _other_user(session, admin, user_id, "reactivate")
    user.deactivated_at = None
    session.flush()
    return user


def reset_totp(session: Session, admin: CurrentUser, user_id: uuid.UUID) -> User:
    """Remove the user's TOTP factor (a lost or stolen authenticator) and sign them out everywhere."""
    user = _other_user(session, admin, user_id, "reset the TOTP of")
    user.totp_secret = None
    user.totp_pending_secret = None
    user.totp_confirmed_at = None
    user.totp_last_counter = None
    repository.end_sessions(session, user.id)
    session.flush()
    return user


def revoke_api_client(session: Session, admin: CurrentUser, api_client_id: uuid.UUID) -> ApiClient:
    """Revoke (again: no change) the client and with it every token it was issued."""
    client = repository.api_client(session, admin.clinic_id, api_client_id)
    if client is None:
        raise ApiError(404, "not_found", f"API client {api_client_id} does not exist in your clinic")
    if client.revoked_at is None:
        client.revoked_at = datetime.now(UTC)
    session.flush()
    return client
