"""Queries of recordings (always scoped by clinic)."""

from __future__ import annotations

import uuid

from sqlalchemy import select
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from gaitlab.models import Recording


def get(session: Session, clinic_id: uuid.UUID, recording_id: uuid.UUID) -> Recording | None:
    return session.scalars(
        select(Recording).where(Recording.id == recording_id, Recording.clinic_id == clinic_id)
    ).first()


def by_sha256(session: Session, clinic_id: uuid.UUID, sha256: str) -> Recording | None:
    return session.scalars(
        select(Recording).where(Recording.clinic_id == clinic_id, Recording.sha256 == sha256)
    ).first()


def add_unless_exists(session: Session, recording: Recording) -> tuple[Recording, bool]:
    """Insert ``recording``; if the clinic already has these bytes (a concurrent upload), return that one."""
    try:
        with session.begin_nested():
            session.add(recording)
    except IntegrityError:
        existing = by_sha256(session, recording.clinic_id, recording.sha256)
        if existing is None:
            raise
        return existing, False
    session.refresh(recording)
    return recording, True


def for_visit(session: Session, clinic_id: uuid.UUID, visit_id: uuid.UUID) -> list[Recording]:
    return list(
        session.scalars(
            select(Recording)
            .where(Recording.clinic_id == clinic_id, Recording.visit_id == visit_id)
            .order_by(Recording.uploaded_at.desc(), Recording.id)
        ).all()
    )
