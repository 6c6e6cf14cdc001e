"""`gaitlab analyze`: summary, JSON document, clear one-line errors, and real recordings."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from gaitcore.simulate import simulate, small_suite
from gaitlab.cli import main
from gaitlab.importers.canonical import simulated_canonical_csv


@pytest.fixture(scope="module")
def sim_csv(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, object]:
    rec = simulate(small_suite()[0], seed=11)
    path = tmp_path_factory.mktemp("sim") / "walk.csv"
    path.write_bytes(simulated_canonical_csv(rec))
    return path, rec


def test_analyze_writes_the_documented_json(sim_csv, tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    path, rec = sim_csv
    out = tmp_path / "result.json"
    assert main(["analyze", str(path), "--shank-m", "0.43", "--thigh-m", "0.45", "--json", str(out)]) == 0
    summary = capsys.readouterr().out
    assert "4-sensor configuration" in summary
    assert "mean step length left" in summary
    assert "freezing of gait: none detected" in summary  # a simulated walk does not freeze
    doc = json.loads(out.read_text())
    assert doc["metrics"]["freezing"]["n_episodes"] == 0
    assert set(doc) >= {"version", "config", "steps", "segments", "metrics"}
    assert doc["config"] == {"sensors": 4, "thigh": None, "method": "best"}
    assert abs(len(doc["steps"]) - len(rec.steps.side)) <= 1
    step = doc["steps"][1]
    assert set(step) == {"side", "heel_strike_s", "length_m", "duration_s", "stride_m", "flags"}
    assert step["side"] in ("left", "right")
    shank = doc["segments"]["left_shank"]
    assert len(shank["time_s"]) == len(shank["tilt_deg"]) == rec.time_s.size
    assert set(shank["bias"]) >= {"acc_x_mps2", "acc_y_mps2", "gyr_z_dps"}
    # Unflagged step lengths are the simulator's, within a few centimetres.
    lengths = [s["length_m"] for s in doc["steps"] if not s["flags"]]
    assert lengths
    assert abs(float(np.median(lengths)) - float(np.median(rec.steps.length_m[1:-1]))) < 0.06


def test_two_and_three_sensor_configurations_use_only_what_they_need(sim_csv, tmp_path) -> None:  # type: ignore[no-untyped-def]
    path, _ = sim_csv
    for args, expected in (
        (["--config", "2"], (2, None)),
        (["--config", "3", "--thigh", "right"], (3, "right")),
    ):
        out = tmp_path / "r.json"
        assert main(["analyze", str(path), *args, "--height-m", "1.75", "--json", str(out)]) == 0
        doc = json.loads(out.read_text())
        assert (doc["config"]["sensors"], doc["config"]["thigh"]) == expected
        if expected[0] == 3:
            assert doc["segments"]["left_thigh"]["predicted"] is True


def test_bad_input_is_one_clear_line_without_traceback(tmp_path: Path) -> None:
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    shanks_only = tmp_path / "shanks.csv"
    shanks_only.write_text(
        "location,time_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_dps,gyr_y_dps,gyr_z_dps\n"
        + "".join(
            f"left_shank,{i / 100:.2f},0,9.81,0,0,0,0\nright_shank,{i / 100:.2f},0,9.81,0,0,0,0\n"
            for i in range(500)
        )
    )
    cases = [
        ([str(tmp_path / "missing.csv")], "no such file"),
        ([str(empty)], "empty.csv"),
        ([str(shanks_only), "--config", "4"], "'left_thigh' is missing"),
    ]
    for argv, expected in cases:
        proc = subprocess.run(
            [sys.executable, "-m", "gaitlab.cli", "analyze", *argv],
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert proc.returncode == 2, proc.stderr
        assert "Traceback" not in proc.stderr
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1, proc.stderr
        assert expected in lines[0]


REAL_FILES = [
    *(f"pd-fog-apdm/{n}" for n in (
        "pt5_visit_27.1_tbc_walklr_1_trial_1.csv.gz", "pt6_visit_27_tbc_walklr_1_trial_1.csv.gz",
        "pt6_visit_50_tbc_walklr_0_trial_1.csv.gz", "pt7_visit_0_tbc_walklr_1_trial_2.csv.gz",
    )),
    *(f"hugadb/HuGaDB_v1_walking_{n}.txt" for n in ("01_00", "03_00", "05_00", "06_00", "08_02-Test", "10_00-Test", "11_03-Test")),
]  # fmt: skip


# Step counts by eye (tests/core/real_step_counts.json): every file within 10 % (or the counter's own
# uncertainty, when larger). pt5 (a very slow PD shuffler with long freezing) was the last one outside: its
# right shank's short swings sweep 9–11°, under the detector's former 12° minimum (22 found against 31
# counted); at 8° it finds 28.


@pytest.mark.shared_data
@pytest.mark.parametrize("name", REAL_FILES)
def test_real_recordings_analyse_and_count_steps_like_a_person(
    shared_data: Path, name: str, tmp_path: Path
) -> None:
    out = tmp_path / "r.json"
    assert main(["analyze", str(shared_data / name), "--height-m", "1.70", "--json", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["config"]["sensors"] == 4
    counts = _hand_counts()[Path(name).name]
    for side in ("left", "right"):
        found = sum(1 for s in doc["steps"] if s["side"] == side)
        expected = counts[side]
        tolerance = max(0.1 * expected, counts[f"uncertain_{side}"])
        assert abs(found - expected) <= tolerance, f"{side}: found {found} steps, counted {expected} by hand"


def _hand_counts() -> dict[str, dict[str, int]]:
    path = Path(__file__).resolve().parents[1] / "core" / "real_step_counts.json"
    data = json.loads(path.read_text())
    return {k: v for k, v in data.items() if isinstance(v, dict)}


def _metabase_zip(path: Path) -> dict[str, str]:
    """A simulated walk exported as MetaBase files (one device per leg location), zipped; returns MAC → location."""
    import zipfile

    rec = simulate(small_suite()[0], seed=4)
    macs = {"left_shank": "EB942CED9472", "right_shank": "F1E55E2FE95F", "left_thigh": "C0FFEE000001", "right_thigh": "C0FFEE000002"}  # fmt: skip
    epoch0_ms = 1_635_455_919_911
    with zipfile.ZipFile(path, "w") as zf:
        for loc, mac in macs.items():
            s = rec.sensors[loc]
            for kind, unit, values in (
                ("Accelerometer", "g", s.acc_mps2 / 9.80665),
                ("Gyroscope", "deg/s", np.degrees(s.gyr_radps)),
            ):
                lines = [
                    f"epoch (ms),time (-13:00),elapsed (s),x-axis ({unit}),y-axis ({unit}),z-axis ({unit})"
                ]
                # The gyroscope stream starts 30 ms later than the accelerometer's (a trap of real exports).
                shift = 3 if kind == "Gyroscope" else 0
                for i in range(shift, rec.time_s.size):
                    t_ms = epoch0_ms + round(rec.time_s[i] * 1000)
                    lines.append(
                        f"{t_ms},2021-10-29T10:18:39.911,{rec.time_s[i]:.3f},{values[i, 0]:.5f},{values[i, 1]:.5f},{values[i, 2]:.5f}"
                    )
                zf.writestr(
                    f"1_MetaWear_2021-10-29T10.18.39.911_{mac}_{kind}_100.000Hz_1.5.1.csv",
                    "\n".join(lines) + "\n",
                )
    return {":".join(mac[i : i + 2] for i in range(0, 12, 2)): loc for loc, mac in macs.items()}


def test_metabase_zip_with_device_mapping(tmp_path: Path) -> None:
    archive = tmp_path / "session.zip"
    mapping = _metabase_zip(archive)
    out = tmp_path / "r.json"
    args = ["analyze", str(archive), "--height-m", "1.75", "--json", str(out)]
    for mac, loc in mapping.items():
        args += ["--map", f"{mac}={loc}"]
    assert main(args) == 0
    doc = json.loads(out.read_text())
    assert doc["config"]["sensors"] == 4
    assert len(doc["steps"]) >= 8
    # Without the mapping the devices are not on any leg location: a clear error, exit code 2.
    proc = subprocess.run(
        [sys.executable, "-m", "gaitlab.cli", "analyze", str(archive)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    assert "no leg sensors" in proc.stderr
    assert "device_" in proc.stderr


def test_console_script_writes_everything_before_its_fast_exit(sim_csv, tmp_path) -> None:  # type: ignore[no-untyped-def]
    """The console script ends a finished analysis with os._exit (no interpreter teardown): the summary on a
    pipe and the JSON file must be complete, and the exit code 0; a failure still exits normally with 2."""
    path, _ = sim_csv
    out = tmp_path / "result.json"
    proc = subprocess.run(
        [sys.executable, "-m", "gaitlab.cli", "analyze", str(path), "--height-m", "1.75", "--json", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    assert "mean step length right" in proc.stdout
    assert proc.stdout.rstrip().splitlines()[-1].startswith(("flags", "warning"))
    assert json.loads(out.read_text())["steps"]
    bad = subprocess.run(
        [sys.executable, "-m", "gaitlab.cli", "analyze", str(tmp_path / "missing.csv")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert bad.returncode == 2


def test_analyze_pauses_the_garbage_collector_only_while_it_runs(sim_csv, tmp_path) -> None:  # type: ignore[no-untyped-def]
    import gc

    path, _ = sim_csv
    assert gc.isenabled()
    assert main(["analyze", str(path), "--json", str(tmp_path / "r.json")]) == 0
    assert gc.isenabled()
    assert main(["analyze", str(tmp_path / "missing.csv")]) == 2  # also after a failure
    assert gc.isenabled()


def test_a_lumbar_sensor_passes_through_and_the_document_names_the_source(sim_csv, tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    """A recording with a lumbar sensor: the runner passes it to the analysis, the summary and the document's
    ``metrics.pelvis_rotation`` name it; the simulator's pelvis does not turn within a stride (its heading
    only, at any mounting), so the steps move by < 1 mm."""
    from scipy.spatial.transform import Rotation

    from gaitlab.importers.canonical import write_canonical_csv

    path, rec = sim_csv
    h = rec.heading_rad
    M = Rotation.from_euler("xyz", [100.0, -20.0, 35.0], degrees=True).as_matrix()  # sensor → world at h = 0
    n = h.shape[0]
    # world: X forward, Y up, Z right; the sensor at rest reads +G up, and the heading's rate about +Y
    acc = np.broadcast_to(9.80665 * M.T[:, 1], (n, 3)) + 0.05
    gyr = np.gradient(h, 1.0 / rec.sample_rate_hz)[:, None] * M.T[:, 1][None, :] + 0.01
    streams = {loc: (s.time_s, s.acc_mps2, s.gyr_radps) for loc, s in rec.sensors.items()}
    with_lumbar = tmp_path / "walk_lumbar.csv"
    with_lumbar.write_bytes(write_canonical_csv({**streams, "lumbar": (rec.time_s, acc, gyr)}))
    docs = {}
    for name, source in (("plain", path), ("lumbar", with_lumbar)):
        out = tmp_path / f"{name}.json"
        assert main(["analyze", str(source), "--height-m", "1.75", "--json", str(out)]) == 0
        docs[name] = (json.loads(out.read_text()), capsys.readouterr().out)
    (plain, plain_out), (lumbar, lumbar_out) = docs["plain"], docs["lumbar"]
    assert plain["metrics"]["pelvis_rotation"]["source"] is None
    assert "pelvis rotation" not in plain_out
    assert lumbar["metrics"]["pelvis_rotation"]["source"] == "lumbar"
    assert "pelvis rotation in the leg geometry: from the lumbar sensor" in lumbar_out
    assert len(plain["steps"]) == len(lumbar["steps"])
    for a, b in zip(plain["steps"], lumbar["steps"], strict=True):
        if not a["flags"] and a["length_m"] is not None:
            assert abs(a["length_m"] - b["length_m"]) < 0.001

    # A recording whose sensors say they have no common clock (TRIPOD's Physilog files): the runner analyses it
    # with separate clocks, and the pelvis sensor is not used.
    import dataclasses

    from gaitcore.pipeline import AnalysisConfig
    from gaitlab.analyses.runner import BodySize, analyze_recording
    from gaitlab.importers import load_recording

    recording = dataclasses.replace(load_recording([with_lumbar]), shared_clock=False)
    analysis = analyze_recording(recording, BodySize(height_m=1.75), AnalysisConfig())
    assert analysis.pelvis_yaw_source is None
    assert any("lumbar: the pelvis sensor is not used" in w for w in analysis.warnings)


def test_the_documents_pelvis_amplitude_is_over_walking_outside_turns() -> None:
    """``metrics.pelvis_rotation.amplitude_deg`` is ψ's half 5–95 % range over the steps' samples outside turns:
    a ψ of ±5° within the steps and 30° while standing or turning reads 5°, not 30°."""
    import math
    from dataclasses import replace

    from gaitcore.anthropometry import segment_lengths_from_height
    from gaitcore.pipeline import SensorInput, analyze_session
    from gaitcore.simulate import GaitScenario
    from gaitlab.analyses.document import pelvis_rotation_document

    rec = simulate(GaitScenario(name="turns", kind="turns"), seed=5)
    legs = {loc: SensorInput(s.acc_mps2, s.gyr_radps, s.clipped) for loc, s in rec.sensors.items()}
    an = analyze_session(rec.time_s, rec.sample_rate_hz, legs, segment_lengths_from_height(1.75))
    n = rec.time_s.shape[0]
    walking = np.zeros(n, dtype=bool)
    for st in an.steps:
        if st.start_idx >= 0:
            walking[st.start_idx : st.heel_strike_idx + 1] = True
    walking &= ~an.turning
    assert walking.sum() > 0.3 * n
    assert (~walking).sum() > 0.1 * n
    psi = np.where(walking, math.radians(5.0) * np.sin(2 * np.pi * rec.time_s / 1.1), math.radians(30.0))
    doc = pelvis_rotation_document(replace(an, pelvis_yaw_rad=psi, pelvis_yaw_source="sacrum"))
    assert doc["source"] == "sacrum"
    assert doc["amplitude_deg"] == pytest.approx(5.0 * math.sin(math.radians(0.9 * 90.0)), abs=0.2)
    assert pelvis_rotation_document(replace(an, pelvis_yaw_rad=None))["amplitude_deg"] is None
