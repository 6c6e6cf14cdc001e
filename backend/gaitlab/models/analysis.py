"""Analysis: one run of the pipeline on a recording with one configuration (never overwritten)."""

from __future__ import annotations

import uuid
from datetime import datetime
from typing import Any

from sqlalchemy import (
    BigInteger,
    CheckConstraint,
    DateTime,
    Float,
    ForeignKey,
    Integer,
    SmallInteger,
    String,
    Text,
    func,
)
from sqlalchemy.dialects.postgresql import JSONB
from sqlalchemy.orm import Mapped, mapped_column

from gaitlab.models.base import Base

ANALYSIS_STATUSES = ("queued", "running", "done", "failed")


class Analysis(Base):
    __tablename__ = "analysis"
    __table_args__ = (
        CheckConstraint("status IN ('queued', 'running', 'done', 'failed')", name="status_known"),
        CheckConstraint("sensors IN (2, 3, 4)", name="sensors_known"),
        CheckConstraint("thigh IS NULL OR thigh IN ('left', 'right')", name="thigh_known"),
        CheckConstraint("(sensors = 3) = (thigh IS NOT NULL)", name="thigh_iff_three_sensors"),
        CheckConstraint("progress >= 0 AND progress <= 1", name="progress_fraction"),
        CheckConstraint("status <> 'failed' OR error IS NOT NULL", name="failed_has_reason"),
    )

    id: Mapped[uuid.UUID] = mapped_column(primary_key=True, default=uuid.uuid4)
    clinic_id: Mapped[uuid.UUID] = mapped_column(ForeignKey("clinic.id", ondelete="CASCADE"), index=True)
    recording_id: Mapped[uuid.UUID] = mapped_column(
        ForeignKey("recording.id", ondelete="CASCADE"), index=True
    )
    sensors: Mapped[int] = mapped_column(SmallInteger, comment="Sensor configuration: 2, 3 or 4")
    thigh: Mapped[str | None] = mapped_column(
        String(5), comment="Measured thigh of the 3-sensor configuration"
    )
    method: Mapped[str] = mapped_column(String(40))
    algorithm_version: Mapped[str] = mapped_column(String(40))
    parameters: Mapped[dict[str, Any]] = mapped_column(
        JSONB, comment="Location mapping, body size, trace rate used"
    )
    status: Mapped[str] = mapped_column(String(10), default="queued")
    error: Mapped[str | None] = mapped_column(Text, comment="Why the analysis failed")
    progress: Mapped[float] = mapped_column(Float, default=0.0)
    attempts: Mapped[int] = mapped_column(Integer, default=0)
    job_id: Mapped[int | None] = mapped_column(BigInteger, comment="procrastinate job id")
    metrics: Mapped[dict[str, Any] | None] = mapped_column(JSONB, comment="SessionMetrics.as_dict()")
    summary: Mapped[dict[str, Any] | None] = mapped_column(
        JSONB, comment="Flat scalar metrics used by trends ({name: value})"
    )
    warnings: Mapped[list[str] | None] = mapped_column(JSONB)
    created_by: Mapped[uuid.UUID | None] = mapped_column(ForeignKey("user_account.id", ondelete="SET NULL"))
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), server_default=func.now())
    started_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True))
    finished_at: Mapped[datetime | None] = mapped_column(DateTime(timezone=True))
