"""Request resource limits, enforced in ASGI middleware before the application sees a request.

- :class:`HeaderLimitMiddleware`: a request whose line and headers together are over ``MAX_HEADER_BYTES``
  is answered 431 (the server, uvicorn's h11, already refuses an *unfinished* block over that size with a
  400 while it arrives — see ``gaitlab.platform.runner.server_config``; a complete block that came in one
  read reaches the app and is refused here).
- :class:`BodyLimitMiddleware`: every route but the recording upload (which streams to disk under its own
  limit) gets a body of at most ``MAX_BODY_BYTES``: a larger declared ``Content-Length`` is answered 413 at
  once, and a streamed body is counted and buffered up to the limit before any parsing — an anonymous
  100 MB JSON body to ``/auth/login`` costs at most the limit, never a parse.
- :class:`ConcurrencyGateMiddleware`: CPU-heavy routes (argon2 password hashing: 64 MB and ~0.1 s of both
  cores each; printable report rendering) are admitted a few at a time, with a bounded queue waiting on the
  event loop (not in a worker thread); beyond it the answer is 503 with ``Retry-After``. A flood of them
  then cannot take every thread of the pool and both cores from the rest of the app (``/api/health``,
  other users' pages). A request waits at most ``Gate.max_wait_s`` for its turn.
- :func:`at_low_priority`: the argon2 work itself runs in threads of low CPU priority (niceness 10), so
  what the admitted sign-ins compute yields the cores to every other request.

``bench/floods.py`` measures ``/api/health`` during the floods.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import os
import re
import sys
import threading
from collections import deque
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import ParamSpec, TypeVar

from starlette.types import ASGIApp, Message, Receive, Scope, Send

_P = ParamSpec("_P")
_T = TypeVar("_T")

LOW_PRIORITY_NICE = 10
"""Niceness of the threads that hash passwords (and of the threads argon2 starts from them: Linux threads
inherit it): under contention the scheduler serves every other request's thread first."""
_low_priority_pool: ThreadPoolExecutor | None = None
_pool_lock = threading.Lock()


def _lower_priority() -> None:
    if sys.platform.startswith("linux"):  # elsewhere the thread id is no PRIO_PROCESS target
        with contextlib.suppress(OSError):
            os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), LOW_PRIORITY_NICE)


def at_low_priority(fn: Callable[_P, _T], *args: _P.args, **kwargs: _P.kwargs) -> _T:
    """``fn(*args, **kwargs)`` in a thread of low CPU priority, waiting for its result (CPU-heavy work that
    should not take the cores from the rest of the app: argon2 password hashing)."""
    global _low_priority_pool
    with _pool_lock:
        if _low_priority_pool is None:
            _low_priority_pool = ThreadPoolExecutor(
                max_workers=4, thread_name_prefix="gaitlab-low-priority", initializer=_lower_priority
            )
    return _low_priority_pool.submit(fn, *args, **kwargs).result()


UPLOAD_ROUTES = (re.compile(r"/api/v1/visits/[^/]+/recordings"),)
"""Routes with a streamed body and a limit of their own (``MAX_UPLOAD_BYTES``)."""


async def _send_error(
    send: Send, status: int, error: str, detail: str, headers: Sequence[tuple[bytes, bytes]] = ()
) -> None:
    body = json.dumps({"error": error, "detail": detail}).encode()
    await send(
        {
            "type": "http.response.start",
            "status": status,
            "headers": [
                (b"content-type", b"application/json"),
                (b"content-length", str(len(body)).encode()),
                *headers,
            ],
        }
    )
    await send({"type": "http.response.body", "body": body})


