"""Gait Up Physilog CSV import: header variants, units, gzip, file-name locations, unsynchronised clocks."""

from __future__ import annotations

import contextlib
import gzip
import io
import zipfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import walking_like
from gaitlab.importers import RecordingImportError, load_bytes, load_recording
from gaitlab.importers.model import CLOCKS_NOT_SYNCHRONISED
from gaitlab.importers.physilog import fallback_location, location_from_filename

TITLE = ["Gait Up - Physilog data export", "Created on: YYYY-MM-DD hh:mm:ss"]
GROUPS = "Time [128 hz],Gyro [128 hz],,,Accel [128 hz],,,Baro [1 hz],,Event [128 hz],Quaternion [128 hz],,,,"
NAMES = "Time,Gyro X,Gyro Y,Gyro Z,Accel X,Accel Y,Accel Z,Pressure,Temperature,Quat W,Quat X,Quat Y,Quat Z,"
UNITS = "[s],[deg/s],[deg/s],[deg/s],[g],[g],[g],[mBar],[degree C],[],[],[],[],"
G = 9.80665


def physilog_text(
    n: int = 640,
    fs: float = 128.0,
    seed: int = 0,
    *,
    title: bool = True,
    groups: bool = True,
    names: str = NAMES,
    units: str | None = UNITS,
    declared_rows: int | None = None,
    t0_s: float = 1.0 / 128.0,
) -> str:
    """A Physilog export as the software writes it: gyro in °/s, accelerometer in g, baro on row 1 only."""
    t, acc, gyr = walking_like(n, fs, seed)
    lines = list(TITLE) if title else []
    if title:
        lines.append(f"Total data points: {n if declared_rows is None else declared_rows}")
        lines.append("")
    if groups:
        lines.append(GROUPS)
    lines.append(names)
    if units is not None:
        lines.append(units)
    for i in range(n):
        baro = "1023.166,25.7" if i == 0 else ","
        a = acc[i] / G
        lines.append(
            f"{t[i] + t0_s:.5f},{gyr[i, 0]:.5f},{gyr[i, 1]:.5f},{gyr[i, 2]:.5f},"
            f"{a[0]:.5f},{a[1]:.5f},{a[2]:.5f},{baro},0.95966,0.27052,0.07660,0.00136,"
        )
    return "\r\n".join(lines) + "\r\n"


def test_one_file_si_units_from_the_header(tmp_path: Path) -> None:
    p = tmp_path / "LS.csv"
    p.write_text(physilog_text())
    rec = load_recording(p)
    assert rec.format == "physilog"
    assert list(rec.sensors) == ["left_shank"]
    s = rec.sensors["left_shank"]
    assert rec.sample_rate_hz == 128.0
    _, acc, gyr = walking_like(640, 128.0, 0)
    # deg/s → rad/s and g → m/s², compared in the units a user reads (°/s, m/s²). The export rounds times to
    # 10 µs, so the 128 Hz grid interpolates by < 0.1 % of a sample (on this white-noise signal < 0.1 °/s).
    np.testing.assert_allclose(np.degrees(s.gyr_radps), gyr, atol=0.1)
    np.testing.assert_allclose(s.acc_mps2, acc, atol=0.01)
    assert s.time_s[0] == pytest.approx(1.0 / 128.0, abs=1e-5)
    assert rec.shared_clock  # one sensor: nothing to synchronise
    assert not any(CLOCKS_NOT_SYNCHRONISED in w for w in rec.all_warnings)


@pytest.mark.parametrize(
    ("variant", "kwargs"),
    [
        ("no title block", {"title": False}),
        ("no group line", {"groups": False}),
        (
            "units in the column names",
            {
                "units": None,
                "names": "Time [s],Gyro X [deg/s],Gyro Y [deg/s],Gyro Z [deg/s],Accel X [g],Accel Y [g],"
                "Accel Z [g],Pressure [mBar],Temperature [degree C],Quat W,Quat X,Quat Y,Quat Z,",
            },
        ),
    ],
)
def test_header_variants(tmp_path: Path, variant: str, kwargs: dict[str, object]) -> None:
    p = tmp_path / "RS.csv"
    p.write_text(physilog_text(**kwargs))  # type: ignore[arg-type]
    rec = load_recording(p)
    assert rec.format == "physilog", variant
    _, _, gyr = walking_like(640, 128.0, 0)
    np.testing.assert_allclose(np.degrees(rec.sensors["right_shank"].gyr_radps), gyr, atol=0.1)


