"""The simulated sensors' output stage (``SensorErrorConfig.anti_alias``): analytic oracles of the
anti-aliasing low-pass and of what it does to a sampled impact."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from gaitcore.errors import ConfigurationError
from gaitcore.simulate import SensorErrorConfig, simulate, small_suite
from gaitcore.simulate.core import anti_alias_decimate, anti_alias_shift

FINE_HZ = 1000.0


def _butterworth(f_hz: float, fc_hz: float, order: int, grid_hz: float = FINE_HZ) -> complex:
    """The Butterworth low-pass of ``order`` with −3 dB at ``fc_hz`` at ``f_hz``, made digital at ``grid_hz``
    by the bilinear transform prewarped at the cut-off (the analog response at tan(πf/F) / tan(πfc/F))."""
    s = 1j * math.tan(math.pi * f_hz / grid_hz) / math.tan(math.pi * fc_hz / grid_hz)
    poles = [np.exp(1j * math.pi * (2 * k + order + 1) / (2 * order)) for k in range(order)]
    h = 1.0 + 0j
    for p in poles:
        h *= -p / (s - p)
    return complex(h)


def _fit_sinusoid(t_s: np.ndarray, y: np.ndarray, f_hz: float) -> tuple[float, float]:
    """Amplitude and phase (rad) of the ``f_hz`` sinusoid in ``y``: least squares on sin and cos."""
    w = 2.0 * math.pi * f_hz
    A = np.stack([np.sin(w * t_s), np.cos(w * t_s)], axis=1)
    (a, b), *_ = np.linalg.lstsq(A, y, rcond=None)
    return math.hypot(a, b), math.atan2(b, a)


@pytest.mark.parametrize("fs", [50.0, 100.0, 200.0])
@pytest.mark.parametrize("order", [1, 2, 4])
@pytest.mark.parametrize("compensated", [False, True])
def test_sinusoid_below_cutoff_has_the_butterworth_gain_and_phase(
    fs: float, order: int, compensated: bool
) -> None:
    err = SensorErrorConfig(anti_alias=True, anti_alias_order=order, anti_alias_delay_compensated=compensated)
    fine = math.ceil(FINE_HZ / fs) * fs
    m = round(fine / fs)
    f_hz = 0.25 * fs  # below the 0.4 × fs cut-off
    t = np.arange(round(4.0 * fine)) / fine
    x = np.sin(2.0 * math.pi * f_hz * t)[:, None]
    pick = np.arange(round(1.0 * fine), t.shape[0] - 400, m)  # after the start transient
    y = anti_alias_decimate(x, pick, err, fs, fine, at_rest=False)[:, 0]
    gain, phase = _fit_sinusoid(t[pick], y, f_hz)
    h = _butterworth(f_hz, 0.4 * fs, order, fine)
    expected_phase = np.angle(h) + 2.0 * math.pi * f_hz * anti_alias_shift(err, fs, fine) / fine
    assert gain == pytest.approx(abs(h), rel=0.01)
    assert math.degrees(phase - expected_phase) == pytest.approx(0.0, abs=1.0)


def test_compensated_delay_is_the_butterworth_low_frequency_group_delay() -> None:
    err = SensorErrorConfig(anti_alias=True, anti_alias_delay_compensated=True)
    # order 2, fc = 20 Hz at 50 Hz: τ = √2 / ωc = 11.25 ms
    assert anti_alias_shift(err, 50.0, 1000.0) == 11
    assert anti_alias_shift(dataclasses.replace(err, anti_alias_delay_compensated=False), 50.0, 1000.0) == 0


def _transient(t_s: np.ndarray, t_e: float, amp: float, rise_s: float, freq_hz: float) -> np.ndarray:
    """The simulator's impact shape: amp · (τ/rise) e^(1 − τ/rise) cos(2π f τ) for τ ≥ 0."""
    tau = t_s - t_e
    out = amp * (tau / rise_s) * np.exp(1.0 - tau / rise_s) * np.cos(2.0 * math.pi * freq_hz * tau)
    return np.where(tau >= 0.0, out, 0.0)


def _transient_spectrum(f_hz: float, amp: float, rise_s: float, freq_hz: float) -> complex:
    """Fourier transform of :func:`_transient` (event at 0)."""
    a, w, w0 = 1.0 / rise_s, 2.0 * math.pi * f_hz, 2.0 * math.pi * freq_hz
    return amp * math.e / rise_s * 0.5 * (1.0 / (a + 1j * (w - w0)) ** 2 + 1.0 / (a + 1j * (w + w0)) ** 2)


