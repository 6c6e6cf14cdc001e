"""Clinic: the tenant. Every patient, user and setting belongs to exactly one clinic."""

from __future__ import annotations

import uuid
from datetime import datetime

from sqlalchemy import CheckConstraint, DateTime, Integer, SmallInteger, String, func, text
from sqlalchemy.orm import Mapped, mapped_column

from gaitlab.models.base import Base


class Clinic(Base):
    __tablename__ = "clinic"
    __table_args__ = (
        CheckConstraint("trend_sensors IS NULL OR trend_sensors IN (2, 3, 4)", name="trend_sensors_known"),
        CheckConstraint("min_steps_for_mean >= 1", name="min_steps_for_mean_positive"),
    )

    id: Mapped[uuid.UUID] = mapped_column(primary_key=True, default=uuid.uuid4)
    name: Mapped[str] = mapped_column(String(200))
    slug: Mapped[str] = mapped_column(String(64), unique=True)
    mrn_system: Mapped[str] = mapped_column(
        String(300), comment="URI of the clinic's medical-record-number system (FHIR identifier system)"
    )
    trend_sensors: Mapped[int | None] = mapped_column(
        SmallInteger,
        comment="Sensor configuration trends and reports show (NULL: the most sensors each visit was analysed with)",
    )
    trend_method: Mapped[str] = mapped_column(
        String(40), server_default=text("'best'"), comment="Estimator trends and reports show"
    )
    min_steps_for_mean: Mapped[int] = mapped_column(
        Integer,
        server_default=text("10"),
        comment="Fewer steps in the means than this: the visit's means are marked unreliable",
    )
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), server_default=func.now())
