"""The knee-joint constraint (:mod:`gaitcore.knee`): simulate, then recover lever arms, biases, segment directions
and the standing posture (knee flexion, lean) that the standing calibration (θ = 0 for each segment) cannot know;
and through the pipeline, the mounting angles ψ."""

from __future__ import annotations

import math
import sys
from dataclasses import replace
from functools import cache
from pathlib import Path

import numpy as np
import pytest

from gaitcore.estimators.base import register_estimator
from gaitcore.estimators.best import BestEstimator, BestEstimatorConfig
from gaitcore.knee import (
    THIGH_AXIS_YAW_WINDOW_S,
    _spd_tridiagonal_solve_kernel,
    common_lean_rad,
    fit_knee_constraint,
    gaussian_kernels,
    segment_tilts_from_posture_rad,
    solve_bordered_tridiagonal,
    standing_posture,
    thigh_axes_rad,
)
from gaitcore.pipeline import AnalysisConfig, SensorInput, analyze_session
from gaitcore.simulate import SimulatedRecording, simulate, small_suite
from gaitcore.types import SegmentSignals, TiltEstimate

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
from accuracy import lengths_of

SEEDS = (0, 1, 2)


@cache
def recording(
    seed: int,
    knee_deg: float,
    lean_deg: float = 0.0,
    rate_hz: float = 100.0,
    anterior_m: tuple[float, float] = (0.0, 0.0),
) -> SimulatedRecording:
    """A short normal walk standing with the knees flexed by ``knee_deg`` and leaning by up to ``lean_deg``,
    the shank and thigh sensors ``anterior_m`` in front of their segment lines."""
    base = next(s for s in small_suite() if s.name.startswith("small-normal"))
    sc = replace(
        base,
        standing_knee_flexion_deg=knee_deg,
        standing_lean_max_deg=lean_deg,
        sample_rate_hz=rate_hz,
        sensor_anterior_offset_m=anterior_m,
    )
    return simulate(sc, seed)


def _leg(
    rec: SimulatedRecording, side: str
) -> tuple[SegmentSignals, TiltEstimate, SegmentSignals, TiltEstimate]:
    """Shank and thigh in their true sagittal frames with the estimator's tilt."""
    s = rec.sensors[f"{side}_shank"].sagittal(standing=rec.standing)
    t = rec.sensors[f"{side}_thigh"].sagittal(standing=rec.standing)
    est = BestEstimator()
    return s, est.estimate(s), t, est.estimate(t)


def _circmean(x: np.ndarray) -> float:
    return math.atan2(float(np.sin(x).mean()), float(np.cos(x).mean()))


def _wrap_deg(x: float) -> float:
    return math.degrees(math.remainder(x, 2.0 * math.pi))


@pytest.mark.parametrize("n_knots", [2, 3, 480])
def test_bordered_tridiagonal_solve_matches_the_dense_solve(n_knots: int) -> None:
    """The knee fit's normal equations (8 dense parameters, a tridiagonal knot block) solved by the Schur
    complement give the dense solve's answer; a singular system raises like numpy's."""
    rng = np.random.default_rng(n_knots)
    p = 8 + n_knots
    jac = rng.standard_normal((4 * p, 8))
    knots = np.zeros((4 * p, n_knots))
    for row in range(4 * p):  # each residual touches two neighbouring knots, like a sample of the spline
        j = row % (n_knots - 1)
        knots[row, j : j + 2] = rng.uniform(0.0, 1.0, 2)
    full = np.hstack([jac, knots])
    matrix = full.T @ full
    diff = np.diff(np.eye(n_knots), axis=0)
    matrix[8:, 8:] += 10.0 * diff.T @ diff
    rhs = rng.standard_normal(p)
    np.testing.assert_allclose(
        solve_bordered_tridiagonal(matrix, rhs, 8), np.linalg.solve(matrix, rhs), rtol=1e-8, atol=1e-10
    )
    singular = matrix.copy()
    singular[8:, :] = 0.0
    singular[:, 8:] = 0.0
    with pytest.raises(np.linalg.LinAlgError):
        solve_bordered_tridiagonal(singular, rhs, 8)


