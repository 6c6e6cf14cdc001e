"""The 3-sensor configuration: the missing thigh predicted (eqs. 34–35), then the 4-sensor geometry.

And the fusion of two estimates (:func:`fuse_step_lengths`, :func:`backward_like`).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.polynomial import polynomial as npoly
from numpy.typing import ArrayLike, NDArray

from gaitcore.anthropometry import SegmentLengths
from gaitcore.conventions import SIDES, Location, Side, location, other_side
from gaitcore.errors import ConfigurationError, NotEnoughGaitError, SignalError
from gaitcore.steplength.foot import FootModel
from gaitcore.steplength.geometry import _tilts, geometry_step_lengths
from gaitcore.steplength.table import INFORMATIONAL_FLAGS, IntArray, StepLength, _as_index_array
from gaitcore.types import FloatArray

# ------------------------------------------------------------------------- 3 sensors: missing thigh


@dataclass(frozen=True)
class ThighPredictionConfig:
    """How the missing thigh is predicted in the 3-sensor configuration (paper eqs. 34–35).

    Parameters
    ----------
    time_base : {"cycle", "normalised", "raw"}
        ``"raw"`` (the paper): the polynomial is a function of time since the measured swing's start and is
        evaluated at the time since the missing leg's swing start (eq. 35). ``"normalised"``: time is divided
        by each swing's own duration, so a missing swing longer or shorter than the fitted one is not
        extrapolated and still ends at the fitted end-of-swing angle. ``"cycle"`` (default): the paper's
        symmetry assumption over the whole gait cycle, timed by heel strikes only — within each stride of the
        missing leg (heel strike to heel strike) its thigh is the measured thigh at the same fraction of the
        ``neighbours`` nearest measured strides of similar duration and shank sweep (both within
        ``cycle_duration_tolerance``; a bout's first and last strides are no templates);
        samples outside such strides (bout ends) keep the ``"normalised"`` swing / ``stance`` model. Heel
        strikes are found within a few ms, toe-offs (which the swing models need) much less precisely.
    degree : int
        Polynomial order (4 in the paper).
    neighbours : int
        The polynomial is fitted (least squares) to this many measured swings nearest in time to each
        missing swing, pooled (1 = the nearest swing only).
    stance : {"phase", "offset", "shank"}
        Missing thigh in stance: ``"shank"`` is the paper's θ_t ≈ θ_s (Fig. 6); ``"offset"`` adds the
        measured leg's mean thigh − shank angle (knee flexion) over its nearest stance phases; ``"phase"``
        (default) adds the measured leg's knee flexion at the same fraction of its nearest stance phase (the
        knee flexes by 30–40° towards the end of stance, exactly when the missing leg is the trailing leg
        of a step).
    """

    time_base: Literal["cycle", "normalised", "raw"] = "cycle"
    degree: int = 4
    neighbours: int = 2
    stance: Literal["phase", "offset", "shank"] = "phase"
    cycle_duration_tolerance: float = 0.2
    max_stride_s: float = 2.5

    def __post_init__(self) -> None:
        """Validate the fields."""
        if self.time_base not in ("cycle", "normalised", "raw"):
            raise ConfigurationError(
                f"time_base: expected 'cycle', 'normalised' or 'raw', got {self.time_base!r}"
            )
        if not (self.cycle_duration_tolerance > 0.0 and self.max_stride_s > 0.0):
            raise ConfigurationError("cycle_duration_tolerance and max_stride_s must be > 0")
        if self.stance not in ("phase", "offset", "shank"):
            raise ConfigurationError(f"stance: expected 'phase', 'offset' or 'shank', got {self.stance!r}")
        if not 1 <= self.degree <= 8:
            raise ConfigurationError(f"degree: expected 1..8, got {self.degree}")
        if self.neighbours < 1:
            raise ConfigurationError(f"neighbours: expected >= 1, got {self.neighbours}")


def swing_intervals(toe_offs_idx: ArrayLike, heel_strikes_idx: ArrayLike) -> IntArray:
    """Pair each heel strike with the latest toe-off before it (and after the previous heel strike).

    Parameters
    ----------
    toe_offs_idx, heel_strikes_idx : (k,) int
        Sorted sample indices of one foot.

    Returns
    -------
    (m, 2) int64
        Rows ``(toe_off_idx, heel_strike_idx)`` of the swings found (heel strikes without a toe-off are
        skipped).
    """
    to = _as_index_array("toe_offs_idx", toe_offs_idx)
    hs = _as_index_array("heel_strikes_idx", heel_strikes_idx)
    rows: list[tuple[int, int]] = []
    prev_hs = -1
    for h in hs:
        j = int(np.searchsorted(to, h, side="left")) - 1
        if j >= 0 and to[j] > prev_hs:
            rows.append((int(to[j]), int(h)))
        prev_hs = int(h)
    return np.asarray(rows, dtype=np.int64).reshape(-1, 2)


def _nearest(centres: FloatArray, t: float, count: int) -> NDArray[np.intp]:
    order = np.argsort(np.abs(centres - t), kind="stable")
    return order[: min(count, centres.shape[0])]


def predict_missing_thigh_rad(
    theta_thigh_measured_rad: FloatArray,
    theta_shank_measured_rad: FloatArray,
    theta_shank_missing_rad: FloatArray,
    swings_measured_idx: IntArray,
    swings_missing_idx: IntArray,
    sample_rate_hz: float,
    config: ThighPredictionConfig | None = None,
    *,
    heel_strikes_measured_idx: ArrayLike | None = None,
    heel_strikes_missing_idx: ArrayLike | None = None,
) -> FloatArray:
    """Predict the tilt of the thigh that carries no sensor (paper Section III-C, eqs. 34–35).

    Swing (toe-off → heel strike, inclusive) of the missing leg: a polynomial of ``config.degree`` fitted by
    least squares to the measured thigh over its nearest swings (among those whose shank swept an angle
    within 25 % of the missing leg's shank sweep in this swing), evaluated at the missing swing's own time
    (raw seconds since toe-off, or normalised to [0, 1] by the swing duration). Stance and everything else:
    the missing shank's tilt, plus (``stance="offset"``) the measured thigh − shank offset averaged over the
    measured leg's nearest stance phases.

    Parameters
    ----------
    theta_thigh_measured_rad, theta_shank_measured_rad : (n,) float64
        θ of the measured leg's thigh and shank, rad.
    theta_shank_missing_rad : (n,) float64
        θ of the other leg's shank, rad.
    swings_measured_idx, swings_missing_idx : (m, 2) int
        Swings ``(toe_off_idx, heel_strike_idx)`` of each leg (see :func:`swing_intervals`).
    sample_rate_hz : float
    config : ThighPredictionConfig, optional
    heel_strikes_measured_idx, heel_strikes_missing_idx : (k,) int, optional
        Sorted heel strikes of each leg, for ``time_base="cycle"`` (without them the ``"normalised"`` swing
        model is used throughout).

    Returns
    -------
    (n,) float64
        Predicted θ of the missing thigh, rad.

    Raises
    ------
    NotEnoughGaitError
        The measured leg has no swing to fit.
    """
    cfg = ThighPredictionConfig() if config is None else config
    thigh = np.asarray(theta_thigh_measured_rad, dtype=np.float64)
    shank_m = np.asarray(theta_shank_measured_rad, dtype=np.float64)
    shank_x = np.asarray(theta_shank_missing_rad, dtype=np.float64)
    n = thigh.shape[0]
    if shank_m.shape != (n,) or shank_x.shape != (n,):
        raise SignalError("thigh and shank tilts must have the same shape (n,)")
    sw_m = np.asarray(swings_measured_idx, dtype=np.int64).reshape(-1, 2)
    sw_x = np.asarray(swings_missing_idx, dtype=np.int64).reshape(-1, 2)
    if sw_m.shape[0] == 0:
        raise NotEnoughGaitError("3-sensor configuration: the measured thigh has no swing to fit")
    if (
        np.any(sw_m[:, 1] <= sw_m[:, 0])
        or np.any(sw_x[:, 1] <= sw_x[:, 0])
        or np.any(sw_m >= n)
        or np.any(sw_x >= n)
    ):
        raise SignalError("swings must be (toe_off, heel_strike) index pairs with toe_off < heel_strike < n")

    # Stance offsets of the measured leg: from each heel strike to the next toe-off.
    offsets: list[float] = []
    stance_centres: list[float] = []
    for j in range(sw_m.shape[0] - 1):
        a, b = int(sw_m[j, 1]), int(sw_m[j + 1, 0])
        if b > a:
            offsets.append(float(np.mean(thigh[a : b + 1] - shank_m[a : b + 1])))
            stance_centres.append(0.5 * (a + b))
    if not offsets:  # a single swing: use everything outside it
        outside = np.ones(n, dtype=np.bool_)
        outside[sw_m[0, 0] : sw_m[0, 1] + 1] = False
        offsets.append(float(np.mean(thigh[outside] - shank_m[outside])) if outside.any() else 0.0)
        stance_centres.append(0.0)
    off = np.asarray(offsets)
    off_t = np.asarray(stance_centres)

    out = shank_x.copy()
    if cfg.stance in ("offset", "phase"):  # "phase" refines the stance phases below
        # Piecewise-constant offset of the nearest measured stance phases.
        samples = np.arange(n, dtype=np.float64)
        if off.shape[0] == 1:
            out = out + off[0]
        else:
            nearest = np.abs(samples[:, None] - off_t[None, :]).argsort(axis=1)[
                :, : min(cfg.neighbours, off.shape[0])
            ]
            out = out + off[nearest].mean(axis=1)

    if cfg.stance == "phase" and sw_m.shape[0] >= 2:
        stances_m = [(int(sw_m[j, 1]), int(sw_m[j + 1, 0])) for j in range(sw_m.shape[0] - 1)]
        stances_m = [(a, b) for a, b in stances_m if b > a]
        mid_m = np.asarray([0.5 * (a + b) for a, b in stances_m])
        for j in range(sw_x.shape[0] - 1):
            a_x, b_x = int(sw_x[j, 1]), int(sw_x[j + 1, 0])
            if b_x <= a_x or not stances_m:
                continue
            a_m, b_m = stances_m[int(np.argmin(np.abs(mid_m - 0.5 * (a_x + b_x))))]
            u_m = (np.arange(a_m, b_m + 1) - a_m) / (b_m - a_m)
            knee_m = thigh[a_m : b_m + 1] - shank_m[a_m : b_m + 1]
            k = np.arange(a_x, b_x + 1)
            out[k] = shank_x[k] + np.interp((k - a_x) / (b_x - a_x), u_m, knee_m)

    # Templates: the measured swings nearest in time among those whose *shank* swept a similar angle (a
    # gait-initiation, closing or stumbling swing is not a template for a normal one, and vice versa).
    def sweep(a: int, b: int, shank: FloatArray) -> float:
        return float(np.ptp(shank[a : b + 1]))

    sweep_m = np.asarray([sweep(int(a), int(b), shank_m) for a, b in sw_m])
    centres = sw_m.mean(axis=1).astype(np.float64)
    for to_x, hs_x in sw_x:
        sweep_x = sweep(int(to_x), int(hs_x), shank_x)
        similar = np.flatnonzero(np.abs(sweep_m - sweep_x) <= 0.25 * max(sweep_x, 1e-6))
        if similar.size == 0:
            similar = np.asarray([int(np.argmin(np.abs(sweep_m - sweep_x)))])
        pool = sw_m[similar]
        use = _nearest(centres[similar], 0.5 * (to_x + hs_x), cfg.neighbours)
        tt: list[FloatArray] = []
        yy: list[FloatArray] = []
        for j in use:
            a, b = int(pool[j, 0]), int(pool[j, 1])
            k = np.arange(a, b + 1)
            tt.append((k - a) / (b - a) if cfg.time_base != "raw" else (k - a) / sample_rate_hz)
            yy.append(thigh[a : b + 1])
        t_fit, y_fit = np.concatenate(tt), np.concatenate(yy)
        degree = min(cfg.degree, t_fit.shape[0] - 1)
        coef = npoly.polyfit(t_fit, y_fit, degree)
        k = np.arange(int(to_x), int(hs_x) + 1)
        t_eval = (k - to_x) / (hs_x - to_x) if cfg.time_base != "raw" else (k - to_x) / sample_rate_hz
        out[k] = npoly.polyval(t_eval, coef)
    if (
        cfg.time_base == "cycle"
        and heel_strikes_measured_idx is not None
        and heel_strikes_missing_idx is not None
    ):
        _thigh_by_cycle(
            thigh,
            shank_m,
            shank_x,
            _as_index_array("heel_strikes_measured_idx", heel_strikes_measured_idx, n),
            _as_index_array("heel_strikes_missing_idx", heel_strikes_missing_idx, n),
            sample_rate_hz,
            cfg,
            out,
        )
    return np.asarray(out, dtype=np.float64)


_CYCLE_GRID = np.linspace(0.0, 1.0, 101)


def _thigh_by_cycle(
    thigh: FloatArray,
    shank_measured: FloatArray,
    shank_missing: FloatArray,
    hs_measured: IntArray,
    hs_missing: IntArray,
    sample_rate_hz: float,
    cfg: ThighPredictionConfig,
    out: FloatArray,
) -> None:
    """``time_base="cycle"`` (see :class:`ThighPredictionConfig`): overwrite ``out`` within the missing leg's strides."""
    max_len = cfg.max_stride_s * sample_rate_hz
    # Template strides: within a bout, not its first or last one (gait initiation, the closing step).
    strides: list[tuple[int, int]] = []
    bout: list[tuple[int, int]] = []
    for a, b in itertools.pairwise(hs_measured):
        if 0 < b - a <= max_len:
            bout.append((int(a), int(b)))
            continue
        strides += bout[1:-1] if len(bout) >= 3 else bout
        bout = []
    strides += bout[1:-1] if len(bout) >= 3 else bout
    if not strides:
        return
    templates = np.empty((len(strides), _CYCLE_GRID.shape[0]))
    for i, (a, b) in enumerate(strides):
        templates[i] = np.interp(_CYCLE_GRID, (np.arange(a, b + 1) - a) / (b - a), thigh[a : b + 1])
    mids = np.asarray([0.5 * (a + b) for a, b in strides])
    durations = np.asarray([b - a for a, b in strides], dtype=np.float64)
    sweeps = np.asarray([np.ptp(shank_measured[a : b + 1]) for a, b in strides])
    tol = cfg.cycle_duration_tolerance
    for a, b in itertools.pairwise(hs_missing):
        a, b = int(a), int(b)
        if not 0 < b - a <= max_len:
            continue
        # templates: strides of similar duration whose shank swept a similar angle (not a closing, initiation
        # or stumbling stride for a regular one)
        sweep = float(np.ptp(shank_missing[a : b + 1]))
        similar = np.flatnonzero(
            (np.abs(durations - (b - a)) <= tol * (b - a))
            & (np.abs(sweeps - sweep) <= tol * max(sweep, 1e-6))
        )
        if similar.size == 0:
            continue
        near = similar[_nearest(mids[similar], 0.5 * (a + b), cfg.neighbours)]
        k = np.arange(a, b + 1)
        out[k] = np.interp((k - a) / (b - a), _CYCLE_GRID, templates[near].mean(axis=0))


def three_sensor_step_lengths(
    tilt_rad: Mapping[Location, FloatArray],
    heel_strikes_idx: Mapping[Side, ArrayLike],
    toe_offs_idx: Mapping[Side, ArrayLike],
    sample_rate_hz: float,
    lengths: SegmentLengths,
    *,
    foot: FootModel | None = None,
    thigh: ThighPredictionConfig | None = None,
    backward: Mapping[Side, ArrayLike] | None = None,
    max_step_s: float = 2.5,
    pelvis_yaw_rad: FloatArray | None = None,
) -> tuple[tuple[StepLength, ...], Location, FloatArray]:
    """3-sensor step lengths: predict the missing thigh (eqs. 34–35), then the 4-sensor geometry.

    Parameters
    ----------
    tilt_rad : mapping location → (n,) float64
        θ of both shanks and exactly one thigh, rad.
    heel_strikes_idx, toe_offs_idx : mapping side → (k,) int
        Sorted event sample indices per foot.
    sample_rate_hz : float
    lengths : SegmentLengths
    foot : FootModel, optional
    thigh : ThighPredictionConfig, optional
    backward : mapping side → (k,) bool, optional
    max_step_s : float
    pelvis_yaw_rad : (n,) float64, optional
        χ for the hip lead (see :func:`geometry_step_lengths`; with one thigh, from that thigh alone).

    Returns
    -------
    steps : tuple of StepLength
    missing : str
        Location of the predicted thigh.
    predicted_rad : (n,) float64
        Its predicted θ.

    Raises
    ------
    ConfigurationError
        Not exactly one thigh, or a shank missing.
    """
    thighs = [loc for loc in ("left_thigh", "right_thigh") if loc in tilt_rad]
    if len(thighs) != 1:
        raise ConfigurationError(f"3-sensor configuration needs exactly one thigh, got {thighs}")
    measured_side: Side = "left" if thighs[0] == "left_thigh" else "right"
    missing_side = other_side(measured_side)
    theta, _ = _tilts(tilt_rad, ("left_shank", "right_shank", location(measured_side, "thigh")))
    swings = {
        s: swing_intervals(
            toe_offs_idx.get(s, np.zeros(0, np.int64)), heel_strikes_idx.get(s, np.zeros(0, np.int64))
        )
        for s in SIDES
    }
    predicted = predict_missing_thigh_rad(
        theta[location(measured_side, "thigh")],
        theta[location(measured_side, "shank")],
        theta[location(missing_side, "shank")],
        swings[measured_side],
        swings[missing_side],
        sample_rate_hz,
        thigh,
        heel_strikes_measured_idx=heel_strikes_idx.get(measured_side, np.zeros(0, np.int64)),
        heel_strikes_missing_idx=heel_strikes_idx.get(missing_side, np.zeros(0, np.int64)),
    )
    full: dict[Location, FloatArray] = {**theta, location(missing_side, "thigh"): predicted}
    steps = geometry_step_lengths(
        full,
        heel_strikes_idx,
        sample_rate_hz,
        lengths,
        foot=foot,
        backward=backward,
        max_step_s=max_step_s,
        pelvis_yaw_rad=pelvis_yaw_rad,
    )
    return steps, location(missing_side, "thigh"), predicted


def fuse_step_lengths(
    geometry: Sequence[StepLength], integrated: Sequence[StepLength], weight: float = 0.5
) -> tuple[StepLength, ...]:
    """The 3-sensor configuration's steps: the geometry's, averaged with the shanks' double integration.

    Two estimates of the same step whose errors come from different places — the geometry's from the
    predicted thigh (the symmetry assumption), the integration's from the strides and their left/right
    split — so their mean is better than either (measurements: ``docs/observer.md``, "Measurements behind
    the code's constants"; an even weight did best). A step is fused when both estimates are finite and in
    the means (no flag but informational ones), the two were found at the same heel strike and go the same
    way; otherwise it is the geometry's as it was. The geometry's flags are kept, ``ankle_length_m`` stays
    the geometry's (the integration has none). Both tables must be in the same sign convention
    (:func:`backward_like`) and carry their quality flags (:func:`flag_steps`) before they are fused.

    Parameters
    ----------
    geometry, integrated : sequence of StepLength
        The same recording's steps from :func:`three_sensor_step_lengths` and :func:`integrated_step_lengths`.
    weight : float
        The integration's weight, in [0, 1].
    """
    if not 0.0 <= weight <= 1.0:
        raise ConfigurationError(f"weight: expected a value in [0, 1], got {weight}")
    by_strike = {(st.side, st.heel_strike_idx): st for st in integrated}

    def usable(st: StepLength) -> bool:
        return math.isfinite(st.length_m) and not st.flags - INFORMATIONAL_FLAGS

    out: list[StepLength] = []
    for st in geometry:
        other = by_strike.get((st.side, st.heel_strike_idx))
        if other is None or not usable(st) or not usable(other):
            out.append(st)
            continue
        if other.length_m * st.length_m <= 0.0:  # they disagree on the direction: keep the geometry's
            out.append(st)
            continue
        out.append(st.with_lengths((1.0 - weight) * st.length_m + weight * other.length_m))
    return tuple(out)


def backward_like(integrated: Sequence[StepLength], geometry: Sequence[StepLength]) -> tuple[StepLength, ...]:
    """The integration's steps in the geometry's convention for the steps the geometry found ``backward``.

    The geometry reports a backward step positive along the direction of progression, flagged
    ``backward``; the integration gives the displacement along the sagittal frame's x, which is the facing
    direction once the leg-sign check has turned a backward walk's frames round (negative, unflagged). For
    each heel strike the geometry calls backward the integrated length is negated and flagged likewise.

    Parameters
    ----------
    integrated : sequence of StepLength
        The double integration's steps.
    geometry : sequence of StepLength
        The geometry's steps of the same walk.

    Returns
    -------
    tuple of StepLength
        ``integrated``, with the backward steps turned round.
    """
    back = {(st.side, st.heel_strike_idx) for st in geometry if "backward" in st.flags}
    return tuple(
        st.with_lengths(-st.length_m, -st.ankle_length_m, -st.stride_m, flags=("backward",))
        if (st.side, st.heel_strike_idx) in back
        else st
        for st in integrated
    )
