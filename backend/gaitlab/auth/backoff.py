"""The sign-in back-off, waited without holding the sign-in slot (``gaitlab.limits``' password gate)."""

from __future__ import annotations

from datetime import UTC, datetime

from fastapi import Request
from starlette.concurrency import run_in_threadpool

from gaitlab.auth import throttle
from gaitlab.auth.dependencies import client_ip
from gaitlab.config import Settings
from gaitlab.db import UnitOfWork
from gaitlab.errors import ApiError
from gaitlab.limits import pause_outside_gate


async def back_off(request: Request, key: str, settings: Settings, units: UnitOfWork) -> None:
    """The sign-in back-off of ``key`` (an e-mail, a client id) from this address: 429 while it is blocked;
    its delay is waited on the event loop without holding the sign-in slot, so a throttled account's guesses
    never keep the other sign-ins waiting (503 if no slot comes back within the gate's wait)."""
    ip, now = client_ip(request), datetime.now(UTC)

    def check() -> float:
        with units() as own:
            return throttle.check(own, key, ip, now, throttle.limits(settings))

    delay = await run_in_threadpool(check)
    if delay and not await pause_outside_gate(request.scope, delay):
        raise ApiError(
            503, "busy", "the server is handling as many sign-ins as it can at once; retry in 1 s"
        ).with_headers({"Retry-After": "1"})
