"""The pelvis' rotation about the vertical in the leg geometry: ψ from the thigh sensors, and the hip lead.

The geometry of eqs. (31)–(33) puts both hip joints at one sagittal position. Walking, the pelvis turns about
the vertical with every stride (the leading leg's side forward at its heel strike): turned by ψ from the walking
direction (counter-clockwise from above), it puts the right hip ``w sin ψ`` ahead of the left, ``w`` the
distance between the hip joint centres (:attr:`gaitcore.anthropometry.SegmentLengths.hip_width_m`). The step
is then the legs' ankle-to-ankle distance plus the leading hip's lead.

ψ comes from the angular rate about the vertical of sensors that turn with the pelvis
(:func:`gaitcore.events.yaw_rate_radps`); the analysis (opt-in, ``AnalysisConfig.pelvis_rotation``) takes the
thighs', which turn with the pelvis *plus* the hip's own internal/external rotation — at the stride frequency a
symmetric gait's hip rotations do not cancel in the mean of the two thighs. Integrated, the rate is a heading;
the walking direction is its centred moving average over one stride (the pelvis faces the walking direction on
average over a stride), which also removes a constant gyro bias (a linear drift of the heading) exactly.
Measurements, and why the thighs are not yet a trusted source: ``docs/observer.md``, "The pelvis' rotation in
the geometry".
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike

from gaitcore.conventions import SIDES, Side
from gaitcore.errors import SignalError
from gaitcore.types import FloatArray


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
    """The pelvis' rotation about the vertical relative to the walking direction, ψ(t), from thigh yaw rates.

    ``H(t) = ∫ mean(yaw rates) dt``; ``ψ = H − (H averaged over one stride centred on t)``. Zero everywhere when
    ``stride_s`` is not finite or shorter than two samples.

    Parameters
    ----------
    yaw_rates_radps : sequence of (n,) float64
        Angular rates about the upward vertical (counter-clockwise from above > 0) of the sensors that turn with
        the pelvis (the thighs), rad/s; averaged.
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
