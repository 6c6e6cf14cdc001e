"""The whole analysis, simulate-then-estimate against the simulator's truth, plus its input errors."""

from __future__ import annotations

import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from gaitcore.calibration import SensorCalibration
from gaitcore.conventions import G_MPS2
from gaitcore.errors import CalibrationError, ConfigurationError, NotEnoughGaitError, SignalError
from gaitcore.pipeline import AnalysisConfig, SensorInput, analyze_session, resolve_configuration
from gaitcore.simulate import SimulatedRecording, simulate, small_suite

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
from accuracy import lengths_of, walkway_lengths_m

SCENARIOS = {sc.kind: sc for sc in small_suite()}


def _inputs(rec: SimulatedRecording) -> dict[str, SensorInput]:
    return {loc: SensorInput(s.acc_mps2, s.gyr_radps, s.clipped) for loc, s in rec.sensors.items()}


def _step_errors_m(rec: SimulatedRecording, config: AnalysisConfig) -> np.ndarray:
    analysis = analyze_session(rec.time_s, rec.sample_rate_hz, _inputs(rec), lengths_of(rec), config)
    truth = walkway_lengths_m(rec)
    est_t = np.array([s.heel_strike_s for s in analysis.steps])
    errors = []
    for i in range(len(rec.steps.side)):
        j = int(np.argmin(np.abs(est_t - rec.steps.heel_strike_s[i])))
        step = analysis.steps[j]
        if abs(est_t[j] - rec.steps.heel_strike_s[i]) > 0.1 or step.flags or rec.steps.turning[i]:
            continue
        errors.append(step.length_m - truth[i])
    return np.asarray(errors)


@pytest.mark.parametrize(
    ("kind", "mae_m", "max_m"),
    [
        # The published MCID for PD step length is 3.6 cm: errors must sit well below it.
        # Measured (seed 7): normal 0.5 / 1.5 cm, pd 0.7 / 1.4, stumble 0.5 / 1.1, asymmetric 0.8 / 2.3.
        ("normal", 0.02, 0.035),
        ("pd", 0.02, 0.035),
        ("stumble", 0.02, 0.035),
        # Legs of unequal length: the pelvis stands tilted (hip_height_offsets_m) — without that the geometry
        # was off by 4.9 / 8.7 cm; with the standing mounting angle alone (θ ≈ 0 assumed) 5 cm.
        ("asymmetric", 0.02, 0.04),
    ],
)
def test_four_sensor_step_length_against_truth(kind: str, mae_m: float, max_m: float) -> None:
    rec = simulate(SCENARIOS[kind], seed=7)
    err = _step_errors_m(rec, AnalysisConfig(sensors=4, method="best"))
    assert err.size >= 4, "too few matched, unflagged steps to judge"
    assert np.mean(np.abs(err)) < mae_m
    assert np.max(np.abs(err)) < max_m


@pytest.mark.parametrize(
    ("kind", "mae_m", "max_m"),
    [
        # 2 sensors (shanks only), from the raw signals: ankle-anchored strides between foot-flat phases, the
        # sensor position fitted. Measured (seed 7, 2026-12-22): normal 0.9 / 1.5 cm, pd 1.0 / 2.2, stumble
        # 1.4 / 3.1, turns 1.2 / 2.3, asymmetric 4.0 / 7.8 (50 Hz; the left/right split of a stride rests on
        # the standing start and the closing step: 8 steps here). Before: 37.7 % MAE on the standard suite.
        ("normal", 0.02, 0.035),
        ("pd", 0.03, 0.05),
        ("stumble", 0.025, 0.045),
        ("turns", 0.02, 0.035),
        ("asymmetric", 0.05, 0.10),
    ],
)
def test_two_sensor_step_length_against_truth(kind: str, mae_m: float, max_m: float) -> None:
    rec = simulate(SCENARIOS[kind], seed=7)
    err = _step_errors_m(rec, AnalysisConfig(sensors=2, method="best"))
    assert err.size >= 4, "too few matched, unflagged steps to judge"
    assert np.mean(np.abs(err)) < mae_m
    assert np.max(np.abs(err)) < max_m


