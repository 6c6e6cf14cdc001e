"""AnalysisTrace: one chart series of an analysis, stored compactly (little-endian float32, downsampled)."""

from __future__ import annotations

import uuid

from sqlalchemy import CheckConstraint, Float, ForeignKey, Integer, LargeBinary, String
from sqlalchemy.orm import Mapped, mapped_column

from gaitlab.models.base import Base


class AnalysisTrace(Base):
    __tablename__ = "analysis_trace"
    __table_args__ = (
        CheckConstraint("n >= 0 AND octet_length(data) = 4 * n", name="data_is_n_float32"),
        CheckConstraint("rate_hz IS NULL OR rate_hz > 0", name="rate_positive"),
    )

    analysis_id: Mapped[uuid.UUID] = mapped_column(
        ForeignKey("analysis.id", ondelete="CASCADE"), primary_key=True
    )
    name: Mapped[str] = mapped_column(
        String(80), primary_key=True, comment="e.g. left_shank.tilt_deg, left_shank.bias.gyr_z_dps"
    )
    rate_hz: Mapped[float | None] = mapped_column(
        Float, comment="Uniform sample rate (None: irregular, e.g. heel strikes)"
    )
    t0_s: Mapped[float] = mapped_column(Float, default=0.0)
    n: Mapped[int] = mapped_column(Integer)
    data: Mapped[bytes] = mapped_column(LargeBinary, comment="n little-endian float32 values (NaN = gap)")