class HeaderLimitMiddleware:
    """431 for a request whose request line and headers are over ``max_header_bytes``.

    Counted as on the wire: method, target (path and query, as sent) and version with their spaces and
    CRLF, each header's name, ``": "``, value and CRLF. The block is already parsed and in memory here; what
    this bounds is what the application is handed, not what the server buffered (h11's limit does that).
    """

    def __init__(self, app: ASGIApp, max_header_bytes: int) -> None:
        self.app = app
        self.max_header_bytes = max_header_bytes

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] == "http":
            target = len(scope.get("raw_path") or b"") + len(scope.get("query_string") or b"")
            size = len(scope.get("method", "")) + target + 12  # "GET " + target + "?" + " HTTP/1.1\r\n"
            size += sum(len(name) + len(value) + 4 for name, value in scope.get("headers", []))
            if size > self.max_header_bytes:
                await _send_error(
                    send,
                    431,
                    "request_header_fields_too_large",
                    f"the request line and headers are over the limit of {self.max_header_bytes} bytes",
                    [(b"connection", b"close")],
                )
                return
        await self.app(scope, receive, send)


class BodyLimitMiddleware:
    """413 for a request body over ``max_body_bytes`` on every route not in ``exempt`` (checked first by its
    ``Content-Length``, then by counting the streamed bytes, before the application reads any of them)."""

    def __init__(
        self, app: ASGIApp, max_body_bytes: int, exempt: Sequence[re.Pattern[str]] = UPLOAD_ROUTES
    ) -> None:
        self.app = app
        self.max_body_bytes = max_body_bytes
        self.exempt = tuple(exempt)

    async def _too_large(self, send: Send) -> None:
        await _send_error(
            send,
            413,
            "payload_too_large",
            f"the request body is over the limit of {self.max_body_bytes} bytes for this route",
            [(b"connection", b"close")],
        )

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        path: str = scope.get("path", "")
        if scope["type"] != "http" or any(p.fullmatch(path) for p in self.exempt):
            await self.app(scope, receive, send)
            return
        limit = self.max_body_bytes
        for name, value in scope.get("headers", []):
            if name == b"content-length":
                if not value.strip().isdigit():
                    await _send_error(
                        send,
                        400,
                        "bad_request",
                        f"Content-Length {value[:40].decode('latin-1')!r} is not a number",
                    )
                    return
                if int(value) > limit:
                    await self._too_large(send)
                    return
        pieces: list[bytes] = []
        size = 0
        while True:
            message = await receive()
            if message["type"] != "http.request":  # the client went away: nothing to answer
                return
            piece = message.get("body", b"")
            size += len(piece)
            if size > limit:
                await self._too_large(send)
                return
            pieces.append(piece)
            if not message.get("more_body", False):
                break
        body = b"".join(pieces)
        replayed = False

        async def replay() -> Message:
            nonlocal replayed
            if not replayed:
                replayed = True
                return {"type": "http.request", "body": body, "more_body": False}
            return await receive()  # later calls: wait for the disconnect, as the server would

        await self.app(scope, replay, send)


class _Slots:
    """At most ``slots`` holders at once and ``queue`` waiting in order; :meth:`enter` is False beyond.

    Plain futures on the running loop (no loop bound at construction: the app may serve several loops
    one after another, as the test client does)."""

    def __init__(self, slots: int, queue: int) -> None:
        self.slots = slots
        self.queue = queue
        self.running = 0
        self.waiters: deque[asyncio.Future[None]] = deque()

    async def enter(self, max_wait_s: float) -> bool:
        """Take a slot, waiting at most ``max_wait_s`` in the queue; False: the queue is full or the wait over."""
        if self.running < self.slots and not self.waiters:
            self.running += 1
            return True
        if len(self.waiters) >= self.queue:
            return False
        turn: asyncio.Future[None] = asyncio.get_running_loop().create_future()
        self.waiters.append(turn)
        try:
            await asyncio.wait_for(turn, max_wait_s)  # cancels ``turn`` when the time is up
        except TimeoutError:
            self._abandon(turn)
            return False
        except asyncio.CancelledError:  # the request was cancelled while waiting
            self._abandon(turn)
            raise
        return True

    def _abandon(self, turn: asyncio.Future[None]) -> None:
        if turn.cancelled():
            if turn in self.waiters:
                self.waiters.remove(turn)
        else:  # handed the slot just as the wait ended: pass it on
            self.leave()

    def leave(self) -> None:
        """Hand the slot to the first waiter still waiting (``running`` unchanged), else free it."""
        while self.waiters:
            turn = self.waiters.popleft()
            if not turn.done():
                turn.set_result(None)
                return
        self.running -= 1