@pytest.mark.parametrize("n_knots", [1, 2, 7, 500])
def test_tridiagonal_solve_matches_scipys_banded_solve(n_knots: int) -> None:
    """The knot block's own solver against ``scipy.linalg.solve_banded`` (an independent implementation):
    a penalised, badly scaled SPD tridiagonal block with several right-hand sides; an indefinite block is
    refused."""
    from scipy.linalg import solve_banded

    rng = np.random.default_rng(100 + n_knots)
    data = rng.uniform(0.0, 1e3, n_knots) * rng.choice([1e-6, 1.0], n_knots)  # knots with little data
    lam2 = 0.5
    diag = data + 2.0 * lam2 + 1e-9
    off = np.full(max(n_knots - 1, 0), -lam2) + rng.uniform(-0.1, 0.1, max(n_knots - 1, 0)) * lam2
    rhs = rng.standard_normal((n_knots, 9))
    bands = np.zeros((3, n_knots))
    bands[0, 1:], bands[1], bands[2, :-1] = off, diag, off
    expected = solve_banded((1, 1), bands, rhs)
    got = rhs.copy()
    assert _spd_tridiagonal_solve_kernel(diag.copy(), off.copy(), got)
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-12)
    if n_knots >= 2:
        indefinite = diag.copy()
        indefinite[n_knots // 2] = -1.0
        assert not _spd_tridiagonal_solve_kernel(indefinite, off.copy(), rhs.copy())
        # the penalty alone (knots without data): DᵀD is exactly singular (a constant is in its null space)
        pen_diag = np.full(n_knots, 2.0 * lam2)
        pen_diag[[0, -1]] = lam2
        assert not _spd_tridiagonal_solve_kernel(pen_diag, np.full(n_knots - 1, -lam2), rhs.copy())


def test_gaussian_kernels_smooth_and_differentiate() -> None:
    dt = 0.01
    g, g2 = gaussian_kernels(0.03, dt)
    t = (np.arange(g.size) - g.size // 2) * dt
    assert math.isclose(float(g.sum()), 1.0)
    assert abs(float(g2.sum())) < 1e-9
    # second derivative of a quadratic, and (smoothed) of a sine
    assert math.isclose(float(g2 @ (3.0 * t**2 + t + 1.0)), 6.0, rel_tol=1e-9)
    w = 2 * math.pi * 2.0
    assert abs(float(g2 @ np.cos(w * t)) + w**2 * math.exp(-0.5 * (w * 0.03) ** 2)) < 0.05 * w**2


@pytest.mark.parametrize("rate_hz", [50.0, 100.0, 200.0])
def test_gaussian_pair_is_a_function_and_its_second_derivative(rate_hz: float) -> None:
    """Analytic oracle: ``Σ g''·y = Σ g·y''`` for the swings of gait (0.5–8 Hz, any phase), as the knee fit's two
    sides need (one smooths ``R(φ)f``, the other differentiates ``R(φ)r``). Cut at 4σ the pair missed it by
    up to 2.4e-3 of y'' — 0.01–0.02 m/s² on a 0.2 m lever arm; measured now < 5e-7 of y''."""
    dt = 1.0 / rate_hz
    g, g2 = gaussian_kernels(0.03, dt)
    t = (np.arange(g.size) - g.size // 2) * dt
    for f_hz in (0.5, 1.0, 2.0, 4.0, 8.0):
        w = 2 * math.pi * f_hz
        for phase in np.linspace(0.0, math.pi, 5):
            y = np.cos(w * t + phase)
            assert abs(float(g2 @ y) + w**2 * float(g @ y)) < 1e-5 * w**2


def test_exact_with_perfect_inputs() -> None:
    """Simulate, then estimate: with every input perfect — the true sagittal frames, tilts and gyro biases; no
    noise, drift or impacts; the constant offsets left in — 10 s of walking give both sensors' biases to
    ≪ 1 mg (measured ≤ 0.0012 m/s² at 100 Hz; it was 0.006–0.007 with the kernels cut at 4σ)."""
    base = next(s for s in small_suite() if s.name.startswith("small-normal"))
    rec = simulate(replace(base, errors=base.errors.offsets_only(), walk_distance_m=16.0, turns_deg=()), 0)
    walk = np.flatnonzero(~rec.standing)
    n = int(walk[0]) + round(10.0 * rec.sample_rate_hz)
    assert n <= rec.n_samples
    assert not rec.standing[walk[0] : n].any()

    def perfect(loc: str) -> tuple[SegmentSignals, TiltEstimate, np.ndarray]:
        sensor = rec.sensors[loc]
        R = sensor.sensor_to_sagittal
        sig = sensor.sagittal(standing=rec.standing).head(n)
        phi = rec.tilt_rad[loc][:n] + sensor.mounting_angle_rad
        est = TiltEstimate(
            phi_rad=phi,
            bias_acc_mps2=np.zeros((n, 2)),
            bias_gyr_z_radps=(sensor.gyr_bias_radps[:n] @ R.T)[:, 2],
            region=np.zeros(n, dtype=np.int8),
            residual_mps2=np.zeros((n, 2)),
            mounting_angle_rad=sensor.mounting_angle_rad,
            mounting_from_standing=True,
        )
        return sig, est, (R @ sensor.acc_bias_mps2[0])[:2]

    for side in ("left", "right"):
        shank, shank_est, b_shank = perfect(f"{side}_shank")
        thigh, thigh_est, b_thigh = perfect(f"{side}_thigh")
        fit = fit_knee_constraint(shank, shank_est, thigh, thigh_est)
        assert fit is not None
        assert float(np.max(np.abs(fit.bias_shank_mps2 - b_shank))) < 0.002
        assert float(np.max(np.abs(fit.bias_thigh_mps2 - b_thigh))) < 0.002
        # the offsets are there to be found
        assert max(float(np.max(np.abs(b_shank))), float(np.max(np.abs(b_thigh)))) > 0.02


def test_no_smoothing_window_runs_off_the_ends(monkeypatch: pytest.MonkeyPatch) -> None:
    """A recording cut mid-walk: no fitted sample lies within the kernel's half-width of either end (its window
    would repeat the end sample — residuals of several m/s² there), yet the fit runs up to that limit."""
    import gaitcore.knee as knee

    rec = recording(0, 4.0)
    n = int(np.argmax(~rec.standing)) + round(6.3 * rec.sample_rate_hz)  # mid-walk
    assert not rec.standing[n - 50 : n].any()
    seen: list[np.ndarray] = []
    kernel = knee._smoothed_terms_kernel

    def spy(*args: np.ndarray) -> None:
        seen.append(np.array(args[3]))
        kernel(*args)

    monkeypatch.setattr(knee, "_smoothed_terms_kernel", spy)
    est = BestEstimator()
    legs = []
    for seg in ("shank", "thigh"):
        cut = rec.sensors[f"left_{seg}"].sagittal(standing=rec.standing).head(n)
        legs += [cut, est.estimate(cut)]
    assert fit_knee_constraint(*legs) is not None
    half = gaussian_kernels(knee.KNEE_FIT_SMOOTH_S, 1.0 / rec.sample_rate_hz)[0].size // 2
    assert len(seen) == 2
    for idx in seen:
        assert int(idx.min()) >= half
        assert int(idx.max()) <= n - 1 - half
        assert int(idx.max()) >= n - 1 - 3 * half  # walking to the end: the limit is what stops it


@pytest.mark.parametrize("rate_hz", [100.0, 50.0])
@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("side", ["left", "right"])
def test_lever_arms_biases_and_segment_directions(rate_hz: float, seed: int, side: str) -> None:
    rec = recording(seed, 4.0, rate_hz=rate_hz)
    fit = fit_knee_constraint(*_leg(rec, side))
    assert fit is not None
    shank, thigh = rec.sensors[f"{side}_shank"], rec.sensors[f"{side}_thigh"]
    # lever arms: the knee → sensor distances
    assert abs(float(np.hypot(*fit.r_shank_m)) - shank.distance_from_joint_m) < 0.005
    thigh_from_knee = rec.segment_lengths_m[f"{side}_thigh"] - thigh.distance_from_joint_m
    assert abs(float(np.hypot(*fit.r_thigh_m)) - thigh_from_knee) < 0.005
    # directions = the mounting angles (the simulated sensors sit on the segment line)
    assert abs(_wrap_deg(fit.shank_direction_rad - shank.mounting_angle_rad)) < 0.5
    assert abs(_wrap_deg(fit.thigh_direction_rad - thigh.mounting_angle_rad)) < 1.5  # measured ≤ 0.8°
    # both accelerometer biases, across gravity too (measured ≤ 0.031 m/s², 50 Hz; the biases are up to 0.39)
    for sensor, b in ((shank, fit.bias_shank_mps2), (thigh, fit.bias_thigh_mps2)):
        truth = (sensor.acc_bias_mps2 @ sensor.sensor_to_sagittal.T)[:, :2].mean(axis=0)
        assert float(np.max(np.abs(b - truth))) < 0.05


def test_bias_standard_errors_match_the_spread_of_the_errors() -> None:
    """The fit's standard errors (cluster-robust sandwich, ``knee_bias_std_mps2``) against the truth over 8
    noise and gait draws of a short walk (64 bias components): the errors divided by their standard errors
    have an RMS near 1 (measured 0.94) and 2σ covers ≥ 85 % of them (measured 95 %). Without the Cauchy
    loss's curvature (the reweighted normal matrix alone) the RMS was 2.1 and 2σ covered 62 %: too narrow."""
    z = []
    for seed in range(8):
        rec = recording(seed, 4.0)
        for side in ("left", "right"):
            fit = fit_knee_constraint(*_leg(rec, side))
            assert fit is not None
            for seg, b, std in (
                ("shank", fit.bias_shank_mps2, fit.bias_shank_std_mps2),
                ("thigh", fit.bias_thigh_mps2, fit.bias_thigh_std_mps2),
            ):
                sensor = rec.sensors[f"{side}_{seg}"]
                truth = (sensor.acc_bias_mps2 @ sensor.sensor_to_sagittal.T)[:, :2].mean(axis=0)
                assert np.all(np.isfinite(std))
                assert np.all(std > 0.0)
                assert np.all(std < 0.03)  # informative: well below the offsets (up to 0.39 m/s²)
                z += list((b - truth) / std)
    z_arr = np.array(z)
    rms = float(np.sqrt(np.mean(z_arr**2)))
    assert 0.75 < rms < 1.25, rms  # ±3 standard errors of an RMS over 64 normal values around 1
    assert float(np.mean(np.abs(z_arr) <= 2.0)) >= 0.85, np.sort(np.abs(z_arr))


@pytest.mark.parametrize("seed", SEEDS)
def test_a_drifting_relative_angle_does_not_move_the_biases(seed: int) -> None:
    """The thigh's angle relative to the shank is the integral of the gyros' difference; a residual gyro bias
    makes it drift (0.3 °/s: 6° over the walk), which the spline δ(t) takes up instead of the biases
    (measured ≤ 0.011 m/s² of change)."""
    rec = recording(seed, 4.0)
    for side in ("left", "right"):
        shank, shank_est, thigh, thigh_est = _leg(rec, side)
        fit = fit_knee_constraint(shank, shank_est, thigh, thigh_est)
        off = replace(thigh_est, bias_gyr_z_radps=thigh_est.bias_gyr_z_radps + math.radians(0.3))
        drifted = fit_knee_constraint(shank, shank_est, thigh, off)
        assert fit is not None
        assert drifted is not None
        for a, b in (
            (fit.bias_shank_mps2, drifted.bias_shank_mps2),
            (fit.bias_thigh_mps2, drifted.bias_thigh_mps2),
        ):
            assert float(np.max(np.abs(a - b))) < 0.02


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("knee_deg", [4.0, 12.0])
def test_standing_knee_flexion_and_lean_recovered(seed: int, knee_deg: float) -> None:
    rec = recording(seed, knee_deg, lean_deg=3.0)
    postures = []
    for side in ("left", "right"):
        s_sig, s_est, t_sig, t_est = _leg(rec, side)
        fit = fit_knee_constraint(s_sig, s_est, t_sig, t_est)
        assert fit is not None
        ls, lt = rec.segment_lengths_m[f"{side}_shank"], rec.segment_lengths_m[f"{side}_thigh"]
        posture = standing_posture(fit, s_sig, t_sig, ls, lt)
        assert posture is not None
        true_s = _circmean(rec.tilt_rad[f"{side}_shank"][posture.standing])
        true_t = _circmean(rec.tilt_rad[f"{side}_thigh"][posture.standing])
        assert abs(_wrap_deg(posture.knee_flexion_rad - (true_t - true_s))) < 1.0
        th_s, th_t = segment_tilts_from_posture_rad(posture.knee_flexion_rad, posture.lean_rad, ls, lt)
        assert abs(_wrap_deg(th_s - true_s)) < 1.0
        assert abs(_wrap_deg(th_t - true_t)) < 1.0
        postures.append(posture)
    lean = common_lean_rad(postures)
    assert lean != 0.0
    assert abs(lean - postures[0].lean_rad) < math.radians(1.0)


def test_common_lean_falls_back_to_zero_when_legs_disagree() -> None:
    rec = recording(0, 4.0, lean_deg=3.0)
    s_sig, s_est, t_sig, t_est = _leg(rec, "left")
    fit = fit_knee_constraint(s_sig, s_est, t_sig, t_est)
    assert fit is not None
    p = standing_posture(fit, s_sig, t_sig, 0.43, 0.45)
    assert p is not None
    assert common_lean_rad([]) == 0.0
    assert common_lean_rad([replace(p, lean_rad=0.2)]) == 0.0  # 11° lean: implausible
    assert common_lean_rad([replace(p, lean_rad=0.0), replace(p, lean_rad=0.1)]) == 0.0  # 6° apart


@pytest.mark.parametrize("seed", SEEDS)
def test_pipeline_mounting_angles_with_a_flexed_leaning_stance(seed: int) -> None:
    """Random mountings, standing with the knees flexed 12° and a lean: the pipeline's ψ (estimated calibration,
    estimated tilt) is within 1.2° of the ψ that makes θ right on average, and far better than ψ from standing."""
    rec = recording(seed, 12.0, lean_deg=3.0)
    inputs = {loc: SensorInput(s.acc_mps2, s.gyr_radps, s.clipped) for loc, s in rec.sensors.items()}
    errors = {}
    for knee in (True, False):
        register_estimator(
            "best-knee-test", lambda knee=knee, **_: BestEstimator(BestEstimatorConfig(knee_constraint=knee))
        )
        a = analyze_session(
            rec.time_s,
            rec.sample_rate_hz,
            inputs,
            lengths_of(rec),
            AnalysisConfig(sensors=4, method="best-knee-test"),
        )
        walking = ~rec.standing & ~rec.turning
        for loc, seg in a.segments.items():
            assert seg.estimate is not None
            ideal = _circmean((seg.estimate.phi_rad - rec.tilt_rad[loc])[walking])
            errors[(knee, loc)] = abs(_wrap_deg(seg.estimate.mounting_angle_rad - ideal))
    for loc in rec.sensors:
        assert errors[(True, loc)] < 1.2, (loc, errors[(True, loc)])
        assert errors[(True, loc)] < 0.5 * errors[(False, loc)], (
            loc,
            errors[(True, loc)],
            errors[(False, loc)],
        )


# ------------------------------------------------------------------- the thighs' axes from their two joints


@pytest.mark.parametrize("rate_hz", [100.0, 50.0])
@pytest.mark.parametrize("seed", SEEDS)
def test_thigh_axes_from_two_joints_with_sensors_in_front_of_the_line(rate_hz: float, seed: int) -> None:
    """Thigh sensors 3 cm in front of the hip–knee line: the knee → sensor direction is off by
    ``atan(0.03 / distance)`` (7–9° here), the line through the hip (the two thighs' common point) and the knee
    is not: within 0.5° of the true ψ (measured ≤ 0.12°, 50 Hz)."""
    rec = recording(seed, 12.0, lean_deg=3.0, rate_hz=rate_hz, anterior_m=(0.0, 0.03))
    sig = {loc: s.sagittal(standing=rec.standing) for loc, s in rec.sensors.items()}
    est = {loc: BestEstimator().estimate(x) for loc, x in sig.items()}
    knees = {}
    for side in ("left", "right"):
        sh, th = f"{side}_shank", f"{side}_thigh"
        fit = fit_knee_constraint(sig[sh], est[sh], sig[th], est[th], yaw_window_s=THIGH_AXIS_YAW_WINDOW_S)
        assert fit is not None
        knees[side] = fit
    hips = fit_knee_constraint(
        sig["left_thigh"], est["left_thigh"], sig["right_thigh"], est["right_thigh"],
        yaw_window_s=THIGH_AXIS_YAW_WINDOW_S,
    )  # fmt: skip
    assert hips is not None
    lengths = {side: rec.segment_lengths_m[f"{side}_thigh"] for side in ("left", "right")}
    axes = thigh_axes_rad(knees, hips, lengths)
    assert set(axes) == {"left", "right"}
    for side, psi in axes.items():
        thigh = rec.sensors[f"{side}_thigh"]
        from_knee = lengths[side] - thigh.distance_from_joint_m
        offset_deg = math.degrees(math.atan(thigh.anterior_offset_m / from_knee))
        # the simulator puts the sensor where it says: the knee → sensor line is off by exactly that angle
        assert abs(_wrap_deg(knees[side].thigh_direction_rad - thigh.mounting_angle_rad) - offset_deg) < 0.5
        assert abs(_wrap_deg(psi - thigh.mounting_angle_rad)) < 0.5, (
            side,
            _wrap_deg(psi - thigh.mounting_angle_rad),
        )
    # two points that are not one thigh apart give no axis, nor fits that are not of rigid segments
    assert thigh_axes_rad(knees, hips, {side: 1.5 * v for side, v in lengths.items()}) == {}
    assert thigh_axes_rad(knees, replace(hips, residual_scale_mps2=1.5), lengths) == {}
    assert set(
        thigh_axes_rad({**knees, "left": replace(knees["left"], residual_scale_mps2=1.5)}, hips, lengths)
    ) == {"right"}


@pytest.mark.parametrize("seed", SEEDS)
def test_pipeline_thigh_mounting_with_sensors_in_front_of_the_line(seed: int) -> None:
    """Standing with the knees flexed 12° and a lean, thigh sensors 3 cm in front of the hip–knee line: with
    ``AnalysisConfig.thigh_axes`` the pipeline's thigh ψ is within 0.5° of the ψ that makes θ right on average
    (from the posture's knee → sensor direction, the default, 6.9–8.6° off); the shanks (on their line) stay
    within 1.2°."""
    rec = recording(seed, 12.0, lean_deg=3.0, anterior_m=(0.0, 0.03))
    inputs = {loc: SensorInput(s.acc_mps2, s.gyr_radps, s.clipped) for loc, s in rec.sensors.items()}
    a = analyze_session(
        rec.time_s,
        rec.sample_rate_hz,
        inputs,
        lengths_of(rec),
        AnalysisConfig(sensors=4, method="best", thigh_axes=True),
    )
    walking = ~rec.standing & ~rec.turning
    for loc, seg in a.segments.items():
        assert seg.estimate is not None
        ideal = _circmean((seg.estimate.phi_rad - rec.tilt_rad[loc])[walking])
        error = abs(_wrap_deg(seg.estimate.mounting_angle_rad - ideal))
        assert error < (0.5 if loc.endswith("thigh") else 1.2), (loc, error)


@pytest.mark.xfail(
    strict=True,
    reason="measured 2026-12-24: shank ψ 4.3–6.1° off = atan(0.02 m / distance) within 0.4° — the posture takes "
    "the shank's direction from the knee → sensor line; the shank has no second joint from these sensors",
)
def test_pipeline_shank_mounting_with_sensors_in_front_of_the_line() -> None:
    rec = recording(0, 12.0, lean_deg=3.0, anterior_m=(0.02, 0.03))
    inputs = {loc: SensorInput(s.acc_mps2, s.gyr_radps, s.clipped) for loc, s in rec.sensors.items()}
    a = analyze_session(
        rec.time_s, rec.sample_rate_hz, inputs, lengths_of(rec), AnalysisConfig(sensors=4, method="best")
    )
    walking = ~rec.standing & ~rec.turning
    for loc in ("left_shank", "right_shank"):
        est = a.segments[loc].estimate  # type: ignore[index]
        assert est is not None
        ideal = _circmean((est.phi_rad - rec.tilt_rad[loc])[walking])
        assert abs(_wrap_deg(est.mounting_angle_rad - ideal)) < 1.2


# ------------------------------------------------------------------- a thigh mirrored against its shank


def _gait_tilts(swing: float = 1.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The simulator's true shank and thigh tilts of one leg (rad), scaled by ``swing`` (shuffling), and its
    walking samples."""
    from gaitcore.simulate import simulate, small_suite

    rec = simulate(small_suite()[0], 0)
    return swing * rec.tilt_rad["left_shank"], swing * rec.tilt_rad["left_thigh"], ~rec.standing


@pytest.mark.parametrize("swing", [1.0, 0.35])
def test_thigh_mirrored_only_when_mirroring_removes_the_hyperextension(swing: float) -> None:
    from gaitcore.knee import thigh_mirrored

    shank, thigh, walking = _gait_tilts(swing)
    assert not thigh_mirrored(shank, thigh, walking)
    assert thigh_mirrored(shank, -thigh, walking)
    # standing samples are not judged; too few walking samples: no verdict
    assert not thigh_mirrored(shank, -thigh, np.zeros_like(walking))


def test_a_leg_that_hyperextends_either_way_is_left_alone() -> None:
    """Noise in both hypotheses (e.g. a loose strap): mirroring must clearly cure it, or nothing changes."""
    from gaitcore.knee import thigh_mirrored

    rng = np.random.default_rng(4)
    shank = rng.normal(0, 0.4, 3000)
    thigh = rng.normal(0, 0.4, 3000)
    assert not thigh_mirrored(shank, thigh, np.ones(3000, dtype=bool))
