"""ApiClient: an EHR integration signing in with OAuth 2 client credentials (secret stored as argon2id)."""

from __future__ import annotations

import uuid
from datetime import datetime

from sqlalchemy import DateTime, ForeignKey, String, UniqueConstraint, func
from sqlalchemy.orm import Mapped, mapped_column

from gaitlab.models.base import Base


class ApiClient(Base):
    __tablename__ = "api_client"
    __table_args__ = (UniqueConstraint("client_id"),)

    id: Mapped[uuid.UUID] = mapped_column(primary_key=True, default=uuid.uuid4)
    clinic_id: Mapped[uuid.UUID] = mapped_column(ForeignKey("clinic.id", ondelete="CASCADE"), index=True)
    client_id: Mapped[str] = mapped_column(String(100))
    name: Mapped[str] = mapped_column(String(200))
    secret_hash: Mapped[str] = mapped_column(String(500), comment="argon2id hash of the client secret")
    scopes: Mapped[str] = mapped_column(String(500), comment="Space-separated scopes it may be granted")
    revoked_at: Mapped[datetime | None] = mapped_column(
        DateTime(timezone=True),
        comment="When an admin revoked the client (NULL: active); its tokens are refused from then on",
    )
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), server_default=func.now())
