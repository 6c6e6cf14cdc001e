"""Trends (the clinic's configuration, one series per condition, MCIDs marked) and the longitudinal report
(JSON and HTML). What the values rest on, uncertainty and like-with-like: test_trends_quality.py."""

from __future__ import annotations

import uuid
from collections.abc import Callable
from datetime import UTC, datetime, timedelta

from apihelpers import accept_short_walks_in_trends, make_visit, upload_visits
from fastapi.testclient import TestClient
from sqlalchemy import insert
from sqlalchemy.orm import Session

from gaitlab.models import Analysis, Recording, Visit


def _visits_with_analyses(
    api: TestClient, walk_csv: bytes, other_walk_csv: bytes, run_jobs: Callable[[], int]
) -> tuple[str, list[str]]:
    """Two visits a month apart, each analysed with 4 sensors and re-analysed with 2; the 4-sensor analyses."""
    patient_id, ids = upload_visits(
        api,
        [("2026-01-05T10:00:00+00:00", walk_csv), ("2026-02-05T10:00:00+00:00", other_walk_csv)],
        mrn="T-1",
    )
    for analysis_id in ids:
        r = api.post(f"/api/v1/analyses/{analysis_id}/reanalyze", json={"sensors": 2})
        assert r.status_code == 202, r.text
    assert run_jobs() == 4  # the two uploads' analyses and the two re-analyses
    return patient_id, ids


def test_trends_show_the_clinics_configuration_and_mark_the_mcid(
    api: TestClient,
    admin_api: TestClient,
    walk_csv: bytes,
    other_walk_csv: bytes,
    run_jobs: Callable[[], int],
    db_session: Session,
) -> None:
    patient_id, four_sensor = _visits_with_analyses(api, walk_csv, other_walk_csv, run_jobs)
    # Pin the second visit's 4-sensor values so the changes are known: +5 cm step, +0.10 m/s speed.
    first = db_session.get(Analysis, uuid.UUID(four_sensor[0]))
    second = db_session.get(Analysis, uuid.UUID(four_sensor[1]))
    assert first is not None
    assert second is not None
    assert first.summary is not None
    second.summary = {
        **first.summary,
        "step_length_m": first.summary["step_length_m"] + 0.05,
        "gait_speed_mps": first.summary["gait_speed_mps"] + 0.10,
    }
    db_session.flush()
    accept_short_walks_in_trends(admin_api)
    response = api.get(f"/api/v1/patients/{patient_id}/trends")
    assert response.status_code == 200
    metrics = {m["metric"]: m for m in response.json()["metrics"]}
    step = metrics["step_length_m"]
    assert [m["value"] for m in step["mcid"]] == [0.036]
    # The 2-sensor re-analyses are comparison runs: the trends show the best available (4 sensors, default).
    assert [s["key"] for s in step["series"]] == ["4 sensors · best · medication ON · straight_walk"]
    assert [s["label"] for s in step["series"]] == ["medication ON · straight walk"]
    assert response.json()["shown"]["label"] == "the most sensors of each visit, default method"
    for series in step["series"]:
        assert len(series["points"]) == 2  # one per visit, configurations never mixed
        assert series["points"][0]["change"] is None
    four = step["series"][0]["points"]
    assert abs(four[1]["change"] - 0.05) < 1e-9
    assert four[1]["mcid_level"] == "meaningful"
    assert four[1]["real_change"] is True  # 5 cm against a margin of ≈ 2 cm (4 sensors, ~100 steps)
    assert four[1]["compared_with"] == four[0]["visit_id"]
    assert [p["analysis_id"] for p in four] == four_sensor
    # The visits are listed once, in time order; every point refers to one of them.
    visits = response.json()["visits"]
    assert [v["visit_at"] for v in visits] == sorted(v["visit_at"] for v in visits)
    assert len(visits) == 2
    assert {p["visit_id"] for s in step["series"] for p in s["points"]} == {v["visit_id"] for v in visits}
    assert "visit_at" not in four[0]
    # SD and n of the step length come from the analysis' metrics document; gait speed has n only.
    assert first.metrics is not None
    both = first.metrics["step_length_m"]["both"]
    assert both["sd"] > 0
    assert abs(four[0]["sd"] - both["sd"]) < 1e-12
    assert four[0]["n"] == both["n"]
    assert metrics["gait_speed_mps"]["series"][0]["points"][0]["sd"] is None
    assert metrics["gait_speed_mps"]["series"][0]["points"][0]["n"] == first.metrics["n_steps_included"]
    speed = metrics["gait_speed_mps"]["series"][0]["points"][1]
    assert speed["mcid_level"] == "small"  # 0.10 m/s: ≥ 0.06, < 0.14
    assert {m["label"]: m["value"] for m in metrics["gait_speed_mps"]["mcid"]} == {
        "small": 0.06,
        "moderate": 0.14,
    }
    # The clinic chooses 2 sensors: those analyses, and only those, make the series.
    chosen = {"trend_sensors": 2, "trend_method": "best", "min_steps_for_mean": 5}
    assert admin_api.put("/api/v1/settings/trends", json=chosen).status_code == 200
    two = api.get(f"/api/v1/patients/{patient_id}/trends").json()
    step2 = next(m for m in two["metrics"] if m["metric"] == "step_length_m")
    assert [s["config"]["sensors"] for s in step2["series"]] == [2]
    assert {p["analysis_id"] for p in step2["series"][0]["points"]}.isdisjoint(four_sensor)
    only = api.get(f"/api/v1/patients/{patient_id}/trends", params={"metric": ["cadence_spm"]}).json()
    assert [m["metric"] for m in only["metrics"]] == ["cadence_spm"]
    assert api.get(f"/api/v1/patients/{patient_id}/trends", params={"metric": "iq"}).status_code == 422


