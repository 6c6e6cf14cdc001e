"""Analyses: queued with the upload (job in the same transaction), run by the task, results, CSV, re-analysis."""

from __future__ import annotations

import csv
import io
import uuid
from collections.abc import Callable

import pytest
from apihelpers import make_visit, upload
from fastapi.testclient import TestClient
from sqlalchemy import func, select, text
from sqlalchemy.orm import Session

from gaitlab.analyses.schemas import AnalysisResult
from gaitlab.analyses.tasks import run_analysis
from gaitlab.db import UnitOfWork
from gaitlab.models import Analysis, Step
from gaitlab.recordings.storage import RawStore


def _queued(api: TestClient, walk_csv: bytes, **params: object) -> dict:  # type: ignore[type-arg]
    visit = make_visit(api)
    response = upload(api, visit.visit_id, walk_csv, analyze="true", **params)
    assert response.status_code == 201, response.text
    return response.json()  # type: ignore[no-any-return]


def test_upload_with_analyze_queues_the_job_in_the_same_transaction(
    api: TestClient, walk_csv: bytes, db_session: Session
) -> None:
    body = _queued(api, walk_csv)
    analysis = body["analysis"]
    assert analysis["status"] == "queued"
    assert analysis["progress"] == 0.0
    assert (analysis["sensors"], analysis["thigh"], analysis["method"]) == (4, None, "best")
    row = db_session.get(Analysis, uuid.UUID(analysis["id"]))
    assert row is not None
    assert row.job_id is not None
    job = db_session.execute(
        text("SELECT task_name, queue_name, status, args FROM procrastinate_jobs WHERE id = :id"),
        {"id": row.job_id},
    ).one()
    assert job.task_name == "gaitlab.analyze"
    assert job.queue_name == "analyses"
    assert job.status == "todo"
    assert job.args == {"analysis_id": analysis["id"]}


def test_a_failed_upload_leaves_no_job(api: TestClient, db_session: Session) -> None:
    visit = make_visit(api)
    before = db_session.scalar(text("SELECT count(*) FROM procrastinate_jobs"))
    assert upload(api, visit.visit_id, b"garbage\n", analyze="true").status_code == 422
    assert db_session.scalar(text("SELECT count(*) FROM procrastinate_jobs")) == before


def test_analysis_runs_and_serves_result_steps_and_traces(
    api: TestClient, walk_csv: bytes, run_jobs: Callable[[], int]
) -> None:
    analysis_id = _queued(api, walk_csv)["analysis"]["id"]
    early = api.get(f"/api/v1/analyses/{analysis_id}/result")
    assert early.status_code == 409
    assert early.json()["error"] == "not_done"
    assert api.get(f"/api/v1/analyses/{analysis_id}/steps.csv").status_code == 409
    assert run_jobs() == 1
    status = api.get(f"/api/v1/analyses/{analysis_id}").json()
    assert status["status"] == "done"
    assert status["progress"] == 1.0
    assert status["attempts"] == 1
    assert status["started_at"] <= status["finished_at"]
    response = api.get(f"/api/v1/analyses/{analysis_id}/result")
    assert response.status_code == 200
    doc = response.json()
    AnalysisResult.model_validate(doc)  # matches the documented schema
    assert len(doc["steps"]) >= 6
    assert {s["side"] for s in doc["steps"]} == {"left", "right"}
    assert [s["index"] for s in doc["steps"]] == list(range(len(doc["steps"])))
    assert 0.3 < doc["summary"]["step_length_m"] < 1.0
    assert doc["metrics"]["n_steps"] == len(doc["steps"])
    # what the means rest on, with the clinic's minimum (default 10 steps)
    used = sum(1 for s in doc["steps"] if not set(s["flags"]) & set(doc["metrics"]["excluded_flags"]))
    coverage = doc["coverage"]
    assert (coverage["n_steps"], coverage["n_included"], coverage["min_steps"]) == (
        len(doc["steps"]),
        used,
        10,
    )
    assert coverage["share"] == pytest.approx(used / len(doc["steps"]))
    assert coverage["partial"] is (used < len(doc["steps"]) / 2)
    assert all(s["stride_m"] is None for s in doc["steps"])  # 4 sensors: no measured stride
    traces = doc["traces"]
    assert abs(traces["rate_hz"] - 20.0) < 0.5
    assert set(traces["segments"]) == {"left_shank", "right_shank", "left_thigh", "right_thigh"}
    shank = traces["segments"]["left_shank"]
    assert len(shank["tilt_deg"]) == len(traces["time_s"]) > 100
    assert set(shank["bias"]) >= {"acc_x_mps2", "acc_y_mps2", "gyr_z_dps"}
    assert len(traces["heel_strikes_s"]["left"]) >= 3

    csv_response = api.get(f"/api/v1/analyses/{analysis_id}/steps.csv")
    assert csv_response.status_code == 200
    assert csv_response.headers["content-type"].startswith("text/csv")
    # named for filing: MRN, visit date, configuration (the visit of make_visit: MRN-1, 2026-03-01)
    filed = "steps_MRN-1_2026-03-01_4-sensors_default-method.csv"
    assert csv_response.headers["content-disposition"] == (
        f"attachment; filename=\"{filed}\"; filename*=UTF-8''{filed}"
    )
    rows = list(csv.DictReader(io.StringIO(csv_response.text)))
    assert len(rows) == len(doc["steps"])
    assert list(rows[0]) == ["index", "side", "heel_strike_s", "length_m", "duration_s", "stride_m", "flags"]
    assert rows[1]["side"] == doc["steps"][1]["side"]