def test_columns_in_another_order_and_si_units(tmp_path: Path) -> None:
    n = 640
    t, acc, gyr = walking_like(n, 128.0, 3)
    lines = [*TITLE, "", "Accel X,Accel Y,Accel Z,Time,Gyro X,Gyro Y,Gyro Z", "[m/s^2],[m/s^2],[m/s^2],[ms],"]
    lines[-1] += "[rad/s],[rad/s],[rad/s]"
    g = np.radians(gyr)
    for i in range(n):
        lines.append(
            f"{acc[i, 0]:.6f},{acc[i, 1]:.6f},{acc[i, 2]:.6f},{t[i] * 1000:.4f},{g[i, 0]:.7f},{g[i, 1]:.7f},"
            f"{g[i, 2]:.7f}"
        )
    p = tmp_path / "left_thigh.csv"
    p.write_text("\n".join(lines) + "\n")
    s = load_recording(p).sensors["left_thigh"]
    np.testing.assert_allclose(s.acc_mps2, acc, atol=1e-6)
    np.testing.assert_allclose(np.degrees(s.gyr_radps), gyr, atol=1e-4)
    assert s.sample_rate_hz == 128.0


def test_gzip_and_several_files_one_recording_without_a_common_clock(tmp_path: Path) -> None:
    for k, name in enumerate(("LS", "RS", "SA", "LH")):
        (tmp_path / f"{name}.csv.gz").write_bytes(gzip.compress(physilog_text(seed=k).encode()))
    rec = load_recording(sorted(tmp_path.glob("*.csv.gz")))
    assert rec.format == "physilog"
    assert set(rec.sensors) == {"left_shank", "right_shank", "sacrum", "physilog_lh"}
    assert rec.shared_clock is False
    clock = [w for w in rec.warnings if w.startswith(CLOCKS_NOT_SYNCHRONISED)]
    assert len(clock) == 1
    assert "left/right step split" in clock[0]
    assert any("LH.csv.gz" in w and "physilog_lh" in w for w in rec.warnings)
    _, _, gyr = walking_like(640, 128.0, 1)
    np.testing.assert_allclose(np.degrees(rec.sensors["right_shank"].gyr_radps), gyr, atol=0.1)


def test_zip_upload_of_physilog_files() -> None:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        z.writestr("Sub/IMU/LS.csv", physilog_text(seed=0))
        z.writestr("Sub/IMU/RS.csv", physilog_text(seed=1))
    rec = load_bytes("walk.zip", buf.getvalue())
    assert set(rec.sensors) == {"left_shank", "right_shank"}
    assert rec.shared_clock is False


def test_unknown_unit_is_refused_naming_file_and_column(tmp_path: Path) -> None:
    p = tmp_path / "LS.csv"
    p.write_text(physilog_text(units=UNITS.replace("[deg/s],[deg/s],[deg/s]", "[deg/s],[rpm],[deg/s]")))
    with pytest.raises(RecordingImportError) as e:
        load_recording(p)
    msg = str(e.value)
    for part in ("LS.csv", "line 7", "'Gyro Y'", "'[rpm]'"):
        assert part in msg


def test_unknown_acceleration_unit_is_refused(tmp_path: Path) -> None:
    p = tmp_path / "RS.csv"
    p.write_text(physilog_text(units=UNITS.replace("[g],[g],[g]", "[g],[g],[ft/s^2]")))
    with pytest.raises(RecordingImportError, match=r"RS\.csv.*'Accel Z'.*ft/s\^2"):
        load_recording(p)


def test_missing_unit_and_missing_column_are_refused(tmp_path: Path) -> None:
    p = tmp_path / "LS.csv"
    p.write_text(physilog_text(units=None))
    with pytest.raises(RecordingImportError, match=r"LS\.csv.*'Time'.*no unit"):
        load_recording(p)
    p.write_text(physilog_text(names=NAMES.replace("Gyro Z", "Gyro Q")))
    with pytest.raises(RecordingImportError, match=r"LS\.csv.*missing column\(s\) Gyro Z"):
        load_recording(p)


def test_declared_unit_contradicting_the_data_is_refused(tmp_path: Path) -> None:
    """Data in g declared as m/s²: the shared unit check names the unit the values look like."""
    p = tmp_path / "LS.csv"
    p.write_text(physilog_text(units=UNITS.replace("[g],[g],[g]", "[m/s^2],[m/s^2],[m/s^2]")))
    with pytest.raises(RecordingImportError, match=r"LS\.csv.*look like g"):
        load_recording(p)


def test_bad_value_names_line_and_column(tmp_path: Path) -> None:
    text = physilog_text().splitlines()
    row = text[20].split(",")
    row[4] = "n/a"
    text[20] = ",".join(row)
    p = tmp_path / "LS.csv"
    p.write_text("\n".join(text) + "\n")
    with pytest.raises(
        RecordingImportError, match=r"LS\.csv: line 21, column 'Accel X': 'n/a' is not a number"
    ):
        load_recording(p)


def test_unequal_lengths_keep_the_common_part_and_say_so(tmp_path: Path) -> None:
    (tmp_path / "LS.csv").write_text(physilog_text(n=1280, seed=0))
    (tmp_path / "RS.csv").write_text(physilog_text(n=640, seed=1))
    rec = load_recording([tmp_path / "LS.csv", tmp_path / "RS.csv"])
    assert rec.sensors["left_shank"].n_samples == rec.sensors["right_shank"].n_samples == 640
    assert any("unequal lengths" in w and "LS.csv 9.99 s" in w and "RS.csv 4.99 s" in w for w in rec.warnings)


