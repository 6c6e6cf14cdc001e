"""Baselines, the estimator registry, the shared standing helpers, conventions, and the bench AHRS adapters."""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

from gaitcore.conventions import G_MPS2
from gaitcore.errors import ConfigurationError
from gaitcore.estimators import (
    TiltEstimator,
    available_methods,
    get_estimator,
    mounting_angle_from_standing,
    standing_calibration,
)
from gaitcore.estimators.baselines import (
    ComplementaryConfig,
    ComplementaryFilter,
    GyroIntegration,
    GyroIntegrationConfig,
    complementary_kernel,
)
from gaitcore.types import SegmentSignals

FS_HZ = 100.0
CORE_METHODS = ("paper", "gyro", "complementary")


def signals_from_tilt(
    theta_rad: np.ndarray,
    psi_rad: float = 0.0,
    bias_gz_radps: float = 0.0,
    standing_s: float = 0.0,
    fs_hz: float = FS_HZ,
) -> SegmentSignals:
    """Quasi-static segment at tilt θ(t), sensor mounted at ψ, derived from the geometry in conventions.md.

    The inertial specific force at rest is f = −g_vec = (0, +G); the sensor axes are e_x = R(φ)(1, 0),
    e_y = R(φ)(0, 1) with φ = θ + ψ, so the sensor reads (e_x·f, e_y·f).
    """
    n = theta_rad.shape[0]
    t = np.arange(n) / fs_hz
    phi = theta_rad + psi_rad
    f = np.array([0.0, G_MPS2])
    e_x = np.column_stack([np.cos(phi), np.sin(phi)])
    e_y = np.column_stack([-np.sin(phi), np.cos(phi)])
    acc = np.column_stack([e_x @ f, e_y @ f, np.zeros(n)])
    gyr = np.column_stack([np.zeros(n), np.zeros(n), np.gradient(theta_rad, 1.0 / fs_hz) + bias_gz_radps])
    standing = (t < standing_s) if standing_s > 0 else None
    return SegmentSignals(t, acc, gyr, fs_hz, "shank", standing)


# ------------------------------------------------------------------------------------------- conventions


@pytest.mark.parametrize("method", CORE_METHODS)
def test_sensor_at_rest_mounted_at_a_known_angle_reads_that_angle(method: str) -> None:
    psi = math.radians(12.0)
    sig = signals_from_tilt(np.zeros(int(10 * FS_HZ)), psi_rad=psi, standing_s=3.0)
    est = get_estimator(method).estimate(sig)
    np.testing.assert_allclose(est.phi_rad, psi, atol=math.radians(0.01))
    assert est.mounting_from_standing
    assert est.mounting_angle_rad == pytest.approx(psi, abs=1e-6)
    np.testing.assert_allclose(est.tilt_rad, 0.0, atol=math.radians(0.01))


@pytest.mark.parametrize("method", CORE_METHODS)
def test_forward_tilt_reads_positive(method: str) -> None:
    """Distal end forward (θ = +20°) with a −5° mounting: φ = +15°, no standing period → ψ unknown."""
    sig = signals_from_tilt(np.full(int(5 * FS_HZ), math.radians(20.0)), psi_rad=math.radians(-5.0))
    est = get_estimator(method).estimate(sig)
    np.testing.assert_allclose(est.phi_rad, math.radians(15.0), atol=math.radians(0.01))
    assert not est.mounting_from_standing
    assert np.isnan(est.mounting_angle_rad)
    np.testing.assert_allclose(est.tilt_rad, est.phi_rad)


# ------------------------------------------------------------------------------------------- baselines


def test_gyro_integration_is_a_cumulative_sum_from_the_accelerometer_angle() -> None:
    rng = np.random.default_rng(2)
    n = 500
    theta = np.full(n, 0.3)
    sig = signals_from_tilt(theta)
    gyr = sig.gyr_radps.copy()
    gyr[:, 2] = rng.normal(0.0, 0.2, n)
    sig = SegmentSignals(sig.time_s, sig.acc_mps2, gyr, FS_HZ, "shank")
    est = GyroIntegration(GyroIntegrationConfig(init_window_s=0.01)).estimate(sig)
    expected = 0.3 + np.concatenate(([0.0], np.cumsum(gyr[:-1, 2]) / FS_HZ))
    np.testing.assert_allclose(est.phi_rad, expected, atol=1e-12)
    assert np.all(np.isnan(est.bias_acc_mps2))
    assert np.all(est.region == -1)


def test_raw_gyro_integration_drifts_by_the_bias_and_standing_removes_it() -> None:
    n = int(20 * FS_HZ)
    sig = signals_from_tilt(np.zeros(n), bias_gz_radps=0.01, standing_s=3.0)
    raw = get_estimator("gyro").estimate(sig)
    assert raw.phi_rad[-1] - raw.phi_rad[0] == pytest.approx(0.01 * (n - 1) / FS_HZ, rel=1e-9)
    corrected = get_estimator("gyro", remove_standing_bias=True).estimate(sig)
    assert abs(corrected.phi_rad[-1]) < 1e-9
    assert corrected.bias_gyr_z_radps[0] == pytest.approx(0.01)


