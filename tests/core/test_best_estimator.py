"""``method="best"``: analytic oracles, simulate-then-estimate accuracy, comparison with the paper, regression."""

from __future__ import annotations

import math
from dataclasses import replace
from functools import cache

import numpy as np
import pytest

from gaitcore.conventions import G_MPS2
from gaitcore.errors import ConfigurationError
from gaitcore.estimators import get_estimator
from gaitcore.estimators.best import BestEstimator, BestEstimatorConfig
from gaitcore.simulate import SimulatedRecording, simulate, small_suite
from gaitcore.types import SegmentSignals

FS_HZ = 100.0


def quasi_static_signals(
    phi_rad: np.ndarray, standing_s: float = 2.0, bias_gyr_radps: tuple[float, float, float] = (0.0, 0.0, 0.0)
) -> SegmentSignals:
    """A sensor rotating slowly about z at φ(t) (no own acceleration): f = G (sin φ, cos φ, 0), ω = (0, 0, φ̇)."""
    n = phi_rad.shape[0]
    t = np.arange(n) / FS_HZ
    acc = np.column_stack([G_MPS2 * np.sin(phi_rad), G_MPS2 * np.cos(phi_rad), np.zeros(n)])
    rate = np.gradient(phi_rad, 1.0 / FS_HZ)
    gyr = np.column_stack([np.zeros(n), np.zeros(n), rate]) + np.asarray(bias_gyr_radps)
    return SegmentSignals(t, acc, gyr, FS_HZ, "shank", t < standing_s)


@cache
def recording(name: str, seed: int) -> SimulatedRecording:
    scenario = next(s for s in small_suite() if s.name.startswith(name))
    return simulate(scenario, seed)


def theta_star_errors_deg(rec: SimulatedRecording, loc: str, method: str = "best") -> np.ndarray:
    """θ error over the non-standing samples with ψ = mean(φ̂ − θ_true) over standing (the estimator's own error;
    the simulator's standing posture is not θ = 0, which no single-sensor method can know)."""
    sig = rec.sensors[loc].sagittal(standing=rec.standing)
    out = get_estimator(method).estimate(sig)
    d = out.phi_rad - rec.tilt_rad[loc]
    psi = math.atan2(float(np.sin(d[rec.standing]).mean()), float(np.cos(d[rec.standing]).mean()))
    e = (d - psi + np.pi) % (2 * np.pi) - np.pi
    return np.degrees(e[~rec.standing])


# ------------------------------------------------------------------------------------------ oracles


def test_registered_and_configurable() -> None:
    est = get_estimator("best")
    assert isinstance(est, BestEstimator)
    assert est.name == "best"
    assert get_estimator("best", k_norm=1.0).config.k_norm == 1.0  # type: ignore[attr-defined]
    with pytest.raises(ConfigurationError):
        get_estimator("best", no_such_field=1.0)
    with pytest.raises(ConfigurationError):
        BestEstimatorConfig(sigma0_mps2=0.0)


@pytest.mark.parametrize("three_axis", [True, False])
def test_at_rest_reads_the_mounting_angle_and_stays_put(three_axis: bool) -> None:
    psi = math.radians(17.0)
    sig = quasi_static_signals(np.full(1000, psi), standing_s=3.0, bias_gyr_radps=(0.01, -0.02, 0.03))
    out = BestEstimator(BestEstimatorConfig(three_axis=three_axis)).estimate(sig)
    assert out.mounting_from_standing
    assert out.mounting_angle_rad == pytest.approx(psi, abs=1e-4)
    assert np.max(np.abs(out.phi_rad - psi)) < math.radians(0.01)
    assert np.max(np.abs(out.tilt_rad)) < math.radians(0.01)
    assert np.allclose(out.bias_gyr_z_radps, 0.03, atol=1e-4)


def test_pure_rotation_integrates_exactly() -> None:
    t = np.arange(3000) / FS_HZ
    phi = 0.1 + np.where(t < 2.0, 0.0, 0.6 * np.sin(2.0 * np.pi * 0.7 * (t - 2.0)) ** 2)
    out = BestEstimator().estimate(quasi_static_signals(phi))
    assert np.max(np.abs(out.phi_rad - phi)) < math.radians(0.05)


