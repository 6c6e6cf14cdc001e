"""User: a member of a clinic's staff who signs in, with a role and an optional TOTP second factor."""

from __future__ import annotations

import uuid
from datetime import datetime

from sqlalchemy import BigInteger, CheckConstraint, DateTime, ForeignKey, String, UniqueConstraint, func
from sqlalchemy.orm import Mapped, mapped_column

from gaitlab.models.base import Base


class User(Base):
    __tablename__ = "user_account"
    __table_args__ = (
        UniqueConstraint("email"),
        CheckConstraint("role IN ('admin', 'clinician', 'viewer')", name="role_known"),
    )

    id: Mapped[uuid.UUID] = mapped_column(primary_key=True, default=uuid.uuid4)
    clinic_id: Mapped[uuid.UUID] = mapped_column(ForeignKey("clinic.id", ondelete="CASCADE"), index=True)
    email: Mapped[str] = mapped_column(String(320))
    display_name: Mapped[str] = mapped_column(String(200))
    password_hash: Mapped[str] = mapped_column(String(500), comment="argon2id hash (pwdlib)")
    role: Mapped[str] = mapped_column(String(20), default="clinician")
    totp_secret: Mapped[str | None] = mapped_column(
        String(64), comment="Base32 TOTP secret in use (RFC 6238)"
    )
    totp_pending_secret: Mapped[str | None] = mapped_column(
        String(64),
        comment="Base32 secret of an enrolment not yet confirmed (the confirmed one stays in use until then)",
    )
    totp_confirmed_at: Mapped[datetime | None] = mapped_column(
        DateTime(timezone=True), comment="When the TOTP enrolment was confirmed (NULL: not in use)"
    )
    totp_last_counter: Mapped[int | None] = mapped_column(
        BigInteger, comment="Time step of the last accepted code (a code is accepted once)"
    )
    deactivated_at: Mapped[datetime | None] = mapped_column(
        DateTime(timezone=True),
        comment="When an admin deactivated the user (NULL: active); a deactivated user cannot sign in",
    )
    created_at: Mapped[datetime] = mapped_column(DateTime(timezone=True), server_default=func.now())
