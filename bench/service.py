"""Service benchmark against a running server (`make run`, or docker compose): prints the figures.

1. upload → analysis done, 10-minute 4-sensor 100 Hz recording, one worker: p50 / p95 (target p95 ≤ 5 s);
   and the result (steps, metrics, chart traces) of that session: p95 (target ≤ 300 ms);
2. trends of a patient with 500 visits: p50 / p95 (target p95 ≤ 100 ms);
3. load: 20 concurrent uploaders plus 100 concurrent readers for 60 s: errors (target 0), then every queued
   analysis must finish, each with exactly one job and no duplicated steps.

Steps 2 and 3's job check need the database (``--database-url``, the server's DATABASE_URL): the 500 visits
with finished analyses are inserted directly (running 500 analyses would only measure the worker again),
and the job table is read. Everything the benchmark creates lives in a patient of its own (MRN BENCH-…).

    python bench/service.py --base-url http://127.0.0.1:8000 --database-url postgresql+psycopg://…
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import threading
import time
import uuid
from datetime import UTC, datetime, timedelta
from pathlib import Path

import httpx
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "backend"))

from gaitcore.simulate import GaitScenario, simulate, small_suite
from gaitlab.importers.canonical import simulated_canonical_csv, write_canonical_csv


def pct(values: list[float], q: float) -> float:
    return float(np.percentile(np.asarray(values), q)) if values else float("nan")


def ten_minute_csv() -> bytes:
    walk = simulate(GaitScenario(name="ten-minutes", walk_distance_m=300.0, turns_deg=()), seed=0)
    n = 60_000  # 10 min at 100 Hz
    reps = int(np.ceil(600.0 / walk.duration_s))
    streams = {
        loc: (
            np.arange(n) / 100.0,
            np.concatenate([walk.sensors[loc].acc_mps2] * reps)[:n],
            np.concatenate([walk.sensors[loc].gyr_radps] * reps)[:n],
        )
        for loc in walk.sensors
    }
    return write_canonical_csv(streams)


def short_csv(seed: int) -> bytes:
    rec = simulate(small_suite()[0], seed=seed)
    return simulated_canonical_csv(rec)


_SALT = uuid.uuid4().int


def variant(data: bytes, i: int) -> bytes:
    """The same recording with two samples nudged by a few 1e-5: new bytes (new SHA-256), same gait.

    The nudges depend on ``i`` and on this run's salt, so reruns against the same database upload new bytes.
    """
    head, first, second, rest = data.split(b"\n", 3)
    lines = []
    for line, k in ((first, (_SALT + i) % 9973), (second, ((_SALT >> 20) + 7 * i) % 9967)):
        fields = line.split(b",")
        fields[2] = f"{float(fields[2]) + 1e-5 * (k + 1):.5f}".encode()
        lines.append(b",".join(fields))
    return b"\n".join([head, *lines, rest])


class Api:
    def __init__(self, base_url: str, email: str, password: str, *, login: bool = True) -> None:
        self.base_url = base_url
        self.http = httpx.Client(base_url=base_url, timeout=120.0)
        self.me: dict = {}  # type: ignore[type-arg]
        if login:
            r = self.http.post("/api/v1/auth/login", json={"email": email, "password": password})
            r.raise_for_status()
            self.me = r.json()
            self._csrf()

    def _csrf(self) -> None:
        """State-changing requests echo the readable CSRF cookie set at sign-in (double-submit)."""
        token = self.http.cookies.get("gaitlab_csrf")
        if token:
            self.http.headers["X-CSRF-Token"] = token

    def clone(self) -> Api:
        """Another client (one per thread) on the same sign-in session, like tabs of one browser."""
        other = Api(self.base_url, "", "", login=False)
        other.http.cookies.update(self.http.cookies)
        other._csrf()
        other.me = self.me
        return other

    def patient(self, mrn: str) -> str:
        r = self.http.post(
            "/api/v1/patients", json={"mrn": mrn, "name": f"Benchmark {mrn}", "height_m": 1.75}
        )
        r.raise_for_status()
        return str(r.json()["id"])

    def visit(self, patient_id: str, when: datetime) -> str:
        r = self.http.post(f"/api/v1/patients/{patient_id}/visits", json={"visit_at": when.isoformat()})
        r.raise_for_status()
        return str(r.json()["id"])

    def upload(self, visit_id: str, data: bytes, name: str) -> dict:  # type: ignore[type-arg]
        r = self.http.post(
            f"/api/v1/visits/{visit_id}/recordings",
            params={"filename": name, "analyze": "true"},
            content=data,
            headers={"Content-Type": "application/octet-stream", "Idempotency-Key": str(uuid.uuid4())},
        )
        r.raise_for_status()
        return r.json()  # type: ignore[no-any-return]

    def wait_done(self, analysis_id: str, timeout_s: float = 600.0) -> dict:  # type: ignore[type-arg]
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            a = self.http.get(f"/api/v1/analyses/{analysis_id}").json()
            if a["status"] in ("done", "failed"):
                return a  # type: ignore[no-any-return]
            time.sleep(0.05)
        raise TimeoutError(f"analysis {analysis_id} not finished after {timeout_s:.0f} s")


def bench_upload_to_done(api: Api, runs: int) -> str:
    data = ten_minute_csv()
    print(f"1. upload → done: 10-minute 4-sensor 100 Hz canonical CSV, {len(data) / 1e6:.1f} MB, {runs} runs")
    patient = api.patient(f"BENCH-U-{uuid.uuid4().hex[:6]}")
    # Warm-up (the worker's first analysis compiles the numba kernels).
    warm = api.upload(api.visit(patient, datetime.now(UTC)), variant(data, 0), "warmup.csv")
    api.wait_done(warm["analysis"]["id"])
    totals: list[float] = []
    last = ""
    for i in range(runs):
        visit = api.visit(patient, datetime.now(UTC) - timedelta(days=i + 1))
        t0 = time.perf_counter()
        body = api.upload(visit, variant(data, i + 1), f"ten-{i}.csv")
        done = api.wait_done(body["analysis"]["id"])
        totals.append(time.perf_counter() - t0)
        if done["status"] != "done":
            raise SystemExit(f"analysis failed: {done['error']}")
        last = body["analysis"]["id"]
    p95 = pct(totals, 95)
    print(
        f"   p50 {pct(totals, 50):.2f} s, p95 {p95:.2f} s, max {max(totals):.2f} s → target p95 ≤ 5 s: "
        f"{'met' if p95 <= 5 else 'NOT met'}"
    )
    times = []
    size = 0
    for _ in range(20):
        t0 = time.perf_counter()
        r = api.http.get(f"/api/v1/analyses/{last}/result")
        r.raise_for_status()
        size = len(r.content)
        json.loads(r.content)
        times.append(time.perf_counter() - t0)
    p95 = pct(times, 95)
    print(
        f"   result of the 10-minute session (steps, metrics, traces; {size / 1e6:.1f} MB JSON): "
        f"p50 {pct(times, 50) * 1000:.0f} ms, p95 {p95 * 1000:.0f} ms → target ≤ 300 ms: "
        f"{'met' if p95 <= 0.3 else 'NOT met'}"
    )
    return last


def metrics_doc(summary: dict[str, float], rng: np.random.Generator) -> dict:  # type: ignore[type-arg]
    """A metrics document shaped like ``SessionMetrics.as_dict()`` (the trends read SD and n from it)."""

    def sided(mean: float, sd: float) -> dict:  # type: ignore[type-arg]
        one = {"mean": mean, "sd": sd, "cv_pct": 100 * sd / mean, "n": 450}
        return {"both": {**one, "n": 900}, "left": one, "right": one}

    doc: dict = {  # type: ignore[type-arg]
        "n_steps": 900,
        "n_steps_left": 450,
        "n_steps_right": 450,
        "n_steps_included": 880,
        "n_steps_by_flag": {"turn": 20},
        "excluded_flags": ["turn"],
        "definitions": "docs/metrics.md",
    }
    for name, mean in (
        ("step_length_m", summary["step_length_m"]),
        ("stride_length_m", 1.2),
        ("step_time_s", 0.57),
        ("stride_time_s", 1.14),
        ("stance_pct", 61.0),
        ("swing_pct", 39.0),
        ("double_support_pct", 22.0),
    ):
        doc[name] = sided(mean, abs(float(mean * (0.05 + 0.01 * rng.standard_normal()))))
    for name in ("cadence_spm", "gait_speed_mps", "step_length_asymmetry_pct", "gait_asymmetry_pct"):
        doc[name] = summary[name]
    doc.update(walking_time_s=500.0, distance_m=540.0, step_length_symmetry_index_pct=1.0)
    doc.update(step_time_symmetry_index_pct=1.0, step_time_asymmetry_pct=1.0)
    doc.update(swing_time_symmetry_index_pct=1.0, swing_time_asymmetry_pct=1.0)
    return doc


def seed_500_visits(database_url: str, clinic_id: str, patient_id: str) -> None:
    from sqlalchemy import create_engine, insert
    from sqlalchemy.orm import Session

    from gaitlab.db import normalise_url
    from gaitlab.models import Analysis, RawBlob, Recording, Visit

    engine = create_engine(normalise_url(database_url))
    rng = np.random.default_rng(0)
    start = datetime(2016, 1, 1, tzinfo=UTC)
    visits, blobs, recordings, analyses = [], [], [], []
    for i in range(500):
        vid, rid = uuid.uuid4(), uuid.uuid4()
        visits.append(
            {
                "id": vid,
                "clinic_id": clinic_id,
                "patient_id": patient_id,
                "visit_at": start + timedelta(days=7 * i),
                "test": "straight_walk",
                "condition": "medication ON" if i % 2 else "medication OFF",
            }
        )
        blobs.append({"sha256": hashlib.sha256(rid.bytes).hexdigest(), "size_bytes": 16, "data": rid.bytes})
        recordings.append(
            {
                "id": rid,
                "clinic_id": clinic_id,
                "visit_id": vid,
                "sha256": hashlib.sha256(rid.bytes).hexdigest(),
                "size_bytes": 16,
                "filename": "x.csv",
                "format": "canonical",
                "sample_rate_hz": 100.0,
                "duration_s": 600.0,
                "sensors": [],
                "device_ids": {},
                "warnings": [],
            }
        )
        for sensors in (4, 2):
            summary = {
                "step_length_m": float(0.6 + 0.05 * rng.standard_normal()),
                "gait_speed_mps": float(1.0 + 0.1 * rng.standard_normal()),
                "cadence_spm": float(105 + 5 * rng.standard_normal()),
                "stride_length_m": 1.2,
                "step_time_s": 0.57,
                "double_support_pct": 22.0,
                "step_length_asymmetry_pct": 3.0,
                "gait_asymmetry_pct": 4.0,
                "n_steps": 900,
            }
            analyses.append(
                {
                    "id": uuid.uuid4(),
                    "clinic_id": clinic_id,
                    "recording_id": rid,
                    "sensors": sensors,
                    "thigh": None,
                    "method": "best",
                    "algorithm_version": "bench",
                    "parameters": {},
                    "status": "done",
                    "progress": 1.0,
                    "attempts": 1,
                    "summary": summary,
                    "metrics": metrics_doc(summary, rng),
                }
            )
    with Session(engine) as session, session.begin():
        session.execute(insert(Visit), visits)
        session.execute(insert(RawBlob), blobs)
        session.execute(insert(Recording), recordings)
        session.execute(insert(Analysis), analyses)
    engine.dispose()


def bench_trends(api: Api, database_url: str) -> str:
    patient = api.patient(f"BENCH-T-{uuid.uuid4().hex[:6]}")
    seed_500_visits(database_url, api.me["clinic_id"], patient)
    url = f"/api/v1/patients/{patient}/trends"
    api.http.get(url).raise_for_status()
    times = []
    for _ in range(50):
        t0 = time.perf_counter()
        r = api.http.get(url)
        r.raise_for_status()
        times.append(time.perf_counter() - t0)
    points = sum(len(s["points"]) for m in r.json()["metrics"] for s in m["series"])
    p95 = pct(times, 95)
    print(
        f"2. trends, 500 visits × 2 configurations × {len(r.json()['metrics'])} metrics ({points} points): "
        f"p50 {pct(times, 50) * 1000:.0f} ms, p95 {p95 * 1000:.0f} ms → target ≤ 100 ms: "
        f"{'met' if p95 <= 0.1 else 'NOT met'}"
    )
    return patient


def bench_load(args: argparse.Namespace, api: Api, trends_patient: str | None, result_id: str) -> None:
    base = short_csv(21)
    patient = api.patient(f"BENCH-L-{uuid.uuid4().hex[:6]}")
    visit = api.visit(patient, datetime.now(UTC))
    stop = time.monotonic() + args.duration
    lock = threading.Lock()
    errors: list[str] = []
    queued: list[str] = []
    reads = [0]
    counter = [1000]

    def record_error(what: str) -> None:
        with lock:
            errors.append(what)

    sessions = [Api(args.base_url, args.email, args.password) for _ in range(10)]

    def uploader() -> None:
        client = sessions[threading.get_ident() % len(sessions)].clone()
        while time.monotonic() < stop:
            with lock:
                counter[0] += 1
                i = counter[0]
            try:
                body = client.upload(visit, variant(base, i), f"load-{i}.csv")
                with lock:
                    queued.append(body["analysis"]["id"])
            except Exception as exc:
                record_error(f"upload: {exc}")

    def reader(k: int) -> None:
        client = sessions[k % len(sessions)].clone()
        paths: list[str] = [
            "/api/v1/auth/me",
            "/api/v1/patients?limit=20",
            f"/api/v1/analyses/{result_id}",
            f"/api/v1/analyses/{result_id}/steps.csv",
            f"/api/v1/patients/{patient}/visits",
        ]
        if trends_patient:
            paths.append(f"/api/v1/patients/{trends_patient}/trends?metric=step_length_m")
        n = k
        while time.monotonic() < stop:
            path = paths[n % len(paths)]
            n += 1
            try:
                r = client.http.get(path)
                if r.status_code != 200:
                    record_error(f"GET {path}: {r.status_code} {r.text[:100]}")
                with lock:
                    reads[0] += 1
            except Exception as exc:
                record_error(f"GET {path}: {exc}")

    threads = [threading.Thread(target=uploader) for _ in range(args.uploaders)]
    threads += [threading.Thread(target=reader, args=(k,)) for k in range(args.readers)]
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    elapsed = time.perf_counter() - t0
    print(
        f"3. load: {args.uploaders} uploaders + {args.readers} readers for {elapsed:.0f} s: {len(queued)} uploads, "
        f"{reads[0]} reads ({reads[0] / elapsed:.0f}/s), {len(errors)} errors"
    )
    for e in errors[:10]:
        print(f"   error: {e}")
    t0 = time.perf_counter()
    statuses: dict[str, int] = {}
    for analysis_id in queued:
        status = api.wait_done(analysis_id, timeout_s=max(600.0, 5.0 * len(queued)))["status"]
        statuses[status] = statuses.get(status, 0) + 1
    print(f"   queue drained {time.perf_counter() - t0:.0f} s after the load: {statuses}")
    if args.database_url:
        check_jobs(args.database_url, queued)
    ok = not errors and statuses.get("done", 0) == len(queued)
    print(f"   → target no error, no lost job: {'met' if ok else 'NOT met'}")


def check_jobs(database_url: str, analysis_ids: list[str]) -> None:
    from sqlalchemy import create_engine, text

    from gaitlab.db import normalise_url

    engine = create_engine(normalise_url(database_url))
    with engine.connect() as conn:
        rows = conn.execute(
            text(
                "SELECT args->>'analysis_id' AS a, count(*) AS n, array_agg(status::text) AS s "
                "FROM procrastinate_jobs WHERE args->>'analysis_id' = ANY(:ids) GROUP BY 1"
            ),
            {"ids": analysis_ids},
        ).all()
        dup_steps = conn.execute(
            text(
                "SELECT count(*) FROM (SELECT analysis_id, index FROM step WHERE analysis_id::text = ANY(:ids) "
                "GROUP BY 1, 2 HAVING count(*) > 1) d"
            ),
            {"ids": analysis_ids},
        ).scalar()
    engine.dispose()
    jobs = {r.a: (r.n, r.s) for r in rows}
    lost = [a for a in analysis_ids if a not in jobs]
    duplicated = [a for a, (n, _) in jobs.items() if n != 1]
    unfinished = [a for a, (_, s) in jobs.items() if s != ["succeeded"]]
    print(
        f"   jobs: {len(jobs)} for {len(analysis_ids)} analyses; lost {len(lost)}, duplicated {len(duplicated)}, "
        f"not succeeded {len(unfinished)}; duplicated steps {dup_steps}"
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--base-url", default="http://127.0.0.1:8000")
    parser.add_argument("--email", default="demo@gaitlab.local")
    parser.add_argument("--password", default="gaitlab-demo")
    parser.add_argument(
        "--database-url", default=None, help="the server's DATABASE_URL (steps 2 and 3's checks)"
    )
    parser.add_argument("--runs", type=int, default=10, help="10-minute uploads timed in step 1")
    parser.add_argument("--duration", type=float, default=60.0, help="length of the load test, s")
    parser.add_argument("--uploaders", type=int, default=20)
    parser.add_argument("--readers", type=int, default=100)
    args = parser.parse_args(argv)
    api = Api(args.base_url, args.email, args.password)
    result_id = bench_upload_to_done(api, args.runs)
    trends_patient = bench_trends(api, args.database_url) if args.database_url else None
    if trends_patient is None:
        print("2. trends: skipped (needs --database-url to insert the 500 visits)")
    bench_load(args, api, trends_patient, result_id)
    return 0


if __name__ == "__main__":
    sys.exit(main())
