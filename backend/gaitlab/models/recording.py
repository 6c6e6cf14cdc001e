"""Recording: an uploaded raw file, stored immutably and content-addressed (SHA-256, one per clinic)."""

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
    String,
    UniqueConstraint,
    func,
)
from sqlalchemy.dialects.postgresql import JSONB
from sqlalchemy.orm import Mapped, mapped_column

from gaitlab.models.base import Base


class Recording(Base):
    __tablename__ = "recording"
    __table_args__ = (
        UniqueConstraint("clinic_id", "sha256"),
        CheckConstraint("sha256 ~ '^[0-9a-f]{64}$'", name="sha256_hex"),
        CheckConstraint("size_bytes > 0", name="size_positive"),
        CheckConstraint(
            "format IN ('canonical', 'metabase', 'apdm_h5', 'wide_csv', 'hugadb', 'physilog')",
            name="format_known",
        ),
        CheckConstraint("sample_rate_hz > 0", name="rate_positive"),
    )

    id: Mapped[uuid.UUID] = mapped_column(primary_key=True, default=uuid.uuid4)
    clinic_id: Mapped[uuid.UUID] = mapped_column(ForeignKey("clinic.id", ondelete="CASCADE"), index=True)
    visit_id: Mapped[uuid.UUID] = mapped_column(ForeignKey("visit.id", ondelete="CASCADE"), index=True)
    sha256: Mapped[str] = mapped_column(
        ForeignKey("raw_blob.sha256"), index=True, comment="SHA-256 of the raw bytes (the raw store's key)"
    )
    size_bytes: Mapped[int] = mapped_column(BigInteger)
    filename: Mapped[str] = mapped_column(String(255))
    format: Mapped[str] = mapped_column(String(20))
    sample_rate_hz: Mapped[float] = mapped_column(Float)
    duration_s: Mapped[float] = mapped_column(Float)
    sensors: Mapped[list[dict[str, Any]]] = mapped_column(
        JSONB, comment="Sensors found: [{name, proposed_location, device_id, n_samples}]"
    )
    device_ids: Mapped[dict[str, str]] = mapped_column(JSONB, comment="Location → device MAC / serial")
    warnings: Mapped[list[str]] = mapped_column(JSONB)
    column_mapping: Mapped[dict[str, Any] | None] = mapped_column(
        JSONB, comment="The column mapping a wide CSV was imported with (a copy of the template used)"
    )
    uploaded_by: Mapped[uuid.UUID | None] = mapped_column(ForeignKey("user_account.id", ondelete="SET NULL"))
    uploaded_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), server_default=func.now())