def test_running_the_job_twice_writes_no_duplicate_steps(
    api: TestClient,
    walk_csv: bytes,
    run_jobs: Callable[[], int],
    db_session: Session,
    units: UnitOfWork,
    raw_store: RawStore,
) -> None:
    analysis_id = uuid.UUID(_queued(api, walk_csv)["analysis"]["id"])
    run_jobs()

    def count() -> int | None:
        return db_session.scalar(
            select(func.count()).select_from(Step).where(Step.analysis_id == analysis_id)
        )

    n = count()
    assert n
    run_analysis(analysis_id, units, raw_store)  # a retry of a finished job: nothing to do
    assert count() == n
    # A worker killed after writing but before the job was acknowledged: the analysis is run again and its
    # steps are replaced, in one transaction with status=done.
    row = db_session.get(Analysis, analysis_id)
    assert row is not None
    row.status = "running"
    db_session.flush()
    run_analysis(analysis_id, units, raw_store)
    assert count() == n
    db_session.refresh(row)
    assert row.status == "done"
    assert row.attempts == 2


def test_confirm_mapping_then_queue(api: TestClient, walk_csv: bytes, run_jobs: Callable[[], int]) -> None:
    rec = upload(api, make_visit(api).visit_id, walk_csv).json()["recording"]
    url = f"/api/v1/recordings/{rec['id']}/analyses"
    # Swap the legs: a mapping is honoured as given.
    mapping = {
        "left_shank": "right_shank",
        "right_shank": "left_shank",
        "left_thigh": None,
        "right_thigh": None,
    }
    response = api.post(url, json={"sensors": 2, "method": "paper", "mapping": mapping})
    assert response.status_code == 202, response.text
    assert response.json()["parameters"]["mapping"] == {
        "left_shank": "right_shank",
        "right_shank": "left_shank",
    }
    run_jobs()
    assert api.get(f"/api/v1/analyses/{response.json()['id']}").json()["status"] == "done"