def test_three_sensor_step_length_either_thigh() -> None:
    rec = simulate(SCENARIOS["normal"], seed=7)
    for thigh in ("left", "right"):
        err = _step_errors_m(rec, AnalysisConfig(sensors=3, thigh=thigh, method="best"))  # type: ignore[arg-type]
        assert err.size >= 4
        assert np.mean(np.abs(err)) < 0.02  # measured 0.8 / 0.7 cm (the geometry alone 1.6 / 1.7 cm)


@pytest.mark.parametrize("kind", ["normal", "pd", "asymmetric", "turns"])
def test_three_sensor_fusion_with_the_integration_beats_the_geometry_alone(kind: str) -> None:
    """3 sensors: each step is the geometry's (the missing thigh predicted) averaged with the shanks'
    double integration (``three_sensor_integration_weight``). Against the walkway, with either thigh
    (measured, seed 7, cm, geometry alone → fused): normal 1.6 / 1.7 → 0.8 / 0.7, pd 2.1 / 1.6 → 1.2 / 1.1,
    asymmetric 7.6 / 7.6 → 2.3 / 3.4 (the geometry's symmetric thigh), turns 7.2 / 3.2 → 4.0 / 1.6."""
    rec = simulate(SCENARIOS[kind], seed=7)
    for thigh in ("left", "right"):
        base = AnalysisConfig(sensors=3, thigh=thigh, method="best")  # type: ignore[arg-type]
        fused = _step_errors_m(rec, base)
        alone = _step_errors_m(rec, replace(base, three_sensor_integration_weight=0.0))
        assert fused.size >= 4
        assert np.mean(np.abs(fused)) < 0.8 * np.mean(np.abs(alone)), (thigh, fused, alone)


@pytest.mark.parametrize("thigh", ["left", "right"])
def test_three_sensor_backward_walk_keeps_both_legs_backward(thigh: str) -> None:
    """Walking backward: the measured leg's knee corrects its sensors' forward/backward sign, and the shank
    without a thigh follows it (both legs walk the same way). Before, that shank kept the swing-asymmetry
    sign — mirrored — and every other step came out 9–13 cm for a true 40–45 cm (backward-* sessions of the
    standard suite); now every step is flagged ``backward`` and its length is the walkway's (reported
    positive along the direction of progression; measured MAE 1.0 / 1.1 cm here, 1.7 / 2.1 with the
    geometry alone)."""
    rec = simulate(SCENARIOS["backward"], seed=7)
    config = AnalysisConfig(sensors=3, thigh=thigh, method="best")  # type: ignore[arg-type]
    analysis = analyze_session(rec.time_s, rec.sample_rate_hz, _inputs(rec), lengths_of(rec), config)
    other = "right" if thigh == "left" else "left"
    assert any(w.startswith(f"{other}_shank: forward/backward sign taken from") for w in analysis.warnings)
    # and the configuration says what it cannot measure (the asymmetric sessions: docs/observer.md §4)
    assert any(
        w.startswith(f"{other}_thigh: predicted from the other leg") and "left/right" in w
        for w in analysis.warnings
    )
    truth = walkway_lengths_m(rec)  # backward steps: negative (the heel prints go backward)
    est_t = np.array([s.heel_strike_s for s in analysis.steps])
    errors = []
    for i in range(len(rec.steps.side)):
        j = int(np.argmin(np.abs(est_t - rec.steps.heel_strike_s[i])))
        step = analysis.steps[j]
        if abs(est_t[j] - rec.steps.heel_strike_s[i]) > 0.1 or rec.steps.transition[i]:
            continue  # (the first step from standing and the closing one)
        assert "backward" in step.flags, (i, step)
        if step.flags - {"backward"}:
            continue
        errors.append(step.length_m - abs(truth[i]))
    assert len(errors) >= 4
    # 1.5 cm: below the geometry alone (1.7 / 2.1 cm), so the fusion with the integration (its sign turned
    # for backward steps) must have happened
    assert float(np.mean(np.abs(errors))) < 0.015, errors


def test_three_sensor_integration_weight_is_validated() -> None:
    for bad in (-0.1, 1.5, math.nan):
        with pytest.raises(ConfigurationError, match="three_sensor_integration_weight"):
            AnalysisConfig(three_sensor_integration_weight=bad)


