"""Queries of the patient domain (always scoped by clinic)."""

from __future__ import annotations

import uuid

from sqlalchemy import func, or_, select
from sqlalchemy.orm import Session

from gaitlab.models import Patient


def get(session: Session, clinic_id: uuid.UUID, patient_id: uuid.UUID) -> Patient | None:
    return session.scalars(
        select(Patient).where(Patient.id == patient_id, Patient.clinic_id == clinic_id)
    ).first()


def by_mrn(session: Session, clinic_id: uuid.UUID, mrn: str) -> Patient | None:
    return session.scalars(select(Patient).where(Patient.clinic_id == clinic_id, Patient.mrn == mrn)).first()


def add(session: Session, patient: Patient) -> Patient:
    session.add(patient)
    session.flush()
    session.refresh(patient)
    return patient


def save(session: Session, patient: Patient) -> Patient:
    session.flush()
    session.refresh(patient)
    return patient


def search(
    session: Session, clinic_id: uuid.UUID, q: str | None, limit: int, offset: int
) -> tuple[list[Patient], int]:
    where = [Patient.clinic_id == clinic_id]
    if q:
        like = "%" + q.replace("\\", "\\\\").replace("%", "\\%").replace("_", "\\_") + "%"
        where.append(or_(Patient.name.ilike(like), Patient.mrn.ilike(like)))
    total = session.scalar(select(func.count()).select_from(Patient).where(*where)) or 0
    rows = session.scalars(
        select(Patient).where(*where).order_by(Patient.name, Patient.id).limit(limit).offset(offset)
    ).all()
    return list(rows), total
