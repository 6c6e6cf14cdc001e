"""The real worker process: it runs queued analyses, and a job whose worker was killed (-9) is retried."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import uuid
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from sqlalchemy import Engine, delete, func, select, text
from sqlalchemy.orm import Session

from gaitlab.analyses.schemas import AnalysisIn
from gaitlab.auth.service import CurrentUser
from gaitlab.models import Analysis, Clinic, Patient, Step, User, Visit
from gaitlab.recordings.service import UploadRequest, upload_recording
from gaitlab.recordings.storage import RawStore

pytestmark = pytest.mark.slow


@pytest.fixture
def committed(engine: Engine, tmp_path: Path, walk_csv: bytes) -> Iterator[Callable[[], uuid.UUID]]:
    """Make committed analyses (a worker process only sees committed rows); removed afterwards."""
    store = RawStore()
    clinic_ids: list[uuid.UUID] = []
    analysis_ids: list[uuid.UUID] = []

    def make() -> uuid.UUID:
        with Session(engine, expire_on_commit=False) as session, session.begin():
            slug = f"w{uuid.uuid4().hex[:10]}"
            clinic = Clinic(name=slug, slug=slug, mrn_system=f"urn:{slug}")
            session.add(clinic)
            session.flush()
            user = User(clinic_id=clinic.id, email=f"{slug}@test", display_name=slug, password_hash="x")
            patient = Patient(clinic_id=clinic.id, mrn="W-1", name="Worker Test", sex="unknown", height_m=1.7)
            session.add_all([user, patient])
            session.flush()
            visit = Visit(
                clinic_id=clinic.id, patient_id=patient.id, visit_at=func.now(), test="straight_walk"
            )
            session.add(visit)
            session.flush()
            actor = CurrentUser(user.id, clinic.id, user.email, user.display_name, user.role)
            staged = store.stage_bytes(walk_csv)
            out = upload_recording(
                session,
                actor,
                store,
                UploadRequest(visit.id, "walk.csv", staged, AnalysisIn(), None, "", len(walk_csv) + 1),
            )
            assert out.analysis is not None
            clinic_ids.append(clinic.id)
            analysis_ids.append(out.analysis.id)
            return out.analysis.id

    yield make
    with Session(engine) as session, session.begin():
        ids = [str(a) for a in analysis_ids]
        session.execute(
            text("DELETE FROM procrastinate_jobs WHERE args->>'analysis_id' = ANY(:ids)"), {"ids": ids}
        )
        session.execute(delete(Clinic).where(Clinic.id.in_(clinic_ids)))


def _start_worker(database_url: str, var_dir: Path, step_delay_s: float) -> subprocess.Popen[bytes]:
    env = {
        **os.environ,
        "DATABASE_URL": database_url,
        "VAR_DIR": str(var_dir),
        "WORKER_HEARTBEAT_S": "0.5",
        "WORKER_STALLED_AFTER_S": "2",
        "ANALYSIS_STEP_DELAY_S": str(step_delay_s),
        "LOG_LEVEL": "info",
    }
    var_dir.mkdir(parents=True, exist_ok=True)
    log = (var_dir / f"worker-{time.monotonic_ns()}.log").open("wb")
    return subprocess.Popen(
        [sys.executable, "-m", "gaitlab.analyses.worker"],
        env=env,
        cwd=var_dir,
        stdout=log,
        stderr=subprocess.STDOUT,
    )


def _logs(var_dir: Path) -> str:
    """The workers' output, for failure messages."""
    return "\n".join(p.read_text(errors="replace")[-3000:] for p in sorted(var_dir.glob("worker-*.log")))


def _wait_for(
    engine: Engine,
    analysis_id: uuid.UUID,
    done: Callable[[Analysis], bool],
    timeout_s: float,
    var_dir: Path | None = None,
) -> Analysis:
    deadline = time.monotonic() + timeout_s
    while True:
        with Session(engine, expire_on_commit=False) as session:
            row = session.get(Analysis, analysis_id)
            assert row is not None
            if done(row):
                return row
        if time.monotonic() > deadline:
            logs = _logs(var_dir) if var_dir else ""
            raise AssertionError(
                f"timed out: analysis {analysis_id} is {row.status} at {row.progress:.2f}\n{logs}"
            )
        time.sleep(0.1)


