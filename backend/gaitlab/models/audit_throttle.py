"""AuditThrottle: how many denied *anonymous* requests were itemised in the audit trail per window and key.

Keys: ``ip:<address>`` (IPv6: its /64) and ``anonymous:*`` (all addresses together). Beyond the limits a
denied anonymous request is only counted here (``suppressed``); when the window is over, one ``throttled``
audit entry states the count (:mod:`gaitlab.audit.throttle`). Bounded: per-address rows exist only for
addresses that had an entry itemised in the current window, and expired rows are removed.
"""

from __future__ import annotations

from datetime import datetime

from sqlalchemy import DateTime, Integer, String
from sqlalchemy.orm import Mapped, mapped_column

from gaitlab.models.base import Base


class AuditThrottle(Base):
    __tablename__ = "audit_throttle"

    key: Mapped[str] = mapped_column(String(120), primary_key=True)
    window_start: Mapped[datetime] = mapped_column(DateTime(timezone=True))
    logged: Mapped[int] = mapped_column(Integer, comment="Denied requests itemised in this window")
    suppressed: Mapped[int] = mapped_column(Integer, comment="Denied requests only counted in this window")