@pytest.mark.parametrize(("fs", "max_ratio"), [(50.0, 0.5), (100.0, 0.2)])
def test_gyro_increments_are_fourth_order(fs: float, max_ratio: float) -> None:
    """A swing-like rotation (2 Hz and 6 Hz, up to 3 rad/s) with its exact rate: the four-point rule's increments
    (``cubic_increments``, gaitcore.integrate) keep φ 0.05° (50 Hz) / 0.004° (100 Hz) off where the trapezoid's
    are 0.12° / 0.03° off — fourth order against second (the knee constraint's biases follow these errors)."""
    t = np.arange(round(12 * fs)) / fs
    w = 2.0 * np.pi * 1.0  # sin²(w τ): 2 Hz
    walk = t >= 2.0
    tau = np.maximum(t - 2.0, 0.0)
    swing = 0.35 * np.sin(w * tau) ** 2 + 0.05 * np.sin(3 * w * tau) ** 2
    swing_rate = 0.35 * w * np.sin(2 * w * tau) + 0.15 * w * np.sin(6 * w * tau)
    onset = 1.0 - np.exp(-((tau / 0.5) ** 4))  # a smooth start (no rule integrates a kink to fourth order)
    onset_rate = 4.0 * tau**3 / 0.5**4 * np.exp(-((tau / 0.5) ** 4))
    phi = 0.1 + onset * swing
    rate = onset_rate * swing + onset * swing_rate
    acc = np.column_stack([G_MPS2 * np.sin(phi), G_MPS2 * np.cos(phi), np.zeros(t.size)])
    gyr = np.column_stack([np.zeros(t.size), np.zeros(t.size), rate])
    sig = SegmentSignals(t, acc, gyr, fs, "shank", t < 2.0)
    errors = {}
    for cubic in (True, False):
        out = BestEstimator(replace(BestEstimatorConfig(), cubic_increments=cubic)).estimate(sig)
        errors[cubic] = float(np.degrees(np.max(np.abs(out.phi_rad - phi)[walk])))
    assert errors[True] < max_ratio * errors[False], errors
    assert errors[True] < 0.06, errors


def test_no_standing_period_gives_nan_mounting() -> None:
    sig = quasi_static_signals(np.full(500, 0.2), standing_s=0.0)
    out = BestEstimator().estimate(sig)
    assert math.isnan(out.mounting_angle_rad)
    assert not out.mounting_from_standing
    assert np.max(np.abs(out.phi_rad - 0.2)) < math.radians(0.05)


# ------------------------------------------------------------------------------ simulate, then estimate

CASES = [("small-normal", 0), ("small-pd", 0), ("small-turn", 0), ("small-stumble", 0)]


@pytest.mark.parametrize(("name", "seed"), CASES)
@pytest.mark.parametrize("segment", ["shank", "thigh"])
def test_tilt_accuracy_targets(name: str, seed: int, segment: str) -> None:
    rec = recording(name, seed)
    errs = np.concatenate([theta_star_errors_deg(rec, f"{side}_{segment}") for side in ("left", "right")])
    rmse = math.sqrt(float(np.mean(errs**2)))
    assert rmse <= 1.5, f"{name} {segment}: RMSE {rmse:.2f}°"
    assert float(np.max(np.abs(errs))) <= 3.0, f"{name} {segment}: max {np.max(np.abs(errs)):.2f}°"


def test_turn_does_not_corrupt_the_steps_after_it() -> None:
    rec = recording("small-turn", 0)
    after = np.zeros(rec.n_samples, dtype=bool)
    after[int(np.nonzero(rec.turning)[0][-1]) + 1 :] = True
    after &= ~rec.standing
    for loc in rec.sensors:
        sig = rec.sensors[loc].sagittal(standing=rec.standing)
        out = BestEstimator().estimate(sig)
        d = out.phi_rad - rec.tilt_rad[loc]
        psi = float(np.mean(d[rec.standing]))
        assert np.max(np.abs(np.degrees(d - psi)[after])) < 3.0, loc


@pytest.mark.parametrize("name", ["small-normal", "small-stumble"])
def test_best_beats_the_paper(name: str) -> None:
    rec = recording(name, 0)
    for loc in rec.sensors:
        best = math.sqrt(float(np.mean(theta_star_errors_deg(rec, loc, "best") ** 2)))
        paper = math.sqrt(float(np.mean(theta_star_errors_deg(rec, loc, "paper") ** 2)))
        assert best < paper, f"{loc}: best {best:.2f}° vs paper {paper:.2f}°"


