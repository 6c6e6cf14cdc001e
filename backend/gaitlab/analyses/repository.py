"""Queries of analyses, their steps and traces."""

from __future__ import annotations

import uuid
from collections.abc import Sequence
from typing import Any

from sqlalchemy import Select, delete, insert, select
from sqlalchemy.dialects.postgresql import distinct_on
from sqlalchemy.orm import Session

from gaitlab.models import Analysis, AnalysisTrace, Recording, Step, Visit


def get(session: Session, clinic_id: uuid.UUID, analysis_id: uuid.UUID) -> Analysis | None:
    return session.scalars(
        select(Analysis).where(Analysis.id == analysis_id, Analysis.clinic_id == clinic_id)
    ).first()


def get_for_update(session: Session, analysis_id: uuid.UUID) -> Analysis | None:
    """The analysis row locked for this transaction (the worker's view: no clinic scope)."""
    return session.scalars(select(Analysis).where(Analysis.id == analysis_id).with_for_update()).first()


def add(session: Session, analysis: Analysis) -> Analysis:
    session.add(analysis)
    session.flush()
    session.refresh(analysis)
    return analysis


def for_recording(session: Session, clinic_id: uuid.UUID, recording_id: uuid.UUID) -> list[Analysis]:
    return list(
        session.scalars(
            select(Analysis)
            .where(Analysis.clinic_id == clinic_id, Analysis.recording_id == recording_id)
            .order_by(Analysis.created_at.desc(), Analysis.id)
        ).all()
    )


def latest_done_of_patient(session: Session, clinic_id: uuid.UUID, patient_id: uuid.UUID) -> list[Analysis]:
    """The newest finished analysis of each (recording, configuration, method) of a patient's visits."""
    return list(
        session.scalars(
            _of_patient(clinic_id, patient_id)
            .where(Analysis.status == "done")
            .ext(distinct_on(Analysis.recording_id, Analysis.sensors, Analysis.thigh, Analysis.method))
            .order_by(
                Analysis.recording_id,
                Analysis.sensors,
                Analysis.thigh,
                Analysis.method,
                Analysis.created_at.desc(),
            )
        ).all()
    )


def pending_of_patient(session: Session, clinic_id: uuid.UUID, patient_id: uuid.UUID) -> list[Analysis]:
    """The queued or running analyses of a patient's visits."""
    return list(
        session.scalars(
            _of_patient(clinic_id, patient_id).where(Analysis.status.in_(("queued", "running")))
        ).all()
    )


def _of_patient(clinic_id: uuid.UUID, patient_id: uuid.UUID) -> Select[Analysis]:
    """The analyses of a patient's visits (of the clinic)."""
    return (
        select(Analysis)
        .join(Recording, Recording.id == Analysis.recording_id)
        .join(Visit, Visit.id == Recording.visit_id)
        .where(Visit.patient_id == patient_id, Analysis.clinic_id == clinic_id)
    )


def steps(session: Session, analysis_id: uuid.UUID) -> list[Step]:
    return list(
        session.scalars(select(Step).where(Step.analysis_id == analysis_id).order_by(Step.index)).all()
    )


def step_dicts(session: Session, analysis_id: uuid.UUID) -> list[dict[str, Any]]:
    """The step table as plain dicts (shaped like ``StepOut``; thousands of rows without ORM overhead)."""
    rows = session.execute(
        select(
            Step.index,
            Step.side,
            Step.heel_strike_s,
            Step.length_m,
            Step.duration_s,
            Step.stride_m,
            Step.flags,
        )
        .where(Step.analysis_id == analysis_id)
        .order_by(Step.index)
    ).all()
    keys = ("index", "side", "heel_strike_s", "length_m", "duration_s", "stride_m", "flags")
    return [dict(zip(keys, row, strict=True)) for row in rows]


def traces(session: Session, analysis_id: uuid.UUID) -> list[AnalysisTrace]:
    return list(session.scalars(select(AnalysisTrace).where(AnalysisTrace.analysis_id == analysis_id)).all())


def replace_results(
    session: Session,
    analysis_id: uuid.UUID,
    step_rows: Sequence[dict[str, Any]],
    trace_rows: Sequence[dict[str, Any]],
) -> None:
    """Delete the analysis's steps and traces, then insert these (idempotent by analysis id)."""
    session.execute(delete(Step).where(Step.analysis_id == analysis_id))
    session.execute(delete(AnalysisTrace).where(AnalysisTrace.analysis_id == analysis_id))
    if step_rows:
        session.execute(insert(Step), list(step_rows))
    if trace_rows:
        session.execute(insert(AnalysisTrace), list(trace_rows))
