"""A pelvis-worn sensor through the web upload path: proposed, confirmed, analysed as by ``analyze_recording``.

The reference is the runner the CLI uses (:func:`gaitlab.analyses.runner.analyze_recording`) on the same file:
the web path must give the same step lengths and name the same source of the pelvis' rotation.
"""

from __future__ import annotations

import io
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from apihelpers import make_visit, upload
from fastapi.testclient import TestClient
from scipy.spatial.transform import Rotation

from gaitcore.pipeline import AnalysisConfig
from gaitcore.simulate import SimulatedRecording, simulate, small_suite
from gaitlab.analyses.runner import BodySize, analyze_recording
from gaitlab.importers import load_bytes
from gaitlab.importers.canonical import write_canonical_csv

HEIGHT_M = 1.7  # apihelpers.make_visit's patient
PSI_AMPLITUDE_DEG = 6.0
G_MPS2 = 9.80665


def _pelvis_sensor(rec: SimulatedRecording) -> tuple[np.ndarray, np.ndarray]:
    """(acc (n, 3) m/s², gyr (n, 3) rad/s) of a sensor on the pelvis, mounted at an arbitrary angle.

    The pelvis turns about the vertical with the walk's heading plus a rotation ψ of ±6° at the stride rate
    (+ at each right heel strike: the right hip ahead), so the sensor changes the 4-sensor geometry's steps.
    """
    strikes = sorted(
        [(t, 1.0) for t in rec.heel_strikes_s["right"]] + [(t, -1.0) for t in rec.heel_strikes_s["left"]]
    )
    psi = np.radians(PSI_AMPLITUDE_DEG) * np.interp(
        rec.time_s, [t for t, _ in strikes], [s for _, s in strikes]
    )
    yaw = rec.heading_rad + psi
    up = (
        Rotation.from_euler("xyz", [100.0, -20.0, 35.0], degrees=True).as_matrix().T[:, 1]
    )  # world +Y, sensor
    n = rec.time_s.shape[0]
    acc = np.broadcast_to(G_MPS2 * up, (n, 3)).copy()
    gyr = np.gradient(yaw, 1.0 / rec.sample_rate_hz)[:, None] * up[None, :]
    return acc, gyr


@pytest.fixture(scope="module")
def pelvis_walk() -> SimulatedRecording:
    return simulate(small_suite()[0], seed=11)


def _canonical(rec: SimulatedRecording, *pelvis_names: str) -> bytes:
    acc, gyr = _pelvis_sensor(rec)
    streams = {loc: (rec.time_s, s.acc_mps2, s.gyr_radps) for loc, s in rec.sensors.items()}
    return write_canonical_csv({**streams, **{name: (rec.time_s, acc, gyr) for name in pelvis_names}})


def _reference_lengths_m(name: str, data: bytes, sensors: int = 4) -> tuple[list[float | None], str | None]:
    """Step lengths and ψ source of ``analyze_recording`` on the file as imported (the CLI's path)."""
    imported = load_bytes(name, data)
    analysis = analyze_recording(
        imported,
        BodySize(height_m=HEIGHT_M),
        AnalysisConfig(sensors=sensors, method="best"),  # type: ignore[arg-type]
    )
    return [s.length_m for s in analysis.steps], analysis.pelvis_yaw_source


def _analyse(api: TestClient, recording_id: str, run_jobs: Callable[[], int], **body: Any) -> dict[str, Any]:
    response = api.post(f"/api/v1/recordings/{recording_id}/analyses", json={"method": "best", **body})
    assert response.status_code == 202, response.text
    assert run_jobs() == 1
    doc = api.get(f"/api/v1/analyses/{response.json()['id']}/result")
    assert doc.status_code == 200, doc.text
    return doc.json()  # type: ignore[no-any-return]


def _assert_same_cm(web: list[dict[str, Any]], reference: list[float | None]) -> None:
    assert len(web) == len(reference)
    for step, ref in zip(web, reference, strict=True):
        if ref is None:
            assert step["length_m"] is None
        else:
            assert step["length_m"] == pytest.approx(ref, abs=0.001)  # 0.1 cm


