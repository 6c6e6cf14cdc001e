"""The numpy/numba replacements of scipy's filters in the core give scipy's results (scipy is a test dependency)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage, signal

from gaitcore.calibration import _autocorrelation, _moving_average
from gaitcore.events import _biquad_zi, butter2_lowpass_sos, lowpass


@pytest.mark.parametrize("wn", [0.005, 0.02, 0.12, 0.3, 0.6, 0.95])
def test_butterworth_biquad_matches_scipy(wn: float) -> None:
    sos = butter2_lowpass_sos(wn)
    ref = signal.butter(2, wn, output="sos")
    np.testing.assert_allclose(sos, ref, rtol=1e-13, atol=1e-16)
    np.testing.assert_allclose(_biquad_zi(sos), signal.sosfilt_zi(ref)[0], rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("n", [1, 18, 19, 20, 257, 10_000])
@pytest.mark.parametrize(
    ("cutoff_hz", "fs_hz"),
    [(6.0, 100.0), (15.0, 100.0), (1.0, 100.0), (15.0, 50.0), (6.0, 200.0), (40.0, 50.0)],
)
def test_lowpass_matches_sosfiltfilt(n: int, cutoff_hz: float, fs_hz: float) -> None:
    x = np.random.default_rng(n).normal(size=n).cumsum()
    out = lowpass(x, cutoff_hz, fs_hz)
    if n <= 18:
        np.testing.assert_array_equal(out, x)
        return
    ref = signal.sosfiltfilt(signal.butter(2, min(cutoff_hz / (fs_hz / 2), 0.95), output="sos"), x)
    np.testing.assert_allclose(out, ref, rtol=1e-12, atol=1e-12 * float(np.max(np.abs(x))))


@pytest.mark.parametrize("n", [1, 2, 5, 30, 1001])
@pytest.mark.parametrize("size", [1, 2, 3, 25, 100])
@pytest.mark.parametrize("mode", ["nearest", "reflect"])
def test_moving_average_is_uniform_filter1d(n: int, size: int, mode: str) -> None:
    x = np.random.default_rng(size).normal(size=n) * 3.0 + 9.8
    np.testing.assert_array_equal(
        _moving_average(x, size, mode), ndimage.uniform_filter1d(x, size, mode=mode)
    )


@pytest.mark.parametrize("n", [300, 8_000, 50_000])
def test_blocked_autocorrelation_is_the_full_one(n: int) -> None:
    x = np.random.default_rng(n).normal(size=n)
    max_lag = 250
    ref = np.array([np.dot(x[: n - lag], x[lag:]) for lag in range(max_lag + 1)])
    np.testing.assert_allclose(_autocorrelation(x, max_lag), ref, rtol=1e-10, atol=1e-9 * ref[0])
