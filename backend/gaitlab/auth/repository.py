"""Queries of the auth domain (users by e-mail, sign-in sessions by token hash)."""

from __future__ import annotations

import uuid
from collections.abc import Iterable
from datetime import datetime

from sqlalchemy import delete, select
from sqlalchemy.orm import Session

from gaitlab.models import ApiClient, LoginThrottle, User, UserSession


def user_by_email(session: Session, email: str) -> User | None:
    """The *active* user of an e-mail: a deactivated account signs in as an unknown e-mail would."""
    return session.scalars(select(User).where(User.email == email, User.deactivated_at.is_(None))).first()


def clinic_of_email(session: Session, email: str) -> uuid.UUID | None:
    """The clinic of the account of an e-mail, active or not (whose admin sees a failed sign-in to it)."""
    return session.scalar(select(User.clinic_id).where(User.email == email))


def add_session(
    session: Session, user_id: uuid.UUID, token_sha256: str, now: datetime, expires: datetime, mfa: bool
) -> None:
    session.add(
        UserSession(
            user_id=user_id,
            token_sha256=token_sha256,
            created_at=now,
            last_seen_at=now,
            expires_at=expires,
            mfa=mfa,
        )
    )
    session.flush()


def live_session(
    session: Session, token_sha256: str, now: datetime, seen_after: datetime
) -> tuple[UserSession, User] | None:
    """The session of a token that is neither past its absolute timeout nor idle since ``seen_after``."""
    row = session.execute(
        select(UserSession, User)
        .join(User, User.id == UserSession.user_id)
        .where(
            UserSession.token_sha256 == token_sha256,
            UserSession.expires_at > now,
            UserSession.last_seen_at > seen_after,
            User.deactivated_at.is_(None),
        )
    ).first()
    return None if row is None else (row[0], row[1])


def session_user(session: Session, token_sha256: str) -> User | None:
    """The user of a session, live or not."""
    return session.scalars(
        select(User)
        .join(UserSession, UserSession.user_id == User.id)
        .where(UserSession.token_sha256 == token_sha256)
    ).first()


def delete_session(session: Session, token_sha256: str) -> None:
    session.execute(delete(UserSession).where(UserSession.token_sha256 == token_sha256))


def delete_expired_sessions(session: Session, user_id: uuid.UUID, now: datetime) -> None:
    session.execute(delete(UserSession).where(UserSession.user_id == user_id, UserSession.expires_at <= now))


def user_by_id(session: Session, user_id: uuid.UUID) -> User | None:
    return session.get(User, user_id)


def api_client_by_client_id(session: Session, client_id: str) -> ApiClient | None:
    """The API client of ``client_id`` (any clinic; revoked ones too)."""
    return session.scalars(select(ApiClient).where(ApiClient.client_id == client_id)).first()


def clinic_api_client(session: Session, client_id: str, clinic_id: uuid.UUID) -> ApiClient | None:
    """The API client of ``client_id`` in clinic ``clinic_id`` (revoked ones too)."""
    return session.scalars(
        select(ApiClient).where(ApiClient.client_id == client_id, ApiClient.clinic_id == clinic_id)
    ).first()


def throttle_rows(session: Session, keys: Iterable[str]) -> dict[str, LoginThrottle]:
    """The sign-in throttle counters of ``keys`` that exist, by key."""
    return {
        r.key: r for r in session.scalars(select(LoginThrottle).where(LoginThrottle.key.in_(tuple(keys))))
    }


def locked_throttle_row(session: Session, key: str) -> LoginThrottle | None:
    """The sign-in throttle counter ``key``, locked for the transaction (None: none yet)."""
    return session.get(LoginThrottle, key, with_for_update=True)


def delete_throttle_rows(session: Session, keys: Iterable[str]) -> None:
    """Remove the sign-in throttle counters of ``keys``."""
    session.execute(delete(LoginThrottle).where(LoginThrottle.key.in_(tuple(keys))))
