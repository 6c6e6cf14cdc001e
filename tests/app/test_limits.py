"""Upload and request resource limits through the API (issue 22, items 1, 5, 6 and 14): HDF5 and gzip bombs,
real compressed recordings analysed by the worker, body limits before parsing, CPU-heavy routes admitted a
few at a time."""

from __future__ import annotations

import asyncio
import gzip
import io
import os
import re
import sys
import threading
import time
import tracemalloc
from collections.abc import Callable, Iterator
from pathlib import Path

import h5py
import httpx
import numpy as np
import pytest
from apihelpers import PASSWORD, Member, make_visit, upload
from fastapi import FastAPI
from fastapi.testclient import TestClient
from sqlalchemy import func, select
from sqlalchemy.orm import Session
from starlette.applications import Starlette
from starlette.requests import Request
from starlette.responses import JSONResponse
from starlette.routing import Route

from gaitlab.auth.service import hash_password, verify_secret
from gaitlab.limits import (
    LOW_PRIORITY_NICE,
    ConcurrencyGateMiddleware,
    Gate,
    at_low_priority,
    password_gate,
    pause_outside_gate,
    report_gate,
)
from gaitlab.models import Analysis, Recording
from gaitlab.security import inline_scripts

BODY_LIMIT = 1024 * 1024  # the default of MAX_BODY_BYTES


def _bomb_h5(n_samples: int) -> bytes:
    """An APDM .h5 of one sensor whose chunked, never-written datasets declare ``n_samples`` × 3 (a few kB)."""
    buffer = io.BytesIO()
    with h5py.File(buffer, "w") as f:
        g = f.create_group("Sensors/5678")
        g.create_group("Configuration").attrs["Label 0"] = np.bytes_("Left Lower Leg")
        g.create_dataset("Accelerometer", shape=(n_samples, 3), dtype="f8", chunks=(4096, 3))
        g.create_dataset("Gyroscope", shape=(n_samples, 3), dtype="f8", chunks=(4096, 3))
        g.create_dataset("Time", shape=(n_samples,), dtype="u8", chunks=(4096,))
    return buffer.getvalue()


def _recordings(db_session: Session) -> int:
    return db_session.scalar(select(func.count()).select_from(Recording)) or 0


@pytest.mark.parametrize("n_samples", [20_000_000, 100_000_000_000])
def test_hdf5_bomb_answers_422_naming_the_dataset_without_allocating(
    api: TestClient, db_session: Session, n_samples: int
) -> None:
    visit = make_visit(api)
    data = _bomb_h5(n_samples)
    assert len(data) < 100_000
    tracemalloc.start()
    try:
        response = upload(api, visit.visit_id, data, name="bomb.h5")
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert response.status_code == 422, response.text
    assert response.json() == {
        "error": "import_error",
        "detail": f"bomb.h5: Sensors/5678/Accelerometer declares {n_samples} samples, over the limit of "
        "10000000 per sensor",
    }
    assert peak < 50_000_000  # the (2e7, 3) bomb alone would read 480 MB
    assert _recordings(db_session) == 0


def test_gzip_bomb_answers_422(api: TestClient, db_session: Session) -> None:
    visit = make_visit(api)
    header = b"location,time_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_dps,gyr_y_dps,gyr_z_dps\n"
    bomb = gzip.compress(header + b"left_shank,0.00,0.0,9.81,0.0,0.0,0.0,0.0\n" * 5_000_000)
    response = upload(api, visit.visit_id, bomb, name="walk.csv.gz")
    assert response.status_code == 422, response.text
    assert response.json()["error"] == "import_error"
    assert response.json()["detail"].startswith("walk.csv.gz: decompresses more than 100-fold")
    assert _recordings(db_session) == 0


def test_real_csv_gz_bigger_than_its_upload_is_analysed_by_the_worker(
    api: TestClient, app: FastAPI, shared_data: Path, run_jobs: Callable[[], int], db_session: Session
) -> None:
    path = shared_data / "pd-fog-apdm" / "pt5_visit_27.1_tbc_walklr_1_trial_1.csv.gz"
    raw = path.read_bytes()
    assert len(raw) < app.state.settings.max_upload_bytes < len(gzip.decompress(raw))
    visit = make_visit(api)
    response = upload(api, visit.visit_id, raw, name=path.name, analyze="true")
    assert response.status_code == 201, response.text
    assert response.json()["recording"]["format"] == "wide_csv"
    assert run_jobs() == 1
    analysis = db_session.get(Analysis, response.json()["analysis"]["id"])
    assert analysis is not None
    assert (analysis.status, analysis.error) == ("done", None)
    assert analysis.summary["cadence_spm"] is not None or analysis.metrics