def test_a_lumbar_sensor_is_proposed_confirmed_and_used_as_by_the_cli(
    api: TestClient, pelvis_walk: SimulatedRecording, run_jobs: Callable[[], int]
) -> None:
    data = _canonical(pelvis_walk, "lumbar")
    visit = make_visit(api)
    uploaded = upload(api, visit.visit_id, data, name="walk_lumbar.csv")
    assert uploaded.status_code == 201, uploaded.text
    rec = uploaded.json()["recording"]
    proposed = {s["name"]: (s["proposed_location"], s["proposed_from"]) for s in rec["sensors"]}
    assert proposed["lumbar"] == ("lumbar", "file")

    reference, source = _reference_lengths_m("walk_lumbar.csv", data)
    assert source == "lumbar"
    # The confirmed mapping as the wizard sends it: every sensor, the pelvis one included.
    mapping = {name: loc for name, (loc, _) in proposed.items()}
    doc = _analyse(api, rec["id"], run_jobs, sensors=4, mapping=mapping)
    assert doc["analysis"]["parameters"]["mapping"]["lumbar"] == "lumbar"
    assert doc["metrics"]["pelvis_rotation"]["source"] == "lumbar"
    assert doc["metrics"]["pelvis_rotation"]["amplitude_deg"] == pytest.approx(PSI_AMPLITUDE_DEG, abs=1.5)
    _assert_same_cm(doc["steps"], reference)

    # Without the pelvis sensor (mapped to null) the steps differ by more than the tolerance: the test above
    # sees whether the sensor went through.
    without = _analyse(api, rec["id"], run_jobs, sensors=4, mapping={**mapping, "lumbar": None})
    assert without["metrics"]["pelvis_rotation"]["source"] is None
    moved = [
        abs(a["length_m"] - b["length_m"])
        for a, b in zip(doc["steps"], without["steps"], strict=True)
        if a["length_m"] is not None and b["length_m"] is not None
    ]
    assert float(np.mean(moved)) > 0.005

    # The "pelvis" name (the picker's one choice for a sensor not named by a pelvis location) works alike.
    renamed = _analyse(api, rec["id"], run_jobs, sensors=4, mapping={**mapping, "lumbar": "pelvis"})
    assert renamed["metrics"]["pelvis_rotation"]["source"] == "pelvis"
    _assert_same_cm(renamed["steps"], reference)

    # The 2-sensor configuration does not use the pelvis (no hip geometry); the mapping is still accepted.
    two = _analyse(api, rec["id"], run_jobs, sensors=2, mapping=mapping)
    assert two["metrics"]["pelvis_rotation"]["source"] is None

    # The visit's FHIR bundle and the patient's report are built with the extra sensor in the mapping.
    bundle = api.get(f"/api/v1/visits/{visit.visit_id}/fhir")
    assert bundle.status_code == 200, bundle.text
    assert any(e["resource"]["resourceType"] == "Observation" for e in bundle.json()["entry"])
    assert api.get(f"/api/v1/patients/{visit.patient_id}/report").status_code == 200
    assert api.get(f"/api/v1/patients/{visit.patient_id}/report.html").status_code == 200

    # The default mapping (the upload's proposals) carries the pelvis too: a re-analysis keeps it.
    again = api.post(f"/api/v1/analyses/{doc['analysis']['id']}/reanalyze", json={"sensors": 4})
    assert again.status_code in (201, 202), again.text
    assert again.json()["parameters"]["mapping"]["lumbar"] == "lumbar"