def test_complementary_steady_state_error_is_bias_over_gain() -> None:
    """φ̇ = −k (φ − φ_acc) + b settles at φ_acc + b/k: an analytic oracle for the uncorrected bias."""
    n = int(120 * FS_HZ)
    sig = signals_from_tilt(np.full(n, 0.2), bias_gz_radps=0.005)
    est = ComplementaryFilter(ComplementaryConfig(gain_per_s=0.1)).estimate(sig)
    assert est.phi_rad[-1] - 0.2 == pytest.approx(0.005 / 0.1, rel=1e-4)
    with_standing = signals_from_tilt(np.full(n, 0.2), bias_gz_radps=0.005, standing_s=3.0)
    est2 = get_estimator("complementary").estimate(with_standing)
    assert abs(est2.phi_rad[-1] - 0.2) < 1e-9


def test_complementary_kernel_equals_a_python_reference() -> None:
    rng = np.random.default_rng(5)
    n = 400
    u = rng.normal(0.0, 1.0, n)
    ax = rng.normal(0.0, 5.0, n)
    ay = rng.normal(0.0, 5.0, n)  # includes angles near ±π: exercises the wrap
    out = np.empty(n)
    complementary_kernel(u, ax, ay, 0.01, 0.7, 3.0, 0.02, out)
    phi, ref = 3.0, []
    for k in range(n):
        ref.append(phi)
        d = math.remainder(math.atan2(ax[k], ay[k]) - phi, 2 * math.pi)
        phi += 0.01 * (u[k] - 0.02 + 0.7 * d)
    np.testing.assert_allclose(out, ref, atol=1e-12)


def test_complementary_tracks_a_pure_rotation() -> None:
    t = np.arange(int(20 * FS_HZ)) / FS_HZ
    theta = 0.5 * np.sin(2 * np.pi * 0.5 * t)
    est = get_estimator("complementary").estimate(signals_from_tilt(theta))
    # Forward Euler lags by about dt/2 · φ̇ (0.45° at the 1.57 rad/s peak rate here).
    assert np.max(np.abs(np.degrees(est.phi_rad - theta))) < 1.0


# -------------------------------------------------------------------------------- registry and helpers


def test_registry_builds_every_method_behind_one_interface() -> None:
    names = available_methods()
    for name in CORE_METHODS:
        assert name in names
        est = get_estimator(name)
        assert isinstance(est, TiltEstimator)
        assert est.name == name
    with pytest.raises(ConfigurationError, match="unknown estimator"):
        get_estimator("no-such-method")
    with pytest.raises(ConfigurationError, match="invalid configuration"):
        get_estimator("complementary", gain=1.0)


def test_standing_calibration_minimum_norm_bias() -> None:
    n = 300
    phi = math.radians(-30.0)
    acc = np.zeros((n, 3))
    acc[:, 0] = (G_MPS2 + 0.2) * math.sin(phi)
    acc[:, 1] = (G_MPS2 + 0.2) * math.cos(phi)
    gyr = np.zeros((n, 3))
    gyr[:, 2] = -0.004
    sig = SegmentSignals(np.arange(n) / FS_HZ, acc, gyr, FS_HZ, "thigh", np.arange(n) < 200)
    cal = standing_calibration(sig)
    assert cal is not None
    assert cal.phi_rad == pytest.approx(phi)
    np.testing.assert_allclose(cal.bias_acc_mps2, [0.2 * math.sin(phi), 0.2 * math.cos(phi)], atol=1e-12)
    assert cal.bias_gyr_z_radps == pytest.approx(-0.004)
    assert cal.n_samples == 200
    short = SegmentSignals(sig.time_s, acc, gyr, FS_HZ, "thigh", np.arange(n) < 3)
    assert standing_calibration(short) is None
    assert mounting_angle_from_standing(np.zeros(n), short) == (pytest.approx(math.nan, nan_ok=True), False)


# ------------------------------------------------------------------------------- bench AHRS adapters


def _load_bench_module() -> ModuleType:
    path = Path(__file__).resolve().parents[2] / "bench" / "ahrs_baselines.py"
    spec = importlib.util.spec_from_file_location("ahrs_baselines", path)
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("ahrs_baselines", module)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("method", ["imufusion", "madgwick", "mahony"])
def test_bench_ahrs_adapters_follow_the_conventions(method: str) -> None:
    pytest.importorskip("imufusion" if method == "imufusion" else "ahrs")
    module = _load_bench_module()
    module.register_ahrs_baselines()
    t = np.arange(int(10 * FS_HZ)) / FS_HZ
    theta = np.where(t < 3.0, 0.0, 0.4 * np.sin(2 * np.pi * 0.3 * (t - 3.0)))
    sig = signals_from_tilt(theta, psi_rad=math.radians(8.0), standing_s=3.0)
    est = get_estimator(method).estimate(sig)
    assert isinstance(est.phi_rad, np.ndarray)
    assert np.max(np.abs(np.degrees(est.phi_rad - theta - math.radians(8.0)))) < 2.0
    assert est.mounting_angle_rad == pytest.approx(math.radians(8.0), abs=math.radians(0.5))
