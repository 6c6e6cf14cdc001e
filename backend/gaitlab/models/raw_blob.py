"""RawBlob: the bytes of an uploaded file, content-addressed by SHA-256 and written once.

Recordings of several clinics may share one blob (the same bytes); ``recording.sha256`` references it, so a
blob cannot be deleted while a recording uses it. The ``data`` column is stored ``EXTERNAL`` (TOAST without
compression, set by the migration) so that ``substring(data …)`` reads only the chunks it needs: downloads
and the worker stream a blob in slices instead of detoasting it whole.
"""

from __future__ import annotations

from datetime import datetime

from sqlalchemy import BigInteger, CheckConstraint, DateTime, LargeBinary, String, func
from sqlalchemy.orm import Mapped, mapped_column

from gaitlab.models.base import Base


class RawBlob(Base):
    __tablename__ = "raw_blob"
    __table_args__ = (
        CheckConstraint("sha256 ~ '^[0-9a-f]{64}$'", name="sha256_hex"),
        CheckConstraint("size_bytes > 0", name="size_positive"),
        CheckConstraint("octet_length(data) = size_bytes", name="size_matches"),
    )

    sha256: Mapped[str] = mapped_column(
        String(64), primary_key=True, comment="SHA-256 of the bytes, lowercase hex (the content address)"
    )
    size_bytes: Mapped[int] = mapped_column(BigInteger)
    data: Mapped[bytes] = mapped_column(
        LargeBinary, comment="The uploaded bytes, byte for byte (TOAST storage EXTERNAL)"
    )
    stored_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), server_default=func.now())