def test_trends_of_a_patient_without_analyses_and_of_another_clinic(
    api: TestClient, other_api: TestClient
) -> None:
    visit = make_visit(api, mrn="T-2")
    trends = api.get(f"/api/v1/patients/{visit.patient_id}/trends").json()
    assert all(m["series"] == [] for m in trends["metrics"])
    assert other_api.get(f"/api/v1/patients/{visit.patient_id}/trends").status_code == 404
    assert other_api.get(f"/api/v1/patients/{visit.patient_id}/report").status_code == 404
    assert other_api.get(f"/api/v1/patients/{visit.patient_id}/report.html").status_code == 404


def test_report_json_and_printable_html_with_plotly_charts(
    api: TestClient,
    admin_api: TestClient,
    walk_csv: bytes,
    other_walk_csv: bytes,
    run_jobs: Callable[[], int],
) -> None:
    patient_id, _ = _visits_with_analyses(api, walk_csv, other_walk_csv, run_jobs)
    api.patch(f"/api/v1/patients/{patient_id}", json={"name": "Ada <script>alert(1)</script>"})
    accept_short_walks_in_trends(admin_api)
    report = api.get(f"/api/v1/patients/{patient_id}/report")
    assert report.status_code == 200
    doc = report.json()
    assert doc["patient"]["id"] == patient_id
    assert len(doc["visits"]) == 2
    figure = doc["figures"]["step_length_m"]
    assert [t["name"] for t in figure["data"]] == ["medication ON · straight walk"]
    assert figure["data"][0]["type"] == "scatter"
    page = api.get(f"/api/v1/patients/{patient_id}/report.html")
    assert page.status_code == 200
    assert page.headers["content-type"].startswith("text/html")
    html = page.text
    assert "Plotly.newPlot" in html
    assert html.count("Plotly.newPlot") == len(doc["figures"])
    assert "<script>alert(1)</script>" not in html
    assert "&lt;script&gt;" in html
    assert "@media print" in html
    cdn = api.get(f"/api/v1/patients/{patient_id}/report.html", params={"plotly_js": "cdn"})
    assert len(cdn.text) < len(html)


def _seed_visits(
    db_session: Session, clinic_id: str, patient_id: str, step_lengths: list[float | None], configs: int = 1
) -> None:
    """Visits a week apart with one finished analysis per configuration (4, then 2 sensors), inserted directly."""
    start = datetime(2020, 1, 1, tzinfo=UTC)
    visits, recordings, analyses = [], [], []
    for i, step in enumerate(step_lengths):
        vid, rid = uuid.uuid4(), uuid.uuid4()
        visits.append(
            {
                "id": vid,
                "clinic_id": clinic_id,
                "patient_id": patient_id,
                "visit_at": start + timedelta(days=7 * i),
            }
        )
        recordings.append(
            {
                "id": rid,
                "clinic_id": clinic_id,
                "visit_id": vid,
                "sha256": rid.hex * 2,
                "size_bytes": 1,
                "filename": "x.csv",
                "format": "canonical",
                "sample_rate_hz": 100.0,
                "duration_s": 60.0,
                "sensors": [],
                "device_ids": {},
                "warnings": [],
            }
        )
        for sensors in (4, 2)[:configs]:
            one = {"mean": step, "sd": 0.04 + 0.0001 * i, "cv_pct": 7.0, "n": 50}
            analyses.append(
                {
                    "clinic_id": clinic_id,
                    "recording_id": rid,
                    "sensors": sensors,
                    "method": "best",
                    "algorithm_version": "test",
                    "parameters": {},
                    "status": "done",
                    "summary": {"step_length_m": step, "gait_speed_mps": 1.0, "cadence_spm": 105.0},
                    "metrics": {
                        "n_steps_included": 98,
                        "step_length_m": {"both": {**one, "n": 100}, "left": one, "right": one},
                        "gait_speed_mps": 1.0,
                        "cadence_spm": 105.0,
                    },
                }
            )
    db_session.execute(insert(Visit), visits)
    blobs = Recording.metadata.tables.get("raw_blob")  # raw bytes in the database: the blob comes first
    if blobs is not None:
        rows = [{"sha256": r["sha256"], "size_bytes": 1, "data": b"x"} for r in recordings]
        db_session.execute(insert(blobs), rows)
    db_session.execute(insert(Recording), recordings)
    db_session.execute(insert(Analysis), analyses)
    db_session.flush()