@pytest.mark.parametrize("order", [2, 4])
def test_sampled_impact_integrates_to_its_velocity_step_within_the_aliasing_bound(order: int) -> None:
    """By Poisson's summation the 50 Hz samples' sum · T misses the transient's integral X(0) by the aliased
    spectrum Σ_{k≠0} H(k fs) X(k fs): the filter bounds that error for every sample phase."""
    fs, amp, rise, freq = 50.0, 35.0, 0.005, 30.0  # a hard shank impact, as drawn without the old caps
    err = SensorErrorConfig(anti_alias=True, anti_alias_order=order)
    t = np.arange(4000) / FINE_HZ
    pick = np.arange(0, 3960, 20)
    step = _transient_spectrum(0.0, amp, rise, freq).real
    bound = 2.0 * sum(
        abs(_butterworth(k * fs, 0.4 * fs, order)) * abs(_transient_spectrum(k * fs, amp, rise, freq))
        for k in range(1, 11)
    )
    errors = []
    for delay in range(20):  # every phase of the 50 Hz samples against the strike
        x = _transient(t, 1.0 + delay / FINE_HZ, amp, rise, freq)[:, None]
        y = anti_alias_decimate(x, pick, err, fs, FINE_HZ, at_rest=False)[:, 0]
        errors.append(y.sum() / fs - step)
    assert max(abs(e) for e in errors) <= 1.15 * bound + 0.002
    # and the filtered transient's spectrum above 0.5 · fs is cut by the filter's gain there
    x = _transient(t, 1.0, amp, rise, freq)[:, None]
    y = anti_alias_decimate(x, np.arange(t.shape[0]), err, fs, FINE_HZ, at_rest=False)[:, 0]
    f = np.fft.rfftfreq(t.shape[0], 1.0 / FINE_HZ)
    X, Y = np.fft.rfft(x[:, 0]), np.fft.rfft(y)
    for f_probe in (25.0, 50.0, 100.0):
        k = int(np.argmin(np.abs(f - f_probe)))
        assert abs(Y[k]) / abs(X[k]) == pytest.approx(abs(_butterworth(f_probe, 0.4 * fs, order)), rel=0.03)


def test_anti_aliased_session_stands_like_the_point_sampled_one_and_is_causal() -> None:
    scenario = next(s for s in small_suite() if s.name.startswith("small-normal"))
    scenario = dataclasses.replace(scenario, sample_rate_hz=50.0)
    aa = dataclasses.replace(scenario, errors=dataclasses.replace(scenario.errors, anti_alias=True))
    point, filtered = simulate(scenario, seed=4), simulate(aa, seed=4)
    first_strike = min(float(v[0]) for v in point.heel_strikes_s.values())
    quiet = point.time_s < min(scenario.standing_start_s, first_strike) - 0.1
    for loc, sensor in filtered.sensors.items():
        ref = point.sensors[loc]
        # standing: a unit-DC-gain filter started at rest changes nothing (same draws of every error)
        np.testing.assert_allclose(sensor.acc_mps2[quiet], ref.acc_mps2[quiet], atol=1e-9)
        np.testing.assert_allclose(sensor.gyr_radps[quiet], ref.gyr_radps[quiet], atol=1e-12)
        np.testing.assert_array_equal(sensor.acc_bias_mps2, ref.acc_bias_mps2)
        # causal: no impact before the first strike; the shank's strikes still show
        before = filtered.time_s < first_strike
        assert np.all(sensor.impact_acc_mps2[before] == 0.0)
    shank = filtered.sensors["left_shank"]
    peaks = [
        np.linalg.norm(
            shank.impact_acc_mps2[(filtered.time_s >= t) & (filtered.time_s < t + 0.06)], axis=1
        ).max()
        for t in filtered.heel_strikes_s["left"]
    ]
    assert min(peaks) > 3.0


def test_anti_alias_settings_are_validated() -> None:
    with pytest.raises(ConfigurationError):
        SensorErrorConfig(anti_alias=True, anti_alias_cutoff_ratio=0.5).validate()
    with pytest.raises(ConfigurationError):
        SensorErrorConfig(anti_alias=True, anti_alias_order=0).validate()
