"""MetaBase, APDM h5, wide CSV and HuGaDB importers (synthetic files in tmp_path) and the real shared files."""

from __future__ import annotations

import gzip
from pathlib import Path

import h5py
import numpy as np
import pytest

from conftest import walking_like
from gaitlab.importers import (
    PD_FOG_APDM_MAPPING,
    ColumnMapping,
    ColumnSpec,
    RecordingImportError,
    load_recording,
)
from gaitlab.importers.apdm import label_to_location

MAC = "EB942CED9472"


def _metabase(
    tmp_path: Path, mac: str = MAC, old: bool = False, gyr_start_ms: int = 9, session: str = "1"
) -> list[Path]:
    fs, n = 100.0, 800
    _t, acc, gyr = walking_like(n, fs)
    ep = "epoc (ms)" if old else "epoch (ms)"
    tm = "timestamp (-0700)" if old else "time (-13:00)"
    out = []
    for kind, unit, vals, start, rows in (
        ("Accelerometer", "g", acc / 9.80665, 0, n),
        ("Gyroscope", "deg/s", gyr, gyr_start_ms, n - 7),
    ):
        name = f"{session}_MetaWear_2021-10-29T10.18.39.911_{mac}_{kind}_100.000Hz_1.5.1.csv"
        lines = [f"{ep},{tm},elapsed (s),x-axis ({unit}),y-axis ({unit}),z-axis ({unit})"]
        for i in range(rows):
            e = 1635517120000 + start + 10 * i
            lines.append(
                f"{e},2021-10-29T10:18:40.000,{i / fs:.3f},{vals[i, 0]:.4f},{vals[i, 1]:.4f},{vals[i, 2]:.4f}"
            )
        p = tmp_path / name
        p.write_text("\n".join(lines) + "\n")
        out.append(p)
    return out


def test_metabase_pairs_and_maps(tmp_path: Path) -> None:
    files = _metabase(tmp_path)
    rec = load_recording(files, mac_map={"eb:94:2c:ed:94:72": "left_shank"})
    assert rec.format == "metabase"
    assert set(rec.sensors) == {"left_shank"}
    assert rec.device_ids["left_shank"] == "EB:94:2C:ED:94:72"
    s = rec.sensors["left_shank"]
    # aligned on epoch: the gyro started 9 ms later, the grid starts where both exist
    assert s.time_s[0] == pytest.approx(1635517120.009)
    assert np.median(np.linalg.norm(s.acc_mps2, axis=1)) == pytest.approx(9.9, abs=0.5)


def test_metabase_old_spelling_and_unmapped(tmp_path: Path) -> None:
    rec = load_recording([tmp_path], mac_map=None) if _metabase(tmp_path, old=True) else None
    assert rec is not None
    assert set(rec.sensors) == {f"device_{MAC}"}
    assert any("device EB:94:2C:ED:94:72 is not mapped to a location" in w for w in rec.warnings)


def test_metabase_missing_gyro(tmp_path: Path) -> None:
    files = _metabase(tmp_path)
    with pytest.raises(
        RecordingImportError,
        match=r"device EB:94:2C:ED:94:72: Accelerometer file .* without a matching Gyroscope file",
    ):
        load_recording(files[:1])


def test_metabase_mismatched_sessions(tmp_path: Path) -> None:
    a = _metabase(tmp_path / "a" if (tmp_path / "a").mkdir() is None else tmp_path)[0]
    g = _metabase(tmp_path / "b" if (tmp_path / "b").mkdir() is None else tmp_path, session="7")[1]
    with pytest.raises(
        RecordingImportError, match=r"mismatched accelerometer/gyroscope files: .* session '1'"
    ):
        load_recording([a, g])


def test_metabase_non_overlapping_epochs(tmp_path: Path) -> None:
    files = _metabase(tmp_path, gyr_start_ms=3_600_000)
    with pytest.raises(
        RecordingImportError,
        match=r"mismatched accelerometer/gyroscope files: their epoch ranges overlap by 0.0 s",
    ):
        load_recording(files)


