"""The 4-sensor configuration: the leg geometry at each heel strike (eqs. 31–33) plus the foot's heel correction."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike

from gaitcore.anthropometry import SegmentLengths
from gaitcore.conventions import SIDES, Location, Side, location, other_side
from gaitcore.errors import ConfigurationError, SignalError
from gaitcore.steplength.foot import FootModel, backward_heel_correction_m, heel_correction_m
from gaitcore.steplength.pelvis import hip_lead_m
from gaitcore.steplength.table import StepLength, step_windows
from gaitcore.types import FloatArray

# ------------------------------------------------------------------------------------- leg geometry


def ankle_to_ankle_m(
    theta_shank_lead_rad: ArrayLike,
    theta_thigh_lead_rad: ArrayLike,
    theta_shank_trail_rad: ArrayLike,
    theta_thigh_trail_rad: ArrayLike,
    lengths: SegmentLengths,
    lead_side: Side,
) -> FloatArray:
    """Forward distance from the trailing ankle to the leading ankle (paper eq. 33 in our θ convention).

    ``L_t,lead sin θ_t,lead + L_s,lead sin θ_s,lead − L_t,trail sin θ_t,trail − L_s,trail sin θ_s,trail``,
    with both hip joints at the same sagittal position.

    Parameters
    ----------
    theta_shank_lead_rad, theta_thigh_lead_rad, theta_shank_trail_rad, theta_thigh_trail_rad : array_like
        Segment tilts θ (distal end forward > 0), rad; broadcast together.
    lengths : SegmentLengths
    lead_side : {"left", "right"}
        Side of the leading leg (the one whose segment lengths go with the ``lead`` angles).

    Returns
    -------
    float64 array (broadcast shape), m
    """
    return _lead_minus_trail_m(
        np.sin,
        theta_shank_lead_rad,
        theta_thigh_lead_rad,
        theta_shank_trail_rad,
        theta_thigh_trail_rad,
        lengths,
        lead_side,
    )


def ankle_height_difference_m(
    theta_shank_lead_rad: ArrayLike,
    theta_thigh_lead_rad: ArrayLike,
    theta_shank_trail_rad: ArrayLike,
    theta_thigh_trail_rad: ArrayLike,
    lengths: SegmentLengths,
    lead_side: Side,
) -> FloatArray:
    """Height of the leading ankle above the trailing ankle (paper eq. 32); a plausibility check.

    ``L_t,trail cos θ_t,trail + L_s,trail cos θ_s,trail − L_t,lead cos θ_t,lead − L_s,lead cos θ_s,lead``.

    Parameters
    ----------
    theta_shank_lead_rad, theta_thigh_lead_rad : (k,) array_like of float
        The leading leg's shank and thigh tilts θ at the instants wanted, rad.
    theta_shank_trail_rad, theta_thigh_trail_rad : (k,) array_like of float
        The trailing leg's, rad.
    lengths : SegmentLengths
        The segment lengths L, m.
    lead_side : {"left", "right"}
        The leading leg.

    Returns
    -------
    (k,) float64
        The height difference, m (0 for level ankles).
    """
    return -_lead_minus_trail_m(
        np.cos,
        theta_shank_lead_rad,
        theta_thigh_lead_rad,
        theta_shank_trail_rad,
        theta_thigh_trail_rad,
        lengths,
        lead_side,
    )


def _lead_minus_trail_m(
    project: np.ufunc,
    theta_shank_lead_rad: ArrayLike,
    theta_thigh_lead_rad: ArrayLike,
    theta_shank_trail_rad: ArrayLike,
    theta_thigh_trail_rad: ArrayLike,
    lengths: SegmentLengths,
    lead_side: Side,
) -> FloatArray:
    """``Σ L·project(θ)`` over the leading leg's thigh and shank minus the same over the trailing leg's, m."""
    trail = other_side(lead_side)
    s_l, t_l, s_t, t_t = (
        np.asarray(v, dtype=np.float64)
        for v in (theta_shank_lead_rad, theta_thigh_lead_rad, theta_shank_trail_rad, theta_thigh_trail_rad)
    )
    out = (
        lengths.thigh_m(lead_side) * project(t_l)
        + lengths.shank_m(lead_side) * project(s_l)
        - lengths.thigh_m(trail) * project(t_t)
        - lengths.shank_m(trail) * project(s_t)
    )
    return np.asarray(out, dtype=np.float64)


def _tilts(
    tilt_rad: Mapping[Location, FloatArray], needed: Sequence[Location]
) -> tuple[dict[Location, FloatArray], int]:
    missing = [loc for loc in needed if loc not in tilt_rad]
    if missing:
        raise ConfigurationError(f"tilt angles missing for {missing}")
    out = {loc: np.asarray(tilt_rad[loc], dtype=np.float64) for loc in needed}
    n = out[needed[0]].shape[0]
    for loc, arr in out.items():
        if arr.shape != (n,):
            raise SignalError(f"tilt_rad[{loc!r}]: expected shape ({n},), got {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise SignalError(f"tilt_rad[{loc!r}]: contains NaN or infinite values")
    return out, n


def _backward_lookup(
    backward: Mapping[Side, ArrayLike] | None, heel_strikes_idx: Mapping[Side, ArrayLike]
) -> dict[tuple[Side, int], bool]:
    out: dict[tuple[Side, int], bool] = {}
    if backward is None:
        return out
    for side in SIDES:
        hs = np.asarray(heel_strikes_idx.get(side, []), dtype=np.int64)
        bw = np.asarray(backward.get(side, np.zeros(hs.shape, dtype=np.bool_)), dtype=np.bool_)
        if bw.shape != hs.shape:
            raise SignalError(f"backward[{side!r}]: expected shape {hs.shape}, got {bw.shape}")
        out.update({(side, int(i)): bool(b) for i, b in zip(hs, bw, strict=True)})
    return out


def hip_height_offsets_m(lengths: SegmentLengths) -> dict[Side, float]:
    """Height of each hip joint above the mean of the two when both feet stand on the floor.

    Legs of unequal length tilt the pelvis sideways (a leg-length discrepancy shows as pelvic obliquity in
    standing): the longer leg's hip sits higher by the difference of ``thigh + shank``. Equal legs give 0.

    Parameters
    ----------
    lengths : SegmentLengths

    Returns
    -------
    dict of side → float
        Each hip's offset, m.
    """
    reach = {s: lengths.thigh_m(s) + lengths.shank_m(s) for s in SIDES}
    mean = 0.5 * (reach["left"] + reach["right"])
    return {s: reach[s] - mean for s in SIDES}


def geometry_step_lengths(
    tilt_rad: Mapping[Location, FloatArray],
    heel_strikes_idx: Mapping[Side, ArrayLike],
    sample_rate_hz: float,
    lengths: SegmentLengths,
    *,
    foot: FootModel | None = None,
    backward: Mapping[Side, ArrayLike] | None = None,
    max_step_s: float = 2.5,
    pelvic_obliquity: bool = True,
    pelvis_yaw_rad: FloatArray | None = None,
) -> tuple[StepLength, ...]:
    """4-sensor step lengths: leg geometry (eqs. 31–33) plus the heel correction at every heel strike.

    Parameters
    ----------
    tilt_rad : mapping location → (n,) float64
        θ of ``left_shank``, ``right_shank``, ``left_thigh``, ``right_thigh``, rad.
    heel_strikes_idx : mapping side → (k,) int
        Sorted heel-strike sample indices per foot.
    sample_rate_hz : float
    lengths : SegmentLengths
    foot : FootModel, optional
    backward : mapping side → (k,) bool, optional
        Per heel strike: the step was taken backward (its length is reported positive along the direction
        of progression, and the step is flagged ``backward``).
    max_step_s : float
        See :func:`step_windows`.
    pelvic_obliquity : bool
        Legs of unequal length (``lengths``): the pelvis stands tilted sideways so that both feet are on the
        floor, the longer leg's hip higher by the difference of the leg lengths (:func:`hip_height_offsets_m`);
        the vertical ankle-to-ankle difference that fixes the trailing foot's pitch (eq. 32,
        ``FootModel.trail_pitch="height"``) includes it. False: both hips at one height (the paper).
    pelvis_yaw_rad : (n,) float64, optional
        The pelvis' rotation about the vertical from the walking direction, χ (counter-clockwise from above,
        rad; :func:`gaitcore.steplength.pelvis.pelvis_yaw_rad`): the leading hip's lead at the strike,
        ``± lengths.hip_width_m · sin χ`` (:func:`~gaitcore.steplength.pelvis.hip_lead_m`), is added to the
        ankle-to-ankle and heel-to-heel lengths. None: both hips at one sagittal position (the paper).

    Returns
    -------
    tuple of StepLength
        One per heel strike, with ``length_m`` (heel-to-heel) and ``ankle_length_m``; structural flags only
        (call :func:`flag_steps` for the quality flags).
    """
    theta, n = _tilts(tilt_rad, ("left_shank", "right_shank", "left_thigh", "right_thigh"))
    yaw_rad = None if pelvis_yaw_rad is None else np.asarray(pelvis_yaw_rad, dtype=np.float64)
    if yaw_rad is not None and (yaw_rad.shape != (n,) or not np.all(np.isfinite(yaw_rad))):
        raise SignalError(
            f"pelvis_yaw_rad: expected finite values of shape ({n},), got shape {yaw_rad.shape}"
        )
    hip = hip_height_offsets_m(lengths) if pelvic_obliquity else {"left": 0.0, "right": 0.0}
    bw = _backward_lookup(backward, heel_strikes_idx)
    steps = step_windows(heel_strikes_idx, sample_rate_hz, max_step_s=max_step_s, n_samples=n)
    # The geometry of all the steps of one leading side at once (elementwise: the same values as per step).
    ankle = np.empty(len(steps))
    heel = np.empty(len(steps))
    for lead in SIDES:
        sel = np.array([i for i, st in enumerate(steps) if st.side == lead], dtype=np.int64)
        if not sel.size:
            continue
        k = np.array([steps[i].heel_strike_idx for i in sel], dtype=np.int64)
        trail = other_side(lead)
        s_l, t_l = theta[location(lead, "shank")][k], theta[location(lead, "thigh")][k]
        s_t, t_t = theta[location(trail, "shank")][k], theta[location(trail, "thigh")][k]
        a = ankle_to_ankle_m(s_l, t_l, s_t, t_t, lengths, lead)
        if yaw_rad is not None:
            a = a + hip_lead_m(yaw_rad[k], lengths.hip_width_m, lead)
        dy = ankle_height_difference_m(s_l, t_l, s_t, t_t, lengths, lead) + (hip[lead] - hip[trail])
        ankle[sel] = a
        # a backward step's feet swap roles: the striking foot lands on its ball behind, the other is ahead
        back = np.array([bw.get((lead, int(i)), False) for i in k], dtype=np.bool_)
        corr = heel_correction_m(s_l, s_t, lengths, foot, ankle_height_difference_m=dy)
        if back.any():
            corr = np.where(
                back, backward_heel_correction_m(s_l, s_t, lengths, foot, ankle_height_difference_m=dy), corr
            )
        heel[sel] = a + corr
    out: list[StepLength] = []
    for step, a_m, h_m in zip(steps, ankle.tolist(), heel.tolist(), strict=True):
        if bw.get((step.side, step.heel_strike_idx), False):
            out.append(step.with_lengths(-h_m, -a_m, flags=("backward",)))
        else:
            out.append(step.with_lengths(h_m, a_m))
    return tuple(out)