# --- bodies -------------------------------------------------------------------------------------------------


def test_oversized_body_to_login_is_413_before_parsing(client: TestClient) -> None:
    body = b'{"email": "a@b.test", "password": "' + b"x" * (BODY_LIMIT + 10) + b'"}'
    response = client.post("/api/v1/auth/login", content=body, headers={"Content-Type": "application/json"})
    assert response.status_code == 413
    assert response.json() == {
        "error": "payload_too_large",
        "detail": f"the request body is over the limit of {BODY_LIMIT} bytes for this route",
    }
    assert response.headers["x-content-type-options"] == "nosniff"  # still inside the security headers


def test_streamed_body_without_length_is_counted(client: TestClient) -> None:
    def pieces() -> Iterator[bytes]:
        yield b'{"email": "a@b.test", "password": "'
        for _ in range(40):
            yield b"x" * 65536
        yield b'"}'

    response = client.post(
        "/api/v1/auth/login", content=pieces(), headers={"Content-Type": "application/json"}
    )
    assert response.status_code == 413
    assert response.json()["error"] == "payload_too_large"


def test_body_limit_applies_to_signed_in_routes_and_spares_small_bodies(
    api: TestClient, member: Member
) -> None:
    big = {"mrn": "MRN-9", "name": "x" * (BODY_LIMIT + 1), "height_m": 1.7}
    assert api.post("/api/v1/patients", json=big).status_code == 413
    small = api.post("/api/v1/patients", json={"mrn": "MRN-9", "name": "Ada Example", "height_m": 1.7})
    assert small.status_code == 201, small.text
    # A body just under the limit is still read whole and parsed (a wrong password: 401, not 413).
    near = {"email": member.email, "password": "y" * (BODY_LIMIT - 200)}
    assert TestClient(api.app).post("/api/v1/auth/login", json=near).status_code in (401, 422)
    assert (
        TestClient(api.app)
        .post("/api/v1/auth/login", json={"email": member.email, "password": PASSWORD})
        .status_code
        == 200
    )


def test_upload_route_keeps_its_own_limit(api: TestClient, app: FastAPI) -> None:
    visit = make_visit(api)
    assert app.state.settings.max_upload_bytes > BODY_LIMIT
    big = b"x" * (BODY_LIMIT + 1000)
    response = upload(api, visit.visit_id, big, name="noise.csv")
    assert response.status_code == 422  # the importer's answer: the body limit did not apply
    assert response.json()["error"] == "import_error"
    over = b"x" * (app.state.settings.max_upload_bytes + 1)
    assert upload(api, visit.visit_id, over, name="noise.csv").status_code == 413


# --- concurrency gates --------------------------------------------------------------------------------------


def _gated_app(gate: Gate, release: threading.Event) -> Starlette:
    def slow(_: Request) -> JSONResponse:
        release.wait(10)
        return JSONResponse({"ok": True})

    def health(_: Request) -> JSONResponse:
        return JSONResponse({"status": "ok"})

    app = Starlette(
        routes=[Route("/api/v1/auth/login", slow, methods=["POST"]), Route("/api/health", health)]
    )
    return ConcurrencyGateMiddleware(app, [gate])  # type: ignore[return-value]


def test_gate_runs_slots_at_once_queues_the_next_and_answers_503_beyond() -> None:
    gate = password_gate(slots=1, queue=1)
    release = threading.Event()
    transport = httpx.ASGITransport(app=_gated_app(gate, release))

    async def scenario() -> list[httpx.Response]:
        async with httpx.AsyncClient(transport=transport, base_url="http://test") as http:
            first = asyncio.create_task(http.post("/api/v1/auth/login"))
            while gate.running < 1:
                await asyncio.sleep(0.01)
            second = asyncio.create_task(http.post("/api/v1/auth/login"))
            while gate.waiting < 1:
                await asyncio.sleep(0.01)
            third = await http.post("/api/v1/auth/login")  # slot and queue taken
            health = await http.get("/api/health")  # not gated: answers meanwhile
            assert (gate.running, gate.waiting) == (1, 1)
            release.set()
            return [await first, await second, third, health]

    first, second, third, health = asyncio.run(scenario())
    assert (first.status_code, second.status_code) == (200, 200)
    assert third.status_code == 503
    assert third.headers["retry-after"] == "1"
    assert third.json() == {
        "error": "busy",
        "detail": "the server is handling as many sign-ins as it can at once; retry in 1 s",
    }
    assert health.status_code == 200
    assert (gate.running, gate.waiting) == (0, 0)