def test_two_pelvis_sensors_are_refused_naming_them(api: TestClient, pelvis_walk: SimulatedRecording) -> None:
    data = _canonical(pelvis_walk, "lumbar", "sacrum")
    visit = make_visit(api)
    rec = upload(api, visit.visit_id, data, name="walk_two_pelvis.csv").json()["recording"]
    proposed = {s["name"]: s["proposed_location"] for s in rec["sensors"]}
    assert proposed["lumbar"] == "lumbar"
    assert proposed["sacrum"] is None  # one pelvis sensor is proposed (the first)

    response = api.post(f"/api/v1/recordings/{rec['id']}/analyses", json={"mapping": {"sacrum": "sacrum"}})
    assert response.status_code == 422
    detail = response.json()["detail"]
    assert "sensors ['lumbar', 'sacrum'] are all mapped to the pelvis" in detail

    both_pelvis = api.post(f"/api/v1/recordings/{rec['id']}/analyses", json={"mapping": {"sacrum": "pelvis"}})
    assert both_pelvis.status_code == 422
    assert "'sacrum'" in both_pelvis.json()["detail"]

    unknown = api.post(f"/api/v1/recordings/{rec['id']}/analyses", json={"mapping": {"sacrum": "chest"}})
    assert unknown.status_code == 422
    assert unknown.json()["detail"].startswith("body.mapping.sacrum: Input should be 'left_shank', ")

    # Keeping one and ignoring the other is accepted.
    ok = api.post(
        f"/api/v1/recordings/{rec['id']}/analyses",
        json={"mapping": {"lumbar": None, "sacrum": "sacrum"}, "sensors": 4},
    )
    assert ok.status_code == 202, ok.text
    assert ok.json()["parameters"]["mapping"]["sacrum"] == "sacrum"
    assert "lumbar" not in ok.json()["parameters"]["mapping"]


def _apdm_h5(rec: SimulatedRecording) -> bytes:
    """The walk as an APDM Opal .h5 (labels as Mobility Lab writes them), its pelvis sensor labelled "Lumbar"."""
    import h5py

    acc, gyr = _pelvis_sensor(rec)
    labels = {
        "left_shank": "Left Lower Leg",
        "right_shank": "Right Lower Leg",
        "left_thigh": "Left Upper Leg",
        "right_thigh": "Right Upper Leg",
    }
    streams = {
        label: (rec.sensors[loc].acc_mps2, rec.sensors[loc].gyr_radps) for loc, label in labels.items()
    }
    streams["Lumbar"] = (acc, gyr)
    buffer = io.BytesIO()
    with h5py.File(buffer, "w") as f:
        for k, (label, (a, g)) in enumerate(streams.items()):
            group = f.create_group(f"Sensors/{1000 + k}")
            group.create_group("Configuration").attrs["Label 0"] = np.bytes_(label)
            group.create_dataset("Accelerometer", data=a)
            group.create_dataset("Gyroscope", data=g)
            group.create_dataset("Time", data=(1_600_000_000_000_000 + rec.time_s * 1e6).astype(np.uint64))
    return buffer.getvalue()


def test_an_apdm_lumbar_sensor_is_proposed_and_used_as_by_the_cli(
    api: TestClient, pelvis_walk: SimulatedRecording, run_jobs: Callable[[], int]
) -> None:
    data = _apdm_h5(pelvis_walk)
    visit = make_visit(api)
    uploaded = upload(api, visit.visit_id, data, name="walk.h5")
    assert uploaded.status_code == 201, uploaded.text
    rec = uploaded.json()["recording"]
    assert rec["format"] == "apdm_h5"
    proposed = {s["name"]: (s["proposed_location"], s["device_id"]) for s in rec["sensors"]}
    assert proposed["lumbar"] == ("lumbar", "1004")
    reference, source = _reference_lengths_m("walk.h5", data)
    doc = _analyse(api, rec["id"], run_jobs, sensors=4)  # the proposals, unchanged
    assert doc["metrics"]["pelvis_rotation"]["source"] == source == "lumbar"
    _assert_same_cm(doc["steps"], reference)
    # The confirmed pelvis device is remembered like a leg device.
    registry = {s["device_id"]: s["location"] for s in api.get("/api/v1/settings/sensors").json()["items"]}
    assert registry["1004"] == "lumbar"


