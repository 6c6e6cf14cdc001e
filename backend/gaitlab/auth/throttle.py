"""Login rate limiting that locks out the attacker, not the user.

Failed sign-ins are counted in ``login_throttle`` under three keys:

* ``pair:{email}|{ip}``: after ``login_max_failures_pair`` failures this e-mail is refused *from this IP*
  (429) for 2, 4, 8, … s (at most 15 min). The same account from another address is not affected.
* ``ip:{ip}``: after ``login_max_failures_ip`` failures (any e-mail) the IP is refused the same way
  (password spraying from one address).
* ``email:{email}``: failures from anywhere only *slow down* answers for that e-mail (up to 2 s), never
  refuse them — a distributed attacker cannot lock the real user out.

A successful sign-in clears the pair and e-mail counters. The counters are written in a transaction of their
own so that they survive the 401 of the failed request.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime, timedelta

from sqlalchemy.orm import Session

from gaitlab.auth import repository
from gaitlab.config import Settings
from gaitlab.errors import ApiError
from gaitlab.models import LoginThrottle

MAX_BLOCK = timedelta(minutes=15)
MAX_DELAY_S = 2.0
WINDOW = timedelta(hours=1)
"""Counters not touched for this long start again from zero."""


@dataclass(frozen=True)
class Limits:
    pair: int
    ip: int
    email: int


def limits(settings: Settings) -> Limits:
    """The configured limits (LOGIN_MAX_FAILURES_*): the same for sign-ins, TOTP enrolment and OAuth tokens."""
    return Limits(
        settings.login_max_failures_pair, settings.login_max_failures_ip, settings.login_max_failures_email
    )


def _keys(email: str, ip: str) -> tuple[str, str, str]:
    email = email.strip().lower()[:320]
    return f"pair:{email}|{ip}", f"ip:{ip}", f"email:{email}"


def _backoff(failures: int, limit: int) -> timedelta | None:
    if failures < limit:
        return None
    return min(timedelta(seconds=2 ** min(failures - limit + 1, 20)), MAX_BLOCK)


def check(session: Session, email: str, ip: str, now: datetime, limits: Limits) -> float:
    """Raise 429 when this (e-mail, IP) or this IP is in back-off; return the delay (s) to add."""
    pair, ip_key, email_key = _keys(email, ip)
    rows = repository.throttle_rows(session, _keys(email, ip))
    for key in (pair, ip_key):
        row = rows.get(key)
        if row is not None and row.blocked_until is not None and row.blocked_until > now:
            wait = int((row.blocked_until - now).total_seconds()) + 1
            raise ApiError(
                429, "too_many_requests", f"too many failed sign-ins from this address; retry in {wait} s"
            ).with_headers({"Retry-After": str(wait)})
    row = rows.get(email_key)
    if row is None or now - row.last_failure_at > WINDOW or row.failures < limits.email:
        return 0.0
    return min(0.1 * 2.0 ** (row.failures - limits.email), MAX_DELAY_S)


def failed(session: Session, email: str, ip: str, now: datetime, limits: Limits) -> None:
    """Count a failed sign-in under the three keys."""
    pair, ip_key, email_key = _keys(email, ip)
    for key, limit in ((pair, limits.pair), (ip_key, limits.ip), (email_key, None)):
        row = repository.locked_throttle_row(session, key)
        if row is None:
            row = LoginThrottle(key=key, failures=0, last_failure_at=now)
            session.add(row)
        elif now - row.last_failure_at > WINDOW and (row.blocked_until is None or row.blocked_until <= now):
            row.failures = 0
        row.failures += 1
        row.last_failure_at = now
        if limit is not None:
            block = _backoff(row.failures, limit)
            row.blocked_until = None if block is None else now + block
    session.flush()


def succeeded(session: Session, email: str, ip: str) -> None:
    """Clear the counters of the (e-mail, IP) pair and of the e-mail."""
    pair, _, email_key = _keys(email, ip)
    repository.delete_throttle_rows(session, (pair, email_key))
