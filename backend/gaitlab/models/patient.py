"""Patient: a person whose gait the clinic follows (medical record number unique per clinic)."""

from __future__ import annotations

import uuid
from datetime import date, datetime

from sqlalchemy import (
    CheckConstraint,
    Date,
    DateTime,
    Float,
    ForeignKey,
    String,
    Text,
    UniqueConstraint,
    func,
)
from sqlalchemy.orm import Mapped, mapped_column

from gaitlab.models.base import Base

SEXES = ("female", "male", "other", "unknown")


class Patient(Base):
    __tablename__ = "patient"
    __table_args__ = (
        UniqueConstraint("clinic_id", "mrn"),
        CheckConstraint("sex IN ('female', 'male', 'other', 'unknown')", name="sex_known"),
        CheckConstraint("height_m IS NULL OR (height_m > 0.5 AND height_m < 2.5)", name="height_plausible"),
        CheckConstraint(
            "(shank_left_m IS NULL OR (shank_left_m > 0.1 AND shank_left_m < 1.0)) AND "
            "(shank_right_m IS NULL OR (shank_right_m > 0.1 AND shank_right_m < 1.0)) AND "
            "(thigh_left_m IS NULL OR (thigh_left_m > 0.1 AND thigh_left_m < 1.0)) AND "
            "(thigh_right_m IS NULL OR (thigh_right_m > 0.1 AND thigh_right_m < 1.0))",
            name="segments_plausible",
        ),
        CheckConstraint("length(trim(mrn)) > 0", name="mrn_not_blank"),
    )

    id: Mapped[uuid.UUID] = mapped_column(primary_key=True, default=uuid.uuid4)
    clinic_id: Mapped[uuid.UUID] = mapped_column(ForeignKey("clinic.id", ondelete="CASCADE"), index=True)
    mrn: Mapped[str] = mapped_column(String(64), comment="Medical record number (unique within the clinic)")
    name: Mapped[str] = mapped_column(String(200))
    birth_date: Mapped[date | None] = mapped_column(Date)
    sex: Mapped[str] = mapped_column(String(10), default="unknown")
    height_m: Mapped[float | None] = mapped_column(Float)
    shank_left_m: Mapped[float | None] = mapped_column(Float)
    shank_right_m: Mapped[float | None] = mapped_column(Float)
    thigh_left_m: Mapped[float | None] = mapped_column(Float)
    thigh_right_m: Mapped[float | None] = mapped_column(Float)
    diagnosis: Mapped[str | None] = mapped_column(String(300))
    notes: Mapped[str | None] = mapped_column(Text)
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), server_default=func.now())
    updated_at: Mapped[datetime] = mapped_column(
        DateTime(timezone=True), server_default=func.now(), onupdate=func.now()
    )
