"""Queries of the visit domain (always scoped by clinic)."""

from __future__ import annotations

import uuid

from sqlalchemy import select
from sqlalchemy.orm import Session

from gaitlab.models import Visit


def get(session: Session, clinic_id: uuid.UUID, visit_id: uuid.UUID) -> Visit | None:
    return session.scalars(select(Visit).where(Visit.id == visit_id, Visit.clinic_id == clinic_id)).first()


def add(session: Session, visit: Visit) -> Visit:
    session.add(visit)
    session.flush()
    session.refresh(visit)
    return visit


def save(session: Session, visit: Visit) -> Visit:
    session.flush()
    session.refresh(visit)
    return visit


def for_patient(session: Session, clinic_id: uuid.UUID, patient_id: uuid.UUID) -> list[Visit]:
    return list(
        session.scalars(
            select(Visit)
            .where(Visit.clinic_id == clinic_id, Visit.patient_id == patient_id)
            .order_by(Visit.visit_at.desc(), Visit.id)
        ).all()
    )
