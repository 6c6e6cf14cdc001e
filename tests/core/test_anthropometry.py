"""Segment lengths from body height (Winter's ratios) and their validation."""

from __future__ import annotations

import pytest

from gaitcore.anthropometry import SegmentLengths, segment_lengths_from_height
from gaitcore.errors import ConfigurationError


def test_winter_ratios() -> None:
    L = segment_lengths_from_height(1.70)
    assert L.left_thigh_m == pytest.approx(0.245 * 1.70)
    assert L.right_shank_m == pytest.approx(0.246 * 1.70)
    assert L.ankle_height_m == pytest.approx(0.039 * 1.70)
    assert L.heel_behind_ankle_m == pytest.approx(0.20 * 0.152 * 1.70)
    assert L.ankle_to_mtp_m == pytest.approx(0.53 * 0.152 * 1.70)
    assert L.source == "height"
    assert L.shank_m("left") == L.shank_m("right")
    assert L.foot_heel_to_mtp_m == pytest.approx(L.heel_behind_ankle_m + L.ankle_to_mtp_m)


def test_overrides_and_sides() -> None:
    L = segment_lengths_from_height(1.8, heel_behind_ankle_m=0.06, ankle_height_m=0.08, ankle_to_mtp_m=0.15)
    assert (L.heel_behind_ankle_m, L.ankle_height_m, L.ankle_to_mtp_m) == (0.06, 0.08, 0.15)
    M = SegmentLengths(0.40, 0.42, 0.44, 0.46, 0.05, 0.07, 0.13)
    assert (M.shank_m("left"), M.shank_m("right"), M.thigh_m("left"), M.thigh_m("right")) == (
        0.40,
        0.42,
        0.44,
        0.46,
    )


@pytest.mark.parametrize("height", [0.5, 3.0, float("nan")])
def test_implausible_height(height: float) -> None:
    with pytest.raises(ConfigurationError):
        segment_lengths_from_height(height)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"left_shank_m": 0.1},
        {"right_thigh_m": 0.9},
        {"heel_behind_ankle_m": -0.01},
        {"ankle_height_m": 0.5},
        {"ankle_to_mtp_m": float("inf")},
    ],
)
def test_implausible_lengths(kwargs: dict[str, float]) -> None:
    base = {
        "left_shank_m": 0.42,
        "right_shank_m": 0.42,
        "left_thigh_m": 0.44,
        "right_thigh_m": 0.44,
        "heel_behind_ankle_m": 0.05,
        "ankle_height_m": 0.07,
        "ankle_to_mtp_m": 0.13,
    }
    with pytest.raises(ConfigurationError):
        SegmentLengths(**(base | kwargs))
