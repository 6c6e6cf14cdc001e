"""Queries of the audit trail and its throttle counters (the only module of the package that queries)."""

from __future__ import annotations

import uuid
from collections.abc import Sequence
from datetime import datetime

from sqlalchemy import func, select, text
from sqlalchemy.dialects.postgresql import insert
from sqlalchemy.orm import Session

from gaitlab.db import sql_offset
from gaitlab.models import Analysis, AuditEvent, AuditThrottle, Patient, Recording, Visit

_LOCK_KEY = 0x6A17_A0D1  # pg_advisory_xact_lock key of the audit chain


def lock_chain(session: Session) -> None:
    """Take the chain's transaction-scoped advisory lock (writers serialise on it)."""
    session.execute(text("SELECT pg_advisory_xact_lock(:k)"), {"k": _LOCK_KEY})


def last_hash(session: Session) -> str | None:
    """The hash of the chain's last entry (None: the chain is empty)."""
    return session.scalar(select(AuditEvent.hash).order_by(AuditEvent.id.desc()).limit(1))


def next_event_id(session: Session) -> int:
    """The next id of ``audit_event``'s sequence (the id is part of the hashed row: taken first)."""
    return int(session.scalar(text("SELECT nextval(pg_get_serial_sequence('audit_event', 'id'))")) or 0)


def events_after(session: Session, last_id: int, batch: int) -> Sequence[AuditEvent]:
    """Up to ``batch`` entries after id ``last_id``, in id order."""
    return session.scalars(
        select(AuditEvent).where(AuditEvent.id > last_id).order_by(AuditEvent.id).limit(batch)
    ).all()


def clinic_page(
    session: Session, clinic_id: uuid.UUID, patient_id: uuid.UUID | None, limit: int | None, offset: int
) -> tuple[list[AuditEvent], int]:
    """The clinic's entries (about ``patient_id`` if given), newest first, and how many there are in all."""
    where = [AuditEvent.clinic_id == clinic_id]
    if patient_id is not None:
        where.append(AuditEvent.patient_id == patient_id)
    total = session.scalar(select(func.count()).select_from(AuditEvent).where(*where)) or 0
    query = select(AuditEvent).where(*where).order_by(AuditEvent.id.desc()).offset(sql_offset(offset))
    if limit is not None:
        query = query.limit(limit)
    return list(session.scalars(query).all()), total


def patient_of(session: Session, param: str, key: uuid.UUID) -> uuid.UUID | None:
    """The patient of the visit, recording or analysis ``key`` (``param``: which of them; any clinic)."""
    if param == "patient_id":
        return key
    if param == "visit_id":
        return session.scalar(select(Visit.patient_id).where(Visit.id == key))
    if param == "recording_id":
        return session.scalar(
            select(Visit.patient_id)
            .join(Recording, Recording.visit_id == Visit.id)
            .where(Recording.id == key)
        )
    return session.scalar(
        select(Visit.patient_id)
        .join(Recording, Recording.visit_id == Visit.id)
        .join(Analysis, Analysis.recording_id == Recording.id)
        .where(Analysis.id == key)
    )


def owner_of(session: Session, param: str, key: uuid.UUID) -> tuple[uuid.UUID, uuid.UUID] | None:
    """(clinic id, patient id) of the patient, visit, recording or analysis ``key``, in any clinic."""
    if param == "patient_id":
        query = select(Patient.clinic_id, Patient.id).where(Patient.id == key)
    elif param == "visit_id":
        query = select(Visit.clinic_id, Visit.patient_id).where(Visit.id == key)
    elif param == "recording_id":
        query = (
            select(Visit.clinic_id, Visit.patient_id)
            .join(Recording, Recording.visit_id == Visit.id)
            .where(Recording.id == key)
        )
    else:
        query = (
            select(Visit.clinic_id, Visit.patient_id)
            .join(Recording, Recording.visit_id == Visit.id)
            .join(Analysis, Analysis.recording_id == Recording.id)
            .where(Analysis.id == key)
        )
    row = session.execute(query).first()
    return None if row is None else (row[0], row[1])


def locked_throttle(session: Session, key: str, now: datetime) -> AuditThrottle:
    """The throttle counter ``key`` (created at ``now`` if missing), locked for the transaction."""
    session.execute(
        insert(AuditThrottle)
        .values(key=key, window_start=now, logged=0, suppressed=0)
        .on_conflict_do_nothing(index_elements=["key"])
    )
    row = session.scalars(
        select(AuditThrottle)
        .where(AuditThrottle.key == key)
        .with_for_update()
        .execution_options(populate_existing=True)
    ).one()
    return row


def stale_throttles(session: Session, overall_key: str, before: datetime) -> Sequence[AuditThrottle]:
    """The per-address counters whose window started at or before ``before``, locked (the busy ones skipped)."""
    return session.scalars(
        select(AuditThrottle)
        .where(AuditThrottle.key != overall_key, AuditThrottle.window_start <= before)
        .order_by(AuditThrottle.key)
        .with_for_update(skip_locked=True)
    ).all()
