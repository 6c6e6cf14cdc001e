"""CPU floods (issue 22, item 14): does ``/api/health`` keep answering while the server is flooded?

Starts everything itself on loopback: a throwaway embedded PostgreSQL (migrated, the demo clinic seeded and
its two demo analyses run), then the server in a child process (uvicorn, as ``gaitlab run`` serves it). Then:

1. idle: ``/api/health`` sampled for a few seconds (the baseline);
2. 300 concurrent sign-ins with the right password (argon2 each);
3. 20 concurrent ``report.html`` (Plotly, plotly.js inline) of a demo patient, signed in;

while another process samples ``/api/health`` one request at a time (every 20 ms). Prints the health
latencies (p50 / p95 / max, ms; target p95 ≤ 250 ms during both floods) and how the flood was answered (status
counts: 503 = refused by a full queue, with Retry-After). Bounded: the floods are fixed counts, loopback only.

    .venv/bin/python bench/floods.py            # as configured (the default gates)
    .venv/bin/python bench/floods.py --no-gates # gates wide open: the behaviour before they existed
    .venv/bin/python bench/floods.py --only reports
"""

from __future__ import annotations

import argparse
import asyncio
import collections
import multiprocessing
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import httpx
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "backend"))

from gaitlab.platform.embedded_pg import EmbeddedPostgres, free_port  # noqa: E402

HOST = "127.0.0.1"
N_LOGINS = 300
N_REPORTS = 20
HEALTH_EVERY_S = 0.02
TARGET_P95_MS = 250.0

SERVER = """
import uvicorn
from gaitlab.app import create_app
from gaitlab.config import Settings
from gaitlab.platform.runner import server_config
settings = Settings()
uvicorn.Server(server_config(settings, create_app(settings))).run()
"""


def prepare(root: Path) -> tuple[EmbeddedPostgres, str, str, str]:
    """A migrated, seeded database; returns (cluster, app URL, demo e-mail, demo password)."""
    from sqlalchemy.orm import Session

    from gaitlab.analyses.tasks import run_analysis
    from gaitlab.db import engine_units, get_engine
    from gaitlab.models import Analysis
    from gaitlab.platform.migrations import prepare_database
    from gaitlab.platform.seed import seed_demo
    from gaitlab.recordings.storage import RawStore

    cluster = EmbeddedPostgres(root / "data", free_port())
    cluster.start()
    roles = cluster.ensure_roles()
    prepare_database(roles.app, roles.owner)
    engine = get_engine(roles.app)
    with Session(engine) as session:
        login = seed_demo(session)
        session.commit()
        queued = [a.id for a in session.query(Analysis).filter(Analysis.status == "queued")]
    for analysis_id in queued:
        run_analysis(analysis_id, engine_units(engine), RawStore())
    engine.dispose()
    return cluster, roles.app, login.email, login.password


def start_server(database_url: str, port: int, no_gates: bool) -> subprocess.Popen[bytes]:
    env = {
        **os.environ,
        "DATABASE_URL": database_url,
        "HOST": HOST,
        "PORT": str(port),
        "LOG_LEVEL": "warning",
    }
    env["PYTHONPATH"] = str(ROOT / "backend")
    if no_gates:
        env.update(
            PASSWORD_HASH_CONCURRENCY="100000",
            PASSWORD_HASH_QUEUE="100000",
            REPORT_CONCURRENCY="100000",
            REPORT_QUEUE="100000",
        )
    server = subprocess.Popen([sys.executable, "-c", SERVER], env=env, cwd=ROOT)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        try:
            if httpx.get(f"http://{HOST}:{port}/api/health", timeout=2).status_code == 200:
                return server
        except httpx.HTTPError:
            pass
        time.sleep(0.2)
    server.terminate()
    raise SystemExit("the server did not answer /api/health within 60 s")


def sample_health(base_url: str, stop: multiprocessing.synchronize.Event, out: multiprocessing.Queue) -> None:  # type: ignore[type-arg]
    """Child process: GET /api/health one at a time until ``stop``; puts the latencies (ms) on ``out``."""
    latencies: list[float] = []
    failures = 0
    with httpx.Client(base_url=base_url, timeout=30) as http:
        while not stop.is_set():
            t0 = time.perf_counter()
            try:
                ok = http.get("/api/health").status_code == 200
            except httpx.HTTPError:
                ok = False
            latencies.append((time.perf_counter() - t0) * 1000)
            failures += not ok
            time.sleep(HEALTH_EVERY_S)
    out.put((latencies, failures))


