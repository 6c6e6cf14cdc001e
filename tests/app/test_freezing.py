"""Freezing of gait through the API: the result document, the summary, the steps CSV."""

from __future__ import annotations

import csv
import io
import uuid
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from apihelpers import accept_short_walks_in_trends, make_visit, upload, upload_visits
from fastapi.testclient import TestClient
from sqlalchemy.orm import Session

from gaitlab.analyses.fog_model import load_fog_model
from gaitlab.analyses.schemas import AnalysisResult
from gaitlab.models import Analysis, Recording

FROZEN_TRIAL = (
    "pt7_visit_0_tbc_walklr_1_trial_2.csv.gz"  # expert labels: 38 % of the trial frozen, 4 episodes
)


def _analysed(api: TestClient, data: bytes, name: str, run_jobs: Callable[[], int]) -> dict[str, Any]:
    visit = make_visit(api)
    response = upload(api, visit.visit_id, data, name=name, analyze="true")
    assert response.status_code == 201, response.text
    analysis_id = response.json()["analysis"]["id"]
    assert run_jobs() == 1
    result = api.get(f"/api/v1/analyses/{analysis_id}/result")
    assert result.status_code == 200, result.text
    doc: dict[str, Any] = result.json()
    doc["csv"] = api.get(f"/api/v1/analyses/{analysis_id}/steps.csv").text
    doc["visit_id"] = visit.visit_id
    return doc


def test_a_freezing_trial_reports_its_episodes(
    api: TestClient, shared_data: Path, run_jobs: Callable[[], int]
) -> None:
    data = (shared_data / "pd-fog-apdm" / FROZEN_TRIAL).read_bytes()
    doc = _analysed(api, data, FROZEN_TRIAL, run_jobs)
    served = {k: v for k, v in doc.items() if k not in ("csv", "visit_id")}
    AnalysisResult.model_validate(served)  # matches the documented schema
    fr = doc["freezing"]
    model, _ = load_fog_model()
    assert fr["model_version"] == model.version
    assert doc["analysis"]["algorithm_version"].endswith("+" + model.version)
    assert fr["n_episodes"] == len(fr["episodes"]) >= 1
    durations = [e["duration_s"] for e in fr["episodes"]]
    assert fr["longest_duration_s"] == pytest.approx(max(durations), abs=0.01)
    assert fr["mean_duration_s"] == pytest.approx(sum(durations) / len(durations), abs=0.01)
    for e in fr["episodes"]:
        assert e["end_s"] - e["start_s"] == pytest.approx(e["duration_s"], abs=0.02)
    duration_s = doc["traces"]["time_s"][-1]
    assert fr["percent_time_frozen"] == pytest.approx(100 * fr["total_duration_s"] / duration_s, abs=1.0)
    assert doc["summary"]["percent_time_frozen"] == fr["percent_time_frozen"]
    assert doc["summary"]["n_freezing_episodes"] == fr["n_episodes"]
    # the steps inside an episode carry the flag, in the result and in the CSV (informational: in the means)
    flagged = [s for s in doc["steps"] if "freezing" in s["flags"]]
    assert len(flagged) == fr["n_steps_freezing"] >= 1
    for s in flagged:  # the step (previous heel strike to its own) overlaps an episode
        start_s = s["heel_strike_s"] - (s["duration_s"] or 0.0)
        assert any(
            e["start_s"] <= s["heel_strike_s"] + 0.01 and start_s <= e["end_s"] + 0.01 for e in fr["episodes"]
        )
    rows = list(csv.DictReader(io.StringIO(doc["csv"])))
    assert sum("freezing" in r["flags"].split(";") for r in rows) == len(flagged)
    assert doc["metrics"]["n_steps_by_flag"]["freezing"] == len(flagged)
    assert "freezing" not in doc["metrics"]["excluded_flags"]


def test_simulated_walking_has_no_freezing(
    api: TestClient, walk_csv: bytes, run_jobs: Callable[[], int]
) -> None:
    doc = _analysed(api, walk_csv, "walk.csv", run_jobs)
    fr = doc["freezing"]
    assert fr["n_episodes"] == 0
    assert fr["episodes"] == []
    assert fr["percent_time_frozen"] == 0.0
    assert fr["mean_duration_s"] is None
    assert fr["longest_duration_s"] is None
    assert doc["summary"]["percent_time_frozen"] == 0.0
    assert not any("freezing" in s["flags"] for s in doc["steps"])


