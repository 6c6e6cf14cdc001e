"""Queries of the patient domain (always scoped by clinic)."""

from __future__ import annotations

import uuid
from collections.abc import Sequence
from datetime import datetime

from sqlalchemy import delete as sql_delete
from sqlalchemy import func, or_, select
from sqlalchemy.dialects.postgresql import distinct_on
from sqlalchemy.orm import Session

from gaitlab.db import sql_offset
from gaitlab.models import Analysis, Patient, Recording, Visit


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
) -> tuple[list[tuple[Patient, datetime | None]], int]:
    """A page of patients by name, each with the time of their last visit (same query); and the total."""
    where = [Patient.clinic_id == clinic_id]
    if q:
        like = "%" + q.replace("\\", "\\\\").replace("%", "\\%").replace("_", "\\_") + "%"
        where.append(or_(Patient.name.ilike(like), Patient.mrn.ilike(like)))
    total = session.scalar(select(func.count()).select_from(Patient).where(*where)) or 0
    last_visit = (
        select(func.max(Visit.visit_at))
        .where(Visit.patient_id == Patient.id, Visit.clinic_id == clinic_id)
        .correlate(Patient)
        .scalar_subquery()
    )
    rows = session.execute(
        select(Patient, last_visit)
        .where(*where)
        .order_by(Patient.name, Patient.id)
        .limit(limit)
        .offset(sql_offset(offset))
    ).all()
    return [(r[0], r[1]) for r in rows], total


def last_two_values(
    session: Session,
    clinic_id: uuid.UUID,
    patient_ids: Sequence[uuid.UUID],
    metric: str,
    method: str,
    sensors: int | None = None,
) -> dict[uuid.UUID, tuple[float, float | None]]:
    """Per patient: the last and the previous value of ``metric`` in the clinic's chosen analysis.

    One grouped query for all the patients: the newest finished analysis of ``method`` (and ``sensors``,
    when the clinic fixes them) per (visit, configuration), as the trends use; of those configurations the
    one with the most visits with a value (ties: more sensors, then thigh by name). Patients without a value
    are absent.
    """
    if not patient_ids:
        return {}
    value = Analysis.summary[metric].as_float()
    latest = (
        select(
            Visit.patient_id,
            Visit.id.label("visit_id"),
            Visit.visit_at,
            Analysis.sensors,
            Analysis.thigh,
            Analysis.method,
            value.label("value"),
        )
        .join(Recording, Recording.visit_id == Visit.id)
        .join(Analysis, Analysis.recording_id == Recording.id)
        .where(
            Visit.patient_id.in_(patient_ids),
            Visit.clinic_id == clinic_id,
            Analysis.status == "done",
            Analysis.method == method,
            *(() if sensors is None else (Analysis.sensors == sensors,)),
        )
        .ext(distinct_on(Visit.id, Analysis.sensors, Analysis.thigh, Analysis.method))
        .order_by(Visit.id, Analysis.sensors, Analysis.thigh, Analysis.method, Analysis.created_at.desc())
        .subquery()
    )
    config = (latest.c.patient_id, latest.c.sensors, latest.c.thigh, latest.c.method)
    counted = (
        select(latest, func.count().over(partition_by=config).label("n_values"))
        .where(latest.c.value.is_not(None))
        .subquery()
    )
    # The default configuration ranks 1 for all its rows; within it, the visits newest first. Both values
    # come from that one configuration: two configurations of one visit are no change over time.
    ranked = select(
        counted.c.patient_id,
        counted.c.value,
        func.dense_rank()
        .over(
            partition_by=counted.c.patient_id,
            order_by=(
                counted.c.n_values.desc(),
                counted.c.sensors.desc(),
                func.coalesce(counted.c.thigh, "").collate("C"),
                counted.c.method.collate("C"),
            ),
        )
        .label("config_rank"),
        func.row_number()
        .over(
            partition_by=(counted.c.patient_id, counted.c.sensors, counted.c.thigh, counted.c.method),
            order_by=(counted.c.visit_at.desc(), counted.c.visit_id.desc()),
        )
        .label("rank"),
    ).subquery()
    rows = session.execute(
        select(
            ranked.c.patient_id,
            func.max(ranked.c.value).filter(ranked.c.rank == 1),
            func.max(ranked.c.value).filter(ranked.c.rank == 2),
        )
        .where(ranked.c.config_rank == 1, ranked.c.rank <= 2)
        .group_by(ranked.c.patient_id)
    ).all()
    return {r[0]: (float(r[1]), None if r[2] is None else float(r[2])) for r in rows}


def raw_hashes(session: Session, patient_id: uuid.UUID) -> list[str]:
    """The distinct raw-file hashes of the patient's recordings."""
    return list(
        session.scalars(
            select(Recording.sha256)
            .join(Visit, Visit.id == Recording.visit_id)
            .where(Visit.patient_id == patient_id)
            .distinct()
        )
    )


def delete(session: Session, clinic_id: uuid.UUID, patient_id: uuid.UUID) -> None:
    """Delete the patient of the clinic (visits, recordings, analyses and steps cascade in the database)."""
    session.execute(sql_delete(Patient).where(Patient.id == patient_id, Patient.clinic_id == clinic_id))
