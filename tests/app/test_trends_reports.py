"""Trends (one series per configuration, MCIDs marked) and the longitudinal report (JSON and HTML)."""

from __future__ import annotations

import uuid
from collections.abc import Callable

from apihelpers import make_visit, upload
from fastapi.testclient import TestClient
from sqlalchemy.orm import Session

from gaitlab.models import Analysis


def _visits_with_analyses(
    api: TestClient, walk_csv: bytes, other_walk_csv: bytes, run_jobs: Callable[[], int], db_session: Session
) -> tuple[str, list[str]]:
    ids = []
    patient_id = ""
    for when, data in (
        ("2026-01-05T10:00:00+00:00", walk_csv),
        ("2026-02-05T10:00:00+00:00", other_walk_csv),
    ):
        visit = make_visit(api, mrn="T-1", when=when)
        patient_id = visit.patient_id
        body = upload(api, visit.visit_id, data, analyze="true").json()
        ids.append(body["analysis"]["id"])
        api.post(f"/api/v1/analyses/{body['analysis']['id']}/reanalyze", json={"sensors": 2})
    run_jobs()
    return patient_id, ids


def test_trends_keep_configurations_apart_and_mark_the_mcid(
    api: TestClient,
    walk_csv: bytes,
    other_walk_csv: bytes,
    run_jobs: Callable[[], int],
    db_session: Session,
) -> None:
    patient_id, four_sensor = _visits_with_analyses(api, walk_csv, other_walk_csv, run_jobs, db_session)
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
    response = api.get(f"/api/v1/patients/{patient_id}/trends")
    assert response.status_code == 200
    metrics = {m["metric"]: m for m in response.json()["metrics"]}
    step = metrics["step_length_m"]
    assert [m["value"] for m in step["mcid"]] == [0.036]
    assert [s["key"] for s in step["series"]] == ["4 sensors · best", "2 sensors · best"]
    for series in step["series"]:
        assert len(series["points"]) == 2  # one per visit, configurations never mixed
        assert series["points"][0]["change"] is None
    four = step["series"][0]["points"]
    assert abs(four[1]["change"] - 0.05) < 1e-9
    assert four[1]["clinically_meaningful"] is True
    assert four[1]["mcid_level"] == "meaningful"
    assert [p["analysis_id"] for p in four] == four_sensor
    speed = metrics["gait_speed_mps"]["series"][0]["points"][1]
    assert speed["mcid_level"] == "small"  # 0.10 m/s: ≥ 0.06, < 0.14
    assert {m["label"]: m["value"] for m in metrics["gait_speed_mps"]["mcid"]} == {
        "small": 0.06,
        "moderate": 0.14,
    }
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
    walk_csv: bytes,
    other_walk_csv: bytes,
    run_jobs: Callable[[], int],
    db_session: Session,
) -> None:
    patient_id, _ = _visits_with_analyses(api, walk_csv, other_walk_csv, run_jobs, db_session)
    api.patch(f"/api/v1/patients/{patient_id}", json={"name": "Ada <script>alert(1)</script>"})
    report = api.get(f"/api/v1/patients/{patient_id}/report")
    assert report.status_code == 200
    doc = report.json()
    assert doc["patient"]["id"] == patient_id
    assert len(doc["visits"]) == 2
    figure = doc["figures"]["step_length_m"]
    assert [t["name"] for t in figure["data"]] == ["4 sensors · best", "2 sensors · best"]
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