def _h5(path: Path, labels: dict[str, str], n: int = 1280, fs: float = 128.0) -> Path:
    with h5py.File(path, "w") as f:
        for k, (sid, label) in enumerate(labels.items()):
            t, acc, gyr = walking_like(n, fs, k)
            g = f.create_group(f"Sensors/{sid}")
            g.create_dataset("Accelerometer", data=acc)
            g.create_dataset("Gyroscope", data=np.radians(gyr))
            g.create_dataset("Time", data=(1_600_000_000_000_000 + t * 1e6).astype(np.uint64))
            c = g.create_group("Configuration")
            c.attrs["Label 0"] = np.bytes_(label)
    return path


def test_apdm_h5(tmp_path: Path) -> None:
    p = _h5(tmp_path / "trial.h5", {"1234": "Left Lower Leg", "5678": "Right Upper Leg", "9": "Lumbar"})
    rec = load_recording([p])
    assert rec.format == "apdm_h5"
    assert set(rec.sensors) == {"left_shank", "right_thigh", "lumbar"}
    assert rec.device_ids["left_shank"] == "1234"
    assert rec.sample_rate_hz == 128.0


def test_apdm_labels() -> None:
    assert label_to_location("Left Lower Leg") == "left_shank"
    assert label_to_location("Right Upper Leg") == "right_thigh"
    assert label_to_location("Left Foot") == "left_foot"
    assert label_to_location("Sternum") == "sternum"


def test_apdm_missing_dataset(tmp_path: Path) -> None:
    p = tmp_path / "bad.h5"
    with h5py.File(p, "w") as f:
        f.create_group("Sensors/1").create_dataset("Time", data=np.arange(10))
    with pytest.raises(RecordingImportError, match=r"bad.h5: Sensors/1 lacks Accelerometer, Gyroscope"):
        load_recording([p])


def _wide(path: Path, n: int = 700, fs: float = 128.0) -> Path:
    t, acc, gyr = walking_like(n, fs)
    cols = ["subject_ID", "time"]
    locs = (
        "chest",
        "lumbar",
        "ankle_l",
        "ankle_r",
        "foot_l",
        "foot_r",
        "head",
        "thigh_l",
        "thigh_r",
        "wrist_l",
        "wrist_r",
    )
    for loc in locs:
        cols += [f"imu_{loc}_{q}{a}" for q in "ag" for a in "xyz"]
    cols.append("freeze_label")
    lines = [",".join(cols)]
    for i in range(n):
        row = ["5", f"{263.305 + t[i]:.3f}"]
        for k, _ in enumerate(locs):
            row += [f"{v:.5f}" for v in acc[i] + 0.01 * k] + [f"{v:.5f}" for v in np.radians(gyr[i])]
        row.append("0")
        lines.append(",".join(row))
    path.write_bytes(gzip.compress(("\n".join(lines) + "\n").encode()))
    return path


def test_wide_pd_fog_builtin(tmp_path: Path) -> None:
    rec = load_recording([_wide(tmp_path / "pt.csv.gz")])
    assert rec.format == "wide_csv"
    assert {"left_shank", "right_shank", "left_thigh", "right_thigh", "left_foot"} <= set(rec.sensors)
    assert rec.sample_rate_hz == 128.0  # 3-decimal timestamps (7/8 ms steps) still give 128 Hz


def test_column_mapping_dict_roundtrip() -> None:
    d = PD_FOG_APDM_MAPPING.to_dict()
    assert ColumnMapping.from_dict(d) == PD_FOG_APDM_MAPPING
    with pytest.raises(RecordingImportError, match="column mapping: missing or malformed entry"):
        ColumnMapping.from_dict({"name": "x"})


def test_column_mapping_custom_and_missing_column(tmp_path: Path) -> None:
    cols = tuple(
        ColumnSpec(
            f"imu_ankle_l_{q}{a}",
            "left_shank",
            "acc" if q == "a" else "gyr",
            a,
            "mps2" if q == "a" else "radps",
        )
        for q in "ag"
        for a in "xyz"
    )
    m = ColumnMapping("mine", "time", cols)
    rec = load_recording([_wide(tmp_path / "x.csv.gz")], column_mapping=m)
    assert set(rec.sensors) == {"left_shank"}
    m2 = ColumnMapping("mine", "time", (*cols[:5], ColumnSpec("nope", "left_shank", "gyr", "z", "radps")))
    with pytest.raises(
        RecordingImportError,
        match=r"x.csv.gz: line 1: column\(s\) 'nope' of mapping 'mine' not in the header",
    ):
        load_recording([tmp_path / "x.csv.gz"], column_mapping=m2)
    with pytest.raises(RecordingImportError, match="location left_shank lacks gyr_z"):
        ColumnMapping("bad", "time", cols[:5])


