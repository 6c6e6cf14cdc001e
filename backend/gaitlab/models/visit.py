"""Visit: one gait session of a patient (date and time, condition, test)."""

from __future__ import annotations

import uuid
from datetime import datetime

from sqlalchemy import CheckConstraint, DateTime, ForeignKey, Index, String, Text, func
from sqlalchemy.orm import Mapped, mapped_column

from gaitlab.models.base import Base

VISIT_TESTS = ("straight_walk", "timed_up_and_go", "free_walk")


class Visit(Base):
    __tablename__ = "visit"
    __table_args__ = (
        CheckConstraint("test IN ('straight_walk', 'timed_up_and_go', 'free_walk')", name="test_known"),
        Index("ix_visit_patient_id_visit_at", "patient_id", "visit_at"),
    )

    id: Mapped[uuid.UUID] = mapped_column(primary_key=True, default=uuid.uuid4)
    clinic_id: Mapped[uuid.UUID] = mapped_column(ForeignKey("clinic.id", ondelete="CASCADE"), index=True)
    patient_id: Mapped[uuid.UUID] = mapped_column(ForeignKey("patient.id", ondelete="CASCADE"))
    visit_at: Mapped[datetime] = mapped_column(DateTime(timezone=True))
    condition: Mapped[str | None] = mapped_column(
        String(200), comment="Free text, e.g. 'medication ON', 'DBS 130 Hz 2.5 mA'"
    )
    test: Mapped[str] = mapped_column(String(30), default="straight_walk")
    notes: Mapped[str | None] = mapped_column(Text)
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), server_default=func.now())
