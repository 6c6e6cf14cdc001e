"""The one query behind trends: every finished analysis of a patient's visits, with the metric values only."""

from __future__ import annotations

import uuid
from collections.abc import Sequence
from datetime import datetime
from typing import NamedTuple

from sqlalchemy import select
from sqlalchemy.orm import Session

from gaitlab.models import Analysis, Recording, Visit


class TrendRow(NamedTuple):
    visit_id: uuid.UUID
    visit_at: datetime
    condition: str | None
    test: str
    analysis_id: uuid.UUID
    sensors: int
    thigh: str | None
    method: str
    values: tuple[float | None, ...]
    """The ``metrics`` asked for, in order (read from the summary document by PostgreSQL)."""


def done_analyses(
    session: Session, clinic_id: uuid.UUID, patient_id: uuid.UUID, metrics: Sequence[str]
) -> list[TrendRow]:
    values = [Analysis.summary[name].as_float() for name in metrics]
    rows = session.execute(
        select(
            Visit.id,
            Visit.visit_at,
            Visit.condition,
            Visit.test,
            Analysis.id,
            Analysis.sensors,
            Analysis.thigh,
            Analysis.method,
            *values,
        )
        .join(Recording, Recording.visit_id == Visit.id)
        .join(Analysis, Analysis.recording_id == Recording.id)
        .where(Visit.patient_id == patient_id, Visit.clinic_id == clinic_id, Analysis.status == "done")
        .order_by(Visit.visit_at, Visit.id, Analysis.created_at)
    ).all()
    return [TrendRow(r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], tuple(r[8:])) for r in rows]
