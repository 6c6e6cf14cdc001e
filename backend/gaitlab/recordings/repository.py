"""Queries of recordings (always scoped by clinic)."""

from __future__ import annotations

import uuid

from sqlalchemy import select
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from gaitlab.models import Patient, Recording, Visit


def get(session: Session, clinic_id: uuid.UUID, recording_id: uuid.UUID) -> Recording | None:
    return session.scalars(
        select(Recording).where(Recording.id == recording_id, Recording.clinic_id == clinic_id)
    ).first()


def recording_context(
    session: Session, clinic_id: uuid.UUID, recording_id: uuid.UUID
) -> tuple[Recording, Visit, Patient] | None:
    """The recording with its visit and patient, all three of the clinic (None otherwise)."""
    row = session.execute(
        select(Recording, Visit, Patient)
        .join(Visit, Visit.id == Recording.visit_id)
        .join(Patient, Patient.id == Visit.patient_id)
        .where(
            Recording.id == recording_id,
            Recording.clinic_id == clinic_id,
            Visit.clinic_id == clinic_id,
            Patient.clinic_id == clinic_id,
        )
    ).first()
    return None if row is None else (row[0], row[1], row[2])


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