def test_best_beats_paper_on_tilt() -> None:
    rec = simulate(SCENARIOS["normal"], seed=3)
    rmse = {}
    for method in ("best", "paper"):
        a = analyze_session(
            rec.time_s,
            rec.sample_rate_hz,
            _inputs(rec),
            lengths_of(rec),
            AnalysisConfig(sensors=4, method=method),
        )
        err = np.degrees(
            np.angle(np.exp(1j * (a.segments["left_shank"].tilt_rad - rec.tilt_rad["left_shank"])))
        )
        rmse[method] = math.sqrt(float(np.mean(err[~rec.standing] ** 2)))
    assert rmse["best"] < 1.0  # measured 0.5° (2.7° before the knee constraint and the stride-mean gravity)
    assert rmse["best"] < rmse["paper"]


@pytest.mark.parametrize(
    ("kind", "seed", "rmse_deg", "max_deg"),
    [
        # issue 8: RMSE ≤ 1.5°, max ≤ 3° — from the raw 3-axis signals (estimated calibration, ψ, biases).
        # Measured (worst segment): normal 0.3 / 0.6°, pd 0.3 / 0.5°, stumble 0.4 / 0.7°, turns 1.0 / 1.4°
        # (straight parts).
        ("normal", 7, 0.6, 1.0),
        ("pd", 7, 0.7, 1.0),
        ("stumble", 7, 0.6, 1.0),
        ("turns", 5, 1.5, 2.5),
    ],
)
def test_four_sensor_tilt_accuracy_from_raw_signals(
    kind: str, seed: int, rmse_deg: float, max_deg: float
) -> None:
    rec = simulate(SCENARIOS[kind], seed=seed)
    a = analyze_session(
        rec.time_s, rec.sample_rate_hz, _inputs(rec), lengths_of(rec), AnalysisConfig(sensors=4)
    )
    walking = ~rec.standing & ~rec.turning
    for segment in ("shank", "thigh"):
        err = np.concatenate(
            [
                np.degrees(np.angle(np.exp(1j * (a.segments[loc].tilt_rad - rec.tilt_rad[loc]))))[walking]
                for loc in (f"left_{segment}", f"right_{segment}")
            ]
        )
        assert math.sqrt(float(np.mean(err**2))) < rmse_deg, segment
        assert float(np.max(np.abs(err))) < max_deg, segment


def test_heel_strikes_match_truth_and_turn_steps_are_flagged() -> None:
    rec = simulate(SCENARIOS["turns"], seed=5)
    a = analyze_session(
        rec.time_s, rec.sample_rate_hz, _inputs(rec), lengths_of(rec), AnalysisConfig(method="best")
    )
    for side in ("left", "right"):
        est = a.heel_strikes_s[side]
        for t in rec.heel_strikes_s[side]:
            assert np.min(np.abs(est - t)) <= 0.08, f"{side} heel strike at {t:.2f} s not found"
    est_t = np.array([s.heel_strike_s for s in a.steps])
    turning_truth = rec.steps.heel_strike_s[rec.steps.turning]
    assert turning_truth.size > 0
    for t in turning_truth:
        step = a.steps[int(np.argmin(np.abs(est_t - t)))]
        assert "turning" in step.flags


def test_auto_configuration_uses_what_is_there() -> None:
    four = {"left_shank", "right_shank", "left_thigh", "right_thigh"}
    assert resolve_configuration(four, "auto", None) == (4, None)
    assert resolve_configuration(four - {"right_thigh"}, "auto", None) == (3, "left")
    assert resolve_configuration({"left_shank", "right_shank", "pelvis"}, "auto", None) == (2, None)
    with pytest.raises(ConfigurationError, match="'right_thigh' is missing"):
        resolve_configuration(four - {"right_thigh"}, 4, None)
    with pytest.raises(ConfigurationError, match="'left_shank' is missing"):
        resolve_configuration(four - {"left_shank"}, "auto", None)
    with pytest.raises(ConfigurationError, match="'right_thigh' is missing"):
        resolve_configuration({"left_shank", "right_shank", "left_thigh"}, 3, "right")


