"""Integration of sampled rates and accelerations over time (pure math).

A swinging shank's rate and acceleration have much of their energy at 5–10 Hz; at 50 Hz the trapezoidal
rule's O(dt²) error is not small: it shortens the 2-sensor strides and biases the knee constraint's
accelerometer biases (:mod:`gaitcore.knee`) even with ideal sensors. Over each sample interval these
functions integrate the cubic through the four neighbouring samples instead,
``dt (−y₋₁ + 13 y₀ + 13 y₁ − y₂) / 24`` — the trapezoid plus its Euler–Maclaurin correction
``−dt² (ẏ₁ − ẏ₀) / 12`` with central-difference derivatives, O(dt⁴). The first and last intervals take the
one-sided cubic through their four nearest samples, ``dt (9 y₀ + 19 y₁ − 5 y₂ + y₃) / 24`` (and mirrored), so
the rule is exact for cubics on every interval; fewer than four samples: the trapezoid.

Not ``scipy.integrate.cumulative_simpson``: its quadratic through three samples per interval is less
accurate on gait frequencies at 50 Hz, and it gives only the cumulative sum, while the estimator needs the
per-interval increments (:func:`add_trapezoid_correction`). Measurements: ``docs/observer.md``,
"Measurements behind the code's constants".
"""

from __future__ import annotations

import numpy as np

from gaitcore.types import FloatArray


def interval_integrals(y: FloatArray, dt_s: float) -> FloatArray:
    """The integral of ``y`` over each sample interval, ``(n − 1, …)`` (see the module docstring).

    Parameters
    ----------
    y : (n, …) float64
        Samples at a uniform interval, along axis 0.
    dt_s : float
        Sample interval, s.

    Returns
    -------
    (n − 1, …) float64
        Element k: the integral from sample k to sample k + 1 (units of ``y`` × s). Empty for n < 2.
    """
    y = np.asarray(y, dtype=np.float64)
    seg = 0.5 * (y[1:] + y[:-1]) * dt_s
    add_trapezoid_correction(y, dt_s, seg)
    return seg


def cumulative_integral(y: FloatArray, dt_s: float) -> FloatArray:
    """Cumulative integral of ``y`` along axis 0 starting at 0: the sums of :func:`interval_integrals`.

    Parameters
    ----------
    y : (n, ...) float64
        Samples (any unit).
    dt_s : float
        Sample interval, s.

    Returns
    -------
    (n, ...) float64
        The integral at each sample, in the unit of ``y`` times s (0 at the first).
    """
    y = np.asarray(y, dtype=np.float64)
    out = np.zeros_like(y)
    if y.shape[0] >= 2:
        np.cumsum(interval_integrals(y, dt_s), axis=0, out=out[1:])
    return out


def add_trapezoid_correction(y: FloatArray, dt_s: float, *increments: FloatArray) -> None:
    """Turn trapezoidal increments into :func:`interval_integrals`, in place.

    To the increments ``½ (y_k + y_{k+1}) dt`` (``increments[k]``, k < n − 1) it adds
    ``dt (−y₋₁ + y₀ + y₁ − y₂) / 24``, in the first interval ``dt (−3 y₀ + 7 y₁ − 5 y₂ + y₃) / 24`` and
    mirrored in the last (0 for a constant).
    Computed once for all ``increments``, added in place with one temporary (an hour at 100 Hz is 360 000
    samples per sensor).

    Parameters
    ----------
    y : (n, …) float64
        Samples at a uniform interval, along axis 0.
    dt_s : float
        Sample interval, s.
    *increments : (n, …) or (n − 1, …) float64
        Modified in place along axis 0: elements 0 … n − 2 (nothing for n < 4).
    """
    y = np.asarray(y, dtype=np.float64)
    n = y.shape[0]
    if n < 4 or not increments:
        return
    corr = y[1:-2] + y[2:-1]
    corr -= y[:-3]
    corr -= y[3:]
    corr *= dt_s / 24.0
    first = (-3.0 * y[0] + 7.0 * y[1] - 5.0 * y[2] + y[3]) * (dt_s / 24.0)
    last = (y[n - 4] - 5.0 * y[n - 3] + 7.0 * y[n - 2] - 3.0 * y[n - 1]) * (dt_s / 24.0)
    for inc in increments:
        inc[1 : n - 2] += corr
        inc[0] += first
        inc[n - 2] += last
