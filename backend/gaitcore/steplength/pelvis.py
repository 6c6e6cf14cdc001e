"""The pelvis' rotation about the vertical in the leg geometry: χ from the thigh sensors, and the hip lead.

The geometry of eqs. (31)–(33) puts both hip joints at one sagittal position. Walking, the pelvis turns about
the vertical with every stride (the leading leg's side forward at its heel strike): turned by χ from the walking
direction (counter-clockwise from above), it puts the right hip ``w sin χ`` ahead of the left, ``w`` the
distance between the hip joint centres (:attr:`gaitcore.anthropometry.SegmentLengths.hip_width_m`). The step
is then the legs' ankle-to-ankle distance plus the leading hip's lead.

χ comes from the angular rate about the vertical of sensors that turn with the pelvis. The analysis takes a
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
from gaitcore.events import lowpass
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
    heading_band_hz : float
        The run-time check (:func:`check_pelvis_sensor`): the turns and heading changes are the yaw rates below
        this frequency, Hz.
    stride_band_hz : (float, float)
        The check's walking band (the pelvis' rotation with every stride), Hz.
    min_rate_radps : float
        A band takes part in the check only when its yaw rates' RMS reach this, rad/s (below it there is
        nothing to compare: a straight walk without turns, a pelvis that does not rotate).
    min_heading_correlation : float
        The heading band's correlation at zero lag the sensor needs.
    max_lag_strides : float
        The largest lag of the heading band's best correlation the sensor may have, in strides.
    """

    vertical_cutoff_hz: float = 0.3
    heading_band_hz: float = 0.5
    stride_band_hz: tuple[float, float] = (0.5, 1.6)
    min_rate_radps: float = 0.05
    min_heading_correlation: float = 0.5
    max_lag_strides: float = 0.2

    def __post_init__(self) -> None:
        """Validate the fields."""
        if not (math.isfinite(self.vertical_cutoff_hz) and 0.0 < self.vertical_cutoff_hz <= 2.0):
            raise ConfigurationError(
                f"vertical_cutoff_hz: expected a value in (0, 2] Hz, got {self.vertical_cutoff_hz}"
            )
        lo, hi = self.stride_band_hz
        if not (self.heading_band_hz > 0.0 and 0.0 < lo < hi and math.isfinite(hi)):
            raise ConfigurationError(
                f"heading_band_hz / stride_band_hz: expected positive cut-offs (the band's increasing), got "
                f"{self.heading_band_hz} / {self.stride_band_hz}"
            )
        if not (
            self.min_rate_radps >= 0.0
            and -1.0 <= self.min_heading_correlation <= 1.0
            and 0.0 < self.max_lag_strides <= 0.5
        ):
            raise ConfigurationError(
                "min_rate_radps >= 0, min_heading_correlation in [-1, 1] and max_lag_strides in (0, 0.5] expected"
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
    degrees within a stride: ≈ 0.3° of χ at ε = 5°, against χ's ±3–6°), and what is constant over a stride is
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
    up = np.stack([lowpass(acc[:, k], config.vertical_cutoff_hz, sample_rate_hz) for k in range(3)], axis=1)
    norm = np.linalg.norm(up, axis=1)
    if acc.shape[0] and float(np.min(norm)) < 1.0:
        raise SignalError("pelvis_sensor_yaw_rate_radps: no gravity in the low-passed specific force")
    return np.asarray(np.sum(gyr * up, axis=1) / np.maximum(norm, 1e-12), dtype=np.float64)


@dataclass(frozen=True)
class PelvisSensorCheck:
    """Whether a pelvis-worn sensor's yaw rate follows the legs' (:func:`check_pelvis_sensor`).

    Attributes
    ----------
    heading_correlation : float
        Correlation at zero lag of the two yaw rates below ``heading_band_hz`` (turns, heading changes); NaN
        when that band is too quiet to compare.
    heading_lag_s : float
        Lag of the best correlation in that band (the pelvis sensor late > 0), s; NaN as above.
    stride_correlation : float
        Correlation at zero lag in the walking band; NaN when too quiet.
    passed : bool
    reason : str
        Why it did not pass, in words for the report ("" when passed).
    """

    heading_correlation: float
    heading_lag_s: float
    stride_correlation: float
    passed: bool
    reason: str


def _correlations(a: FloatArray, b: FloatArray, max_lag: int) -> FloatArray:
    """Normalised cross-correlation of ``a`` against ``b`` at lags −max_lag…max_lag (``a`` late > 0)."""
    a, b = a - a.mean(), b - b.mean()
    n = a.shape[0]
    scale = float(np.linalg.norm(a) * np.linalg.norm(b))
    out = np.zeros(2 * max_lag + 1)
    if scale <= 0.0:
        return out
    for i, k in enumerate(range(-max_lag, max_lag + 1)):
        out[i] = np.dot(a[k:], b[: n - k]) if k >= 0 else np.dot(a[:k], b[-k:])
    return out / scale


def check_pelvis_sensor(
    pelvis_yaw_rate_radps: ArrayLike,
    legs_yaw_rate_radps: ArrayLike,
    sample_rate_hz: float,
    stride_s: float,
    config: PelvisSensorConfig = PelvisSensorConfig(),
) -> PelvisSensorCheck:
    """Check that a pelvis-worn sensor turns with the legs, with the sign and clock χ assumes.

    The pelvis and the legs turn together: over turns and heading changes (the yaw rates below
    ``heading_band_hz``) their rates are nearly equal, at zero lag; over walking (``stride_band_hz``) the legs'
    mean yaw rate follows the pelvis' rotation with every stride (plus the hips' own rotations). A sensor
    whose rate has the wrong sign (an importer's axis flip, a left-handed frame, a −g convention) correlates
    negatively in both bands; one on another clock, half a stride out of step, has its best heading
    correlation at a lag and a negative one over walking — both would subtract the lead instead of adding it.
    Each band is compared only when both rates have some motion in it (``min_rate_radps``); a straight walk
    without turns is checked over walking alone, a quiet pelvis not at all (its χ is small anyway).

    Parameters
    ----------
    pelvis_yaw_rate_radps : (n,) float64
        The pelvis sensor's yaw rate (:func:`pelvis_sensor_yaw_rate_radps`), rad/s.
    legs_yaw_rate_radps : (n,) float64
        The leg sensors' mean yaw rate (:func:`gaitcore.events.yaw_rate_radps`), rad/s.
    sample_rate_hz : float
    stride_s : float
        The walk's stride duration (:func:`typical_stride_s`), s; not finite: one second is assumed.
    config : PelvisSensorConfig

    Returns
    -------
    PelvisSensorCheck

    Raises
    ------
    SignalError
        Rates of different shapes.
    """
    p = np.asarray(pelvis_yaw_rate_radps, dtype=np.float64)
    legs = np.asarray(legs_yaw_rate_radps, dtype=np.float64)
    if p.ndim != 1 or legs.shape != p.shape:
        raise SignalError(
            f"check_pelvis_sensor: expected two rates of one shape (n,), got {p.shape}, {legs.shape}"
        )
    stride = stride_s if math.isfinite(stride_s) and stride_s > 0 else 1.0
    max_lag = min(max(1, round(stride * sample_rate_hz)), max(0, p.shape[0] // 2))
    fs = sample_rate_hz

    def rms(x: FloatArray) -> float:
        return float(np.sqrt(np.mean((x - x.mean()) ** 2))) if x.size else 0.0

    hp, hl = lowpass(p, config.heading_band_hz, fs), lowpass(legs, config.heading_band_hz, fs)
    heading_r, lag_s = math.nan, math.nan
    if min(rms(hp), rms(hl)) >= config.min_rate_radps and max_lag >= 1:
        c = _correlations(hp, hl, max_lag)
        heading_r, lag_s = float(c[max_lag]), (int(np.argmax(c)) - max_lag) / fs
    lo, hi = config.stride_band_hz
    sp = lowpass(p, hi, fs) - lowpass(p, lo, fs)
    sl = lowpass(legs, hi, fs) - lowpass(legs, lo, fs)
    stride_r = math.nan
    if min(rms(sp), rms(sl)) >= config.min_rate_radps:
        stride_r = float(_correlations(sp, sl, 0)[0])
    reasons = []
    if math.isfinite(heading_r) and heading_r < config.min_heading_correlation:
        reasons.append(f"its turning does not follow the legs' (correlation {heading_r:+.2f})")
    elif math.isfinite(lag_s) and abs(lag_s) > config.max_lag_strides * stride:
        reasons.append(f"its turning follows the legs' {lag_s:+.2f} s out of step")
    if math.isfinite(stride_r) and stride_r <= 0.0:
        reasons.append(f"its rotation with every stride is against the legs' (correlation {stride_r:+.2f})")
    return PelvisSensorCheck(heading_r, lag_s, stride_r, not reasons, "; ".join(reasons))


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
    """The pelvis' rotation about the vertical relative to the walking direction, χ(t), from yaw rates.

    ``H(t) = ∫ mean(yaw rates) dt``; ``χ = H − (H averaged over one stride centred on t)``. Zero everywhere when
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
        χ, rad (counter-clockwise from above > 0: the right hip ahead).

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

    ``± w sin χ``: the right hip leads by ``w sin χ`` (χ counter-clockwise from above), the left by its negative.

    Parameters
    ----------
    pelvis_yaw_rad : array_like
        χ at the instants wanted, rad.
    hip_width_m : float
        Distance between the hip joint centres, m.
    lead_side : {"left", "right"}
    """
    sign = 1.0 if lead_side == "right" else -1.0
    return np.asarray(sign * hip_width_m * np.sin(np.asarray(pelvis_yaw_rad, dtype=np.float64)))
