"""Import findings as the clinician reads them (the wizard, the visit page): condensed, no repository paths,
the full list kept for IT in ``import_details``."""

from __future__ import annotations

from pathlib import Path

import pytest

from gaitlab.importers import ImportLimits, load_bytes
from gaitlab.importers.findings import clinician_findings
from gaitlab.recordings.schemas import RecordingOut

HUGADB = (
    Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "hugadb" / "HuGaDB_v1_walking_05_00.txt"
)


def test_a_sensors_saturated_axes_are_said_once_and_unused_sensors_in_one_line() -> None:
    found = [
        "walk.txt: sample rate ASSUMED",
        "left_shank: channel acc_ls_x saturates at ±19.61 m/s² on 2.5 % of the samples (flagged as clipped)",
        "left_shank: channel acc_ls_y saturates at ±19.61 m/s² on 0.0 % of the samples (flagged as clipped)",
        "left_thigh: channel acc_lt_x saturates at ±19.61 m/s² on 0.0 % of the samples (flagged as clipped)",
        "left_foot: channel acc_lf_x saturates at ±19.61 m/s² on 13.2 % of the samples (flagged as clipped)",
        "right_foot: no standing period",
        "device_AB12: channel gyr_x saturates at ±34.91 rad/s on 4.2 % of the samples (the tilt …)",
    ]
    assert clinician_findings(found) == [
        "walk.txt: sample rate ASSUMED",
        "left shank: the accelerometer reached its limit (±19.61 m/s²) on 2 axes, up to 2.5 % of the samples — "
        "its samples there are flagged clipped",
        "left thigh: the accelerometer reached its limit (±19.61 m/s²) on 1 axis, under 0.1 % of the samples — "
        "its samples there are flagged clipped",
        "device AB12: the gyroscope reached its limit (±34.91 rad/s) on 1 axis, up to 4.2 % of the samples — the "
        "tilt integrated from it is wrong there: its steps are kept out of the means (check the sensor's "
        "gyroscope range setting)",
        "Findings on sensors no analysis uses (left foot, right foot) do not affect the results.",
    ]


def test_the_api_keeps_every_finding_for_it_and_shows_the_clinician_the_short_list() -> None:
    if not HUGADB.exists():
        pytest.skip(f"real recordings not available: {HUGADB}")
    rec = load_bytes(HUGADB.name, HUGADB.read_bytes(), limits=ImportLimits())
    detail = list(rec.all_warnings)
    out = RecordingOut.model_validate(
        {
            "id": "1f2e3d4c-5b6a-4978-8695-a4b3c2d1e0f9",
            "visit_id": "1f2e3d4c-5b6a-4978-8695-a4b3c2d1e0f9",
            "sha256": "0" * 64,
            "size_bytes": 1,
            "filename": HUGADB.name,
            "format": "hugadb",
            "sample_rate_hz": 58.0,
            "duration_s": 10.0,
            "sensors": [],
            "device_ids": {},
            "warnings": detail,
            "uploaded_by": None,
            "uploaded_at": "2026-12-24T10:00:00Z",
        }
    )
    assert out.import_details == detail
    assert len(detail) == 22  # the rate, then one line per sensor and saturated channel
    assert len(out.warnings) == 7  # the rate, 4 leg sensors × instruments, the feet in one line
    assert not any("0.0 %" in w or "foot:" in w for w in out.warnings)
    assert (
        out.warnings[-1]
        == "Findings on sensors no analysis uses (right foot, left foot) do not affect the results."
    )
    again = RecordingOut.model_validate(out.model_dump())  # a round trip keeps the full list
    assert again.import_details == detail
    assert again.warnings == out.warnings
