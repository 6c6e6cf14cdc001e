"""Bound the audit entries of denied *anonymous* requests — failed sign-ins included — so that nobody can fill
the database from outside.

Every denied request of a signed-in user or an EHR client is itemised (they are accountable, and their
successful requests are not bounded either). A request denied with no identity (no, expired or forged
session; bad token) is itemised only while both hold, per window of ``audit_denied_window_minutes``:

* its address (an IPv6 address counts as its /64, what one host can easily rotate through) has had fewer
  than ``audit_denied_per_ip`` entries;
* all addresses together have had fewer than ``audit_denied_overall`` entries (a distributed attacker).

Beyond that the request is only counted (``audit_throttle.suppressed``). When a window is over, the next
denied anonymous request writes one ``throttled`` entry per key whose count is not zero — "N further denied
requests from 203.0.113.7 between … and …" — and removes the expired per-address rows. So the trail grows by
at most ``per_ip`` entries per address and ``overall`` entries per window in all, the counter table by at
most ``overall`` rows, and no denied request goes uncounted.

Runs in the denied entry's own transaction; the rows are locked (``anonymous:*`` first, then the address) so
that server processes agree on the counts.
"""

from __future__ import annotations

import ipaddress
from dataclasses import dataclass, field
from datetime import datetime, timedelta

from sqlalchemy.orm import Session

from gaitlab.audit import repository
from gaitlab.models import AuditThrottle

OVERALL_KEY = "anonymous:*"


@dataclass(frozen=True)
class Limits:
    per_ip: int
    overall: int
    window: timedelta


@dataclass(frozen=True)
class Summary:
    """Denied anonymous requests of one key and window that were counted, not itemised."""

    key: str
    count: int
    since: datetime
    until: datetime

    @property
    def address(self) -> str | None:
        return self.key.removeprefix("ip:") if self.key.startswith("ip:") else None


@dataclass
class Decision:
    itemise: bool
    summaries: list[Summary] = field(default_factory=list)


def ip_key(ip: str | None) -> str:
    """``ip:<address>``; an IPv6 address as its /64 (IPv4-mapped ones as the IPv4 address)."""
    text = (ip or "unknown").strip()
    try:
        address = ipaddress.ip_address(text)
    except ValueError:
        return f"ip:{text[:100]}"
    if isinstance(address, ipaddress.IPv6Address):
        if address.ipv4_mapped is not None:
            return f"ip:{address.ipv4_mapped}"
        return f"ip:{ipaddress.ip_network(f'{address}/64', strict=False)}"
    return f"ip:{address}"


def _locked(session: Session, key: str, now: datetime) -> AuditThrottle:
    return repository.locked_throttle(session, key, now)


def _roll_over(row: AuditThrottle, now: datetime, limits: Limits, summaries: list[Summary]) -> None:
    if now - row.window_start < limits.window:
        return
    if row.suppressed:
        summaries.append(Summary(row.key, row.suppressed, row.window_start, now))
    row.window_start, row.logged, row.suppressed = now, 0, 0


def admit(session: Session, ip: str | None, now: datetime, limits: Limits) -> Decision:
    """Whether to itemise one more denied anonymous request from ``ip``, and the counts now due as summaries."""
    summaries: list[Summary] = []
    overall = _locked(session, OVERALL_KEY, now)
    if now - overall.window_start >= limits.window:
        # A new window for everyone: state and drop the per-address counts of the windows that are over.
        stale = repository.stale_throttles(session, OVERALL_KEY, now - limits.window)
        for row in stale:
            if row.suppressed:
                summaries.append(Summary(row.key, row.suppressed, row.window_start, now))
            session.delete(row)
        session.flush()
        _roll_over(overall, now, limits, summaries)
    if overall.logged >= limits.overall:
        overall.suppressed += 1
        session.flush()
        return Decision(False, summaries)
    row = _locked(session, ip_key(ip), now)
    _roll_over(row, now, limits, summaries)
    if row.logged >= limits.per_ip:
        row.suppressed += 1
        session.flush()
        return Decision(False, summaries)
    row.logged += 1
    overall.logged += 1
    session.flush()
    return Decision(True, summaries)