def test_gyro_bias_within_20_percent_and_flags() -> None:
    rec = recording("small-normal", 0)
    for loc, sensor in rec.sensors.items():
        detailed = BestEstimator().estimate_detailed(sensor.sagittal(standing=rec.standing))
        truth = (sensor.gyr_bias_radps @ sensor.sensor_to_sagittal.T)[:, 2]
        k = rec.n_samples - 1
        assert detailed.bias_gyr_z_observable
        assert abs(detailed.tilt.bias_gyr_z_radps[k] - truth[k]) <= 0.2 * abs(truth[k]) + math.radians(
            0.02
        ), loc
        # across-gravity accelerometer bias is not separable from the tilt on a straight walk: flagged so
        assert detailed.bias_acc_observable.shape == (2,)
        assert detailed.bias_acc_std_mps2.shape == (rec.n_samples, 2)


def test_acc_bias_along_gravity_at_standing_is_found() -> None:
    """The observable combination: the bias component along gravity while standing (‖f − b‖ = G)."""
    rec = recording("small-normal", 0)
    for loc, sensor in rec.sensors.items():
        out = BestEstimator().estimate(sensor.sagittal(standing=rec.standing))
        truth = (sensor.acc_bias_mps2 @ sensor.sensor_to_sagittal.T)[0, :2]
        phi0 = float(out.phi_rad[0])
        up = np.array([math.sin(phi0), math.cos(phi0)])
        assert abs(float(up @ (out.bias_acc_mps2[0] - truth))) < 0.03, loc


# ------------------------------------------------------------------------------------------ regression


def test_default_config_regression() -> None:
    """Defaults chosen on the standard suite (bench/tilt_compare.py): strong rate gating, dynamic model, 3-D."""
    cfg = BestEstimatorConfig()
    assert cfg.three_axis
    assert cfg.dynamic_model
    assert cfg.k_rate_mps2_per_radps == 20.0
    assert cfg.k_accel_mps2_per_radps2 == 0.5
    assert cfg.sigma0_mps2 == 0.05


def test_output_regression_small_normal_seed0() -> None:
    """Seeded outputs (recorded from this implementation; change only with a bench comparison)."""
    rec = recording("small-normal", 0)
    out = BestEstimator().estimate(rec.sensors["left_shank"].sagittal(standing=rec.standing))
    errs = theta_star_errors_deg(rec, "left_shank")
    assert math.sqrt(float(np.mean(errs**2))) < 0.3
    assert out.mounting_from_standing
    assert np.all(out.region == -1)
    assert np.all(np.isfinite(out.phi_rad))
    assert out.residual_mps2.shape == (rec.n_samples, 2)


def test_planar_variant_is_available() -> None:
    rec = recording("small-normal", 0)
    sig = rec.sensors["right_thigh"].sagittal(standing=rec.standing)
    a = BestEstimator(replace(BestEstimatorConfig(), three_axis=False)).estimate(sig)
    b = BestEstimator().estimate(sig)
    assert np.max(np.abs(a.phi_rad - b.phi_rad)) < math.radians(1.0)  # straight walk: 3-D ≈ planar


# ------------------------------------------------------------------------------ stride-mean gravity, known bias


@cache
def _long_drifting_walk() -> SimulatedRecording:
    """A 40 m straight walk with a strongly drifting gyro bias (0.6 °/s peak, periods 20–60 s)."""
    from gaitcore.simulate import GaitScenario, SensorErrorConfig

    errors = SensorErrorConfig(gyr_drift_radps=math.radians(0.6), drift_period_s=(20.0, 60.0))
    return simulate(GaitScenario(name="drift", kind="normal", walk_distance_m=40.0, errors=errors), 11)