def flood(base_url: str, requests: list[tuple[str, str, dict[str, object]]], cookies: dict[str, str]) -> None:
    """Child process: send ``requests`` (method, path, json) all at once; prints the statuses and timing."""

    async def run() -> collections.Counter[str]:
        limits = httpx.Limits(max_connections=len(requests), max_keepalive_connections=0)
        async with httpx.AsyncClient(base_url=base_url, timeout=300, limits=limits, cookies=cookies) as http:

            async def one(method: str, path: str, body: dict[str, object]) -> str:
                try:
                    response = await http.request(method, path, json=body or None)
                    return str(response.status_code)
                except httpx.HTTPError as exc:
                    return type(exc).__name__

            return collections.Counter(await asyncio.gather(*(one(*r) for r in requests)))

    t0 = time.perf_counter()
    counts = asyncio.run(run())
    print(f"    answers: {dict(sorted(counts.items()))} in {time.perf_counter() - t0:.1f} s", flush=True)


def measure(
    name: str, base_url: str, flood_args: tuple[object, ...] | None, idle_s: float = 3.0
) -> list[float]:
    stop = multiprocessing.Event()
    out: multiprocessing.Queue = multiprocessing.Queue()  # type: ignore[type-arg]
    sampler = multiprocessing.Process(target=sample_health, args=(base_url, stop, out))
    sampler.start()
    print(f"{name}:", flush=True)
    if flood_args is None:
        time.sleep(idle_s)
    else:
        worker = multiprocessing.Process(target=flood, args=flood_args)
        worker.start()
        worker.join()
    stop.set()
    latencies, failures = out.get(timeout=60)
    sampler.join()
    arr = np.asarray(latencies)
    p95 = float(np.percentile(arr, 95))
    verdict = (
        "" if flood_args is None else ("  ok" if p95 <= TARGET_P95_MS else f"  OVER {TARGET_P95_MS:.0f} ms")
    )
    print(
        f"    /api/health: n={arr.size} p50={np.percentile(arr, 50):.0f} ms p95={p95:.0f} ms "
        f"max={arr.max():.0f} ms failures={failures}{verdict}",
        flush=True,
    )
    return latencies


def _stop(signum: int, _frame: object) -> None:
    raise SystemExit(128 + signum)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--no-gates", action="store_true", help="gates wide open (the behaviour before them)")
    parser.add_argument(
        "--only", choices=("sign-ins", "reports"), help="run one flood only (after the idle baseline)"
    )
    args = parser.parse_args(argv)
    signal.signal(signal.SIGTERM, _stop)  # `timeout` and Ctrl-C alike: stop the server and the database
    root = Path(tempfile.mkdtemp(prefix="gaitlab-floods-"))
    root.chmod(0o755)
    cluster, url, email, password = prepare(root)
    port = free_port()
    try:
        server = start_server(url, port, args.no_gates)
    except BaseException:
        cluster.stop()
        raise
    base_url = f"http://{HOST}:{port}"
    try:
        with httpx.Client(base_url=base_url, timeout=60) as http:
            signed_in = http.post("/api/v1/auth/login", json={"email": email, "password": password})
            signed_in.raise_for_status()
            patient = http.get("/api/v1/patients").json()["items"][0]["id"]
            cookies = dict(http.cookies)
        print(f"gates: {'off (--no-gates)' if args.no_gates else 'as configured'}; {os.cpu_count()} CPUs")
        measure("idle", base_url, None)
        if args.only in (None, "sign-ins"):
            logins = [("POST", "/api/v1/auth/login", {"email": email, "password": password})] * N_LOGINS
            measure(f"{N_LOGINS} concurrent sign-ins", base_url, (base_url, logins, {}))
        if args.only in (None, "reports"):
            reports = [("GET", f"/api/v1/patients/{patient}/report.html", {})] * N_REPORTS
            measure(f"{N_REPORTS} concurrent report.html", base_url, (base_url, reports, cookies))
    finally:
        server.terminate()
        try:
            server.wait(10)
        except subprocess.TimeoutExpired:  # requests still running (the floods without gates)
            server.kill()
            server.wait(10)
        cluster.stop()
        shutil.rmtree(root, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
