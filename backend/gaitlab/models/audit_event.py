"""AuditEvent: one access to patient data (who, what, which patient, when, from where, outcome).

Append-only (a trigger refuses UPDATE, DELETE and TRUNCATE; the privileges are revoked from PUBLIC) and
hash-chained: ``hash = sha256(prev_hash + canonical row)`` (:mod:`gaitlab.audit.service`). No foreign keys: an
entry outlives the patient, user or clinic it names.
"""

from __future__ import annotations

import uuid
from datetime import datetime

from sqlalchemy import BigInteger, DateTime, Index, Integer, String
from sqlalchemy.orm import Mapped, mapped_column

from gaitlab.models.base import Base


class AuditEvent(Base):
    __tablename__ = "audit_event"
    __table_args__ = (
        Index("ix_audit_event_clinic_id_id", "clinic_id", "id"),
        Index("ix_audit_event_patient_id", "patient_id"),
    )

    id: Mapped[int] = mapped_column(BigInteger, primary_key=True, autoincrement=True)
    occurred_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), comment="UTC")
    clinic_id: Mapped[uuid.UUID | None] = mapped_column()
    actor_type: Mapped[str] = mapped_column(String(20), comment="user, api_client or anonymous")
    actor_id: Mapped[str | None] = mapped_column(String(100))
    actor_label: Mapped[str | None] = mapped_column(String(320), comment="E-mail or OAuth client id")
    action: Mapped[str] = mapped_column(String(20), comment="read, create, update, delete, login, …")
    resource: Mapped[str] = mapped_column(String(300), comment="Method and route, e.g. GET /api/v1/…")
    resource_id: Mapped[str | None] = mapped_column(String(100), comment="The id in the route")
    patient_id: Mapped[uuid.UUID | None] = mapped_column()
    outcome: Mapped[str] = mapped_column(String(20), comment="success, failure or denied")
    status_code: Mapped[int] = mapped_column(Integer)
    source_ip: Mapped[str | None] = mapped_column(String(64))
    prev_hash: Mapped[str] = mapped_column(String(64))
    hash: Mapped[str] = mapped_column(String(64))