@dataclass
class Gate:
    """Routes (method, path pattern) that share ``slots`` running requests and ``queue`` waiting ones."""

    what: str
    routes: Sequence[tuple[str, re.Pattern[str]]]
    slots: int
    queue: int
    retry_after_s: int = 1
    max_wait_s: float = 10.0
    """Longest wait in the queue; then 503 as for a full queue (a client long gone is not served late)."""
    _slots: _Slots = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self._slots = _Slots(self.slots, self.queue)

    def matches(self, method: str, path: str) -> bool:
        return any(method == m and p.fullmatch(path) for m, p in self.routes)

    @property
    def running(self) -> int:
        return self._slots.running

    @property
    def waiting(self) -> int:
        return len(self._slots.waiters)


def password_gate(slots: int, queue: int) -> Gate:
    """The routes that check or hash a password or client secret with argon2."""
    routes = [
        ("POST", "/api/v1/auth/login"),
        ("POST", "/api/v1/oauth/token"),
        ("POST", "/api/v1/auth/totp"),
        ("POST", "/api/v1/users"),
        ("POST", "/api/v1/api-clients"),
    ]
    return Gate("sign-ins", [(m, re.compile(re.escape(p))) for m, p in routes], slots, queue, 1)


def report_gate(slots: int, queue: int) -> Gate:
    """The printable report (Plotly figures rendered to HTML with plotly.js inline)."""
    return Gate(
        "printable reports", [("GET", re.compile(r"/api/v1/patients/[^/]+/report\.html"))], slots, queue, 2
    )


GATE_SCOPE_KEY = "gaitlab.gate"
"""Where a gated request's :class:`_Held` slot sits in the ASGI scope (for :func:`pause_outside_gate`)."""


class _Held:
    """A request's slot of a gate, which it may give up for a while (:func:`pause_outside_gate`)."""

    def __init__(self, gate: Gate) -> None:
        self.gate = gate
        self.holding = True

    async def pause(self, delay_s: float) -> bool:
        if self.holding:
            self.gate._slots.leave()
            self.holding = False
        await asyncio.sleep(delay_s)
        self.holding = await self.gate._slots.enter(self.gate.max_wait_s)
        return self.holding

    def release(self) -> None:
        if self.holding:
            self.holding = False
            self.gate._slots.leave()


async def pause_outside_gate(scope: Scope, delay_s: float) -> bool:
    """Wait ``delay_s`` on the event loop without holding the request's gate slot (a throttled sign-in's
    back-off: meanwhile other sign-ins are served), then take a slot again. False: none within the gate's
    longest wait (answer 503). Ungated requests just wait."""
    held = scope.get(GATE_SCOPE_KEY)
    if not isinstance(held, _Held):
        await asyncio.sleep(delay_s)
        return True
    return await held.pause(delay_s)


class ConcurrencyGateMiddleware:
    """Admits the requests of each gate's routes ``slots`` at a time; 503 + ``Retry-After`` when its queue is full."""

    def __init__(self, app: ASGIApp, gates: Sequence[Gate]) -> None:
        self.app = app
        self.gates = tuple(gates)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        gate = None
        if scope["type"] == "http":
            method, path = scope.get("method", ""), scope.get("path", "")
            gate = next((g for g in self.gates if g.matches(method, path)), None)
        if gate is None:
            await self.app(scope, receive, send)
            return
        if not await gate._slots.enter(gate.max_wait_s):
            await _send_error(
                send,
                503,
                "busy",
                f"the server is handling as many {gate.what} as it can at once; retry in "
                f"{gate.retry_after_s} s",
                [(b"retry-after", str(gate.retry_after_s).encode())],
            )
            return
        held = _Held(gate)
        scope[GATE_SCOPE_KEY] = held
        try:
            await self.app(scope, receive, send)
        finally:
            held.release()
