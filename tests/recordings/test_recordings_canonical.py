"""Canonical CSV import, checks and safety limits; every error message is asserted."""

from __future__ import annotations

import io
import zipfile
from pathlib import Path

import numpy as np
import pytest

from conftest import HEADER, canonical_text
from gaitlab.importers import RecordingImportError, load_bytes, load_recording


def test_canonical_roundtrip(canonical_file: Path) -> None:
    rec = load_recording([canonical_file])
    assert rec.format == "canonical"
    assert rec.sample_rate_hz == 100.0
    assert set(rec.sensors) == {"left_shank", "right_shank", "left_thigh", "right_thigh"}
    s = rec.sensors["left_shank"]
    assert s.acc_mps2.shape == (s.n_samples, 3)
    assert np.allclose(np.diff(s.time_s), 0.01)
    # gyro converted from °/s to rad/s
    assert np.max(np.abs(s.gyr_radps[:, 2])) == pytest.approx(np.radians(150), rel=0.02)
    assert np.median(np.linalg.norm(s.acc_mps2, axis=1)) == pytest.approx(9.9, abs=0.5)
    assert not s.clipped.any()


def test_units_g_and_radps(tmp_path: Path) -> None:
    text = canonical_text(acc_scale=1 / 9.80665, header=HEADER.replace("_mps2", "_g"))
    p = tmp_path / "g.csv"
    p.write_text(text)
    rec = load_recording(p)
    assert np.median(np.linalg.norm(rec.sensors["left_shank"].acc_mps2, axis=1)) == pytest.approx(
        9.9, abs=0.5
    )


def test_other_locations_kept_and_column_order_free(tmp_path: Path) -> None:
    text = canonical_text(locs=("pelvis", "left_foot"))
    p = tmp_path / "o.csv"
    p.write_text(text)
    assert set(load_recording(p).sensors) == {"pelvis", "left_foot"}


def _err(tmp_path: Path, text: str | bytes, name: str = "bad.csv", **kw: object) -> str:
    p = tmp_path / name
    if isinstance(text, bytes):
        p.write_bytes(text)
    else:
        p.write_text(text)
    with pytest.raises(RecordingImportError) as e:
        load_recording([p], **kw)  # type: ignore[arg-type]
    return str(e.value)


def test_empty_file(tmp_path: Path) -> None:
    assert "bad.csv: the file is empty" in _err(tmp_path, "")


def test_header_only(tmp_path: Path) -> None:
    assert "header but no data rows" in _err(tmp_path, HEADER + "\n")


def test_missing_header_column(tmp_path: Path) -> None:
    msg = _err(tmp_path, canonical_text(header=HEADER.replace(",gyr_z_dps", ",foo")))
    assert "bad.csv: line 1: header is missing column(s) gyr_z" in msg


def _set_cell(lines: list[str], line: int, column: int, value: str) -> None:
    """Replaces one cell of a canonical CSV's ``lines`` (0-based line and column)."""
    parts = lines[line].split(",")
    parts[column] = value
    lines[line] = ",".join(parts)


def test_wrong_header(tmp_path: Path) -> None:
    msg = _err(tmp_path, "a,b,c\n1,2,3\n")
    assert "bad.csv: line 1: unrecognised header 'a,b,c'" in msg


def test_text_in_numeric_column(tmp_path: Path) -> None:
    lines = canonical_text().splitlines()
    _set_cell(lines, 7, 3, "abc")
    msg = _err(tmp_path, "\n".join(lines))
    assert "bad.csv: line 8, column 'acc_y_mps2': 'abc' is not a number" in msg


def test_nan_run(tmp_path: Path) -> None:
    lines = canonical_text().splitlines()
    for i in range(101, 161, 4):  # 15 consecutive left_shank samples
        _set_cell(lines, i, 2, "nan")
    msg = _err(tmp_path, "\n".join(lines))
    assert "left_shank: column acc_x_mps2 has a run of 15 missing (NaN) samples starting at line 102" in msg


def test_isolated_nan_dropped(tmp_path: Path) -> None:
    lines = canonical_text().splitlines()
    _set_cell(lines, 101, 2, "nan")
    p = tmp_path / "n.csv"
    p.write_text("\n".join(lines))
    rec = load_recording(p)
    assert any("missing values dropped (first at line 102)" in w for w in rec.all_warnings)


def test_non_monotonic_time(tmp_path: Path) -> None:
    lines = canonical_text().splitlines()
    _set_cell(lines, 201, 1, "0.1")
    msg = _err(tmp_path, "\n".join(lines))
    assert "left_shank: time is not monotonic: 0.1 s at line 202" in msg