def test_gate_frees_the_place_of_a_request_cancelled_while_waiting() -> None:
    gate = password_gate(slots=1, queue=1)
    release = threading.Event()
    transport = httpx.ASGITransport(app=_gated_app(gate, release))

    async def scenario() -> int:
        async with httpx.AsyncClient(transport=transport, base_url="http://test") as http:
            first = asyncio.create_task(http.post("/api/v1/auth/login"))
            while gate.running < 1:
                await asyncio.sleep(0.01)
            waiting = asyncio.create_task(http.post("/api/v1/auth/login"))
            while gate.waiting < 1:
                await asyncio.sleep(0.01)
            waiting.cancel()  # the client gave up
            await asyncio.sleep(0.05)
            assert gate.waiting == 0
            queued_again = asyncio.create_task(http.post("/api/v1/auth/login"))
            while gate.waiting < 1:
                await asyncio.sleep(0.01)
            release.set()
            await first
            return (await queued_again).status_code

    assert asyncio.run(scenario()) == 200
    assert (gate.running, gate.waiting) == (0, 0)


def test_gate_answers_503_after_the_longest_wait() -> None:
    gate = password_gate(slots=1, queue=4)
    gate.max_wait_s = 0.2
    release = threading.Event()
    transport = httpx.ASGITransport(app=_gated_app(gate, release))

    async def scenario() -> tuple[int, float, int]:
        async with httpx.AsyncClient(transport=transport, base_url="http://test") as http:
            first = asyncio.create_task(http.post("/api/v1/auth/login"))
            while gate.running < 1:
                await asyncio.sleep(0.01)
            t0 = time.perf_counter()
            late = await http.post("/api/v1/auth/login")
            waited_s = time.perf_counter() - t0
            assert gate.waiting == 0
            release.set()
            return late.status_code, waited_s, (await first).status_code

    late, waited_s, first = asyncio.run(scenario())
    assert late == 503
    assert 0.2 <= waited_s < 2.0
    assert first == 200
    assert (gate.running, gate.waiting) == (0, 0)


def test_gates_cover_the_password_and_report_routes() -> None:
    passwords = password_gate(1, 0)
    for path in (
        "/api/v1/auth/login",
        "/api/v1/oauth/token",
        "/api/v1/auth/totp",
        "/api/v1/users",
        "/api/v1/api-clients",
    ):
        assert passwords.matches("POST", path), path
    assert not passwords.matches("GET", "/api/v1/users")
    assert not passwords.matches("POST", "/api/v1/auth/logout")
    reports = report_gate(1, 0)
    assert reports.matches("GET", "/api/v1/patients/0b0c8f7e-0000-4000-8000-000000000000/report.html")
    assert not reports.matches("GET", "/api/v1/patients/0b0c8f7e-0000-4000-8000-000000000000/report")


def test_the_app_answers_503_when_the_sign_in_queue_is_full(app: FastAPI, member: Member) -> None:
    from gaitlab.app import create_app

    settings = app.state.settings.model_copy(update={"password_hash_queue": 0})
    gated = create_app(settings)
    gated.dependency_overrides = app.dependency_overrides
    gate = _find_gate(gated, "sign-ins")
    gate._slots.running = gate.slots  # every slot taken (as by sign-ins in progress)
    with TestClient(gated) as http:
        response = http.post("/api/v1/auth/login", json={"email": member.email, "password": PASSWORD})
        assert response.status_code == 503
        assert response.headers["retry-after"] == "1"
        assert http.get("/api/health").status_code == 200
        gate._slots.running = 0
        ok = http.post("/api/v1/auth/login", json={"email": member.email, "password": PASSWORD})
        assert ok.status_code == 200, ok.text


def _find_gate(app: FastAPI, what: str) -> Gate:
    for middleware in app.user_middleware:
        for gate in middleware.kwargs.get("gates", ()):
            if gate.what == what:
                return gate  # type: ignore[no-any-return]
    raise AssertionError(f"no {what} gate")


