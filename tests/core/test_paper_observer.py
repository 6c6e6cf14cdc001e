"""The paper's switched-gain observer: analytic oracles, switching, an independent reference, regression."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gaitcore.conventions import G_MPS2
from gaitcore.errors import ConfigurationError
from gaitcore.estimators import get_estimator
from gaitcore.estimators.paper import PaperObserver, PaperObserverConfig, observer_kernel
from gaitcore.lmi import A_FULL, C_FULL, LmiDesignConfig, design_gains
from gaitcore.types import SegmentSignals

FS_HZ = 100.0
NO_LOWPASS = PaperObserverConfig(lowpass_cutoff_hz=None)


def planar_signals(
    phi_rad: np.ndarray,
    fs_hz: float = FS_HZ,
    bias_gz_radps: float = 0.0,
    bias_acc_mps2: tuple[float, float] = (0.0, 0.0),
    standing_s: float = 0.0,
    noise: float = 0.0,
    seed: int = 0,
) -> SegmentSignals:
    """Quasi-static planar sensor: specific force = gravity only, gyro = dφ/dt (+ bias)."""
    n = phi_rad.shape[0]
    t = np.arange(n) / fs_hz
    rng = np.random.default_rng(seed)
    acc = np.zeros((n, 3))
    acc[:, 0] = G_MPS2 * np.sin(phi_rad) + bias_acc_mps2[0] + noise * rng.standard_normal(n)
    acc[:, 1] = G_MPS2 * np.cos(phi_rad) + bias_acc_mps2[1] + noise * rng.standard_normal(n)
    gyr = np.zeros((n, 3))
    gyr[:, 2] = np.gradient(phi_rad, 1.0 / fs_hz) + bias_gz_radps + 0.1 * noise * rng.standard_normal(n)
    standing = (t < standing_s) if standing_s > 0 else None
    return SegmentSignals(t, acc, gyr, fs_hz, "shank", standing)


@pytest.mark.parametrize("phi_deg", [-60.0, -20.0, -8.5, 0.0, 3.0, 9.0, 35.0, 70.0])
def test_at_rest_converges_to_and_stays_at_the_angle(phi_deg: float) -> None:
    """Unknown gyro bias 0.01 rad/s: the bias integrates into φ̂ at first, then the observer removes it."""
    n = int(30 * FS_HZ)
    phi = np.full(n, math.radians(phi_deg))
    est = PaperObserver().estimate(planar_signals(phi, bias_gz_radps=0.01))
    err_deg = np.degrees(est.phi_rad - phi)
    assert np.max(np.abs(err_deg[n // 3 :])) < 0.2
    assert abs(err_deg[-1]) < 1e-3
    assert est.bias_gyr_z_radps[-1] == pytest.approx(0.01, abs=1e-5)
    assert np.isnan(est.mounting_angle_rad)
    assert not est.mounting_from_standing


@pytest.mark.parametrize("phi_deg", [-20.0, 0.0, 35.0])
def test_at_rest_with_sensor_noise_stays_close(phi_deg: float) -> None:
    """0.05 m/s² accelerometer noise: the paper's gains pass some of it (its R1/R3 modes are fast)."""
    n = int(60 * FS_HZ)
    phi = np.full(n, math.radians(phi_deg))
    est = PaperObserver().estimate(planar_signals(phi, bias_gz_radps=0.01, noise=0.05))
    err_deg = np.degrees(est.phi_rad[n // 2 :] - phi[n // 2 :])
    assert np.sqrt(np.mean(err_deg**2)) < 0.15
    assert np.max(np.abs(err_deg)) < 0.5
    assert est.bias_gyr_z_radps[-1] == pytest.approx(0.01, abs=2e-3)


def test_pure_rotation_with_known_gyro_bias_is_tracked() -> None:
    """Gravity rotating in the sensor frame, constant gyro bias known from a standing period."""
    t = np.arange(int(40 * FS_HZ)) / FS_HZ
    phi = np.where(t < 3.0, 0.3, 0.3 + 0.6 * np.sin(2 * np.pi * 0.25 * (t - 3.0)))  # −20°…+52°
    est = PaperObserver(NO_LOWPASS).estimate(planar_signals(phi, bias_gz_radps=0.03, standing_s=3.0))
    err_deg = np.degrees(est.phi_rad - phi)
    assert np.max(np.abs(err_deg)) < 0.5
    assert np.sqrt(np.mean(err_deg**2)) < 0.2
    assert set(np.unique(est.region)) == {0, 1, 2}  # the swing visits all three regions
    assert est.mounting_from_standing
    assert est.mounting_angle_rad == pytest.approx(0.3, abs=1e-3)


def test_gyro_and_acc_bias_converge_with_rotation() -> None:
    """Unknown biases (no standing period); rest alternating with slow swings makes them observable."""
    t = np.arange(int(120 * FS_HZ)) / FS_HZ
    swing = np.sin(2 * np.pi * 0.1 * t) ** 3
    phi = 0.7 * swing
    est = PaperObserver(NO_LOWPASS).estimate(
        planar_signals(phi, bias_gz_radps=-0.02, bias_acc_mps2=(0.15, 0.0), noise=0.02)
    )
    assert est.bias_gyr_z_radps[-1] == pytest.approx(-0.02, abs=5e-4)
    assert est.bias_acc_mps2[-1, 0] == pytest.approx(0.15, abs=0.03)
    np.testing.assert_array_equal(est.bias_acc_mps2[:, 1], 0.0)  # b_ay held at its start value
    assert np.max(np.abs(np.degrees(est.phi_rad[-2000:] - phi[-2000:]))) < 0.5


def _switch_times(region: np.ndarray) -> np.ndarray:
    return np.flatnonzero(np.diff(region.astype(np.int64)) != 0) + 1


def test_no_chattering_inside_the_hysteresis_band() -> None:
    t = np.arange(int(20 * FS_HZ)) / FS_HZ
    phi = math.radians(8.0) + math.radians(1.5) * np.sin(2 * np.pi * 3.0 * t)  # ±1.5° < 2° band
    est = PaperObserver(NO_LOWPASS).estimate(planar_signals(phi, noise=0.02))
    assert _switch_times(est.region).size == 0


def test_dwell_time_limits_switching_on_a_boundary_crossing_signal() -> None:
    t = np.arange(int(20 * FS_HZ)) / FS_HZ
    phi = math.radians(8.0) + math.radians(4.0) * np.sign(np.sin(2 * np.pi * 8.0 * t))  # crosses every 62 ms
    phi = np.convolve(phi, np.ones(3) / 3, mode="same")
    phi[0] = phi[-1] = math.radians(8.0)
    config = PaperObserverConfig(lowpass_cutoff_hz=None, dwell_time_s=0.3)
    est = PaperObserver(config).estimate(planar_signals(phi))
    switches = _switch_times(est.region)
    assert switches.size > 0
    assert np.min(np.diff(switches)) >= 30  # 0.3 s at 100 Hz
    assert switches.size <= 20.0 / 0.3 + 1


def _reference(
    u: np.ndarray,
    y: np.ndarray,
    dt: float,
    gains: np.ndarray,
    boundaries: np.ndarray,
    hyst: float,
    dwell: int,
    x0: np.ndarray,
    r0: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Plain-Python, matrix-form version of the same discrete equations (written independently)."""
    B = np.array([1.0, 0.0, 0.0, 0.0])
    x = x0.astype(float).copy()
    r, last_switch = r0, -(10**9)
    xs, regions, residuals = [], [], []
    for k in range(u.shape[0]):
        if k - last_switch >= dwell:
            lower = boundaries[r - 1] - hyst if r > 0 else -math.inf
            upper = boundaries[r] + hyst if r < len(boundaries) else math.inf
            if not lower <= x[0] <= upper:
                # go to the farthest region whose hysteresis-widened entry threshold φ̂ has cleared
                target = r
                while target < len(boundaries) and x[0] > boundaries[target] + hyst:
                    target += 1
                while target > 0 and x[0] < boundaries[target - 1] - hyst:
                    target -= 1
                if target != r:
                    r, last_switch = target, k
        e = y[k] - C_FULL @ x - G_MPS2 * np.array([math.sin(x[0]), math.cos(x[0])])
        xs.append(x.copy())
        regions.append(r)
        residuals.append(e)
        x = x + dt * (A_FULL @ x + B * u[k] + gains[r] @ e)
    return np.array(xs), np.array(regions), np.array(residuals)


def test_kernel_equals_an_independent_python_reference() -> None:
    rng = np.random.default_rng(7)
    n = 3000
    dt = 0.01
    phi = 0.4 * np.sin(np.linspace(0.0, 6 * np.pi, n)) + np.cumsum(rng.normal(0.0, 0.01, n))
    u = np.gradient(phi, dt) + rng.normal(0.0, 0.5, n)
    y = np.column_stack([G_MPS2 * np.sin(phi), G_MPS2 * np.cos(phi)]) + rng.normal(0.0, 0.5, (n, 2))
    gains = design_gains(LmiDesignConfig(), 100.0).gain_stack()
    boundaries = np.radians([-8.0, 8.0])
    hyst, dwell = math.radians(2.0), 5
    x0 = np.array([0.05, 0.1, -0.05, 0.01])
    outs = [np.empty(n) for _ in range(4)]
    region = np.empty(n, dtype=np.int8)
    r1, r2 = np.empty(n), np.empty(n)
    observer_kernel(
        u, y[:, 0].copy(), y[:, 1].copy(), dt, gains, boundaries, hyst, dwell, x0, 1, *outs, region, r1, r2
    )
    xs, regions, residuals = _reference(u, y, dt, gains, boundaries, hyst, dwell, x0, 1)
    assert len(set(regions.tolist())) == 3
    np.testing.assert_array_equal(region, regions)
    np.testing.assert_allclose(np.column_stack(outs), xs, rtol=0, atol=1e-9)
    np.testing.assert_allclose(np.column_stack([r1, r2]), residuals, rtol=0, atol=1e-9)


def test_regression_default_output_on_a_fixed_input() -> None:
    """Default config (low-pass on). At rest for 3 s (standing), a 0.2 Hz swing, then rest at 25°.

    Justification: the final φ must equal the true resting angle 25° and b_gz the true 0.01 rad/s (analytic);
    the mid-swing values are this implementation's own numbers, stored once to catch unintended changes.
    """
    t = np.arange(int(40 * FS_HZ)) / FS_HZ
    swing = np.clip((t - 3.0) / 10.0, 0.0, 1.0)
    phi = np.radians(10.0) + np.radians(15.0) * (1 - np.cos(np.pi * swing)) / 2 * (
        1 + np.sin(2 * np.pi * 0.2 * t)
    )
    phi = np.where(t >= 13.0, np.radians(25.0), phi)
    sig = planar_signals(phi, bias_gz_radps=0.01, standing_s=3.0, noise=0.03, seed=3)
    est = get_estimator("paper").estimate(sig)
    assert math.degrees(est.phi_rad[-1]) == pytest.approx(25.0, abs=0.05)
    assert est.bias_gyr_z_radps[-1] == pytest.approx(0.01, abs=2e-4)
    assert est.mounting_from_standing
    assert math.degrees(est.mounting_angle_rad) == pytest.approx(10.0, abs=0.05)
    stored = {500: REG_500, 800: REG_800, 1200: REG_1200}
    for k, value in stored.items():
        assert est.phi_rad[k] == pytest.approx(value, abs=1e-7), k
    assert est.region[0] == 2
    assert est.region[-1] == 2


# Stored once from this implementation (default config). The true φ there is 11.43°, 13.09° and 33.23°: the
# 1.5 Hz low-pass of the paper's remark lags the swing, so the estimate is 0.4–1.8° off mid-swing.
REG_500 = 0.19192070575064943
REG_800 = 0.24616052573050107
REG_1200 = 0.6111452975149793


def test_config_validation() -> None:
    with pytest.raises(ConfigurationError, match="printed"):
        PaperObserverConfig(lmi=LmiDesignConfig(formulation="printed"))
    with pytest.raises(ConfigurationError, match="hysteresis"):
        PaperObserverConfig(hysteresis_rad=math.radians(5.0))
    with pytest.raises(ConfigurationError):
        get_estimator("paper", no_such_option=1)
    with pytest.raises(ConfigurationError, match="Nyquist"):
        PaperObserver(PaperObserverConfig(lowpass_cutoff_hz=60.0)).estimate(planar_signals(np.zeros(100)))
    with pytest.raises(ConfigurationError, match="not certified"):
        PaperObserver().estimate(planar_signals(np.zeros(100), fs_hz=2.0))
