"""Queries of the clinic's accounts: users, their sessions, EHR API clients (always scoped by clinic)."""

from __future__ import annotations

import uuid

from sqlalchemy import delete, select
from sqlalchemy.orm import Session

from gaitlab.models import ApiClient, User, UserSession


def email_taken(session: Session, email: str) -> bool:
    return session.scalars(select(User.id).where(User.email == email)).first() is not None


def users(session: Session, clinic_id: uuid.UUID) -> list[User]:
    return list(session.scalars(select(User).where(User.clinic_id == clinic_id).order_by(User.email)).all())


def user(session: Session, clinic_id: uuid.UUID, user_id: uuid.UUID) -> User | None:
    """The user of that id in the clinic, locked for the change (None: none, or another clinic's)."""
    return session.scalars(
        select(User).where(User.id == user_id, User.clinic_id == clinic_id).with_for_update()
    ).first()


def end_sessions(session: Session, user_id: uuid.UUID) -> None:
    """Sign the user out everywhere (every session row goes)."""
    session.execute(delete(UserSession).where(UserSession.user_id == user_id))


def api_clients(session: Session, clinic_id: uuid.UUID) -> list[ApiClient]:
    return list(
        session.scalars(
            select(ApiClient).where(ApiClient.clinic_id == clinic_id).order_by(ApiClient.created_at)
        ).all()
    )


def api_client(session: Session, clinic_id: uuid.UUID, api_client_id: uuid.UUID) -> ApiClient | None:
    return session.scalars(
        select(ApiClient)
        .where(ApiClient.id == api_client_id, ApiClient.clinic_id == clinic_id)
        .with_for_update()
    ).first()


def add_user(session: Session, user: User) -> User:
    """Insert ``user`` and read back its server-side defaults."""
    session.add(user)
    session.flush()
    session.refresh(user)
    return user


def add_api_client(session: Session, client: ApiClient) -> ApiClient:
    """Insert ``client`` and read back its server-side defaults."""
    session.add(client)
    session.flush()
    session.refresh(client)
    return client
