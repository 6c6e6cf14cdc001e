"""Uploading a Gait Up Physilog export (a zip of one CSV per sensor) through the API."""

from __future__ import annotations

import io
import zipfile

import numpy as np
from apihelpers import make_visit, upload
from fastapi.testclient import TestClient

HEADER = (
    "Gait Up - Physilog data export\r\nCreated on: YYYY-MM-DD hh:mm:ss\r\nTotal data points: {n}\r\n\r\n"
    "Time [128 hz],Gyro [128 hz],,,Accel [128 hz],,,\r\n"
    "Time,Gyro X,Gyro Y,Gyro Z,Accel X,Accel Y,Accel Z,\r\n"
    "[s],[deg/s],[deg/s],[deg/s],[g],[g],[g],\r\n"
)


def physilog_csv(seed: int, n: int = 1280, fs: float = 128.0) -> str:
    """10 s of a leg-like sensor: gravity on y (g) with a 1 Hz swing, the sagittal rate up to 150 °/s."""
    rng = np.random.default_rng(seed)
    t = np.arange(1, n + 1) / fs
    acc = np.column_stack(
        [0.2 * np.sin(2 * np.pi * t), 1.0 + 0.15 * np.cos(2 * np.pi * t), 0.03 * rng.standard_normal(n)]
    )
    gyr = np.column_stack(
        [5 * rng.standard_normal(n), 3 * rng.standard_normal(n), 150 * np.sin(2 * np.pi * t)]
    )
    rows = (
        f"{t[i]:.5f},{gyr[i, 0]:.5f},{gyr[i, 1]:.5f},{gyr[i, 2]:.5f},{acc[i, 0]:.5f},{acc[i, 1]:.5f},{acc[i, 2]:.5f},"
        for i in range(n)
    )
    return HEADER.format(n=n) + "\r\n".join(rows) + "\r\n"


def test_physilog_zip_upload_proposes_locations_from_file_names_and_flags_the_clocks(api: TestClient) -> None:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as z:
        for k, name in enumerate(("LS", "RS", "LH")):
            z.writestr(f"Sub_FZ/IMU/{name}.csv", physilog_csv(k))
    visit = make_visit(api)
    response = upload(api, visit.visit_id, buf.getvalue(), name="treadmill.zip")
    assert response.status_code == 201, response.text
    rec = response.json()["recording"]
    assert rec["format"] == "physilog"
    assert rec["sample_rate_hz"] == 128.0
    found = {s["name"]: (s["proposed_location"], s["proposed_from"]) for s in rec["sensors"]}
    assert found == {
        "left_shank": ("left_shank", "file"),
        "right_shank": ("right_shank", "file"),
        "physilog_lh": (None, None),  # no location in its name: the clinician maps it
    }
    assert any(w.startswith("sensor clocks not synchronised") for w in rec["warnings"])
    assert api.get(f"/api/v1/recordings/{rec['id']}").json() == rec


def test_physilog_upload_with_an_unknown_unit_is_refused_naming_file_and_column(api: TestClient) -> None:
    text = physilog_csv(0).replace("[deg/s],[deg/s],[deg/s]", "[deg/s],[deg/s],[rev/min]")
    visit = make_visit(api)
    response = upload(api, visit.visit_id, text.encode(), name="RS.csv")
    assert response.status_code == 422
    detail = response.text
    assert "RS.csv" in detail
    assert "Gyro Z" in detail
    assert "rev/min" in detail
    assert api.get(f"/api/v1/visits/{visit.visit_id}/recordings").json()["items"] == []
