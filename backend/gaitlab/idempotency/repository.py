"""Stored first responses of idempotent requests."""

from __future__ import annotations

import uuid
from typing import Any

from sqlalchemy import select
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from gaitlab.models import IdempotencyKey


def get(session: Session, user_id: uuid.UUID, key: str) -> IdempotencyKey | None:
    return session.scalars(
        select(IdempotencyKey).where(IdempotencyKey.user_id == user_id, IdempotencyKey.key == key)
    ).first()


def try_add(
    session: Session, user_id: uuid.UUID, key: str, fingerprint: str, status_code: int, body: dict[str, Any]
) -> bool:
    """Insert the record in a savepoint; False when another request stored the same key first."""
    try:
        with session.begin_nested():
            session.add(
                IdempotencyKey(
                    user_id=user_id, key=key, fingerprint=fingerprint, status_code=status_code, response=body
                )
            )
    except IntegrityError:
        return False
    return True
