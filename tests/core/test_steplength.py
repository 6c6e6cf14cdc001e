"""Step length: analytic oracles for each building block, then simulate-then-estimate with the TRUE tilt
angles (and, for the 2-sensor integration, the true φ and biases), so the geometry is tested, not an
estimator."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from gaitcore.anthropometry import SegmentLengths
from gaitcore.conventions import G_MPS2, SIDES, Side
from gaitcore.errors import ConfigurationError, NotEnoughGaitError, SignalError
from gaitcore.simulate import GaitScenario, SensorErrorConfig, SimulatedRecording, simulate
from gaitcore.steplength import (
    FootModel,
    IntegrationConfig,
    StepLength,
    ThighPredictionConfig,
    ankle_height_above_floor_m,
    ankle_height_difference_m,
    ankle_strides_m,
    ankle_to_ankle_m,
    backward_like,
    fit_ankle_lever_m,
    flag_steps,
    foot_flat_intervals,
    fuse_step_lengths,
    geometry_step_lengths,
    heel_correction_m,
    heel_forward_of_ankle_m,
    hip_height_offsets_m,
    inertial_acceleration_mps2,
    integrate_displacement_m,
    integrated_step_lengths,
    predict_missing_thigh_rad,
    solve_alternating_steps,
    step_windows,
    swing_intervals,
    three_sensor_step_lengths,
    trailing_pitch_from_height_rad,
    trailing_pitch_rad,
)
from gaitcore.types import FloatArray, SegmentSignals, TiltEstimate

L = SegmentLengths(0.43, 0.41, 0.45, 0.47, 0.055, 0.075, 0.14)


# ------------------------------------------------------------------------------------- analytic oracles


def test_ankle_to_ankle_known_angles() -> None:
    th = np.radians([10.0, 25.0, -40.0, -8.0])  # lead shank, lead thigh, trail shank, trail thigh
    got = ankle_to_ankle_m(*th, L, "left")
    want = 0.45 * math.sin(th[1]) + 0.43 * math.sin(th[0]) - 0.47 * math.sin(th[3]) - 0.41 * math.sin(th[2])
    assert float(got) == pytest.approx(want, abs=1e-12)
    # Right leading uses the right leg's lengths with the lead angles.
    got_r = ankle_to_ankle_m(*th, L, "right")
    want_r = 0.47 * math.sin(th[1]) + 0.41 * math.sin(th[0]) - 0.45 * math.sin(th[3]) - 0.43 * math.sin(th[2])
    assert float(got_r) == pytest.approx(want_r, abs=1e-12)


def test_straight_legs_at_rest_give_zero() -> None:
    assert float(ankle_to_ankle_m(0.0, 0.0, 0.0, 0.0, L, "left")) == 0.0
    assert float(ankle_height_difference_m(0.0, 0.0, 0.0, 0.0, L, "left")) == pytest.approx(
        0.43 + 0.45 - 0.41 - 0.47
    )
    assert (
        float(heel_correction_m(0.0, 0.0, L, FootModel(lead_ankle_angle_rad=0.0, trail_ankle_angle_rad=0.0)))
        == 0.0
    )


def test_inverted_pendulum_step() -> None:
    # Straight legs (θ_t = θ_s) at ±α: ankle-to-ankle = 2 (L_t + L_s) sin α for a symmetric leg.
    sym = SegmentLengths(0.42, 0.42, 0.45, 0.45, 0.05, 0.07, 0.13)
    a = math.radians(20.0)
    assert float(ankle_to_ankle_m(a, a, -a, -a, sym, "right")) == pytest.approx(2 * 0.87 * math.sin(a))


def test_heel_offsets() -> None:
    # Foot flat: heel (print) d behind the ankle, both references.
    for ref in ("print", "heel"):
        assert float(heel_forward_of_ankle_m(0.0, L, ref)) == pytest.approx(-0.055)  # type: ignore[arg-type]
    # Flat feet give zero correction whatever the model.
    for ref in ("print", "heel"):
        foot = FootModel(
            lead_ankle_angle_rad=0.0, trail_ankle_angle_rad=0.0, trail_pitch="nominal", reference=ref
        )  # type: ignore[arg-type]
        assert float(heel_correction_m(0.0, 0.0, L, foot)) == 0.0
    # A foot on its heel: R(β)(−d, −h). A foot on its ball left its print (a + d) behind the MTP joints.
    b = math.radians(15.0)
    assert float(heel_forward_of_ankle_m(b, L)) == pytest.approx(-0.055 * math.cos(b) + 0.075 * math.sin(b))
    b = math.radians(-30.0)
    mtp_x = 0.14 * math.cos(b) + 0.075 * math.sin(b)
    assert float(heel_forward_of_ankle_m(b, L, "print")) == pytest.approx(mtp_x - 0.195)
    assert float(heel_forward_of_ankle_m(b, L, "heel")) == pytest.approx(
        -0.055 * math.cos(b) + 0.075 * math.sin(b)
    )
    # Continuity at β = 0.
    eps = 1e-7
    assert float(heel_forward_of_ankle_m(-eps, L)) == pytest.approx(
        float(heel_forward_of_ankle_m(eps, L)), abs=1e-6
    )


def test_trailing_pitch_inverts_ankle_height() -> None:
    beta = np.radians(np.linspace(-60.0, 0.0, 13))
    y = ankle_height_above_floor_m(beta, L)
    np.testing.assert_allclose(trailing_pitch_from_height_rad(y, L), beta, atol=1e-9)
    assert float(trailing_pitch_from_height_rad(0.05, L)) == 0.0  # lower than flat: foot flat


def test_heel_correction_height_mode_recovers_true_pitch() -> None:
    # Build a consistent posture: lead foot on its heel at β_l, trail foot on its ball at β_t.
    beta_l, beta_t = math.radians(15.0), math.radians(-30.0)
    dy = float(ankle_height_above_floor_m(beta_l, L) - ankle_height_above_floor_m(beta_t, L))
    th_l, th_t = math.radians(5.0), math.radians(-40.0)
    foot = FootModel(lead_ankle_angle_rad=beta_l - th_l, trail_height_std_m=0.0)  # the exact inversion
    got = float(heel_correction_m(th_l, th_t, L, foot, ankle_height_difference_m=dy))
    want = float(heel_forward_of_ankle_m(beta_l, L) - heel_forward_of_ankle_m(beta_t, L))
    assert got == pytest.approx(want, abs=1e-9)
    # the default weighs the nominal pitch (θ_s,trail + 14° = −26°) in, a little: here the height pins β down
    default = float(
        heel_correction_m(
            th_l, th_t, L, FootModel(lead_ankle_angle_rad=beta_l - th_l), ankle_height_difference_m=dy
        )
    )
    assert default == pytest.approx(want, abs=0.005)


def test_trailing_pitch_is_the_exact_inversion_with_a_precise_height() -> None:
    beta = np.radians(np.linspace(-55.0, 0.0, 12))
    y = ankle_height_above_floor_m(beta, L)
    got = trailing_pitch_rad(y, np.zeros_like(beta), L, height_std_m=1e-6, pitch_std_rad=math.radians(15.0))
    np.testing.assert_allclose(got, beta, atol=math.radians(0.1))  # Newton's, after a 2° grid
    exact = trailing_pitch_rad(y, np.zeros_like(beta), L, height_std_m=0.0, pitch_std_rad=1.0)
    np.testing.assert_allclose(exact, beta, atol=1e-9)


def test_trailing_pitch_is_the_minimum_of_its_objective() -> None:
    """Independent reference: the objective's minimum over a fine grid (0.003° apart). Where two local minima
    cost nearly the same either pitch is right; the objective reached is what is compared."""
    rng = np.random.default_rng(4)
    y = rng.uniform(0.05, 0.2, 400)  # up to beyond what the foot can reach (R ≈ 0.16 m)
    nominal = np.radians(rng.uniform(-70.0, 5.0, 400))
    sy, sb = 0.01, math.radians(15.0)
    a, h = L.ankle_to_mtp_m, L.ankle_height_m

    def objective(beta: np.ndarray) -> np.ndarray:
        yy, nn = (y, nominal) if beta.ndim == 1 else (y[:, None], nominal[:, None])
        return ((-a * np.sin(beta) + h * np.cos(beta) - yy) / sy) ** 2 + ((beta - nn) / sb) ** 2

    got = trailing_pitch_rad(y, nominal, L, sy, sb)
    assert np.all((got <= 0.0) & (got >= -math.atan2(a, h)))
    fine = np.linspace(-math.atan2(a, h), 0.0, 20001)
    best = objective(fine[None, :]).min(axis=1)
    np.testing.assert_allclose(objective(got), best, rtol=1e-6, atol=1e-6)


def test_trailing_pitch_with_a_foot_measured_short_stays_near_the_truth() -> None:
    """A heel lifted far (fast walking): the ankle stands nearly above the ball of the foot, where its height
    barely changes with the pitch. The clinic entered the ankle-to-MTP length 2 cm short: the exact inversion
    finds no pitch that high and lands at the upright foot; weighed against the nominal pitch it stays close."""
    true_foot = SegmentLengths(0.43, 0.41, 0.45, 0.47, 0.055, 0.075, 0.17)
    entered = SegmentLengths(0.43, 0.41, 0.45, 0.47, 0.055, 0.075, 0.15)
    beta_true = math.radians(-42.0)
    y = float(ankle_height_above_floor_m(beta_true, true_foot))
    nominal = math.radians(-32.0)  # θ_s,trail + trail_ankle_angle_rad, 10° off
    print_true = float(heel_forward_of_ankle_m(beta_true, true_foot))
    errors = {}
    for std in (0.0, FootModel().trail_height_std_m):
        beta = float(trailing_pitch_rad(y, nominal, entered, std, FootModel().trail_pitch_std_rad))
        errors[std] = abs(float(heel_forward_of_ankle_m(beta, entered)) - print_true)
    assert errors[0.0] > 0.05  # the heel print 5 cm off: a step 5 cm long
    assert errors[FootModel().trail_height_std_m] < 0.01


def test_inertial_acceleration_of_a_sensor_at_rest_is_zero() -> None:
    phi = np.radians(np.linspace(-80, 80, 17))
    f = np.column_stack([G_MPS2 * np.sin(phi) + 0.2, G_MPS2 * np.cos(phi) - 0.1, np.zeros_like(phi)])
    a = inertial_acceleration_mps2(f, phi, np.array([0.2, -0.1]))
    np.testing.assert_allclose(a, 0.0, atol=1e-12)


def test_integrator_constant_acceleration() -> None:
    fs, T, a = 100.0, 0.8, 1.7
    acc = np.full(round(T * fs) + 1, a)
    x, v = integrate_displacement_m(acc, fs, "paper", initial_velocity_mps=0.3)
    assert x == pytest.approx(0.3 * T + 0.5 * a * T**2, rel=1e-12)
    assert v[-1] == pytest.approx(0.3 + a * T)


def test_zupt_removes_constant_bias_exactly() -> None:
    fs = 100.0
    t = np.arange(0, 81) / fs
    T = t[-1]
    # A true motion starting and ending at rest (x = D·smoothstep) plus a constant accelerometer bias.
    D = 0.9
    u = t / T
    acc_true = D * (60 * u - 180 * u**2 + 120 * u**3) / T**2
    x_true, _ = integrate_displacement_m(acc_true, fs, "paper")
    x, v = integrate_displacement_m(acc_true + 0.37, fs, "zupt")
    assert x == pytest.approx(x_true, abs=1e-12)
    assert v[-1] == pytest.approx(0.0, abs=1e-12)
    assert x_true == pytest.approx(D, abs=1e-3)
    with pytest.raises(ConfigurationError):
        integrate_displacement_m(acc_true, fs, "magic")  # type: ignore[arg-type]


def test_polynomial_reproduces_a_polynomial_thigh() -> None:
    fs, n = 100.0, 400
    swings_m = np.array([[20, 80], [220, 280]])
    swings_x = np.array([[120, 180], [320, 380]])
    k = np.arange(n)
    coef = [0.3, -2.0, 9.0, -12.0, 5.0]  # θ(u) on u ∈ [0, 1]

    def poly(u: FloatArray) -> FloatArray:
        return np.asarray(sum(c * u**j for j, c in enumerate(coef)), dtype=np.float64)

    thigh = np.zeros(n)
    truth = np.zeros(n)
    for a, b in swings_m:
        thigh[a : b + 1] = poly((k[a : b + 1] - a) / (b - a))
    for a, b in swings_x:
        truth[a : b + 1] = poly((k[a : b + 1] - a) / (b - a))
    zeros = np.zeros(n)
    for time_base in ("raw", "normalised"):
        cfg = ThighPredictionConfig(time_base=time_base, stance="shank")  # type: ignore[arg-type]
        got = predict_missing_thigh_rad(thigh, zeros, zeros, swings_m, swings_x, fs, cfg)
        for a, b in swings_x:
            np.testing.assert_allclose(got[a : b + 1], truth[a : b + 1], atol=1e-9)


def test_polynomial_normalised_handles_a_longer_swing() -> None:
    fs, n = 100.0, 300
    swings_m = np.array([[20, 80]])
    swings_x = np.array([[120, 200]])  # 33 % longer swing
    k = np.arange(n)
    thigh = np.zeros(n)
    thigh[20:81] = 0.5 * np.sin(np.pi * (k[20:81] - 20) / 60)
    got = predict_missing_thigh_rad(thigh, np.zeros(n), np.zeros(n), swings_m, swings_x, fs)
    np.testing.assert_allclose(got[[120, 160, 200]], [0.0, 0.5, 0.0], atol=2e-3)
    with pytest.raises(NotEnoughGaitError):
        predict_missing_thigh_rad(thigh, np.zeros(n), np.zeros(n), np.zeros((0, 2), np.int64), swings_x, fs)


def test_stance_offset_models() -> None:
    n = 300
    swings_m = np.array([[20, 60], [160, 200]])
    swings_x = np.array([[90, 130], [230, 270]])
    thigh = np.full(n, 0.1)  # knee flexed 0.1 rad in the measured stance (shank 0)
    shank_x = np.linspace(-0.3, 0.3, n)
    for stance in ("offset", "phase"):
        got = predict_missing_thigh_rad(
            thigh,
            np.zeros(n),
            shank_x,
            swings_m,
            swings_x,
            100.0,
            ThighPredictionConfig(stance=stance),  # type: ignore[arg-type]
        )
        np.testing.assert_allclose(got[131:230], shank_x[131:230] + 0.1, atol=1e-12)


def test_swing_intervals_pairs_latest_toe_off() -> None:
    got = swing_intervals([5, 40, 45, 120], [30, 60, 100, 150])
    np.testing.assert_array_equal(got, [[5, 30], [45, 60], [120, 150]])


def test_solve_alternating_steps_exact_and_unanchored() -> None:
    s = np.array([0.45, 0.62, 0.55, 0.63, 0.54, 0.64, 0.56, 0.20])
    D = np.concatenate([[s[0]], s[1:] + s[:-1]])
    got = solve_alternating_steps(D, anchor_m=float(D[0]), smoothness=0.0, symmetry=0.0)
    np.testing.assert_allclose(got, s, atol=1e-9)
    # Without an anchor the split is decided by the weak symmetry prior: the sums still hold.
    got = solve_alternating_steps(D, anchor_m=None)
    np.testing.assert_allclose(got[1:] + got[:-1], D[1:], atol=0.02)


def _asymmetric_bout(n: int, left_m: float, right_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Steps of a bout from standing to standing: initiation, alternating left/right steps, closing ≈ 0."""
    s = np.where(np.arange(n) % 2 == 0, left_m, right_m)
    s[0], s[-1] = 0.5 * left_m, 0.0
    return s, np.concatenate([[s[0]], s[1:] + s[:-1]])


