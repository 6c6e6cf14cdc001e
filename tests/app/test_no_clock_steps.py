"""A 2-sensor analysis without a common clock, from the upload to the API (review 4 item 9): each step's
measured stride (``stride_m``) is stored and served in ``/result`` and the steps CSV, its heel-to-heel length
and its duration are null (the two heel strikes are on two clocks).

The file is the synthetic Physilog export of ``test_pelvis_upload`` (one file per sensor: no common clock).
References: the runner the CLI uses (:func:`analyze_recording`) on the same file, to 1 mm, and the simulator's
truth (the striking heel's advance since the same foot's previous strike).
"""

from __future__ import annotations

import csv
import io
import zipfile
from collections.abc import Callable

import numpy as np
import pytest
from apihelpers import make_visit, upload
from fastapi.testclient import TestClient
from test_pelvis_upload import HEIGHT_M, _physilog_csv

from gaitcore.pipeline import AnalysisConfig
from gaitcore.simulate import SimulatedRecording, simulate, small_suite
from gaitlab.analyses.runner import BodySize, analyze_recording
from gaitlab.importers import load_bytes


@pytest.fixture(scope="module")
def walk() -> SimulatedRecording:
    return simulate(small_suite()[0], seed=11)


def _physilog_zip(rec: SimulatedRecording) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as z:
        for loc, code in {"left_shank": "LS", "right_shank": "RS"}.items():
            s = rec.sensors[loc]
            z.writestr(
                f"IMU/{code}.csv", _physilog_csv(rec.time_s, s.acc_mps2, s.gyr_radps, rec.sample_rate_hz)
            )
    return buf.getvalue()


def _truth_stride_m(rec: SimulatedRecording, side: str, heel_strike_s: float) -> float | None:
    """The striking heel's advance along the path since the same foot's previous strike (None: no match)."""
    truth = rec.steps
    same = np.flatnonzero(truth.side == side)
    k = same[np.argmin(np.abs(truth.heel_strike_s[same] - heel_strike_s))]
    if abs(truth.heel_strike_s[k] - heel_strike_s) > 0.1 or k == same[0]:
        return None
    before = same[same < k][-1]
    return float(truth.heel_x_m[k] - truth.heel_x_m[before])


def test_a_two_sensor_walk_without_a_common_clock_serves_strides_not_steps(
    api: TestClient, walk: SimulatedRecording, run_jobs: Callable[[], int]
) -> None:
    data = _physilog_zip(walk)
    visit = make_visit(api)
    uploaded = upload(api, visit.visit_id, data, name="walk_physilog.zip")
    assert uploaded.status_code == 201, uploaded.text
    recording = uploaded.json()["recording"]
    started = api.post(
        f"/api/v1/recordings/{recording['id']}/analyses", json={"method": "best", "sensors": 2}
    )
    assert started.status_code == 202, started.text
    assert run_jobs() == 1
    analysis_id = started.json()["id"]
    response = api.get(f"/api/v1/analyses/{analysis_id}/result")
    assert response.status_code == 200, response.text
    doc = response.json()
    steps = doc["steps"]
    assert len(steps) >= 10
    assert doc["metrics"]["clocks"]["verdict"] == "separate"
    assert all("unsynchronised" in s["flags"] for s in steps)
    assert all(s["length_m"] is None and s["duration_s"] is None for s in steps)
    measured = [s for s in steps if s["stride_m"] is not None]
    assert len(measured) >= len(steps) - 4  # each foot's first strike has no stride before it

    # the CLI's runner on the same file, to 1 mm
    reference = analyze_recording(
        load_bytes("walk_physilog.zip", data),
        BodySize(height_m=HEIGHT_M),
        AnalysisConfig(sensors=2, method="best"),
    )
    assert [s["heel_strike_s"] for s in steps] == pytest.approx(
        [s.heel_strike_s for s in reference.steps], abs=1e-3
    )
    for served, ref in zip(steps, reference.steps, strict=True):
        if ref.stride_m is None or not np.isfinite(ref.stride_m):
            assert served["stride_m"] is None
        else:
            assert served["stride_m"] == pytest.approx(ref.stride_m, abs=0.001)

    # the simulator's truth: mean stride within 5 %, each stride within 15 cm
    pairs = [(s["stride_m"], _truth_stride_m(walk, s["side"], s["heel_strike_s"])) for s in measured]
    pairs = [(m, t) for m, t in pairs if t is not None and t > 0.5]
    assert len(pairs) >= 8
    served_m, truth_m = np.array(pairs).T
    assert abs(served_m.mean() / truth_m.mean() - 1) < 0.05
    assert np.max(np.abs(served_m - truth_m)) < 0.15

    csv_response = api.get(f"/api/v1/analyses/{analysis_id}/steps.csv")
    assert csv_response.status_code == 200
    rows = list(csv.DictReader(io.StringIO(csv_response.text)))
    assert len(rows) == len(steps)
    for row, served in zip(rows, steps, strict=True):
        assert (row["length_m"], row["duration_s"]) == ("", "")
        if served["stride_m"] is None:
            assert row["stride_m"] == ""
        else:
            assert float(row["stride_m"]) == pytest.approx(served["stride_m"], abs=5e-5)  # 4 decimals
