"""Step: one heel strike of an analysis — the per-patient step history."""

from __future__ import annotations

import uuid

from sqlalchemy import BigInteger, CheckConstraint, Float, ForeignKey, Integer, String, UniqueConstraint
from sqlalchemy.dialects.postgresql import ARRAY
from sqlalchemy.orm import Mapped, mapped_column

from gaitlab.models.base import Base


class Step(Base):
    __tablename__ = "step"
    __table_args__ = (
        UniqueConstraint("analysis_id", "index"),
        CheckConstraint("side IN ('left', 'right')", name="side_known"),
        CheckConstraint("index >= 0", name="index_nonnegative"),
    )

    id: Mapped[int] = mapped_column(BigInteger, primary_key=True, autoincrement=True)
    analysis_id: Mapped[uuid.UUID] = mapped_column(ForeignKey("analysis.id", ondelete="CASCADE"))
    index: Mapped[int] = mapped_column(Integer)
    side: Mapped[str] = mapped_column(String(5))
    heel_strike_s: Mapped[float] = mapped_column(Float)
    length_m: Mapped[float | None] = mapped_column(Float)
    duration_s: Mapped[float | None] = mapped_column(Float)
    stride_m: Mapped[float | None] = mapped_column(
        Float, comment="The striking foot's measured stride (heel-print displacement), m; NULL: not measured"
    )
    flags: Mapped[list[str]] = mapped_column(ARRAY(String(40)))
