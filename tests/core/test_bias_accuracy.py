"""Issue #8's bias target on a small seeded suite: the estimated sensor offsets after 10 s of walking.

"The estimated constant accelerometer and gyro offsets within 20 % of the simulator's truth after 10 s of
walking, when they are observable." Measured as ``bench/accuracy.py`` does (the full table is in
``docs/observer.md`` §4): the recording is cut 10 s after the walk starts and analysed end to end from the raw
3-axis signals (``method="best"``, estimated calibration); each sensor's bias at the last sample is compared
with the simulator's truth there (constant offset + drift) rotated into the estimated sagittal frame. A true
offset too small for a relative error to mean anything gets an absolute tolerance instead (0.05 °/s; 0.01 m/s²).
"""

from __future__ import annotations

import math
import sys
from functools import cache
from pathlib import Path

import numpy as np
import pytest

from gaitcore.pipeline import AnalysisConfig, SensorInput, SessionAnalysis, analyze_session
from gaitcore.simulate import GaitScenario, SimulatedRecording, simulate
from gaitcore.uncertainty import bias_uncertainties

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
from accuracy import lengths_of

WALKING_S = 10.0
REL_TOL = 0.20
GYR_ABS_TOL_RADPS = math.radians(0.05)
ACC_ABS_TOL_MPS2 = 0.01
SESSIONS = (
    (GaitScenario(name="bias-normal", kind="normal", sample_rate_hz=100.0, walk_distance_m=16.0), 5),
    (GaitScenario(name="bias-slow", kind="slow", sample_rate_hz=50.0, walk_distance_m=14.0), 6),
)


@cache
def recording(i: int) -> SimulatedRecording:
    scenario, seed = SESSIONS[i]
    return simulate(scenario, seed)


def cut_index(rec: SimulatedRecording) -> int:
    """Samples up to 10 s after the walk starts (the session must walk that long without standing)."""
    k0 = int(np.argmax(~rec.standing))
    k1 = k0 + round(WALKING_S * rec.sample_rate_hz)
    assert k1 <= rec.n_samples, "the session walks less than 10 s"
    assert not rec.standing[k0:k1].any(), "the session stands within its first 10 s of walking"
    return k1


def analyse_first(rec: SimulatedRecording, k: int, sensors: int) -> SessionAnalysis:
    """``best`` end to end on the recording's first ``k`` samples with ``sensors`` sensors, as an upload runs."""
    inputs = {
        loc: SensorInput(s.acc_mps2[:k], s.gyr_radps[:k], s.clipped[:k]) for loc, s in rec.sensors.items()
    }
    return analyze_session(
        rec.time_s[:k],
        rec.sample_rate_hz,
        inputs,
        lengths_of(rec),
        AnalysisConfig(sensors=sensors, method="best"),  # type: ignore[arg-type]
    )


def b_ax_error(rec: SimulatedRecording, analysis: SessionAnalysis, loc: str, k: int) -> float:
    """|estimated − true| b_ax of one sensor at sample ``k − 1`` (truth rotated into the estimated frame), m/s²."""
    seg = analysis.segments[loc]  # type: ignore[index]
    assert seg.estimate is not None
    assert seg.calibration is not None
    true = (seg.calibration.sensor_to_sagittal @ rec.sensors[loc].acc_bias_mps2[k - 1])[0]
    return abs(float(seg.estimate.bias_acc_mps2[k - 1, 0]) - true)


@cache
def analysis_after_10s(i: int) -> SessionAnalysis:
    rec = recording(i)
    return analyse_first(rec, cut_index(rec), 4)