def _hugadb(path: Path, n: int = 600) -> Path:
    rng = np.random.default_rng(1)
    lines = [
        "#Activity\twalking ",
        "#ActivityID\t1 ",
        "#Date 2016-10-20-15-35",
        "\t".join(f"c{i}" for i in range(39)),
    ]
    t = np.arange(n) / 58.0
    for i in range(n):
        row = []
        for _ in range(6):
            row += [int(16384 * 0.3 * np.sin(t[i])), 16384, int(1000 * rng.standard_normal())]
            row += [
                int(300 * rng.standard_normal()),
                int(300 * rng.standard_normal()),
                int(3000 * np.sin(6 * t[i])),
            ]
        row += [120, 130, 1]
        lines.append("\t".join(str(min(max(v, -32768), 32767)) for v in row))
    path.write_text("\n".join(lines) + "\n")
    return path


def test_hugadb(tmp_path: Path) -> None:
    rec = load_recording([_hugadb(tmp_path / "HuGaDB_v1_walking_99_00.txt")])
    assert rec.format == "hugadb"
    assert rec.sample_rate_hz == 58.0
    assert any("sample rate ASSUMED" in w for w in rec.warnings)
    s = rec.sensors["right_shank"]
    assert np.median(s.acc_mps2[:, 1]) == pytest.approx(9.80665, rel=1e-3)


def test_hugadb_bad_value(tmp_path: Path) -> None:
    p = _hugadb(tmp_path / "h.txt")
    lines = p.read_text().splitlines()
    lines[10] = lines[10].replace("\t", "\tx", 1)
    p.write_text("\n".join(lines))
    with pytest.raises(RecordingImportError, match=r"h.txt: line 11, column 'c1': 'x.*' is not a number"):
        load_recording([p])


# --- real files -------------------------------------------------------------------------------


@pytest.mark.shared_data
def test_real_hugadb(shared_data: Path) -> None:
    for f in sorted((shared_data / "hugadb").glob("*.txt")):
        rec = load_recording([f])
        assert {"left_shank", "right_shank", "left_thigh", "right_thigh"} <= set(rec.sensors)
        assert rec.sensors["left_shank"].n_samples > 1000
        assert any("saturates" in w for w in rec.all_warnings)  # ±2 g clipping is flagged


@pytest.mark.shared_data
def test_real_pd_fog(shared_data: Path) -> None:
    six = {"chest", "lumbar", "left_shank", "right_shank", "left_foot", "right_foot"}
    eleven = six | {"head", "left_thigh", "right_thigh", "left_wrist", "right_wrist"}
    seen: dict[str, int] = {}
    for f in sorted((shared_data / "pd-fog-apdm").glob("*.csv.gz")):
        rec = load_recording([f])  # the 6-sensor trials too: the mapping's other sensors are optional
        assert rec.sample_rate_hz == 128.0
        assert set(rec.sensors) in (six, eleven), f.name
        assert rec.sensors["right_shank"].n_samples > 3000
        seen[f.name] = len(rec.sensors)
    assert sorted(seen.values()).count(6) == 11
    assert sorted(seen.values()).count(11) == 4
    dup = load_recording([shared_data / "pd-fog-apdm" / "pt6_visit_50_tbc_walklr_0_trial_1.csv.gz"])
    assert any("left_shank and left_foot carry identical accelerometer data" in w for w in dup.warnings)