def test_duplicate_timestamps_and_gap_reported(tmp_path: Path) -> None:
    lines = canonical_text(locs=("left_shank",)).splitlines()
    lines[51] = lines[50]  # duplicate
    del lines[200:260]  # 0.6 s gap
    p = tmp_path / "d.csv"
    p.write_text("\n".join(lines))
    warns = load_recording(p).all_warnings
    assert any("duplicated timestamp(s) dropped" in w for w in warns)
    assert any("gap(s) in the timestamps (longest 0.610 s" in w for w in warns)


def test_low_sample_rate(tmp_path: Path) -> None:
    assert "sample rate 20.0 Hz is below the minimum of 40 Hz" in _err(tmp_path, canonical_text(fs=20.0))


def test_acc_declared_mps2_but_in_g(tmp_path: Path) -> None:
    msg = _err(tmp_path, canonical_text(acc_scale=1 / 9.80665))
    assert "accelerometer declared in m/s² but the median magnitude is 1.02 m/s²" in msg
    assert "look like g" in msg


def test_gyro_declared_radps_but_in_dps(tmp_path: Path) -> None:
    msg = _err(tmp_path, canonical_text(header=HEADER.replace("_dps", "_radps")))
    assert "gyroscope declared in rad/s" in msg
    assert "look like °/s" in msg


def test_clipping_flagged(tmp_path: Path) -> None:
    lines = canonical_text(locs=("left_shank",)).splitlines()
    for i in range(100, 110):
        _set_cell(lines, i, 2, "39.2")
    p = tmp_path / "c.csv"
    p.write_text("\n".join(lines))
    s = load_recording(p).sensors["left_shank"]
    assert 9 <= s.clipped.sum() <= 12
    assert any("acc_x_mps2 saturates at ±39.2 m/s²" in w for w in s.warnings)


def test_size_limit(canonical_file: Path) -> None:
    with pytest.raises(
        RecordingImportError, match=r"rec.csv: file is .* over the upload limit of 1000 bytes"
    ):
        load_recording([canonical_file], max_bytes=1000)


def test_xlsx_renamed_csv(tmp_path: Path) -> None:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        z.writestr("[Content_Types].xml", "<Types/>")
        z.writestr("xl/workbook.xml", "<workbook/>")
    msg = _err(tmp_path, buf.getvalue(), "sheet.csv")
    assert "sheet.csv: this is an Excel workbook (xlsx) renamed to .csv" in msg


def test_xls_renamed_csv(tmp_path: Path) -> None:
    msg = _err(tmp_path, b"\xd0\xcf\x11\xe0\xa1\xb1\x1a\xe1" + b"\0" * 100, "old.csv")
    assert "old.csv: this is a legacy Excel/Office file (.xls)" in msg


def _zip(members: dict[str, bytes]) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for k, v in members.items():
            z.writestr(k, v)
    return buf.getvalue()


def test_zip_ok(canonical_file: Path) -> None:
    rec = load_bytes("up.zip", _zip({"folder/rec.csv": canonical_file.read_bytes()}))
    assert rec.source_files == ("up.zip!folder/rec.csv",)


def test_zip_nested(tmp_path: Path) -> None:
    msg = _err(tmp_path, _zip({"inner.zip": _zip({"a.csv": b"x"})}), "up.zip")
    assert "up.zip: nested archive 'inner.zip'" in msg


def test_zip_traversal(tmp_path: Path) -> None:
    msg = _err(tmp_path, _zip({"../../etc/evil.csv": b"x"}), "up.zip")
    assert "up.zip: unsafe path '../../etc/evil.csv' in the archive (path traversal)" in msg


def test_zip_bomb(tmp_path: Path) -> None:
    msg = _err(tmp_path, _zip({"big.csv": b"0" * 20_000_000}), "up.zip")
    assert "expands" in msg
    assert "zip bomb" in msg


def test_folder_and_mixed_formats(tmp_path: Path, canonical_file: Path) -> None:
    (tmp_path / "x.txt").write_text("#Activity\twalking\n")
    with pytest.raises(RecordingImportError, match="mixes formats"):
        load_recording([tmp_path])


def test_times_beyond_an_epoch_in_seconds_are_shown_as_numbers() -> None:
    """Epoch milliseconds (1.6e12) are not a date in seconds: shown as the number, never a crash."""
    from gaitlab.importers.align import time_label

    assert time_label(1_600_000_000.0) == "2020-09-13 12:26:40.000 UTC"
    assert time_label(1_600_000_000_000.0) == "1600000000000.00 s"
    assert time_label(12.5) == "12.50 s"