def test_the_pd_fog_apdm_11_sensor_file_uses_its_lumbar_sensor_as_by_the_cli(
    api: TestClient, shared_data: Path, run_jobs: Callable[[], int]
) -> None:
    path = shared_data / "pd-fog-apdm" / "pt6_visit_50_tbc_walklr_0_trial_1.csv.gz"
    if not path.is_file():
        pytest.skip(f"{path} is not available")
    data = path.read_bytes()
    visit = make_visit(api)
    uploaded = upload(api, visit.visit_id, data, name=path.name)
    assert uploaded.status_code == 201, uploaded.text
    rec = uploaded.json()["recording"]
    proposed = {s["name"]: s["proposed_location"] for s in rec["sensors"]}
    assert proposed["lumbar"] == "lumbar"
    reference, source = _reference_lengths_m(path.name, data)
    doc = _analyse(api, rec["id"], run_jobs, sensors=4)
    assert doc["metrics"]["pelvis_rotation"]["source"] == source == "lumbar"
    _assert_same_cm(doc["steps"], reference)


def _physilog_csv(time_s: np.ndarray, acc_mps2: np.ndarray, gyr_radps: np.ndarray, rate_hz: float) -> str:
    head = (
        f"Gait Up - Physilog data export\r\nTotal data points: {time_s.size}\r\n\r\n"
        f"Time [{rate_hz:g} hz],Gyro [{rate_hz:g} hz],,,Accel [{rate_hz:g} hz],,,\r\n"
        "Time,Gyro X,Gyro Y,Gyro Z,Accel X,Accel Y,Accel Z,\r\n"
        "[s],[rad/s],[rad/s],[rad/s],[m/s^2],[m/s^2],[m/s^2],\r\n"
    )
    rows = np.column_stack([time_s + 1.0 / rate_hz, gyr_radps, acc_mps2])
    body = "\r\n".join(",".join(f"{v:.6f}" for v in row) + "," for row in rows)
    return head + body + "\r\n"


def test_separate_clocks_keep_the_pelvis_sensor_out_through_the_web_path(
    api: TestClient, pelvis_walk: SimulatedRecording, run_jobs: Callable[[], int]
) -> None:
    """A Physilog export (one file per sensor, no common clock) with its sacrum sensor: proposed, mapped, and
    left out of the geometry by the core, with a warning saying why."""
    rec = pelvis_walk
    acc, gyr = _pelvis_sensor(rec)
    codes = {"left_shank": "LS", "right_shank": "RS", "left_thigh": "LT", "right_thigh": "RT"}
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as z:
        for loc, code in codes.items():
            s = rec.sensors[loc]
            z.writestr(
                f"IMU/{code}.csv", _physilog_csv(rec.time_s, s.acc_mps2, s.gyr_radps, rec.sample_rate_hz)
            )
        z.writestr("IMU/SA.csv", _physilog_csv(rec.time_s, acc, gyr, rec.sample_rate_hz))
    visit = make_visit(api)
    uploaded = upload(api, visit.visit_id, buf.getvalue(), name="walk_physilog.zip")
    assert uploaded.status_code == 201, uploaded.text
    recording = uploaded.json()["recording"]
    assert {s["name"]: s["proposed_location"] for s in recording["sensors"]}["sacrum"] == "sacrum"
    doc = _analyse(api, recording["id"], run_jobs, sensors=4)
    assert doc["analysis"]["parameters"]["mapping"]["sacrum"] == "sacrum"
    assert doc["metrics"]["pelvis_rotation"]["source"] is None
    assert any("sacrum: the pelvis sensor is not used" in w for w in doc["warnings"])


def test_the_mapping_takes_the_cores_leg_and_pelvis_locations() -> None:
    from typing import get_args

    from gaitcore.conventions import LEG_LOCATIONS, PELVIS_LOCATIONS
    from gaitlab.analyses.schemas import MappedLocation

    assert get_args(MappedLocation) == LEG_LOCATIONS + PELVIS_LOCATIONS