def test_trends_of_500_visits_carry_sd_and_n(api: TestClient, db_session: Session) -> None:
    visit = make_visit(api, mrn="T-500")
    clinic_id = api.get("/api/v1/auth/me").json()["clinic_id"]
    _seed_visits(
        db_session, clinic_id, visit.patient_id, [0.6 + 0.001 * (i % 7) for i in range(500)], configs=2
    )
    url = f"/api/v1/patients/{visit.patient_id}/trends"
    response = api.get(url)  # its latency: bench/service.py (p95 of the same 500 visits)
    response.raise_for_status()
    step = next(m for m in response.json()["metrics"] if m["metric"] == "step_length_m")
    # one series: the 4-sensor analyses (the best available); make_visit's visit has no analysis
    assert [len(s["points"]) for s in step["series"]] == [500]
    assert len(response.json()["visits"]) == 500
    point = step["series"][0]["points"][0]
    assert (point["sd"], point["n"]) == (0.04, 100)
    assert step["series"][0]["points"][-1]["sd"] == 0.04 + 0.0001 * 499
    speed = next(m for m in response.json()["metrics"] if m["metric"] == "gait_speed_mps")
    assert (speed["series"][0]["points"][0]["sd"], speed["series"][0]["points"][0]["n"]) == (None, 98)
    # bench/service.py measures the 100 ms target against a real server; here only a generous bound.


def test_patient_list_carries_last_visit_and_step_length_trend(api: TestClient, db_session: Session) -> None:
    clinic_id = api.get("/api/v1/auth/me").json()["clinic_id"]
    cases = {
        "A up": [0.50, 0.55],
        "B down": [0.60, 0.60, 0.55],
        "C stable": [0.60, 0.63],
        "D one visit": [0.60],
        "E missing last": [0.50, 0.60, None],
    }
    ids = {}
    for name, steps in cases.items():
        patient = api.post("/api/v1/patients", json={"mrn": name, "name": name}).json()
        ids[name] = patient["id"]
        _seed_visits(db_session, clinic_id, patient["id"], steps)
    # A 2-sensor configuration with more visits becomes F's default configuration.
    f = api.post("/api/v1/patients", json={"mrn": "F", "name": "F default"}).json()
    _seed_visits(db_session, clinic_id, f["id"], [0.6, 0.5])
    db_session.execute(
        insert(Analysis).values(
            clinic_id=clinic_id,
            recording_id=db_session.query(Recording.id)
            .join(Visit)
            .filter(Visit.patient_id == f["id"])
            .first()[0],
            sensors=4,
            method="paper",
            algorithm_version="test",
            parameters={},
            status="done",
            summary={"step_length_m": 0.9},
            metrics={},
        )
    )
    api.post("/api/v1/patients", json={"mrn": "G", "name": "G no visits"})
    page = api.get("/api/v1/patients").json()
    by_name = {p["name"]: p for p in page["items"]}
    assert {n: p["step_length_trend"] for n, p in by_name.items()} == {
        "A up": "up",
        "B down": "down",
        "C stable": "stable",
        "D one visit": None,
        "E missing last": "up",  # the newest visit without a value is skipped
        "F default": "down",  # 4 sensors · paper has one visit only; the 2 visits of 4 · best decide
        "G no visits": None,
    }
    assert by_name["B down"]["last_visit_at"].startswith("2020-01-15")
    assert by_name["G no visits"]["last_visit_at"] is None
