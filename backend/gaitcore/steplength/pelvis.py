"""The pelvis' rotation about the vertical in the leg geometry: ψ from the thigh sensors, and the hip lead.

The geometry of eqs. (31)–(33) puts both hip joints at one sagittal position. Walking, the pelvis turns about
the vertical with every stride (the leading leg's side forward at its heel strike): turned by ψ from the walking
direction (counter-clockwise from above), it puts the right hip ``w sin ψ`` ahead of the left, ``w`` the
distance between the hip joint centres (:attr:`gaitcore.anthropometry.SegmentLengths.hip_width_m`). The step
is then the legs' ankle-to-ankle distance plus the leading hip's lead.

ψ comes from the angular rate about the vertical of sensors that turn with the pelvis. The analysis takes a
pelvis-worn sensor's (a lumbar, sacrum or pelvis sensor, :data:`gaitcore.conventions.PELVIS_LOCATIONS`; its
gyro projected on the upward vertical, :func:`pelvis_sensor_yaw_rate_radps`) when the recording has one on the
legs' clock; otherwise, opt-in (``AnalysisConfig.pelvis_rotation``), the thighs'
(:func:`gaitcore.events.yaw_rate_radps`), which turn with the pelvis *plus* the hip's own internal/external
rotation — at the stride frequency a symmetric gait's hip rotations do not cancel in the mean of the two thighs. Integrated, the rate is a heading;
the walking direction is its centred moving average over one stride (the pelvis faces the walking direction on
average over a stride), which also removes a constant gyro bias (a linear drift of the heading) exactly.
Measurements, and why the thighs are not yet a trusted source: ``docs/observer.md``, "The pelvis' rotation in
the geometry".
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from gaitcore.conventions import SIDES, Side
from gaitcore.errors import ConfigurationError, SignalError
from gaitcore.events import _lowpass
from gaitcore.types import FloatArray


@dataclass(frozen=True)
class PelvisSensorConfig:
    """How a pelvis-worn sensor's yaw rate is made (:func:`pelvis_sensor_yaw_rate_radps`).

    Parameters
    ----------
    vertical_cutoff_hz : float
        Cut-off of the zero-phase 2nd-order Butterworth low-pass of the specific force whose direction is taken
        as the upward vertical, Hz. Well below the stride frequency (≈ 1 Hz; the pelvis' lateral sway is at it,
        its vertical and forward accelerations at twice it), above the minutes a strap takes to slip.
    """

    vertical_cutoff_hz: float = 0.3

    def __post_init__(self) -> None:
        if not (math.isfinite(self.vertical_cutoff_hz) and 0.0 < self.vertical_cutoff_hz <= 2.0):
            raise ConfigurationError(
                f"vertical_cutoff_hz: expected a value in (0, 2] Hz, got {self.vertical_cutoff_hz}"
            )


def pelvis_sensor_yaw_rate_radps(
    acc_mps2: ArrayLike,
    gyr_radps: ArrayLike,
    sample_rate_hz: float,
    config: PelvisSensorConfig = PelvisSensorConfig(),
) -> FloatArray:
    """Angular rate about the upward vertical of a pelvis-worn sensor, whatever its mounting.

    The upward vertical in the sensor's axes is the direction of its own low-passed specific force (at rest
    the accelerometer reads +G upward; walking's accelerations average out below the stride frequency); the yaw
    rate is the gyro projected on it: ``ω · u``. No sagittal calibration and no knowledge of the mounting: a
    right-handed sensor turned any way gives the same rate (counter-clockwise from above > 0).

    What a wrong vertical costs: with ``u`` off by ε, the rate is ``ω_v cos ε + ω_h sin ε`` (``ω_h`` the
    pelvis' rate about a horizontal axis in the plane of the error). The scale error ``1 − cos ε`` is ≤ 1.5 %
    at ε = 10°; the cross-talk integrates to ``sin ε`` times the pelvis' tilt or obliquity excursion (a few
    degrees within a stride: ≈ 0.3° of ψ at ε = 5°, against ψ's ±3–6°), and what is constant over a stride is
    removed by :func:`pelvis_yaw_rad`'s centred average anyway. ε comes from the horizontal acceleration the
    low-pass keeps: zero on average over steady walking, ≈ 1.5° for a speed change of 0.25 m/s², a few degrees
    in a turn (whose steps are not in the means). So a few degrees of error in the vertical are tolerated;
    the sensor's tilt on the body (any) is not an error at all.

    Parameters
    ----------
    acc_mps2 : (n, 3) float64
        Specific force in the sensor's own axes, m/s².
    gyr_radps : (n, 3) float64
        Angular rate in the same axes, rad/s.
    sample_rate_hz : float
    config : PelvisSensorConfig

    Returns
    -------
    (n,) float64
        Yaw rate, rad/s (counter-clockwise from above > 0).

    Raises
    ------
    SignalError
        Shapes other than (n, 3), non-finite samples, or a low-passed specific force of (near) zero.
    """
    acc = np.asarray(acc_mps2, dtype=np.float64)
    gyr = np.asarray(gyr_radps, dtype=np.float64)
    if acc.ndim != 2 or acc.shape[1] != 3 or gyr.shape != acc.shape:
        raise SignalError(
            f"pelvis_sensor_yaw_rate_radps: expected acc and gyro of one shape (n, 3), got {acc.shape} and "
            f"{gyr.shape}"
        )
    if not (np.isfinite(acc).all() and np.isfinite(gyr).all()):
        raise SignalError("pelvis_sensor_yaw_rate_radps: non-finite samples")
    up = np.stack([_lowpass(acc[:, k], config.vertical_cutoff_hz, sample_rate_hz) for k in range(3)], axis=1)
    norm = np.linalg.norm(up, axis=1)
    if acc.shape[0] and float(np.min(norm)) < 1.0:
        raise SignalError("pelvis_sensor_yaw_rate_radps: no gravity in the low-passed specific force")
    return np.asarray(np.sum(gyr * up, axis=1) / np.maximum(norm, 1e-12), dtype=np.float64)


def typical_stride_s(
    heel_strikes_idx: Mapping[Side, ArrayLike], sample_rate_hz: float, max_stride_s: float = 2.5
) -> float:
    """Median stride duration (successive heel strikes of one foot, both feet pooled), s; NaN without any.

    Parameters
    ----------
    heel_strikes_idx : mapping side → (k,) int
        Sorted heel-strike sample indices per foot.
    sample_rate_hz : float
    max_stride_s : float
        Longer intervals (pauses) are not strides.
    """
    durations = [
        (int(b) - int(a)) / sample_rate_hz
        for side in SIDES
        for a, b in itertools.pairwise(np.asarray(heel_strikes_idx.get(side, []), dtype=np.int64))
        if 0 < (int(b) - int(a)) / sample_rate_hz <= max_stride_s
    ]
    return float(np.median(durations)) if durations else float("nan")


def pelvis_yaw_rad(
    yaw_rates_radps: Sequence[ArrayLike], sample_rate_hz: float, stride_s: float
) -> FloatArray:
    """The pelvis' rotation about the vertical relative to the walking direction, ψ(t), from yaw rates.

    ``H(t) = ∫ mean(yaw rates) dt``; ``ψ = H − (H averaged over one stride centred on t)``. Zero everywhere when
    ``stride_s`` is not finite or shorter than two samples.

    Parameters
    ----------
    yaw_rates_radps : sequence of (n,) float64
        Angular rates about the upward vertical (counter-clockwise from above > 0) of the sensors that turn with
        the pelvis (a pelvis-worn sensor, or the thighs), rad/s; averaged.
    sample_rate_hz : float
    stride_s : float
        The walk's stride duration (:func:`typical_stride_s`), s.

    Returns
    -------
    (n,) float64
        ψ, rad (counter-clockwise from above > 0: the right hip ahead).

    Raises
    ------
    SignalError
        No rates, or rates of different shapes.
    """
    rates = [np.asarray(r, dtype=np.float64) for r in yaw_rates_radps]
    if not rates:
        raise SignalError("pelvis_yaw_rad: no yaw rates given")
    n = rates[0].shape[0]
    if any(r.shape != (n,) for r in rates):
        raise SignalError(f"pelvis_yaw_rad: every yaw rate must have shape ({n},)")
    width = round(stride_s * sample_rate_hz) if np.isfinite(stride_s) else 0
    if width < 2 or n == 0:
        return np.zeros(n)
    heading = np.cumsum(np.mean(rates, axis=0)) / sample_rate_hz
    # centred moving average over `width` samples from cumulative sums; the ends held at the first/last value
    pad = np.concatenate([np.full(width, heading[0]), heading, np.full(width, heading[-1])])
    csum = np.concatenate([[0.0], np.cumsum(pad)])
    lo = np.arange(n) + width - width // 2
    avg = (csum[lo + width] - csum[lo]) / width
    return np.asarray(heading - avg, dtype=np.float64)


def hip_lead_m(pelvis_yaw_rad: ArrayLike, hip_width_m: float, lead_side: Side) -> FloatArray:
    """How far the ``lead_side`` hip joint is ahead of the other along the walking direction, m.

    ``± w sin ψ``: the right hip leads by ``w sin ψ`` (ψ counter-clockwise from above), the left by its negative.

    Parameters
    ----------
    pelvis_yaw_rad : array_like
        ψ at the instants wanted, rad.
    hip_width_m : float
        Distance between the hip joint centres, m.
    lead_side : {"left", "right"}
    """
    sign = 1.0 if lead_side == "right" else -1.0
    return np.asarray(sign * hip_width_m * np.sin(np.asarray(pelvis_yaw_rad, dtype=np.float64)))