def test_bad_configurations_are_422(api: TestClient, walk_csv: bytes) -> None:
    rec = upload(api, make_visit(api).visit_id, walk_csv).json()["recording"]
    url = f"/api/v1/recordings/{rec['id']}/analyses"
    only_shanks = {"left_thigh": None, "right_thigh": None}
    for body, needle in (
        ({"sensors": 4, "mapping": only_shanks}, "left_thigh"),
        ({"sensors": 3, "thigh": "left", "mapping": {"left_thigh": None}}, "left_thigh"),
        ({"method": "magic"}, "magic"),
        ({"mapping": {"pelvis": "left_shank"}}, "pelvis"),
        ({"mapping": {"left_thigh": "left_shank"}}, "more than one sensor"),
        ({"mapping": {"left_shank": None}}, "left_shank"),
        ({"sensors": 5}, "sensors"),
    ):
        response = api.post(url, json=body)
        assert response.status_code == 422, body
        assert needle in response.json()["detail"], response.json()


def test_failed_analysis_reports_the_reason(
    api: TestClient, walk_csv: bytes, run_jobs: Callable[[], int], db_session: Session
) -> None:
    analysis_id = _queued(api, walk_csv)["analysis"]["id"]
    row = db_session.get(Analysis, uuid.UUID(analysis_id))
    assert row is not None
    row.parameters = {**row.parameters, "body": {"height_m": None, "shank_m": 0.4, "thigh_m": None}}
    db_session.flush()
    run_jobs()
    status = api.get(f"/api/v1/analyses/{analysis_id}").json()
    assert status["status"] == "failed"
    assert "thigh" in status["error"]
    result = api.get(f"/api/v1/analyses/{analysis_id}/result")
    assert result.status_code == 409
    assert "failed" in result.json()["detail"]


def test_reanalysis_creates_a_new_analysis_and_keeps_the_old(
    api: TestClient, walk_csv: bytes, run_jobs: Callable[[], int]
) -> None:
    body = _queued(api, walk_csv)
    first = body["analysis"]["id"]
    run_jobs()
    before = api.get(f"/api/v1/analyses/{first}/result").json()
    again = api.post(f"/api/v1/analyses/{first}/reanalyze", json={"sensors": 3, "thigh": "right"})
    assert again.status_code == 202
    second = again.json()
    assert second["id"] != first
    assert (second["sensors"], second["thigh"], second["method"]) == (3, "right", "best")
    two = api.post(f"/api/v1/analyses/{first}/reanalyze", json={"sensors": 2, "method": "paper"}).json()
    run_jobs()
    assert api.get(f"/api/v1/analyses/{first}/result").json()["steps"] == before["steps"]
    listed = api.get(f"/api/v1/recordings/{body['recording']['id']}/analyses").json()["items"]
    assert {a["id"] for a in listed} == {first, second["id"], two["id"]}
    three = api.get(f"/api/v1/analyses/{second['id']}/result").json()
    assert three["traces"]["segments"]["left_thigh"]["predicted"] is True
    assert three["traces"]["segments"]["right_thigh"]["predicted"] is False

    comparison = api.get(f"/api/v1/recordings/{body['recording']['id']}/comparison")
    assert comparison.status_code == 200
    cmp = comparison.json()
    assert [(a["sensors"], a["method"]) for a in cmp["analyses"]] == [(4, "best"), (3, "best"), (2, "paper")]
    step = next(r for r in cmp["rows"] if r["metric"] == "step_length_m")
    assert set(step["values"]) == {first, second["id"], two["id"]}
    assert step["spread"] is not None
    assert step["spread"] >= 0
    bad = api.post(f"/api/v1/analyses/{first}/reanalyze", json={"sensors": 3, "thigh": "middle"})
    assert bad.status_code == 422


def test_other_clinic_cannot_see_analyses(
    api: TestClient, other_api: TestClient, walk_csv: bytes, run_jobs: Callable[[], int]
) -> None:
    analysis_id = _queued(api, walk_csv)["analysis"]["id"]
    run_jobs()
    for path in ("", "/result", "/steps.csv"):
        assert other_api.get(f"/api/v1/analyses/{analysis_id}{path}").status_code == 404
    assert other_api.post(f"/api/v1/analyses/{analysis_id}/reanalyze", json={}).status_code == 404
    assert api.get(f"/api/v1/analyses/{uuid.uuid4()}").status_code == 404