@pytest.mark.parametrize("loc", ["left_thigh", "right_thigh", "left_shank", "right_shank"])
def test_stride_gravity_holds_the_tilt_through_gyro_drift(loc: str) -> None:
    """Between two standing periods only the stride-mean specific force observes the thigh's tilt: without it the
    thigh follows the gyro-bias drift."""
    rec = _long_drifting_walk()
    sig = rec.sensors[loc].sagittal(standing=rec.standing)
    walking = ~rec.standing

    def err(cfg: BestEstimatorConfig) -> np.ndarray:
        out = BestEstimator(cfg).estimate(sig)
        d = out.phi_rad - rec.tilt_rad[loc] - rec.sensors[loc].mounting_angle_rad
        d -= math.atan2(float(np.sin(d[rec.standing]).mean()), float(np.cos(d[rec.standing]).mean()))
        return np.degrees(np.angle(np.exp(1j * d)))[walking]

    with_sg = err(BestEstimatorConfig())
    without = err(BestEstimatorConfig(stride_gravity=False))
    rms_with = math.sqrt(float(np.mean(with_sg**2)))
    rms_without = math.sqrt(float(np.mean(without**2)))
    assert rms_with < 0.8, f"{loc}: {rms_with:.2f}° with, {rms_without:.2f}° without"
    if loc.endswith("thigh"):
        assert rms_with < 0.5 * rms_without, f"{loc}: {rms_with:.2f}° with, {rms_without:.2f}° without"


def test_known_accelerometer_bias_removes_the_tilt_offset() -> None:
    """Standing sees only the bias along gravity; the rest offsets φ. Given the full bias, φ is right."""
    rec = recording("small-normal", 0)
    for loc, sensor in rec.sensors.items():
        sig = sensor.sagittal(standing=rec.standing)
        truth_bias = (sensor.acc_bias_mps2 @ sensor.sensor_to_sagittal.T)[:, :2].mean(axis=0)
        true_phi = rec.tilt_rad[loc] + sensor.mounting_angle_rad
        offsets = []
        for bias in (None, truth_bias):
            out = BestEstimator().estimate(sig, acc_bias_mps2=bias)
            d = np.angle(np.exp(1j * (out.phi_rad - true_phi)))[rec.standing]
            offsets.append(abs(math.degrees(float(np.mean(d)))))
        assert offsets[1] < 0.3, (loc, offsets)
        assert offsets[1] <= offsets[0] + 0.05, (loc, offsets)


def test_new_stages_are_on_by_default_and_validated() -> None:
    cfg = BestEstimatorConfig()
    assert cfg.knee_constraint
    assert cfg.stride_gravity
    assert BestEstimator().uses_knee_constraint
    with pytest.raises(ConfigurationError):
        BestEstimatorConfig(stride_gravity_median_strides=4)
    with pytest.raises(ConfigurationError):
        BestEstimatorConfig(stride_gravity_yaw_max_radps=0.0)


# ------------------------------------------------------------------- compiled stages vs numpy references