def _stop(worker: subprocess.Popen[bytes]) -> int:
    if worker.poll() is None:
        worker.send_signal(signal.SIGTERM)
        try:
            return worker.wait(timeout=20)
        except subprocess.TimeoutExpired:
            worker.kill()
            worker.wait()
    return worker.returncode


def _job_statuses(engine: Engine, analysis_id: uuid.UUID) -> list[str]:
    with engine.connect() as conn:
        return list(
            conn.execute(
                text("SELECT status::text FROM procrastinate_jobs WHERE args->>'analysis_id' = :id"),
                {"id": str(analysis_id)},
            ).scalars()
        )


def _step_indexes(engine: Engine, analysis_id: uuid.UUID) -> list[int]:
    with Session(engine) as session:
        return list(session.scalars(select(Step.index).where(Step.analysis_id == analysis_id)).all())


def test_a_real_worker_runs_the_queued_analysis(
    engine: Engine, database_url: str, committed: Callable[[], uuid.UUID], tmp_path: Path
) -> None:
    analysis_id = committed()
    worker = _start_worker(database_url, tmp_path / "var", 0.0)
    try:
        row = _wait_for(engine, analysis_id, lambda a: a.status in ("done", "failed"), 90, tmp_path / "var")
        assert row.status == "done", f"{row.error}\n{_logs(tmp_path / 'var')}"
        assert row.progress == 1.0
    finally:
        code = _stop(worker)
    assert code == 0  # SIGTERM: graceful stop
    indexes = _step_indexes(engine, analysis_id)
    assert indexes
    assert sorted(indexes) == list(range(len(indexes)))
    assert _job_statuses(engine, analysis_id) == ["succeeded"]


def test_a_worker_with_only_the_database_url_and_an_empty_var_dir_completes_an_analysis(
    engine: Engine, database_url: str, committed: Callable[[], uuid.UUID], tmp_path: Path
) -> None:
    """A worker on another machine: no shared directory, no other setting; the raw file comes from the database."""
    analysis_id = committed()
    elsewhere = tmp_path / "other-machine"
    var_dir = elsewhere / "var"
    var_dir.mkdir(parents=True)
    logs = elsewhere / "logs"
    logs.mkdir()
    with (logs / "worker-0.log").open("wb") as log:
        worker = subprocess.Popen(
            [sys.executable, "-m", "gaitlab.analyses.worker"],
            env={"DATABASE_URL": database_url, "VAR_DIR": str(var_dir)},
            cwd=elsewhere,
            stdout=log,
            stderr=subprocess.STDOUT,
        )
        try:
            row = _wait_for(engine, analysis_id, lambda a: a.status in ("done", "failed"), 90, logs)
            assert row.status == "done", f"{row.error}\n{_logs(logs)}"
        finally:
            code = _stop(worker)
    assert code == 0
    assert _step_indexes(engine, analysis_id)
    assert _job_statuses(engine, analysis_id) == ["succeeded"]
    assert not (var_dir / "raw").exists()


def test_killing_the_worker_mid_job_leaves_the_job_to_be_retried_and_completed(
    engine: Engine, database_url: str, committed: Callable[[], uuid.UUID], tmp_path: Path
) -> None:
    analysis_id = committed()
    slow = _start_worker(database_url, tmp_path / "var", 1.0)
    try:
        _wait_for(
            engine, analysis_id, lambda a: a.status == "running" and a.progress >= 0.1, 90, tmp_path / "var"
        )
        slow.send_signal(signal.SIGKILL)
        slow.wait(timeout=10)
    finally:
        if slow.poll() is None:
            slow.kill()
    assert _wait_for(engine, analysis_id, lambda a: True, 1).status == "running"
    assert _job_statuses(engine, analysis_id) == ["doing"]  # stuck with the dead worker

    rescuer = _start_worker(database_url, tmp_path / "var", 0.0)
    try:
        row = _wait_for(engine, analysis_id, lambda a: a.status in ("done", "failed"), 90, tmp_path / "var")
    finally:
        _stop(rescuer)
    assert row.status == "done", f"{row.error}\n{_logs(tmp_path / 'var')}"
    assert row.attempts == 2
    indexes = _step_indexes(engine, analysis_id)
    assert indexes
    assert sorted(indexes) == list(range(len(indexes)))  # no duplicate steps
    assert _job_statuses(engine, analysis_id) == ["succeeded"]  # one job, not lost, not duplicated