def test_constant_asymmetry_prior_is_exact_for_a_constant_asymmetry() -> None:
    """Exact strides of a gait with a constant 14 cm left/right difference, anchored at both ends: the
    constant-asymmetry prior is satisfied by the truth, so the solution is the truth (to 0.5 mm: the weak
    symmetry prior stays on the initiation and closing steps). A symmetry prior of the same weight pulls the
    difference towards zero instead."""
    s, D = _asymmetric_bout(24, 0.66, 0.52)
    got = solve_alternating_steps(D, anchor_m=float(D[0]), end_anchor_m=0.0, constant_asymmetry=0.2)
    np.testing.assert_allclose(got, s, atol=5e-4)
    pulled = solve_alternating_steps(D, anchor_m=float(D[0]), end_anchor_m=0.0, symmetry=0.2)
    inner = slice(2, -2)
    diff = float(np.mean(pulled[inner][::2]) - np.mean(pulled[inner][1::2]))
    assert abs(diff) < 0.5 * abs(0.66 - 0.52), diff  # measured 0.017 of the true 0.140 (exact strides)
    # no anchor: the prior has nothing to hold the split against, and the old symmetry prior decides
    np.testing.assert_array_equal(
        solve_alternating_steps(D, constant_asymmetry=0.2), solve_alternating_steps(D)
    )


