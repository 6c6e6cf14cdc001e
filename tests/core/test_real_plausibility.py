"""Plausibility of step lengths on real recordings (no ground truth): ranges, left/right symmetry, outliers.

The real files (``../shared/data``, see its README) have no step-length truth, but their subjects are known:
healthy HuGaDB adults walking at their own pace take steps of about 0.55–0.8 m; the PD-FOG patients
0.2–0.6 m (shuffling smaller). Neither group is strongly asymmetric. A tilt that is offset or mis-signed on one
leg or segment shows up as alternating long/short or negative steps, which these checks catch.

Which steps count: those the analysis keeps in its means (no flag of ``metrics.excluded_flags``). HuGaDB's
accelerometers clip at ±2 g on most heel strikes; in the geometry configurations that flag (``clipped``) is
informational — the tilt comes from the gyro — while a saturated *gyroscope* (``gyro_clipped``) keeps its
steps, and the stride after, out of the means: HuGaDB 03_00 and 05_00, whose right shank gyro saturates on
every swing, must therefore report no trusted step at all (their own test below).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gaitcore.pipeline import AnalysisConfig
from gaitlab.analyses.runner import BodySize, analyze_recording
from gaitlab.importers import load_recording

HUGADB = [f"hugadb/HuGaDB_v1_walking_{n}.txt" for n in ("01_00", "03_00", "05_00", "06_00", "08_02-Test", "10_00-Test", "11_03-Test")]  # fmt: skip
PD_FOG = [
    f"pd-fog-apdm/{n}"
    for n in (
        "pt5_visit_27.1_tbc_walklr_1_trial_1.csv.gz",
        "pt6_visit_27_tbc_walklr_1_trial_1.csv.gz",
        "pt6_visit_50_tbc_walklr_0_trial_1.csv.gz",
        "pt7_visit_0_tbc_walklr_1_trial_2.csv.gz",
    )
]
MEDIAN_RANGE_M = {"hugadb": (0.45, 0.9), "pd-fog-apdm": (0.15, 0.75)}
MAX_SIDE_DIFFERENCE = 0.25
PLAUSIBLE_STEP_M = (0.05, 1.1)
MIN_PLAUSIBLE_FRACTION = 0.8
MIN_STEPS = 5
SATURATED_GYRO = ("hugadb/HuGaDB_v1_walking_03_00.txt", "hugadb/HuGaDB_v1_walking_05_00.txt")
"""Right shank gyro flat-topped at the int16 limit on every swing (~8× the left's amplitude: the sensor's range
setting does not match the file's scale; ../shared/data/README.md)."""
KNOWN_FAILURES = {
    "pd-fog-apdm/pt5_visit_27.1_tbc_walklr_1_trial_1.csv.gz": (
        "very slow shuffling with long freezing: with the right thigh turned round (its own sign was a coin "
        "toss) the right steps are positive but short — medians left ≈ 0.18 m, right ≈ 0.10 m (the "
        "2-sensor integration: 0.26 / 0.21 m). Their sum, the stride, agrees with the foot sensors' ZUPT "
        "strides (test_footpath.py: +13 %); how it splits between the feet is not known"
    ),
}


def _lengths(steps: list[tuple[str, float, tuple[str, ...]]], side: str, excluded: set[str]) -> np.ndarray:
    kept = [length for s, length, flags in steps if s == side and not set(flags) & excluded]
    return np.asarray(kept, dtype=np.float64)


@pytest.mark.shared_data
@pytest.mark.parametrize(
    "name",
    [
        pytest.param(n, marks=pytest.mark.xfail(reason=KNOWN_FAILURES[n], strict=True))
        if n in KNOWN_FAILURES
        else n
        for n in (*PD_FOG, *HUGADB)
        if n not in SATURATED_GYRO
    ],
)
def test_real_step_lengths_are_plausible(shared_data: Path, name: str) -> None:
    recording = load_recording([shared_data / name])
    analysis = analyze_recording(recording, BodySize(height_m=1.75), AnalysisConfig())
    steps = [(str(s.side), float(s.length_m), tuple(s.flags)) for s in analysis.steps]
    lo, hi = MEDIAN_RANGE_M[name.split("/")[0]]
    medians = {}
    for side in ("left", "right"):
        lengths = _lengths(steps, side, set(analysis.metrics.excluded_flags))
        assert lengths.size >= MIN_STEPS, f"{side}: only {lengths.size} usable steps"
        medians[side] = float(np.median(lengths))
        assert lo <= medians[side] <= hi, f"{side}: median step {medians[side]:.2f} m outside {lo}–{hi} m"
    ratio = min(medians.values()) / max(medians.values())
    assert ratio >= 1.0 - MAX_SIDE_DIFFERENCE, f"left/right medians {medians} differ by more than 25 %"
    every = np.array([length for _, length, _ in steps])
    ok = float(np.mean((every >= PLAUSIBLE_STEP_M[0]) & (every <= PLAUSIBLE_STEP_M[1])))
    assert ok >= MIN_PLAUSIBLE_FRACTION, f"only {100 * ok:.0f} % of steps within {PLAUSIBLE_STEP_M} m"


@pytest.mark.shared_data
@pytest.mark.parametrize("name", SATURATED_GYRO)
def test_a_saturated_gyro_is_reported_and_no_step_is_trusted(shared_data: Path, name: str) -> None:
    recording = load_recording([shared_data / name])
    shank = recording.sensors["right_shank"]
    assert shank.gyr_clipped is not None
    assert shank.gyr_clipped.mean() > 0.01
    assert any("gyro_rs" in w and "gyro_clipped" in w for w in shank.warnings), shank.warnings
    assert recording.sensors["left_shank"].gyr_clipped is not None
    assert not recording.sensors["left_shank"].gyr_clipped.any()
    analysis = analyze_recording(recording, BodySize(height_m=1.75), AnalysisConfig())
    assert len(analysis.steps) > 20
    assert all("gyro_clipped" in s.flags for s in analysis.steps)
    assert analysis.metrics.n_steps_included == 0


@pytest.mark.shared_data
def test_a_thigh_mirrored_against_its_shank_is_turned_round(shared_data: Path) -> None:
    """pt5's right thigh swings too little for its own forward/backward sign: taken as it came, its knee
    hyperextended on 14 % of the walk, the thigh pointed backward at its own heel strikes (−9°; every other
    leg of the data +11…+40°) and nearly every right step came out negative."""
    recording = load_recording([shared_data / "pd-fog-apdm/pt5_visit_27.1_tbc_walklr_1_trial_1.csv.gz"])
    analysis = analyze_recording(recording, BodySize(height_m=1.7), AnalysisConfig())
    assert any(w.startswith("right_thigh: sagittal frame mirrored") for w in analysis.warnings)
    assert not any(w.startswith("left_thigh: sagittal frame mirrored") for w in analysis.warnings)
    for side in ("left", "right"):
        thigh = analysis.segments[f"{side}_thigh"].tilt_rad
        assert np.degrees(np.median(thigh[analysis.shank_events[side].heel_strike_idx])) > 5.0
    right = np.array([s.length_m for s in analysis.steps if s.side == "right"])
    assert float(np.mean(right < 0.0)) <= 0.1  # before: nearly all of them
    assert float(np.median(right)) > 0.05


@pytest.mark.shared_data
@pytest.mark.parametrize("name", [n for n in HUGADB + PD_FOG if "pt5" not in n])
def test_no_other_thigh_is_turned_round(shared_data: Path, name: str) -> None:
    recording = load_recording([shared_data / name])
    analysis = analyze_recording(recording, BodySize(height_m=1.75), AnalysisConfig())
    assert not any("sagittal frame mirrored" in w for w in analysis.warnings)