def test_wide_mapping_leaves_out_an_optional_location_absent_as_a_whole(tmp_path: Path) -> None:
    cols = ["time"] + [f"imu_ankle_{s}_{q}{a}" for s in "lr" for q in "ag" for a in "xyz"]
    still = ["-9.8", "0.1", "0.2", "0.01", "0.02", "0.03"]  # one side at rest: gravity on x (m/s², rad/s)
    rows = [",".join([f"{i / 100:.2f}"] + still * 2) for i in range(300)]
    p = tmp_path / "ankles.csv"
    p.write_text(",".join(cols) + "\n" + "\n".join(rows) + "\n")
    rec = load_recording([p])
    assert set(rec.sensors) == {"left_shank", "right_shank"}
    # one thigh column present without the others: the file is refused, naming what is missing
    p2 = tmp_path / "half.csv"
    p2.write_text(",".join([*cols, "imu_thigh_l_ax"]) + "\n" + "\n".join(r + ",1.0" for r in rows) + "\n")
    with pytest.raises(RecordingImportError, match=r"half.csv: line 1: column\(s\) 'imu_thigh_l_ay'"):
        load_recording([p2])
    # a required location (the shanks) may not be absent
    p3 = tmp_path / "noankle.csv"
    p3.write_text("time,imu_ankle_l_ax\n0.0,1.0\n")
    with pytest.raises(RecordingImportError, match=r"noankle.csv: line 1: column\(s\) 'imu_ankle_l_ay'"):
        load_recording([p3])


def test_a_mapping_round_trips_its_optional_locations() -> None:
    d = PD_FOG_APDM_MAPPING.to_dict()
    assert "left_thigh" in d["optional_locations"]
    assert "left_shank" not in d["optional_locations"]
    assert ColumnMapping.from_dict(d) == PD_FOG_APDM_MAPPING
    with pytest.raises(RecordingImportError, match="optional location"):
        ColumnMapping.from_dict({**d, "optional_locations": ["nowhere"]})


@pytest.mark.shared_data
def test_real_metabase(shared_data: Path) -> None:
    rec = load_recording([shared_data / "metabase" / "fw1.5.0_sample"], mac_map={"F1:E5:5E:2F:E9:5F": "head"})
    assert rec.sample_rate_hz == 100.0
    assert set(rec.sensors) == {"head"}
    old = load_recording([shared_data / "metabase" / "fw1.4.5_sample"])
    assert set(old.sensors) == {"device_F1E55E2FE95F"}
    one = load_recording(sorted((shared_data / "metabase").glob("1_*.csv")), mac_map={MAC: "head"})
    assert any("ignored" in w and "Magnetometer" in w for w in one.warnings)
    with pytest.raises(RecordingImportError, match="2 Accelerometer files"):
        load_recording([shared_data / "metabase"])


def test_metabase_devices_from_different_days_are_refused_with_dates_and_times(tmp_path: Path) -> None:
    """Issue 23 item 13: two devices whose clocks do not overlap: the error gives each one's dates and times
    (UTC), not epoch seconds in scientific notation."""
    first = _metabase(tmp_path)
    second = _metabase(tmp_path, mac="C81F3D2E1A07")
    for path in second:  # the second device recorded a day later (its epoch column + 86 400 000 ms)
        lines = path.read_text().splitlines()
        shifted = [lines[0]] + [
            f"{int(ln.split(',', 1)[0]) + 86_400_000},{ln.split(',', 1)[1]}" for ln in lines[1:]
        ]
        path.write_text("\n".join(shifted) + "\n")
    with pytest.raises(RecordingImportError) as refused:
        load_recording(first + second)
    message = str(refused.value)
    assert "device_EB942CED9472: 2021-10-29 14:18:40.010 UTC to 2021-10-29 14:18:47.920 UTC" in message
    assert "device_C81F3D2E1A07: 2021-10-30 14:18:40.010 UTC to 2021-10-30 14:18:47.920 UTC" in message
    assert "e+09" not in message
    assert "are these files from the same recording?" in message


@pytest.mark.shared_data
def test_real_metabase_devices_from_different_days(shared_data: Path) -> None:
    files = sorted((shared_data / "metabase" / "fw1.4.5_sample").glob("*.csv")) + sorted(
        p
        for p in (shared_data / "metabase").glob("1_*.csv")
        if "Accelerometer" in p.name or "Gyroscope" in p.name
    )
    with pytest.raises(RecordingImportError, match=r"2019-09-14 \d\d:\d\d:\d\d\.\d{3} UTC") as refused:
        load_recording(files)
    assert "2021-10-29" in str(refused.value)
    assert "e+09" not in str(refused.value)