_SCRIPT_REGEX = re.compile(r"<script(?![^>]*\bsrc=)[^>]*>(.*?)</script>", re.DOTALL | re.IGNORECASE)


@pytest.mark.parametrize(
    "html",
    [
        "<p>no script</p>",
        "<script>a()</script><SCRIPT type='module'>b()</Script>",
        '<script src="/x.js"></script><script>c()</script>',
        '<script SRC="/x.js">ignored()</script>',
        "<script>unclosed(",
        "<script>one()</script><script>two()</script",
        "<script>\n<div>\n</div>x</script>tail<script>y</script>",
        "<scriptx>odd</script>",
    ],
)
def test_inline_scripts_reads_what_the_csp_pattern_read(html: str) -> None:
    """The report's CSP scanner (two plain searches, not one lazy pattern over 4.8 MB) finds the same bodies."""
    assert inline_scripts(html) == _SCRIPT_REGEX.findall(html)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="per-thread niceness is Linux's")
def test_password_hashing_runs_at_low_cpu_priority() -> None:
    """argon2 runs in threads of niceness 10 (its own lane threads inherit it): under contention the other
    requests' threads get the cores first; the caller's thread keeps its priority."""

    def niceness() -> int:
        return os.getpriority(os.PRIO_PROCESS, threading.get_native_id())

    mine = niceness()
    assert at_low_priority(niceness) >= max(mine, LOW_PRIORITY_NICE)
    assert niceness() == mine
    assert verify_secret(PASSWORD, hash_password(PASSWORD))
    assert not verify_secret("wrong", hash_password(PASSWORD))


def test_a_paused_request_gives_its_sign_in_slot_to_the_next_meanwhile() -> None:
    """A throttled sign-in waits out its back-off without the slot (gaitlab.auth.backoff): two sign-ins that
    each pause 0.4 s through one slot take ≈ 0.4 s together, not 0.8 s, and the slot count stays right."""
    gate = password_gate(slots=1, queue=4)

    async def paused(request: Request) -> JSONResponse:
        assert await pause_outside_gate(request.scope, 0.4)
        return JSONResponse({"ok": True})

    app = ConcurrencyGateMiddleware(
        Starlette(routes=[Route("/api/v1/auth/login", paused, methods=["POST"])]), [gate]
    )
    transport = httpx.ASGITransport(app=app)  # type: ignore[arg-type]

    async def scenario() -> tuple[list[int], float]:
        async with httpx.AsyncClient(transport=transport, base_url="http://test") as http:
            t0 = time.perf_counter()
            both = await asyncio.gather(http.post("/api/v1/auth/login"), http.post("/api/v1/auth/login"))
            return [r.status_code for r in both], time.perf_counter() - t0

    codes, elapsed_s = asyncio.run(scenario())
    assert codes == [200, 200]
    assert elapsed_s < 0.7
    assert (gate.running, gate.waiting) == (0, 0)


def test_a_paused_request_that_cannot_take_a_slot_back_is_told() -> None:
    gate = password_gate(slots=1, queue=0)
    gate.max_wait_s = 0.1
    release = threading.Event()

    async def scenario() -> tuple[bool, int]:
        held = None

        async def paused(request: Request) -> JSONResponse:
            nonlocal held
            held = await pause_outside_gate(request.scope, 0.2)
            return JSONResponse({"back": held})

        app = ConcurrencyGateMiddleware(
            Starlette(
                routes=[
                    Route("/api/v1/auth/login", paused, methods=["POST"]),
                    Route(
                        "/api/v1/oauth/token",
                        lambda _: (release.wait(5), JSONResponse({}))[1],
                        methods=["POST"],
                    ),
                ]
            ),
            [gate],
        )
        async with httpx.AsyncClient(transport=httpx.ASGITransport(app=app), base_url="http://test") as http:  # type: ignore[arg-type]
            first = asyncio.create_task(http.post("/api/v1/auth/login"))
            await asyncio.sleep(0.05)  # it paused: the slot is free
            other = asyncio.create_task(http.post("/api/v1/oauth/token"))  # takes it and keeps it
            answer = await first
            release.set()
            await other
            return bool(answer.json()["back"]), gate.running

    back, running = asyncio.run(scenario())
    assert back is False  # no slot within the gate's wait: the caller answers 503
    assert running == 0