def test_constant_asymmetry_prior_stops_stride_errors_accumulating() -> None:
    """Independent stride errors (1.5 cm) on a 60-step asymmetric bout: with the symmetry prior they
    accumulate in the left/right split (a random walk pinned at the two anchors), with the constant-asymmetry
    prior each splits between its two steps. Over 200 draws the RMS step error falls by more than 40 %
    (measured 3.6 → 1.7 cm; on 40 steps 2.9 → 1.9), and the bout's left/right difference is unbiased: its
    mean within 0.7 cm of the truth's 14 cm (one bout's is only as good as the anchors: ±3 cm here)."""
    rng = np.random.default_rng(11)
    s, D0 = _asymmetric_bout(60, 0.66, 0.52)
    rms_old, rms_new, diffs = [], [], []
    for _ in range(200):
        D = D0 + np.concatenate([[0.0], rng.normal(0.0, 0.015, D0.size - 1)])
        old = solve_alternating_steps(D, anchor_m=float(D[0]), end_anchor_m=0.0)
        new = solve_alternating_steps(D, anchor_m=float(D[0]), end_anchor_m=0.0, constant_asymmetry=0.2)
        rms_old.append(float(np.sqrt(np.mean((old - s) ** 2))))
        rms_new.append(float(np.sqrt(np.mean((new - s) ** 2))))
        diffs.append(float(np.mean(new[2:-2][::2]) - np.mean(new[2:-2][1::2])))
    assert np.mean(rms_new) < 0.6 * np.mean(rms_old), (np.mean(rms_old), np.mean(rms_new))
    assert abs(float(np.mean(diffs)) - 0.14) < 0.007, np.mean(diffs)


