"""Sample rate of a recording without timestamps, from its own inertial signals (research; not in the product).

Status
------
Research code, moved out of the core: no importer uses it. It recovers the rate on simulated walks when the
accelerometer's gravity reading and the gyro bias are known, but not well enough on real recordings to
replace a documented nominal rate (the figures: ``docs/formats.md``, HuGaDB section, and
``tests/bench/test_sample_rate.py``).

Principle
---------
Walking is periodic: a segment's velocity at one phase of a stride is (nearly) its velocity at the
same phase of the next stride. Over such a *stride-synchronous* window the mean world-frame
acceleration is therefore zero and the mean world-frame specific force is the gravity reaction, of
magnitude ``G``. The orientation that brings the samples into a common frame is the gyro integrated
over *time*, so it depends on the candidate sample interval ``dt``: a wrong ``dt`` scales every
rotation by ``dt / dt_true``. The initial orientation is free (the window's own start frame is used),
which absorbs the horizontal part of the error, but not its component along gravity: to first order
``|mean R_k(dt) f_k| − G ≈ (dt/dt_true − 1) · ẑ·mean(φ_k × a_k)``, with ``φ_k`` the rotation since the
window start and ``a_k`` the segment's acceleration (the correlation of pitch with fore-aft
acceleration, ≈ 2 m/s² per unit rate ratio for a shank or thigh). The rate is the zero of the median
over strides of ``|mean R_k f_k| − G``.

Why it fails in practice: 1 % of rate is ≈ 0.02 m/s² (2 mg) of that residual, so ``G`` (the
accelerometer's reading of gravity in the mean walking orientation) and the gyro bias must be known to
about that accuracy; a walk without a long standing period does not give them, stride-to-stride speed
changes add ≈ 0.1 m/s², and the gyro scale factor is indistinguishable from ``dt`` (every method that
compares gyro-integrated angles with gravity measures ``gyro scale × dt``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.signal import butter, find_peaks, sosfiltfilt

from gaitcore.errors import NotEnoughGaitError, SignalError
from gaitcore.jit import njit

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

MIN_STRIDES = 8
"""Fewest clean stride windows a sensor needs for an estimate."""


@dataclass(frozen=True)
class RateEstimate:
    """Result of :func:`estimate_sample_rate`.

    Attributes
    ----------
    rate_hz : float
        Combined estimate (median of the per-sensor estimates), Hz.
    per_sensor_rate_hz : tuple of float
        Each sensor's estimate, Hz (NaN when it had too few clean strides or no zero crossing).
    spread_hz : float
        Max − min of the finite per-sensor estimates, Hz (0 with one sensor).
    n_strides : int
        Clean stride windows used, over all sensors.
    """

    rate_hz: float
    per_sensor_rate_hz: tuple[float, ...]
    spread_hz: float
    n_strides: int


def _check_imu(acc_mps2: FloatArray, gyr_radps: FloatArray, clipped: BoolArray | None) -> BoolArray:
    if acc_mps2.ndim != 2 or acc_mps2.shape[1] != 3 or gyr_radps.shape != acc_mps2.shape:
        raise SignalError(
            f"acc_mps2 and gyr_radps: expected two (n, 3) arrays, got {acc_mps2.shape} and {gyr_radps.shape}"
        )
    if not (np.all(np.isfinite(acc_mps2)) and np.all(np.isfinite(gyr_radps))):
        raise SignalError("acc_mps2 / gyr_radps: non-finite values")
    n = acc_mps2.shape[0]
    if clipped is None:
        return np.zeros(n, dtype=np.bool_)
    if clipped.shape != (n,):
        raise SignalError(f"clipped: expected shape ({n},), got {clipped.shape}")
    return np.asarray(clipped, dtype=np.bool_)


def stride_windows(
    gyr_radps: FloatArray, nominal_rate_hz: float, clipped: BoolArray | None = None
) -> tuple[IntArray, IntArray]:
    """Stride-synchronous windows: from one swing peak of the main gyro axis to the next.

    Parameters
    ----------
    gyr_radps : (n, 3) float64
        Angular rate in the sensor's axes, rad/s (bias removed).
    nominal_rate_hz : float
        Rate used only to size filters and plausible stride durations (0.7–2.0 s), Hz.
    clipped : (n,) bool, optional
        Samples not to trust; a window containing one is dropped.

    Returns
    -------
    starts, ends : (k,) int64
        Sample indices; each window is ``[start, end)``, ``end`` at the same gait phase as ``start``.
    """
    n = gyr_radps.shape[0]
    mask = _check_imu(gyr_radps, gyr_radps, clipped)
    if n < int(4 * nominal_rate_hz):
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    g = gyr_radps - gyr_radps.mean(axis=0)
    _, _, vt = np.linalg.svd(g[:: max(n // 4000, 1)], full_matrices=False)
    p = g @ vt[0]
    sos = butter(2, min(3.0 / (nominal_rate_hz / 2.0), 0.9), output="sos")
    p = sosfiltfilt(sos, p)
    if abs(float(p.min())) > abs(float(p.max())):
        p = -p
    peaks, _ = find_peaks(p, distance=int(0.6 * nominal_rate_hz), height=0.4 * float(np.percentile(p, 99)))
    peaks = peaks[(peaks > 0) & (peaks < n - 2)].astype(np.int64)
    a, b = peaks[:-1], peaks[1:]
    d = b - a
    ok = (d > 0.7 * nominal_rate_hz) & (d < 2.0 * nominal_rate_hz)
    cum = np.concatenate(([0], np.cumsum(mask)))
    ok &= (cum[np.minimum(b + 1, n)] - cum[a]) == 0
    return a[ok], b[ok]


@njit(cache=True)
def _window_mean_norms(
    acc: FloatArray, gyr: FloatArray, starts: IntArray, ends: IntArray, dt: float
) -> FloatArray:
    """|mean_k R_k f_k| per window, R_k the gyro integrated (midpoint rate, Rodrigues) from the start frame."""
    out = np.empty(starts.shape[0])
    for w in range(starts.shape[0]):
        r = np.eye(3)
        e = np.empty((3, 3))
        s0 = 0.0
        s1 = 0.0
        s2 = 0.0
        for k in range(starts[w], ends[w]):
            f0 = acc[k, 0]
            f1 = acc[k, 1]
            f2 = acc[k, 2]
            s0 += r[0, 0] * f0 + r[0, 1] * f1 + r[0, 2] * f2
            s1 += r[1, 0] * f0 + r[1, 1] * f1 + r[1, 2] * f2
            s2 += r[2, 0] * f0 + r[2, 1] * f1 + r[2, 2] * f2
            wx = 0.5 * (gyr[k, 0] + gyr[k + 1, 0]) * dt
            wy = 0.5 * (gyr[k, 1] + gyr[k + 1, 1]) * dt
            wz = 0.5 * (gyr[k, 2] + gyr[k + 1, 2]) * dt
            th = np.sqrt(wx * wx + wy * wy + wz * wz)
            if th < 1e-12:
                continue
            sa = np.sin(th) / th
            cb = (1.0 - np.cos(th)) / (th * th)
            e[0, 0] = 1.0 - cb * (wy * wy + wz * wz)
            e[0, 1] = -sa * wz + cb * wx * wy
            e[0, 2] = sa * wy + cb * wx * wz
            e[1, 0] = sa * wz + cb * wx * wy
            e[1, 1] = 1.0 - cb * (wx * wx + wz * wz)
            e[1, 2] = -sa * wx + cb * wy * wz
            e[2, 0] = -sa * wy + cb * wx * wz
            e[2, 1] = sa * wx + cb * wy * wz
            e[2, 2] = 1.0 - cb * (wx * wx + wy * wy)
            r = r @ e
        out[w] = np.sqrt(s0 * s0 + s1 * s1 + s2 * s2) / (ends[w] - starts[w])
    return out


def sensor_sample_rate(
    acc_mps2: FloatArray,
    gyr_radps: FloatArray,
    nominal_rate_hz: float,
    *,
    gravity_mps2: float,
    gyr_bias_radps: FloatArray,
    clipped: BoolArray | None = None,
    search: tuple[float, float] = (0.8, 1.25),
    n_grid: int = 46,
) -> tuple[float, int]:
    """One sensor's rate: zero of the median stride-window gravity residual.

    Parameters
    ----------
    acc_mps2 : (n, 3) float64
        Specific force in the sensor's axes, m/s².
    gyr_radps : (n, 3) float64
        Angular rate in the sensor's axes, rad/s.
    nominal_rate_hz : float
        Centre of the search, Hz.
    gravity_mps2 : float
        This accelerometer's reading of gravity (|f| at rest, in the walking orientation), m/s². Must be
        known to ≈ 0.02 m/s² for 1 % rate accuracy.
    gyr_bias_radps : (3,) float64
        Gyro bias, rad/s (subtracted).
    clipped : (n,) bool, optional
        Samples to exclude (saturation plateaus); windows containing one are dropped.
    search : (float, float)
        Search interval as factors of ``nominal_rate_hz``.
    n_grid : int
        Grid points of the search (the zero is interpolated linearly between them).

    Returns
    -------
    rate_hz : float
        The estimate, Hz; NaN when the residual has no zero crossing in the search interval.
    n_strides : int
        Clean stride windows used.

    Raises
    ------
    SignalError
        Wrong shapes or non-finite values.
    NotEnoughGaitError
        Fewer than :data:`MIN_STRIDES` clean stride windows.
    """
    mask = _check_imu(acc_mps2, gyr_radps, clipped)
    if not (np.isfinite(nominal_rate_hz) and nominal_rate_hz > 0):
        raise SignalError(f"nominal_rate_hz: expected a positive rate, got {nominal_rate_hz}")
    gyr = np.ascontiguousarray(gyr_radps - np.asarray(gyr_bias_radps, dtype=np.float64).reshape(1, 3))
    acc = np.ascontiguousarray(acc_mps2, dtype=np.float64)
    starts, ends = stride_windows(gyr, nominal_rate_hz, mask)
    if starts.size < MIN_STRIDES:
        raise NotEnoughGaitError(
            f"sample-rate estimate: {starts.size} clean stride windows, need at least {MIN_STRIDES}"
        )
    rates = np.linspace(search[0], search[1], n_grid) * nominal_rate_hz
    resid = np.array(
        [
            float(np.median(_window_mean_norms(acc, gyr, starts, ends, 1.0 / fr))) - gravity_mps2
            for fr in rates
        ]
    )
    sign_change = np.flatnonzero((resid[:-1] <= 0.0) & (resid[1:] > 0.0))
    if sign_change.size == 0:
        return float("nan"), int(starts.size)
    i = int(sign_change[0])
    frac = -resid[i] / (resid[i + 1] - resid[i])
    return float(rates[i] + frac * (rates[i + 1] - rates[i])), int(starts.size)


def estimate_sample_rate(
    sensors: Sequence[tuple[FloatArray, FloatArray, BoolArray | None]],
    nominal_rate_hz: float,
    *,
    gravity_mps2: Sequence[float],
    gyr_bias_radps: Sequence[FloatArray],
) -> RateEstimate:
    """Combine the sensors of one clock: median of the per-sensor estimates and their spread.

    Parameters
    ----------
    sensors : sequence of (acc (n, 3) m/s², gyr (n, 3) rad/s, clipped (n,) bool or None)
        The recording's sensors (one clock, same ``n`` not required).
    nominal_rate_hz : float
        Centre of the search, Hz.
    gravity_mps2 : sequence of float
        Each accelerometer's reading of gravity, m/s² (see :func:`sensor_sample_rate`).
    gyr_bias_radps : sequence of (3,) float64
        Each gyro's bias, rad/s.

    Returns
    -------
    RateEstimate

    Raises
    ------
    NotEnoughGaitError
        No sensor gave an estimate.
    """
    if not (len(sensors) == len(gravity_mps2) == len(gyr_bias_radps)) or not sensors:
        raise SignalError("sensors, gravity_mps2, gyr_bias_radps: expected equal, non-zero lengths")
    per: list[float] = []
    total = 0
    for (acc, gyr, clip), g, b in zip(sensors, gravity_mps2, gyr_bias_radps, strict=True):
        try:
            r, k = sensor_sample_rate(
                acc, gyr, nominal_rate_hz, gravity_mps2=g, gyr_bias_radps=b, clipped=clip
            )
        except NotEnoughGaitError:
            r, k = float("nan"), 0
        per.append(r)
        total += k
    good = np.array([r for r in per if np.isfinite(r)])
    if good.size == 0:
        raise NotEnoughGaitError(
            "sample-rate estimate: no sensor has enough clean strides with a zero crossing"
        )
    return RateEstimate(
        rate_hz=float(np.median(good)),
        per_sensor_rate_hz=tuple(per),
        spread_hz=float(good.max() - good.min()),
        n_strides=total,
    )
