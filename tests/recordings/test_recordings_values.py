"""Sample values no sensor can measure are refused with the line and column, never analysed silently.

Found by an outside probe: one field of ``1e308`` m/s² in a canonical CSV was accepted without a warning and
moved the first step lengths of the walk from 0.510/0.656/0.673 m to 0.580/0.502/0.803 m; ``inf`` was
dropped as a "missing" value.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from conftest import canonical_text
from gaitlab.importers import RecordingImportError, load_bytes, load_recording
from gaitlab.importers.checks import MAX_ABS_ACC_MPS2, MAX_ABS_GYR_RADPS

LINE = 102  # a left_shank row of canonical_text()


def _with(column: int, value: str) -> bytes:
    lines = canonical_text().splitlines()
    parts = lines[LINE - 1].split(",")
    assert parts[0] == "left_shank"
    parts[column] = value
    lines[LINE - 1] = ",".join(parts)
    return ("\n".join(lines) + "\n").encode()


def test_a_corrupt_acceleration_is_refused_naming_line_and_column() -> None:
    with pytest.raises(RecordingImportError) as err:
        load_bytes("walk.csv", _with(2, "1e308"))
    assert str(err.value) == (
        f"walk.csv: left_shank: line {LINE}, column acc_x_mps2: 1e+308 m/s² is beyond the range of any "
        "body-worn sensor (1 such value(s)); expected |acceleration| ≤ 2452 m/s² (250 g) and |angular rate| "
        "≤ 87.3 rad/s (5000 °/s)"
    )


def test_a_corrupt_angular_rate_is_refused_naming_line_and_column() -> None:
    with pytest.raises(RecordingImportError) as err:
        load_bytes("walk.csv", _with(7, "-9000"))  # °/s
    assert str(err.value).startswith(
        f"walk.csv: left_shank: line {LINE}, column gyr_z_dps: -157.08 rad/s is beyond the range of any "
        "body-worn sensor (1 such value(s));"
    )


@pytest.mark.parametrize("value", ["inf", "-inf", "Infinity"])
def test_an_infinite_value_is_refused_not_dropped_as_missing(value: str) -> None:
    with pytest.raises(RecordingImportError) as err:
        load_bytes("walk.csv", _with(3, value))
    sign = "-" if value.startswith("-") else ""
    assert str(err.value) == (
        f"walk.csv: left_shank: line {LINE}, column acc_y_mps2: {sign}inf is not a measurement (1 infinite "
        "value(s)); expected finite numbers (a missing sample may be NaN)"
    )


def test_the_extremes_of_real_sensors_still_import() -> None:
    """16 g (a common full scale) and 2000 °/s (HuGaDB's saturation) are real readings."""
    clean = load_bytes("walk.csv", canonical_text().encode()).sensors["left_shank"]
    # (the samples are interpolated onto the common grid, a few ms away: the peak comes out lower)
    spike = load_bytes("walk.csv", _with(2, f"{16 * 9.80665:.3f}")).sensors["left_shank"]
    assert spike.acc_mps2.max() > 10 * 9.80665 > clean.acc_mps2.max()
    fast = load_bytes("walk.csv", _with(7, "2000")).sensors["left_shank"]
    assert fast.gyr_radps.max() > 20.0 > clean.gyr_radps.max()
    assert MAX_ABS_ACC_MPS2 > 200 * 9.80665  # APDM Opal's high-g accelerometer ends at ±200 g
    assert MAX_ABS_GYR_RADPS > 4000 * 3.14159 / 180  # the widest gyroscopes end at ±4000 °/s


def test_the_most_extreme_shared_recordings_import(shared_data: Path) -> None:
    """The shared recordings' largest values (scan of all 31: HuGaDB walking_03_00 reaches ±2000 °/s, the
    TRIPOD right shank 10.5 g) are within the limits."""
    hugadb = load_recording(shared_data / "hugadb" / "HuGaDB_v1_walking_03_00.txt")
    assert max(float(abs(s.gyr_radps).max()) for s in hugadb.sensors.values()) == pytest.approx(34.9, abs=0.1)
    tripod = load_recording(shared_data / "tripod-treadmill" / "Sub_FZ" / "PWS" / "IMU" / "RL.csv.gz")
    assert max(float(abs(s.acc_mps2).max()) for s in tripod.sensors.values()) > 9.80665


def test_a_sensor_at_another_rate_is_resampled_with_a_warning() -> None:
    """Found by the probe: a 50 Hz right shank beside a 100 Hz left one was interpolated without a word."""
    left = canonical_text(n=500, fs=100.0, locs=("left_shank",))
    right = canonical_text(n=250, fs=50.0, locs=("right_shank",)).split("\n", 1)[1]
    rec = load_bytes("walk.csv", (left + right).encode())
    assert rec.sample_rate_hz == 100.0
    assert rec.sensors["right_shank"].warnings == (
        "recorded at 50 Hz, resampled to 100 Hz by linear interpolation (the sensors' rates differ)",
    )
    assert rec.sensors["left_shank"].warnings == ()
    same = load_bytes("walk.csv", canonical_text().encode())
    assert not any("resampled" in w for w in same.all_warnings)