def test_measurement_kernel_matches_the_numpy_model() -> None:
    """y = f − â_dyn (predict_dynamic_mps2) and σ = σ₀ + k_norm |‖y‖ − G| + k_rate |φ̇| + k_accel |φ̈|, gated."""
    from gaitcore.estimators._best_kernels import measurement_kernel
    from gaitcore.estimators.best import predict_dynamic_mps2

    rng = np.random.default_rng(5)
    n = 5000
    acc = rng.normal(0, 6, (n, 3))
    rate = rng.normal(0, 3, n)
    accel = rng.normal(0, 40, n)
    coef = rng.normal(0, 0.2, (2, 2, 2))
    cfg = BestEstimatorConfig()
    y, sigma = np.empty((n, 2)), np.empty(n)
    measurement_kernel(
        acc, rate, accel, coef, cfg.sigma0_mps2, cfg.k_norm, cfg.k_rate_mps2_per_radps,
        cfg.k_accel_mps2_per_radps2, cfg.gate_sigma_mps2, 1e9, y, sigma,
    )  # fmt: skip
    y_ref = acc[:, :2] - predict_dynamic_mps2(coef, rate, accel)
    s_ref = (
        cfg.sigma0_mps2
        + cfg.k_norm * np.abs(np.hypot(y_ref[:, 0], y_ref[:, 1]) - G_MPS2)
        + cfg.k_rate_mps2_per_radps * np.abs(rate)
        + cfg.k_accel_mps2_per_radps2 * np.abs(accel)
    )
    s_ref[s_ref > cfg.gate_sigma_mps2] = 1e9
    np.testing.assert_allclose(y, y_ref, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(sigma, s_ref, rtol=1e-12)
    assert 0 < np.count_nonzero(sigma == 1e9) < n  # both branches exercised


def test_quasi_static_kernel_matches_numpy() -> None:
    from gaitcore.estimators._best_kernels import quasi_static_kernel

    rng = np.random.default_rng(6)
    n, dt = 4000, 0.01
    acc = rng.normal(0, 1, (n, 3)) + np.array([0.0, G_MPS2, 0.0])
    gyr = rng.normal(0, 0.4, (n, 3))
    ba, bg = np.array([0.1, -0.2, 0.05]), np.array([0.01, 0.02, -0.03])
    w, d = np.empty(n), np.empty(n)
    quasi_static_kernel(acc, gyr, ba, bg, dt, 0.5, 0.5, w, d)
    a, g = acc - ba, gyr - bg
    w_ref = np.exp(
        -0.5
        * ((np.abs(np.linalg.norm(a, axis=1) - G_MPS2) / 0.5) ** 2 + (np.linalg.norm(g, axis=1) / 0.5) ** 2)
    )
    d_ref = np.append(0.5 * (g[:-1, 2] + g[1:, 2]) * dt, g[-1, 2] * dt)
    np.testing.assert_allclose(w, w_ref, rtol=1e-12, atol=1e-300)
    np.testing.assert_allclose(d, d_ref, rtol=1e-12, atol=1e-18)


# ------------------------------------------------------------ pass 1 on a leading window (long recordings)


@pytest.mark.parametrize("loc", ["left_shank", "right_thigh"])
def test_model_window_keeps_the_tilt_accuracy_and_changes_nothing_on_a_short_walk(loc: str) -> None:
    """Pass 1 (propagation check, dynamic-model fit) on the first 10 s of motion of a ~40 s walk gives the
    same accuracy against the simulator's truth as on the whole walk; with a window longer than the walk the
    estimate is bit for bit the whole-recording one."""
    rec = _long_drifting_walk()
    sig = rec.sensors[loc].sagittal(standing=rec.standing)
    true_phi = rec.tilt_rad[loc] + rec.sensors[loc].mounting_angle_rad
    walking = ~rec.standing

    def rms_deg(phi: np.ndarray) -> float:
        d = np.angle(np.exp(1j * (phi - true_phi)))
        d -= math.atan2(float(np.sin(d[rec.standing]).mean()), float(np.cos(d[rec.standing]).mean()))
        return math.degrees(math.sqrt(float(np.mean(np.angle(np.exp(1j * d))[walking] ** 2))))

    whole = BestEstimator(BestEstimatorConfig(model_window_motion_s=0.0)).estimate(sig)
    window = BestEstimator(BestEstimatorConfig(model_window_motion_s=10.0)).estimate(sig)
    longer = BestEstimator(BestEstimatorConfig(model_window_motion_s=1e4)).estimate(sig)
    np.testing.assert_array_equal(longer.phi_rad, whole.phi_rad)
    assert rms_deg(window.phi_rad) < 1.0
    assert rms_deg(window.phi_rad) < rms_deg(whole.phi_rad) + 0.2
    with pytest.raises(ConfigurationError):
        BestEstimatorConfig(model_window_motion_s=-1.0)


# ------------------------------------------------------------------ long continuous walks (no standing between)


@cache
def _continuous_walk(distance_m: float, seed: int) -> SimulatedRecording:
    from gaitcore.simulate import GaitScenario

    return simulate(GaitScenario(name="continuous", walk_distance_m=distance_m, turns_deg=()), seed)


def _tilt_errors_deg(rec: SimulatedRecording, loc: str, cfg: BestEstimatorConfig) -> np.ndarray:
    sig = rec.sensors[loc].sagittal(standing=rec.standing)
    d = BestEstimator(cfg).estimate(sig).phi_rad - rec.tilt_rad[loc] - rec.sensors[loc].mounting_angle_rad
    d = np.angle(np.exp(1j * d))
    d -= math.atan2(float(np.sin(d[rec.standing]).mean()), float(np.cos(d[rec.standing]).mean()))
    return np.degrees(np.angle(np.exp(1j * d)))[~rec.standing]


def test_long_continuous_walk_pass_one_window_matches_the_whole_recording() -> None:
    """A 10-minute continuous walk: pass 1 on the first 120 s of motion (the default) gives the θ of pass 1
    on the whole walk, both at target against the simulator's truth. (With the 3-D stage's x/y gyro-bias
    integral of the wrong sign, the right thigh's propagation drifted out of the plane after two minutes:
    29° RMSE with the window.)"""
    rec = _continuous_walk(800.0, 0)
    for loc in rec.sensors:
        default = _tilt_errors_deg(rec, loc, BestEstimatorConfig())
        whole = _tilt_errors_deg(rec, loc, BestEstimatorConfig(model_window_motion_s=0.0))
        assert math.sqrt(float(np.mean(default**2))) <= 1.5, loc
        assert float(np.max(np.abs(default))) <= 3.0, loc
        assert float(np.max(np.abs(default - whole))) < 0.2, loc


@pytest.mark.parametrize("loc", ["left_shank", "right_shank", "left_thigh", "right_thigh"])
def test_tilt_targets_hold_through_a_five_minute_continuous_walk(loc: str) -> None:
    """Minutes of walking without standing between the anchors at the ends (a six-minute walk test): the
    stride-mean gravity keeps the shank (whose sagittal gyro bias walking hardly reveals) and the fixed 3-D
    bias integral keeps the thigh (never quasi-static) at target."""
    errs = _tilt_errors_deg(_continuous_walk(400.0, 1), loc, BestEstimatorConfig())
    assert math.sqrt(float(np.mean(errs**2))) <= 1.5
    assert float(np.max(np.abs(errs))) <= 3.0
    # the stride-mean gravity is what holds the shank: without it, tens of degrees
    if loc.endswith("shank"):
        without = _tilt_errors_deg(_continuous_walk(400.0, 1), loc, BestEstimatorConfig(stride_gravity=False))
        assert float(np.max(np.abs(without))) > 10.0


def _three_stride_walk(errors_deg: tuple[float, float, float]) -> tuple[SegmentSignals, np.ndarray]:
    """A segment swinging once a second whose stride-mean specific force says the estimate (φ̂ = 0) is off by
    ``errors_deg`` in its three stride windows (mid-swing to mid-swing, as the correction cuts them)."""
    from gaitcore.estimators.best import STRIDE_SWING_MIN_DEG
    from gaitcore.events import EventConfig, detect_swings

    fs = 100.0
    t = np.arange(0.0, 4.6, 1.0 / fs)  # five swings
    wave = np.sin(2 * math.pi * t)
    rate = 3.0 * np.maximum(wave, 0.0) - 0.4 * np.maximum(-wave, 0.0)  # forward swings, slow stance
    _, _, peaks, _ = detect_swings(rate, fs, EventConfig(min_swing_deg=STRIDE_SWING_MIN_DEG))
    mid = (peaks[:-1] + peaks[1:]) // 2
    assert mid.size == 4, "three stride windows expected"
    eps = np.zeros(t.size)
    for k, e in enumerate(errors_deg):
        eps[mid[k] : mid[k + 1]] = math.radians(e)
    acc = np.column_stack([-G_MPS2 * np.sin(eps), G_MPS2 * np.cos(eps), np.zeros_like(t)])
    gyr = np.column_stack([np.zeros_like(t), np.zeros_like(t), rate])
    return SegmentSignals(t, acc, gyr, fs, "thigh"), mid


@pytest.mark.parametrize(("errors_deg", "used"), [((1.0, 1.5, 2.0), True), ((-3.0, 5.0, 1.0), False)])
def test_a_three_stride_bout_is_corrected_only_when_its_strides_agree(
    errors_deg: tuple[float, float, float], used: bool
) -> None:
    from gaitcore.estimators.best import stride_gravity_correction_rad

    signals, mid = _three_stride_walk(errors_deg)
    n = signals.n_samples
    eps = stride_gravity_correction_rad(
        signals, np.zeros(n), np.zeros((n, 2)), np.zeros(n), np.zeros(2), BestEstimatorConfig()
    )
    centre = int(0.5 * (mid[1] + mid[2]))  # the middle window's centre
    if used:  # the 3-stride median there: 1.5°
        assert math.degrees(eps[centre]) == pytest.approx(1.5, abs=0.05)
    else:  # −3°, +5°, +1°: a trip in a short walk; the median of three would be a guess
        np.testing.assert_array_equal(eps, 0.0)