def test_standing_only_recording_reports_not_enough_gait() -> None:
    rec = simulate(SCENARIOS["normal"], seed=1)
    quiet = np.flatnonzero(~rec.standing)[0]  # the standing period before the first step
    assert quiet >= 2 * rec.sample_rate_hz
    inputs = {
        loc: SensorInput(
            s.acc_mps2[:quiet],
            s.gyr_radps[:quiet],
            calibration=SensorCalibration(s.sensor_to_sagittal, math.nan, True, 0.0, 1.0),
        )
        for loc, s in rec.sensors.items()
    }
    with pytest.raises(NotEnoughGaitError, match="found 0 steps; at least 4"):
        analyze_session(rec.time_s[:quiet], rec.sample_rate_hz, inputs, lengths_of(rec))
    # Without a known mounting the calibration itself says why: there is no walking to find the plane from.
    raw = {loc: SensorInput(s.acc_mps2[:quiet], s.gyr_radps[:quiet]) for loc, s in rec.sensors.items()}
    with pytest.raises(CalibrationError):
        analyze_session(rec.time_s[:quiet], rec.sample_rate_hz, raw, lengths_of(rec))


def test_low_sample_rate_and_bad_shapes_are_refused() -> None:
    rec = simulate(SCENARIOS["normal"], seed=1)
    with pytest.raises(SignalError, match="below the minimum of 40 Hz"):
        analyze_session(rec.time_s, 30.0, _inputs(rec), lengths_of(rec))
    bad = _inputs(rec)
    bad["left_shank"] = SensorInput(bad["left_shank"].acc_mps2[:-5], bad["left_shank"].gyr_radps)
    with pytest.raises(SignalError, match="left_shank"):
        analyze_session(rec.time_s, rec.sample_rate_hz, bad, lengths_of(rec))


def test_unknown_method_is_a_configuration_error() -> None:
    rec = simulate(SCENARIOS["normal"], seed=1)
    with pytest.raises(ConfigurationError, match="unknown estimator method 'magic'"):
        analyze_session(
            rec.time_s, rec.sample_rate_hz, _inputs(rec), lengths_of(rec), AnalysisConfig(method="magic")
        )


def test_tilt_next_to_a_turn_keeps_the_stride_mean_correction() -> None:
    """The standard suite's long walk with a turn: the stride-mean gravity correction is carried across the
    turn (held and interpolated) instead of ramping to 0 on both sides of it, where the thigh was 3.6° off."""
    from accuracy import SEED
    from gaitcore.simulate import standard_suite

    k = next(i for i, sc in enumerate(standard_suite()) if sc.name == "normal-long-medium-100hz")
    rec = simulate(standard_suite()[k], seed=SEED + k)
    a = analyze_session(
        rec.time_s, rec.sample_rate_hz, _inputs(rec), lengths_of(rec), AnalysisConfig(sensors=4)
    )
    straight = ~rec.standing & ~rec.turning
    for loc in ("left_thigh", "right_thigh", "left_shank", "right_shank"):
        err = np.degrees(np.angle(np.exp(1j * (a.segments[loc].tilt_rad - rec.tilt_rad[loc]))))[straight]
        assert np.max(np.abs(err)) < 2.5, loc  # measured ≤ 2.0° (3.6° on the left thigh before)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_a_shank_with_the_largest_offset_along_gravity_keeps_the_standing_start(sign: float) -> None:
    """40 mg on each axis, all adding up along gravity (69 mg: ‖a‖ − G ≈ ±0.68 m/s² while still): the shank
    still stands, so the 2-sensor step split keeps its standing anchor (no step ``weak_anchor``). With a
    0.5 m/s² level test its standing was lost and every step of the walk came out ``weak_anchor``."""
    rec = simulate(SCENARIOS["normal"], seed=7)
    inputs = _inputs(rec)
    loc = "right_shank"
    raw = rec.sensors[loc]
    still = raw.acc_mps2[rec.standing].mean(axis=0)
    offset = sign * 0.040 * G_MPS2 * math.sqrt(3.0) * still / np.linalg.norm(still)
    inputs[loc] = SensorInput(raw.acc_mps2 + offset, raw.gyr_radps, raw.clipped)
    analysis = analyze_session(
        rec.time_s, rec.sample_rate_hz, inputs, lengths_of(rec), AnalysisConfig(sensors=2, method="best")
    )
    assert len(analysis.steps) >= 10
    assert not [s for s in analysis.steps if "weak_anchor" in s.flags]