def _step(side: str, hs: int, length: float, *flags: str) -> StepLength:
    return StepLength(side, hs, hs - 50, hs / 100.0, 0.5, length, flags=frozenset(flags))  # type: ignore[arg-type]


def test_fuse_step_lengths_averages_matching_usable_steps() -> None:
    geometry = (
        _step("left", 100, 0.60),
        _step("right", 150, 0.50, "weak_anchor"),  # informational: still in the means, fused
        _step("left", 200, 0.62, "implausible_length"),  # not usable: kept as it is
        _step("right", 250, 0.40, "backward"),  # reported positive; the integration's is along the facing x
        _step("left", 300, 0.55),  # no integrated step at this heel strike
        _step("right", 350, 0.52),
    )
    integrated = (
        _step("left", 100, 0.70, "weak_anchor"),
        _step("right", 150, 0.56),
        _step("left", 200, 0.60),
        _step("right", 250, 0.44, "backward"),
        _step("right", 350, -0.30),  # the two disagree on the direction: the geometry's
    )
    got = fuse_step_lengths(geometry, integrated, 0.5)
    np.testing.assert_allclose([s.length_m for s in got], [0.65, 0.53, 0.62, 0.42, 0.55, 0.52], atol=1e-12)
    assert [s.flags for s in got] == [s.flags for s in geometry]  # the geometry's flags
    np.testing.assert_allclose(fuse_step_lengths(geometry, integrated, 0.0)[0].length_m, 0.60)
    np.testing.assert_allclose(fuse_step_lengths(geometry, integrated, 1.0)[0].length_m, 0.70)
    with pytest.raises(ConfigurationError):
        fuse_step_lengths(geometry, integrated, 1.5)