def bias_errors(i: int) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Per sensor: estimated and true (b_ax, b_ay, b_gz) at the last sample of the 10 s analysis."""
    rec, analysis = recording(i), analysis_after_10s(i)
    k = int(analysis.time_s.shape[0]) - 1
    out: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for loc, seg in analysis.segments.items():
        assert seg.estimate is not None
        assert seg.calibration is not None
        R = seg.calibration.sensor_to_sagittal
        true_acc = R @ rec.sensors[loc].acc_bias_mps2[k]
        true_gyr = R @ rec.sensors[loc].gyr_bias_radps[k]
        est = np.array([*seg.estimate.bias_acc_mps2[k], seg.estimate.bias_gyr_z_radps[k]])
        out[loc] = (est, np.array([true_acc[0], true_acc[1], true_gyr[2]]))
    return out


def within(err: float, true: float, abs_tol: float) -> bool:
    """The target: within 20 % of |true|, or within ``abs_tol`` where 20 % of |true| is smaller."""
    return abs(err) <= max(REL_TOL * abs(true), abs_tol)


@pytest.mark.parametrize("i", range(len(SESSIONS)))
def test_gyro_bias_within_20_percent_after_10s_of_walking(i: int) -> None:
    """Every sensor's b_gz within target after 10 s of walking (4 sensors).

    On the bench's standard suite 97–99 % of the sensors are (the misses: offsets below 0.4 °/s off by
    0.06–0.1 °/s); on these two sessions the largest error is 0.45× the tolerance, so the target itself is
    asserted.
    """
    for loc, (est, true) in bias_errors(i).items():
        assert within(est[2] - true[2], true[2], GYR_ABS_TOL_RADPS), (
            f"{SESSIONS[i][0].name} {loc}: b_gz {math.degrees(est[2]):.3f} °/s, "
            f"true {math.degrees(true[2]):.3f} °/s"
        )


def test_knee_constraint_observes_the_accelerometer_bias_across_gravity() -> None:
    """b_ax (across standing gravity): with the knee constraint (4 sensors) every sensor within target after
    10 s of walking here (the largest error 0.38× its tolerance; on the bench's standard suite 97 % of the
    sensors are — the shanks 100 %, the thighs 94 % — median error 0.004–0.005 m/s²); for a shank alone (2 sensors) it is a tilt offset, and the
    estimate carries no information (median error ≈ median |true| on the bench)."""
    four, two = [], []
    for i in range(len(SESSIONS)):
        rec = recording(i)
        k = cut_index(rec)
        alone = analyse_first(rec, k, 2)
        for loc, (est, true) in bias_errors(i).items():
            assert within(est[0] - true[0], true[0], ACC_ABS_TOL_MPS2), (
                f"{SESSIONS[i][0].name} {loc}: b_ax {est[0]:.3f} m/s², true {true[0]:.3f} m/s²"
            )
            if loc.endswith("shank"):
                four.append(abs(est[0] - true[0]))
                two.append(b_ax_error(rec, alone, loc, k))
    assert float(np.median(four)) < 0.2 * float(np.median(two)), (four, two)


def test_fast_walking_at_50_hz_keeps_the_knee_constraint_biases() -> None:
    """b_ax through the knee constraint on fast walking sampled at 50 Hz (8 seeds, 32 sensors): median error
    below 0.012 m/s². The tilts are integrated from the gyro; with the trapezoid (second order) their
    sample-level errors at 50 Hz put the biases 0.026 m/s² off in the median (19 of 32 sensors within target),
    with the four-point rule 0.008 (28 of 32; 29 with the knee kernels cut at 6σ) — gaitcore.integrate."""
    scenario = GaitScenario(name="bias-fast-50hz", kind="fast", sample_rate_hz=50.0, walk_distance_m=18.0)
    errors = []
    for seed in range(8):
        rec = simulate(scenario, seed)
        k = cut_index(rec)
        analysis = analyse_first(rec, k, 4)
        errors += [b_ax_error(rec, analysis, loc, k) for loc in analysis.segments]
    assert len(errors) == 32
    assert float(np.median(errors)) < 0.012, sorted(errors)


@pytest.mark.parametrize("sensors", [4, 2])
def test_every_bias_the_estimator_resolves_is_within_20_percent(sensors: int) -> None:
    """Say when they are not: after 10 s of walking each sensor's bias comes with the estimator's own standard
    error (:mod:`gaitcore.uncertainty`), and every bias it calls resolved (2σ ≤ 20 % of the estimate) is
    within 20 % of the truth — the relative target alone, no absolute tolerance. With the knee constraint
    most biases are resolved (here 17 of 24; with 2 sensors 1 of 12: the smoother's standard errors are wide);
    a lone shank's b_ax (a tilt offset) never is. On the bench's
    standard suite 98–100 % of the resolved biases are within 20 % on three seeds (``docs/observer.md`` §4)."""
    resolved_count, total = 0, 0
    for i in range(len(SESSIONS)):
        rec = recording(i)
        k = cut_index(rec)
        analysis = analysis_after_10s(i) if sensors == 4 else analyse_first(rec, k, sensors)
        unc = bias_uncertainties(analysis)
        assert set(unc) == set(analysis.segments)
        for loc, u in unc.items():
            seg = analysis.segments[loc]
            assert seg.calibration is not None
            R = seg.calibration.sensor_to_sagittal
            true_acc = R @ rec.sensors[loc].acc_bias_mps2[k - 1]
            truth = {
                "b_gz": (u.gyr_z_radps, float((R @ rec.sensors[loc].gyr_bias_radps[k - 1])[2])),
                "b_ax": (float(u.acc_mps2[0]), float(true_acc[0])),
                "b_ay": (float(u.acc_mps2[1]), float(true_acc[1])),
            }
            resolved = u.resolved(REL_TOL)
            if sensors == 2:
                assert not resolved["b_ax"], loc
            for name, (est, true) in truth.items():
                total += 1
                if resolved[name]:
                    resolved_count += 1
                    assert abs(est - true) <= REL_TOL * abs(true), (
                        f"{SESSIONS[i][0].name} {loc} {name}: {est:.4f}, true {true:.4f}"
                    )
    print(f"{resolved_count} of {total} resolved")
    if sensors == 4:
        assert resolved_count >= 0.6 * total
