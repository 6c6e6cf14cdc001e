"""ColumnTemplate: a clinic's named column mapping for wide CSVs (``ColumnMapping.to_dict()``), reusable."""

from __future__ import annotations

import uuid
from datetime import datetime
from typing import Any

from sqlalchemy import CheckConstraint, DateTime, ForeignKey, String, UniqueConstraint, func
from sqlalchemy.dialects.postgresql import JSONB
from sqlalchemy.orm import Mapped, mapped_column

from gaitlab.models.base import Base


class ColumnTemplate(Base):
    __tablename__ = "column_template"
    __table_args__ = (
        UniqueConstraint("clinic_id", "name"),
        CheckConstraint("length(trim(name)) > 0", name="name_not_blank"),
        CheckConstraint("jsonb_typeof(mapping) = 'object'", name="mapping_is_object"),
    )

    id: Mapped[uuid.UUID] = mapped_column(primary_key=True, default=uuid.uuid4)
    clinic_id: Mapped[uuid.UUID] = mapped_column(ForeignKey("clinic.id", ondelete="CASCADE"), index=True)
    name: Mapped[str] = mapped_column(String(100), comment="Unique within the clinic")
    mapping: Mapped[dict[str, Any]] = mapped_column(
        JSONB, comment="ColumnMapping.to_dict(): time_column, time_unit, delimiter, columns[]"
    )
    created_by: Mapped[uuid.UUID | None] = mapped_column(ForeignKey("user_account.id", ondelete="SET NULL"))
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), server_default=func.now())
    updated_at: Mapped[datetime] = mapped_column(
        DateTime(timezone=True), server_default=func.now(), onupdate=func.now()
    )
