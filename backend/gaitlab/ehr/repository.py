"""Queries of the EHR export (the only module of the package that queries)."""

from __future__ import annotations

import uuid
from collections.abc import Sequence

from sqlalchemy import select
from sqlalchemy.orm import Session

from gaitlab.models import Analysis, Clinic, Patient, Recording, Visit


def clinic(session: Session, clinic_id: uuid.UUID) -> Clinic | None:
    return session.get(Clinic, clinic_id)


def finished_analyses(session: Session, visit_id: uuid.UUID, method: str) -> list[tuple[Analysis, Recording]]:
    """The visit's finished analyses (with metrics) of ``method`` and their recordings, newest created first
    (as the trends choose: trends.service.chosen_rows)."""
    rows = session.execute(
        select(Analysis, Recording)
        .join(Recording, Recording.id == Analysis.recording_id)
        .where(
            Recording.visit_id == visit_id,
            Analysis.status == "done",
            Analysis.metrics.is_not(None),
            Analysis.method == method,
        )
        .order_by(Analysis.created_at.desc())
    ).all()
    return [(r[0], r[1]) for r in rows]


def patient_visits(session: Session, patient: Patient) -> Sequence[Visit]:
    """The patient's visits (in the patient's clinic)."""
    return session.scalars(
        select(Visit).where(Visit.patient_id == patient.id, Visit.clinic_id == patient.clinic_id)
    ).all()
