"""The estimator interface, the method registry, and helpers every tilt estimator shares.

An estimator turns one sensor's :class:`~gaitcore.types.SegmentSignals` (sagittal sensor frame, specific
force, rad/s) into a per-sample :class:`~gaitcore.types.TiltEstimate` of φ = θ + ψ and the sensor biases.
Methods are registered by name (``"paper"``, ``"gyro"``, ``"complementary"``, later ``"best"``) so that benches
can build every method from a name and run them side by side::

    for name in available_methods():
        estimate = get_estimator(name).estimate(signals)

Built-in methods live in modules that register themselves on import; :func:`get_estimator` imports them on
first use, so a new method only needs a module that calls :func:`register_estimator` and an entry in
``_BUILTIN_MODULES``.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Final, Protocol, runtime_checkable

import numpy as np

from gaitcore.conventions import G_MPS2
from gaitcore.errors import ConfigurationError, SignalError
from gaitcore.types import BoolArray, FloatArray, SegmentSignals, TiltEstimate


@runtime_checkable
class TiltEstimator(Protocol):
    """A tilt/bias estimator for one sensor.

    Attributes
    ----------
    name : str
        Registry name of the method (e.g. ``"paper"``).
    """

    name: str

    def estimate(self, signals: SegmentSignals) -> TiltEstimate:
        """Estimate φ (and biases) for every sample of ``signals``; pure, no I/O, no state kept."""
        ...


EstimatorFactory = Callable[..., TiltEstimator]
"""Builds an estimator from keyword configuration (``factory(**config)``)."""

ESTIMATORS: dict[str, EstimatorFactory] = {}
"""Registered methods: name → factory. Filled by the methods' modules on import (see :func:`get_estimator`)."""

_BUILTIN_MODULES: Final[dict[str, str]] = {
    "paper": "gaitcore.estimators.paper",
    "gyro": "gaitcore.estimators.baselines",
    "complementary": "gaitcore.estimators.baselines",
    "best": "gaitcore.estimators.best",
}


def register_estimator(name: str, factory: EstimatorFactory) -> None:
    """Register ``factory`` under ``name`` (re-registering the same name replaces it).

    Parameters
    ----------
    name : str
        The method's name (``AnalysisConfig.method``).
    factory : callable
        Builds the estimator from keyword configuration (``factory(**config)``).
    """
    ESTIMATORS[name] = factory


def _load_builtin(name: str) -> None:
    module = _BUILTIN_MODULES.get(name)
    if module is None or name in ESTIMATORS:
        return
    try:
        importlib.import_module(module)
    except ModuleNotFoundError as exc:
        if exc.name != module:  # a real missing dependency inside the module: surface it
            raise


def available_methods() -> tuple[str, ...]:
    """Names of every method that can be built now (built-ins whose module exists, plus registered ones)."""
    for name in _BUILTIN_MODULES:
        _load_builtin(name)
    return tuple(ESTIMATORS)


def get_estimator(method: str, **config: Any) -> TiltEstimator:
    """Build the estimator registered as ``method`` with keyword configuration ``config``.

    Parameters
    ----------
    method : str
        ``"paper"``, ``"gyro"``, ``"complementary"``, ``"best"`` (once written) or any registered name.
    **config
        Passed to the method's factory (its config dataclass fields).

    Raises
    ------
    ConfigurationError
        Unknown method, or a configuration the method does not accept.
    """
    _load_builtin(method)
    factory = ESTIMATORS.get(method)
    if factory is None:
        raise ConfigurationError(f"unknown estimator method {method!r}; available: {available_methods()}")
    try:
        return factory(**config)
    except TypeError as exc:
        raise ConfigurationError(f"estimator {method!r}: invalid configuration: {exc}") from exc


# ------------------------------------------------------------------------------------- shared helpers

MIN_STANDING_SAMPLES: Final = 10
"""Fewer standing samples than this count as "no standing period"."""


@dataclass(frozen=True)
class StandingCalibration:
    """Start values from a quiet-standing period.

    Parameters
    ----------
    phi_rad : float
        Accelerometer tilt ``atan2(f̄_x − b_ax, f̄_y − b_ay)`` of the mean standing specific force, rad.
    bias_acc_mps2 : (2,) float64
        Accelerometer bias (b_ax, b_ay), m/s²: the minimum-norm bias that makes the corrected mean
        specific force have norm G, ``b = (1 − G/‖f̄‖)·f̄`` (it lies along f̄, so it does not change the tilt).
        One orientation cannot separate an angle from two biases; this is the least-committal choice.
    bias_gyr_z_radps : float
        Mean sagittal gyro rate while standing (φ̇ ≈ 0), rad/s.
    n_samples : int
        Standing samples used.
    """

    phi_rad: float
    bias_acc_mps2: FloatArray
    bias_gyr_z_radps: float
    n_samples: int


def standing_mask(signals: SegmentSignals) -> BoolArray | None:
    """The signals' standing samples, if there are enough of them.

    Parameters
    ----------
    signals : SegmentSignals

    Returns
    -------
    (n,) bool or None
        The standing mask; None without at least ``MIN_STANDING_SAMPLES`` standing samples.
    """
    if signals.standing is None:
        return None
    mask = np.asarray(signals.standing, dtype=np.bool_)
    if int(np.count_nonzero(mask)) < MIN_STANDING_SAMPLES:
        return None
    return mask