def test_backward_like_turns_the_integration_into_the_geometry_convention() -> None:
    """A backward walk: the geometry reports the step positive and flagged, the integration (frames turned
    round by the leg-sign check) negative and unflagged; only the geometry's backward heel strikes change."""
    geometry = (_step("left", 100, 0.40, "backward"), _step("right", 150, 0.50))
    integrated = (_step("left", 100, -0.42), _step("right", 150, 0.52), _step("left", 200, -0.3))
    got = backward_like(integrated, geometry)
    assert [s.length_m for s in got] == [0.42, 0.52, -0.3]
    assert [sorted(s.flags) for s in got] == [["backward"], [], []]


def test_step_windows_bouts_and_irregular() -> None:
    steps = step_windows({"left": [100, 210, 900], "right": [150, 205 + 60]}, 100.0, max_step_s=2.5)
    assert [s.side for s in steps] == ["left", "right", "left", "right", "left"]
    assert steps[0].flags == {"bout_start"}
    assert steps[0].start_idx == -1
    assert math.isnan(steps[0].duration_s)
    assert steps[1].start_idx == 100
    assert steps[1].duration_s == pytest.approx(0.5)
    assert steps[4].flags == {"bout_start"}
    assert steps[4].bout == 1
    steps = step_windows({"left": [100, 200, 300], "right": [150]}, 100.0)
    assert "irregular" in steps[3].flags
    with pytest.raises(SignalError):
        step_windows({"left": [100, 90]}, 100.0)
    with pytest.raises(SignalError):
        step_windows({"left": [100], "right": [100]}, 100.0)


def test_flag_steps() -> None:
    hs = {"left": np.arange(100, 2000, 110), "right": np.arange(155, 2000, 110)}
    base = step_windows(hs, 100.0)
    rows = [s.__class__(**{**s.__dict__, "length_m": 0.6 + 0.01 * (i % 3)}) for i, s in enumerate(base)]
    rows[5] = rows[5].__class__(**{**rows[5].__dict__, "length_m": 1.0})  # outlier
    rows[7] = rows[7].__class__(**{**rows[7].__dict__, "length_m": 1.5})  # out of bounds
    n = 2100
    turning = np.zeros(n, dtype=bool)
    turning[rows[9].heel_strike_idx - 3] = True
    converged = np.ones(n, dtype=bool)
    converged[rows[10].heel_strike_idx] = False
    clipped = np.zeros(n, dtype=bool)
    clipped[rows[12].start_idx + 1] = True
    out = flag_steps(rows, turning=turning, converged=converged, clipped=clipped)
    assert len(out) == len(rows)  # flagged, never dropped
    assert "implausible_length" in out[5].flags
    assert "implausible_length" in out[7].flags
    assert "turning" in out[9].flags
    assert "not_converged" in out[10].flags
    assert "clipped" in out[12].flags
    clean = [i for i in range(1, len(out)) if i not in (5, 7, 9, 10, 12)]
    assert {i: sorted(out[i].flags) for i in clean if out[i].flags} == {}


# ------------------------------------------------------------------------------ simulate, then estimate


def _lengths(rec: SimulatedRecording) -> SegmentLengths:
    sl = rec.segment_lengths_m
    return SegmentLengths(
        sl["left_shank"],
        sl["right_shank"],
        sl["left_thigh"],
        sl["right_thigh"],
        heel_behind_ankle_m=-rec.heel_offset_m[0],
        ankle_height_m=-rec.heel_offset_m[1],
        ankle_to_mtp_m=rec.toe_offset_m[0],
    )


def _events(rec: SimulatedRecording) -> tuple[dict[Side, np.ndarray], dict[Side, np.ndarray]]:
    fs = rec.sample_rate_hz
    hs = {s: np.round(rec.heel_strikes_s[s] * fs).astype(np.int64) for s in SIDES}
    to = {s: np.round(rec.toe_offs_s[s] * fs).astype(np.int64) for s in SIDES}
    return hs, to


def _print_truth(rec: SimulatedRecording) -> FloatArray:
    """Walkway step length: striking heel print minus the other foot's latest heel print."""
    st = rec.steps
    last = {"left": 0.0, "right": 0.0}
    out = []
    for k in range(len(st)):
        side = str(st.side[k])
        other = "right" if side == "left" else "left"
        out.append(st.heel_x_m[k] - last[other])
        last[side] = float(st.heel_x_m[k])
    return np.asarray(out)


def _steady(rec: SimulatedRecording) -> np.ndarray:
    return ~rec.steps.transition & ~rec.steps.turning


def _rms(e: FloatArray) -> float:
    return float(np.sqrt(np.mean(e**2)))


_SCENARIOS = {kind: GaitScenario(name=kind, kind=kind) for kind in ("normal", "pd", "fast", "asymmetric")}


@pytest.fixture(scope="module")
def recordings() -> dict[str, SimulatedRecording]:
    return {kind: simulate(sc, seed=3) for kind, sc in _SCENARIOS.items()}