def test_truncated_export_is_reported(tmp_path: Path) -> None:
    p = tmp_path / "LS.csv"
    p.write_text(physilog_text(declared_rows=700))
    rec = load_recording(p)
    assert any("640 data rows but the header declares 700" in w for w in rec.warnings)


def test_two_files_for_one_location_are_refused(tmp_path: Path) -> None:
    (tmp_path / "S01_LS.csv").write_text(physilog_text(seed=0))
    (tmp_path / "S02_LS.csv").write_text(physilog_text(seed=1))
    with pytest.raises(RecordingImportError, match="'left_shank' appears twice"):
        load_recording(sorted(tmp_path.glob("*.csv")))


def test_mixed_with_another_format_is_refused(tmp_path: Path) -> None:
    (tmp_path / "LS.csv").write_text(physilog_text())
    (tmp_path / "rec.csv").write_text(
        "location,time_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_dps,gyr_y_dps,gyr_z_dps\n"
    )
    with pytest.raises(RecordingImportError, match="mixes formats"):
        load_recording(sorted(tmp_path.glob("*.csv")))


@pytest.mark.parametrize(
    ("name", "location"),
    [
        ("LS.csv.gz", "left_shank"),
        ("RS.csv", "right_shank"),
        ("FZ_PWS_RT.csv", "right_thigh"),
        ("SA.csv", "sacrum"),
        ("S01-left_shank.csv", "left_shank"),
        ("Right-Foot.csv", "right_foot"),
        ("LH.csv", None),  # a TRIPOD foot-level sensor with no documented placement
        ("RL.csv", None),
        ("ls.csv", None),  # codes are upper case, as the exports name them
        ("LS_RS.csv", None),  # two locations: states nothing
        ("CLASS.csv", None),  # "LS" inside a word is not a token
    ],
)
def test_location_from_the_file_name(name: str, location: str | None) -> None:
    assert location_from_filename(name) == location


def test_fallback_location_is_a_valid_location_name() -> None:
    assert fallback_location("Sensor 3 (lab).csv.gz") == "physilog_sensor_3_lab"
    assert len(fallback_location("x" * 80 + ".csv")) == 31


def test_tripod_treadmill_files(shared_data: Path) -> None:
    files = sorted((shared_data / "tripod-treadmill" / "Sub_FZ" / "PWS" / "IMU").glob("*.csv.gz"))
    assert len(files) == 7
    rec = load_recording(files)
    assert rec.format == "physilog"
    assert rec.sample_rate_hz == 128.0
    assert set(rec.sensors) == {
        "left_shank",
        "right_shank",
        "left_foot",
        "right_foot",
        "sacrum",
        "physilog_lh",
        "physilog_rl",
    }
    assert rec.shared_clock is False
    assert any(w.startswith(CLOCKS_NOT_SYNCHRONISED) for w in rec.warnings)
    ls = rec.sensors["left_shank"]
    assert ls.n_samples == 20693  # "Total data points: 20693", no truncation warning
    assert not any("truncated" in w for w in rec.all_warnings)
    # Standing at the start: about 1 g, and the gyro quiet (°/s, as the file states it).
    still = slice(0, 128)
    assert np.linalg.norm(ls.acc_mps2[still], axis=1).mean() == pytest.approx(G, rel=0.03)
    assert np.abs(np.degrees(ls.gyr_radps[still])).max() < 5.0
    # Walking: the shank's sagittal rate reaches a few hundred °/s in swing.
    assert 150.0 < np.abs(np.degrees(ls.gyr_radps)).max() < 800.0


_cell = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-(10**6), 10**6).map(str),
    st.sampled_from(["", "[s]", "[deg/s]", "[g]", "[rad/s]", "[m/s^2]", "[]", "Time", "Gyro X", "Accel Z"]),
    st.text(alphabet="abc_,.-e[]/ \"'\n", max_size=6),
)
_line = st.lists(_cell, min_size=0, max_size=14).map(lambda r: ",".join(r))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    header=st.lists(st.sampled_from([*TITLE, GROUPS, NAMES, UNITS, "Total data points: 3", ""]), max_size=7),
    rows=st.lists(_line, max_size=30),
)
def test_fuzz_physilog_raises_only_import_errors(header: list[str], rows: list[str]) -> None:
    """Whatever follows the Physilog title line, the importer raises only RecordingImportError."""
    with contextlib.suppress(RecordingImportError):
        load_bytes("LS.csv", "\n".join([TITLE[0], *header, *rows]).encode(), max_bytes=1_000_000)


@pytest.mark.parametrize("rate", ["1.2.3", ".", "12..8"])
def test_a_malformed_rate_in_the_group_line_is_no_rate(tmp_path: Path, rate: str) -> None:
    """``Time [1.2.3 hz]`` is not a rate: the file is read from its times, never a 500."""
    p = tmp_path / "LS.csv"
    p.write_text(physilog_text().replace("[128 hz]", f"[{rate} hz]", 1))
    rec = load_recording(p)
    assert rec.sample_rate_hz == 128.0