def standing_calibration(signals: SegmentSignals) -> StandingCalibration | None:
    """Bias start values and tilt from ``signals.standing`` (None when absent or too short).

    Parameters
    ----------
    signals : SegmentSignals

    Returns
    -------
    StandingCalibration or None
    """
    mask = standing_mask(signals)
    if mask is None:
        return None
    f = signals.acc_mps2[mask, :2].mean(axis=0)
    norm = float(np.hypot(f[0], f[1]))
    bias = (1.0 - G_MPS2 / norm) * f if norm > 0.0 else np.zeros(2)
    g = f - bias
    return StandingCalibration(
        phi_rad=float(math.atan2(g[0], g[1])),
        bias_acc_mps2=np.asarray(bias, dtype=np.float64),
        bias_gyr_z_radps=float(signals.gyr_z_radps[mask].mean()),
        n_samples=int(np.count_nonzero(mask)),
    )


def mounting_angle_from_standing(phi_rad: FloatArray, signals: SegmentSignals) -> tuple[float, bool]:
    """Mounting angle ψ from the estimated φ over the standing samples (θ ≈ 0 while standing).

    Parameters
    ----------
    phi_rad : (n,) float64
        Estimated φ = θ + ψ, rad.
    signals : SegmentSignals
        Supplies the ``standing`` mask.

    Returns
    -------
    mounting_angle_rad : float
        Circular mean of φ over standing, rad; NaN without a standing period.
    from_standing : bool
        Whether a standing period gave ψ.
    """
    mask = standing_mask(signals)
    if mask is None:
        return math.nan, False
    phi = phi_rad[mask]
    return float(math.atan2(float(np.sin(phi).mean()), float(np.cos(phi).mean()))), True


def accelerometer_tilt_rad(acc_x_mps2: FloatArray, acc_y_mps2: FloatArray) -> FloatArray:
    """Sensor orientation φ implied by the specific force if it were gravity alone: ``atan2(acc_x, acc_y)``.

    Parameters
    ----------
    acc_x_mps2, acc_y_mps2 : (n,) float64
        Specific force along the sagittal sensor frame's x and y, m/s².

    Returns
    -------
    (n,) float64
        The sensor orientation φ it implies, rad.
    """
    return np.asarray(np.arctan2(acc_x_mps2, acc_y_mps2), dtype=np.float64)


def initial_tilt_rad(
    acc_x_mps2: FloatArray,
    acc_y_mps2: FloatArray,
    gyr_z_radps: FloatArray,
    dt_s: float,
    bias_gyr_z_radps: float,
) -> float:
    """φ at the first sample from a leading window, robust to noise at rest and exact under pure rotation.

    Each sample's accelerometer tilt ``atan2(acc_x, acc_y)`` is carried back to the first sample with the
    integrated (bias-corrected) gyro rate, then the circular mean is taken.

    Parameters
    ----------
    acc_x_mps2, acc_y_mps2, gyr_z_radps : (n0,) float64
        The leading window (bias-corrected specific force, m/s²; raw gyro rate, rad/s).
    dt_s : float
        Sample interval, s.
    bias_gyr_z_radps : float
        Gyro bias to remove, rad/s.

    Returns
    -------
    float
        φ at the first sample, rad.
    """
    rotated = np.concatenate(([0.0], np.cumsum(gyr_z_radps[:-1] - bias_gyr_z_radps) * dt_s))
    back = np.arctan2(acc_x_mps2, acc_y_mps2) - rotated
    return float(math.atan2(float(np.sin(back).mean()), float(np.cos(back).mean())))


def initial_window_samples(sample_rate_hz: float, window_s: float, n_samples: int) -> int:
    """Number of leading samples in a window of ``window_s``.

    Parameters
    ----------
    sample_rate_hz : float
        Sample rate, Hz.
    window_s : float
        Window length, s.
    n_samples : int
        Samples available.

    Returns
    -------
    int
        Samples, at least 1 and at most ``n_samples``.
    """
    return max(1, min(n_samples, round(window_s * sample_rate_hz)))


LIMB_MOTION_RATE_RADPS = 0.5
"""A sample counts as limb motion when its sagittal rate exceeds this, rad/s (:func:`leading_motion_samples`)."""


def leading_motion_samples(gyr_z_radps: FloatArray, sample_rate_hz: float, motion_s: float) -> int:
    """Length of the recording's leading part that holds ``motion_s`` of limb motion, samples.

    Parameters
    ----------
    gyr_z_radps : (n,) float64
        Sagittal angular rate, rad/s.
    sample_rate_hz : float
        Its rate, Hz.
    motion_s : float
        Wanted motion time, s; ≤ 0 means the whole recording.

    Returns
    -------
    int
        ``n`` when the recording holds no more motion than that, else the number of samples up to and
        including the sample that completes it.
    """
    n = int(gyr_z_radps.shape[0])
    need = round(motion_s * sample_rate_hz)
    if motion_s <= 0.0 or n == 0:
        return n
    counts = np.cumsum(np.abs(gyr_z_radps) > LIMB_MOTION_RATE_RADPS)
    if counts[-1] <= need:
        return n
    return int(np.searchsorted(counts, need)) + 1


def check_not_empty(signals: SegmentSignals) -> None:
    """Raise :class:`~gaitcore.errors.SignalError` when ``signals`` has no samples.

    Parameters
    ----------
    signals : SegmentSignals

    Raises
    ------
    SignalError
        No samples.
    """
    if signals.n_samples == 0:
        raise SignalError("signals: no samples")