@pytest.mark.parametrize("kind", list(_SCENARIOS))
def test_four_sensor_with_true_angles(recordings: dict[str, SimulatedRecording], kind: str) -> None:
    rec = recordings[kind]
    hs, _ = _events(rec)
    m = _steady(rec)
    # Instantaneous heel (the simulator's StepTruth.length_m) and heel print (walkway) definitions.
    heel = geometry_step_lengths(
        rec.tilt_rad, hs, rec.sample_rate_hz, _lengths(rec), foot=FootModel(reference="heel")
    )
    prints = geometry_step_lengths(rec.tilt_rad, hs, rec.sample_rate_hz, _lengths(rec))
    assert len(heel) == len(rec.steps)
    ankle_err = np.array([s.ankle_length_m for s in heel]) - rec.steps.ankle_length_m
    heel_err = np.array([s.length_m for s in heel]) - rec.steps.length_m
    print_err = np.array([s.length_m for s in prints]) - _print_truth(rec)
    assert _rms(ankle_err[m]) < 0.006  # only the heel-strike sampling (±half a sample)
    assert _rms(heel_err[m]) < 0.02
    assert _rms(print_err[m]) < 0.03


def test_hip_height_offsets_of_unequal_legs() -> None:
    off = hip_height_offsets_m(L)  # left leg 0.45 + 0.43, right 0.47 + 0.41: equal
    assert abs(off["left"]) < 1e-12
    assert abs(off["right"]) < 1e-12
    uneven = SegmentLengths(0.44, 0.43, 0.46, 0.45, 0.055, 0.075, 0.14)
    off = hip_height_offsets_m(uneven)
    assert math.isclose(off["left"], 0.01)
    assert math.isclose(off["right"], -0.01)


def test_four_sensor_with_true_angles_and_unequal_legs() -> None:
    """Legs 2 cm apart in length: the pelvis stands tilted; ignoring it puts the trailing foot's pitch (from the
    vertical ankle difference) off and the step lengths alternate by several cm."""
    rec = simulate(
        GaitScenario(name="uneven", kind="normal", shank_m=(0.44, 0.43), thigh_m=(0.46, 0.45)), seed=3
    )
    hs, _ = _events(rec)
    m = _steady(rec)
    truth = _print_truth(rec)
    errs = {}
    for oblique in (True, False):
        steps = geometry_step_lengths(
            rec.tilt_rad, hs, rec.sample_rate_hz, _lengths(rec), pelvic_obliquity=oblique
        )
        errs[oblique] = _rms((np.array([s.length_m for s in steps]) - truth)[m])
    assert errs[True] < 0.02  # measured 1.3 cm RMS
    # measured 2.4 cm (2.7 with the exact height inversion, FootModel.trail_height_std_m = 0)
    assert errs[False] > 1.5 * errs[True]


@pytest.mark.parametrize("kind", ["normal", "pd", "fast"])
@pytest.mark.parametrize("thigh", ["left_thigh", "right_thigh"])
def test_three_sensor_with_true_angles(
    recordings: dict[str, SimulatedRecording], kind: str, thigh: str
) -> None:
    rec = recordings[kind]
    hs, to = _events(rec)
    tilt = {loc: v for loc, v in rec.tilt_rad.items() if loc != thigh}
    steps, missing, predicted = three_sensor_step_lengths(
        tilt,
        hs,
        to,
        rec.sample_rate_hz,
        _lengths(rec),
        foot=FootModel(reference="heel"),  # type: ignore[arg-type]
    )
    assert missing == thigh
    m = _steady(rec)
    err = np.array([s.length_m for s in steps]) - rec.steps.length_m
    assert _rms(err[m]) < 0.04
    walking = slice(int(min(v[1] for v in hs.values())), int(max(v[-2] for v in hs.values())))
    assert _rms((predicted - rec.tilt_rad[thigh])[walking]) < math.radians(6.0)


def _true_tilt_estimates(
    rec: SimulatedRecording,
) -> tuple[dict[Side, SegmentSignals], dict[Side, TiltEstimate], dict[Side, float]]:
    sig: dict[Side, SegmentSignals] = {}
    est: dict[Side, TiltEstimate] = {}
    lever: dict[Side, float] = {}
    for side in SIDES:
        sen = rec.sensors[f"{side}_shank"]
        R = sen.sensor_to_sagittal
        b_acc = sen.acc_bias_mps2 @ R.T
        b_gyr = sen.gyr_bias_radps @ R.T
        phi = rec.tilt_rad[f"{side}_shank"] + sen.mounting_angle_rad
        n = phi.shape[0]
        sig[side] = sen.sagittal(standing=rec.standing)
        est[side] = TiltEstimate(
            phi,
            b_acc[:, :2].copy(),
            b_gyr[:, 2].copy(),
            np.full(n, -1, np.int8),
            np.zeros((n, 2)),
            sen.mounting_angle_rad,
            True,
        )
        lever[side] = rec.segment_lengths_m[f"{side}_shank"] - sen.distance_from_joint_m
    return sig, est, lever


@pytest.mark.parametrize(
    ("kind", "rms_m"),
    # Measured (seed 3): normal 1.5 cm, pd 0.8, fast 2.5, asymmetric 1.4 (was < 4 cm with the toe-off windows).
    [("normal", 0.025), ("pd", 0.02), ("fast", 0.035), ("asymmetric", 0.025)],
)
def test_two_sensor_with_true_tilt_and_biases(
    recordings: dict[str, SimulatedRecording], kind: str, rms_m: float
) -> None:
    rec = recordings[kind]
    hs, to = _events(rec)
    sig, est, lever = _true_tilt_estimates(rec)
    steps = integrated_step_lengths(
        sig, est, hs, _lengths(rec), lever, toe_offs_idx=to, standing=rec.standing
    )
    m = _steady(rec)
    err = np.array([s.length_m for s in steps]) - _print_truth(rec)
    assert _rms(err[m]) < rms_m
    assert "weak_anchor" not in steps[1].flags
    assert "bout_start" in steps[0].flags