def test_the_visits_fhir_bundle_carries_the_freezing_observations(
    api: TestClient, walk_csv: bytes, run_jobs: Callable[[], int]
) -> None:
    doc = _analysed(api, walk_csv, "walk.csv", run_jobs)
    bundle = api.get(f"/api/v1/visits/{doc['visit_id']}/fhir")
    assert bundle.status_code == 200, bundle.text
    observations = [
        e["resource"] for e in bundle.json()["entry"] if e["resource"]["resourceType"] == "Observation"
    ]
    by_code = {o["code"]["coding"][-1]["code"]: o for o in observations}
    assert by_code["freezing-of-gait-time"]["valueQuantity"] == {
        "value": 0.0, "unit": "%", "system": "http://unitsofmeasure.org", "code": "%"
    }  # fmt: skip
    assert by_code["freezing-of-gait-episodes"]["valueQuantity"]["value"] == 0
    assert "freezing-of-gait-episode-duration" not in by_code  # no episode, no duration


@pytest.fixture
def two_analysed_visits(
    api: TestClient, walk_csv: bytes, other_walk_csv: bytes, run_jobs: Callable[[], int]
) -> tuple[str, list[str]]:
    """A patient with two analysed visits (March and June); (patient id, the two analysis ids)."""
    patient_id, ids = upload_visits(
        api, [("2026-03-01T10:00:00+00:00", walk_csv), ("2026-06-01T10:00:00+00:00", other_walk_csv)]
    )
    run_jobs()
    return patient_id, ids


def test_the_time_frozen_is_a_trend_across_visits(
    api: TestClient,
    admin_api: TestClient,
    two_analysed_visits: tuple[str, list[str]],
    db_session: Session,
) -> None:
    patient_id, ids = two_analysed_visits
    # the second visit froze for 12.5 % of its recording (pinned: the simulated walk does not freeze)
    second = db_session.get(Analysis, uuid.UUID(ids[1]))
    assert second is not None
    assert second.summary is not None
    second.summary = {**second.summary, "percent_time_frozen": 12.5}
    db_session.flush()
    accept_short_walks_in_trends(admin_api)
    response = api.get(f"/api/v1/patients/{patient_id}/trends", params={"metric": "percent_time_frozen"})
    assert response.status_code == 200, response.text
    (trend,) = response.json()["metrics"]
    assert trend["metric"] == "percent_time_frozen"
    assert trend["unit"] == "% of the recording"
    (series,) = trend["series"]
    points = series["points"]
    assert [p["value"] for p in points] == [0.0, 12.5]
    assert points[1]["change"] == pytest.approx(12.5)
    assert [p["sd"] for p in points] == [None, None]  # a share of the time, not a mean over steps


def test_the_report_gives_the_time_frozen_per_visit_and_what_it_rests_on(
    api: TestClient,
    admin_api: TestClient,
    two_analysed_visits: tuple[str, list[str]],
    db_session: Session,
) -> None:
    patient_id, ids = two_analysed_visits
    # the second visit froze twice, 12.8 s (pinned: the simulated walk does not freeze)
    second = db_session.get(Analysis, uuid.UUID(ids[1]))
    assert second is not None
    assert second.metrics is not None
    assert second.metrics["freezing"]["n_episodes"] == 0  # the detector ran and found nothing
    frozen = {"percent_time_frozen": 12.5, "n_episodes": 2, "total_duration_s": 12.8}
    second.metrics = {**second.metrics, "freezing": {**second.metrics["freezing"], **frozen}}
    recording = db_session.get(Recording, second.recording_id)
    assert recording is not None
    recording_s = recording.duration_s
    db_session.flush()
    accept_short_walks_in_trends(admin_api)
    report = api.get(f"/api/v1/patients/{patient_id}/report")
    assert report.status_code == 200, report.text
    table = report.json()["tables"]["freezing"]
    assert table["columns"][3:7] == ["Time frozen (%)", "Episodes", "Time in episodes", "Recording analysed"]
    first_row, second_row = (r["cells"] for r in table["rows"])
    assert first_row[0] == "2026-03-01"
    assert first_row[3:6] == ["0.0", "0", "0.0 s"]
    assert second_row[0] == "2026-06-01"
    assert second_row[3:6] == ["12.5", "2", "12.8 s"]
    minutes, seconds = divmod(round(recording_s), 60)
    assert second_row[6] == (f"{minutes} min {seconds} s" if recording_s >= 60 else f"{recording_s:.1f} s")
    assert second_row[7].startswith("fog-")
    (analysis,) = [a for a in report.json()["trends"]["analyses"] if a["analysis_id"] == ids[1]]
    assert analysis["freezing"]["analysed_duration_s"] == pytest.approx(recording_s)
    notes = report.json()["tables"]["freezing_notes"]
    assert any("not yet validated" in n for n in notes)
    page = api.get(f"/api/v1/patients/{patient_id}/report.html").text
    assert "<h2>Freezing of gait</h2>" in page
    assert "<caption>" not in page  # the heading names each table; no second visible title
    assert "<td>12.5</td><td>2</td><td>12.8 s</td>" in page
