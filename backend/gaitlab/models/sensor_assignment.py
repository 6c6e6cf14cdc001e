"""SensorAssignment: where a clinic wears one of its devices (MAC / serial → body location), remembered.

Filled when a clinician confirms the sensor mapping of an upload (and edited in the clinic settings); the next
upload from the same device gets the location proposed without asking.
"""

from __future__ import annotations

import uuid
from datetime import datetime

from sqlalchemy import CheckConstraint, DateTime, ForeignKey, String, UniqueConstraint, func
from sqlalchemy.orm import Mapped, mapped_column

from gaitlab.models.base import Base

DEVICE_ID_PATTERN = "^[A-Z0-9][A-Z0-9._:-]*$"
"""A normalised device id: a MAC as ``EB:94:2C:ED:94:72``, a serial upper-cased (``SI-000123``)."""
LOCATION_PATTERN = "^[a-z][a-z_]*$"
"""A body location: ``left_shank``, ``right_thigh``, ``lumbar`` …"""


class SensorAssignment(Base):
    __tablename__ = "sensor_assignment"
    __table_args__ = (
        UniqueConstraint("clinic_id", "device_id"),
        CheckConstraint(f"device_id ~ '{DEVICE_ID_PATTERN}'", name="device_id_normalised"),
        CheckConstraint(f"location ~ '{LOCATION_PATTERN}'", name="location_known"),
    )

    id: Mapped[uuid.UUID] = mapped_column(primary_key=True, default=uuid.uuid4)
    clinic_id: Mapped[uuid.UUID] = mapped_column(ForeignKey("clinic.id", ondelete="CASCADE"), index=True)
    device_id: Mapped[str] = mapped_column(
        String(64), comment="Normalised MAC (EB:94:2C:ED:94:72) or serial (upper case)"
    )
    location: Mapped[str] = mapped_column(String(40), comment="Body location, e.g. left_shank")
    updated_by: Mapped[uuid.UUID | None] = mapped_column(ForeignKey("user_account.id", ondelete="SET NULL"))
    updated_at: Mapped[datetime] = mapped_column(
        DateTime(timezone=True), server_default=func.now(), onupdate=func.now()
    )