def test_two_sensor_ideal_sensors_strides_are_exact() -> None:
    rec = simulate(GaitScenario(name="ideal", kind="normal", errors=SensorErrorConfig.ideal()), seed=5)
    hs, to = _events(rec)
    sig, est, lever = _true_tilt_estimates(rec)
    steps = integrated_step_lengths(
        sig, est, hs, _lengths(rec), lever, toe_offs_idx=to, standing=rec.standing
    )
    last = {"left": 0.0, "right": 0.0}
    stride_truth = []
    for k in range(len(rec.steps)):
        side = str(rec.steps.side[k])
        stride_truth.append(rec.steps.heel_x_m[k] - last[side])
        last[side] = float(rec.steps.heel_x_m[k])
    err = np.array([s.stride_m for s in steps]) - np.array(stride_truth)
    assert _rms(err) < 0.005  # measured 0.2 cm (ankle-anchored strides; 1 cm with the toe-off windows)
    # The paper's strike-to-strike window with zero boundary velocities is far worse (documented).
    paper = integrated_step_lengths(
        sig, est, hs, _lengths(rec), lever, toe_offs_idx=to, standing=rec.standing,
        config=IntegrationConfig(window="strike_to_strike", boundary_velocity="zero"),
    )  # fmt: skip
    err_paper = np.array([s.stride_m for s in paper]) - np.array(stride_truth)
    assert _rms(err_paper) > 3 * _rms(err)


def test_two_sensor_without_standing_is_weakly_anchored(recordings: dict[str, SimulatedRecording]) -> None:
    rec = recordings["normal"]
    hs, to = _events(rec)
    sig, est, lever = _true_tilt_estimates(rec)
    steps = integrated_step_lengths(sig, est, hs, _lengths(rec), lever, toe_offs_idx=to)
    assert all("weak_anchor" in s.flags for s in steps)
    with pytest.raises(ConfigurationError):
        integrated_step_lengths(sig, est, hs, _lengths(rec), {"left": 0.2}, toe_offs_idx=to)


# ------------------------------------------------------------------- 2 sensors: the ankle-anchored stride


def test_foot_flat_intervals() -> None:
    hs = np.array([100, 200, 310, 900])
    iv = foot_flat_intervals(hs, 1000, 100.0, (0.1, 0.3), max_stride_s=2.0)
    np.testing.assert_array_equal(iv[0], [110, 130])  # its own stride: 100 samples
    np.testing.assert_array_equal(iv[1], [211, 233])  # 110 samples
    np.testing.assert_array_equal(iv[2], [321, 343])  # next is a pause: the previous stride's duration
    np.testing.assert_array_equal(iv[3], [910, 932])  # after a pause: the median stride (105 samples)
    assert (foot_flat_intervals(hs, 920, 100.0, (0.1, 0.3))[3] == -1).all()  # does not fit the recording


def test_ankle_strides_of_a_synthetic_pendulum_with_bias() -> None:
    """A sensor on a shank that rotates about a still ankle, then swings forward by a known stride: the stride
    is recovered exactly, also with a constant acceleration error (removed by the fitted linear drift)."""
    fs, D, r = 100.0, 1.2, 0.22
    n = 300
    t = np.arange(n) / fs
    # ankle: still until 0.8 s, then moves D with a smooth (cosine) profile until 1.8 s, still after
    u = np.clip((t - 0.8) / 1.0, 0.0, 1.0)
    ankle_x = D * 0.5 * (1.0 - np.cos(np.pi * u))
    theta = 0.3 * np.sin(2.0 * np.pi * 0.9 * t)  # shank tilt; ψ = 0 so φ = θ
    rate = np.gradient(theta, 1.0 / fs)
    rho = np.array([0.0, r])  # ankle → sensor along the shank
    sensor_x = ankle_x - r * np.sin(theta)
    sensor_y = r * np.cos(theta)
    acc = np.column_stack(
        [
            np.gradient(np.gradient(sensor_x, 1.0 / fs), 1.0 / fs),
            np.gradient(np.gradient(sensor_y, 1.0 / fs), 1.0 / fs),
        ]
    )
    pairs = np.array([[10, 60, 200, 260]])
    for bias in (0.0, 0.15):
        got = ankle_strides_m(acc + np.array([bias, 0.0]), theta, rate, rho, pairs, fs)
        assert got[0] == pytest.approx(D, abs=2e-3)
    # The lever arm is recovered from the still phases alone.
    fit = fit_ankle_lever_m(acc, theta, rate, np.array([[5, 75], [205, 290], [10, 40], [220, 280]]), fs)
    assert fit is not None
    assert fit.distance_m == pytest.approx(r, abs=2e-3)


@pytest.mark.parametrize("seed", range(4))
def test_ankle_lever_fit_recovers_the_sensor_position(seed: int) -> None:
    """Sensors anywhere between 20 % and 85 % of the shank: the fitted ankle → sensor distance (foot-flat
    phases after the true heel strikes) is within 5 mm, with the true tilt and with the
    ``best`` estimator's (measured: ≤ 0.5 mm on the simulator, whose ankle is perfectly still in foot flat)."""
    from gaitcore.estimators import get_estimator

    rec = simulate(GaitScenario(name="pos", kind="normal", shank_sensor_fraction=(0.2, 0.85)), seed=seed)
    hs, _ = _events(rec)
    sig, est, lever = _true_tilt_estimates(rec)
    fs = rec.sample_rate_hz
    for side in SIDES:
        iv = foot_flat_intervals(hs[side], rec.time_s.shape[0], fs)
        for e in (est[side], get_estimator("best").estimate(sig[side])):
            acc = inertial_acceleration_mps2(sig[side].acc_mps2, e.phi_rad, e.bias_acc_mps2)
            rate = sig[side].gyr_z_radps - np.nan_to_num(e.bias_gyr_z_radps)
            fit = fit_ankle_lever_m(acc, e.phi_rad, rate, iv, fs)
            assert fit is not None
            assert abs(fit.distance_m - lever[side]) < 0.005


def test_two_sensor_given_lever_and_old_windows_still_run(recordings: dict[str, SimulatedRecording]) -> None:
    rec = recordings["normal"]
    hs, to = _events(rec)
    sig, est, lever = _true_tilt_estimates(rec)
    m = _steady(rec)
    for cfg in (IntegrationConfig(lever="given"), IntegrationConfig(window="flat_to_flat")):
        steps = integrated_step_lengths(
            sig, est, hs, _lengths(rec), lever, toe_offs_idx=to, standing=rec.standing, config=cfg
        )
        err = np.array([s.length_m for s in steps]) - _print_truth(rec)
        assert _rms(err[m]) < 0.06
    with pytest.raises(ConfigurationError):
        IntegrationConfig(flat_fractions=(0.3, 0.2))
    with pytest.raises(ConfigurationError):
        IntegrationConfig(lever="guess")  # type: ignore[arg-type]


def test_solve_alternating_steps_end_anchor() -> None:
    """A bout closing in standing (last step ≈ 0) pins the left/right split at its end too: a stride error
    early in the bout no longer shifts the split of every later step by its full size."""
    s = np.array([0.45, 0.62, 0.55, 0.63, 0.54, 0.64, 0.56, 0.62, 0.0])
    d = s.copy()
    d[1:] = s[1:] + s[:-1]
    d[2] += 0.06  # one stride 6 cm long
    start_only = solve_alternating_steps(d, anchor_m=0.45)
    both = solve_alternating_steps(d, anchor_m=0.45, end_anchor_m=0.0)
    assert np.mean(np.abs(both - s)) < 0.6 * np.mean(np.abs(start_only - s))
    exact = s.copy()
    exact[1:] = s[1:] + s[:-1]
    np.testing.assert_allclose(solve_alternating_steps(exact, anchor_m=0.45, end_anchor_m=0.0), s, atol=0.01)


def test_foot_model_refuses_bad_uncertainties() -> None:
    with pytest.raises(ValueError, match=r"FootModel\.trail_height_std_m"):
        FootModel(trail_height_std_m=-0.01)
    with pytest.raises(ValueError, match=r"FootModel\.trail_pitch_std_rad"):
        FootModel(trail_pitch_std_rad=0.0)


def test_trailing_pitch_of_a_missing_height_is_missing() -> None:
    got = trailing_pitch_rad(np.array([0.12, np.nan]), np.array([np.nan, -0.3]), L, 0.01, 0.26)
    assert np.isnan(got).all()


def test_step_copies_keep_every_field_as_dataclasses_replace_does() -> None:
    """``StepLength.with_lengths`` / ``with_flags`` build the copy field by field (the step table's loops copy
    thousands): every field, including one added later, must come through as ``dataclasses.replace`` has it."""
    values: dict[str, object] = {
        "side": "right",
        "heel_strike_idx": 420,
        "start_idx": 371,
        "heel_strike_s": 4.2,
        "duration_s": 0.49,
        "length_m": 0.61,
        "ankle_length_m": 0.58,
        "stride_m": 1.23,
        "bout": 3,
        "flags": frozenset({"irregular"}),
    }
    names = [f.name for f in dataclasses.fields(StepLength)]
    assert sorted(names) == sorted(values), "a new StepLength field: give it a value here and in with_lengths"
    step = StepLength(**values)  # type: ignore[arg-type]
    assert step.with_lengths(0.7) == dataclasses.replace(step, length_m=0.7)
    assert step.with_lengths(-0.7, -0.66, flags=("backward",)) == dataclasses.replace(
        step, length_m=-0.7, ankle_length_m=-0.66, flags=frozenset({"irregular", "backward"})
    )
    assert step.with_lengths(0.5, stride_m=1.0) == dataclasses.replace(step, length_m=0.5, stride_m=1.0)
    assert step.with_flags("turning", "clipped") == dataclasses.replace(
        step, flags=frozenset({"irregular", "turning", "clipped"})
    )
    assert step.with_flags() == step
    nan_step = dataclasses.replace(step, length_m=math.nan)
    assert math.isnan(nan_step.with_flags("turning").length_m)
