"""Session gait metrics from a step table (definitions: ``docs/metrics.md``).

The input is a step table — one row per heel strike with its side, time, duration, heel-to-heel length and
quality flags (:class:`gaitcore.steplength.StepLength` or anything with the same attributes) — plus each
foot's toe-off times for the phase percentages. Flagged steps are counted but, by default, left out of
every mean (see :data:`DEFAULT_EXCLUDED_FLAGS`).
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import Any, Final, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gaitcore.conventions import SIDES, Side
from gaitcore.errors import SignalError
from gaitcore.steplength import INFORMATIONAL_FLAGS, SPLIT_FLAGS, STEP_FLAGS
from gaitcore.types import FloatArray

DEFAULT_EXCLUDED_FLAGS: Final[frozenset[str]] = frozenset(STEP_FLAGS) - INFORMATIONAL_FLAGS
"""Flags that keep a step out of the means by default: every step flag but the informational ones
(``backward``, ``weak_anchor``: a backward walk or a 2-sensor bout without a standing start still has metrics)."""

INTEGRATION_EXCLUDED_FLAGS: Final[frozenset[str]] = DEFAULT_EXCLUDED_FLAGS - SPLIT_FLAGS
"""The 2-sensor configuration: each foot's stride is its own sensor's, so a step whose left/right split is
unknown (``unsynchronised``) still counts in the overall means and the strides (not per side)."""

GEOMETRY_EXCLUDED_FLAGS: Final[frozenset[str]] = DEFAULT_EXCLUDED_FLAGS - {"clipped"}
"""The 3- and 4-sensor configurations: their step lengths come from the tilts (the gyro, corrected by gravity
only where the limb is quasi-static), so a saturated accelerometer sample — the heel-strike impact on a
±2 g sensor, on nearly every step — does not corrupt them and ``clipped`` is informational; a saturated
gyroscope (``gyro_clipped``) still excludes the step. The 2-sensor configuration integrates the
acceleration itself and keeps :data:`DEFAULT_EXCLUDED_FLAGS`."""


MEANS_MIN_SHARE: Final[float] = 0.5
"""The session means are *partial* when they rest on fewer than this share of the session's steps
(``docs/metrics.md``, "What a mean rests on"): the steps left out are not a random sample — turns, freezing,
gait initiation — so a mean of the minority describes the steady straight walking, not the session."""


@dataclass(frozen=True)
class MeansCoverage:
    """How much of the session the means rest on.

    ``share`` = ``n_included / n_steps`` (NaN without steps); ``partial``: below :data:`MEANS_MIN_SHARE`
    (False without steps: no step was left out, and ``few`` already says there is no mean to trust);
    ``few``: fewer than ``min_steps`` steps (the clinic's minimum behind a reliable mean).
    """

    n_steps: int
    n_included: int
    share: float
    partial: bool
    few: bool

    def as_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (NaN → None)."""
        return {f.name: _json(getattr(self, f.name)) for f in fields(self)}


def means_coverage(n_included: int, n_steps: int, min_steps: int) -> MeansCoverage:
    """Say how much of the session the means rest on.

    Parameters
    ----------
    n_included : int
        Steps that enter the means.
    n_steps : int
        All the steps found.
    min_steps : int
        The clinic's minimum number of steps behind a reliable mean (≥ 1).

    Returns
    -------
    MeansCoverage
    """
    share = n_included / n_steps if n_steps > 0 else math.nan
    return MeansCoverage(
        n_steps=n_steps,
        n_included=n_included,
        share=share,
        partial=n_steps > 0 and share < MEANS_MIN_SHARE,
        few=n_included < min_steps,
    )


class StepRow(Protocol):
    """What :func:`session_metrics` reads from a step (``StepLength`` satisfies it)."""

    @property
    def side(self) -> str:
        """``"left"`` or ``"right"``."""

    @property
    def heel_strike_s(self) -> float:
        """Time of the heel strike that ends the step, s."""

    @property
    def duration_s(self) -> float:
        """Step time, s."""

    @property
    def length_m(self) -> float:
        """Step length, m."""

    @property
    def stride_m(self) -> float:
        """Stride length, m (NaN unless measured)."""

    @property
    def bout(self) -> int:
        """Index of the walking bout the step belongs to."""

    @property
    def flags(self) -> Collection[str]:
        """The step's flags."""


@dataclass(frozen=True)
class Summary:
    """Mean, sample standard deviation (ddof = 1) and coefficient of variation of one quantity.

    ``cv_pct = 100 · sd / mean``. NaN when there are too few values (mean: 0, sd/cv: < 2).
    """

    mean: float
    sd: float
    cv_pct: float
    n: int

    @classmethod
    def of(cls, values: ArrayLike) -> Summary:
        """Summarise the finite entries of ``values``."""
        v = np.asarray(values, dtype=np.float64)
        v = v[np.isfinite(v)]
        if v.size == 0:
            return cls(math.nan, math.nan, math.nan, 0)
        mean = float(v.mean())
        sd = float(v.std(ddof=1)) if v.size >= 2 else math.nan
        cv = 100.0 * sd / mean if v.size >= 2 and mean != 0.0 else math.nan
        return cls(mean, sd, cv, int(v.size))


@dataclass(frozen=True)
class Sided:
    """A :class:`Summary` over both sides and per side."""

    both: Summary
    left: Summary
    right: Summary

    @classmethod
    def of(cls, values: ArrayLike, sides: ArrayLike) -> Sided:
        """Summaries of ``values`` overall and split by ``sides`` (``"left"``/``"right"`` per value)."""
        v = np.asarray(values, dtype=np.float64)
        s = np.asarray(sides).astype(str)
        return cls(Summary.of(v), Summary.of(v[s == "left"]), Summary.of(v[s == "right"]))


def symmetry_index_pct(left: float, right: float) -> float:
    """Signed symmetry index ``100 · (L − R) / ((L + R) / 2)`` (Robinson et al. 1987).

    Parameters
    ----------
    left, right : float
        The two sides' values, in one unit.

    Returns
    -------
    float
        The index, % (> 0: left larger); NaN when a value is not finite or their mean is 0.
    """
    mean = 0.5 * (left + right)
    if not (math.isfinite(left) and math.isfinite(right)) or mean == 0.0:
        return math.nan
    return 100.0 * (left - right) / mean


def _json(value: Any) -> Any:
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, Summary | Sided):
        return {f.name: _json(getattr(value, f.name)) for f in fields(value)}
    if isinstance(value, Mapping):
        return {str(k): _json(v) for k, v in value.items()}
    if isinstance(value, tuple | list):
        return [_json(v) for v in value]
    return value


@dataclass(frozen=True)
class SessionMetrics:
    """Gait metrics of one session (definitions in ``docs/metrics.md``; units in the names).

    Parameters
    ----------
    n_steps : int
        Every step of the table (every heel strike), flagged or not.
    n_steps_left, n_steps_right : int
        The same per striking side.
    n_steps_included : int
        Steps that entered the means (no excluded flag).
    n_steps_by_flag : mapping flag → int
        How many steps carry each flag.
    excluded_flags : tuple of str
        The flags that kept a step out of the means.
    step_length_m, stride_length_m : Sided
        Heel-to-heel step length; stride length (the striking foot's heel-print displacement), m.
    step_time_s, stride_time_s : Sided
        Heel strike → next contralateral / same-side heel strike, s.
    stance_pct, swing_pct, double_support_pct : Sided
        Phase durations as % of the stride (gait cycle) of the side named.
    cadence_spm : float
        Steps per minute of walking: ``60 · N / Σ step time`` over the included steps.
    gait_speed_mps : float
        ``Σ step length / Σ step time`` over the included steps, m/s.
    walking_time_s, distance_m : float
        ``Σ step time`` and ``Σ step length`` over the included steps.
    step_length_symmetry_index_pct, step_time_symmetry_index_pct, swing_time_symmetry_index_pct : float
        Signed symmetry index ``100 (L − R) / mean(L, R)`` of the side means (> 0: left larger).
    step_length_asymmetry_pct, step_time_asymmetry_pct, swing_time_asymmetry_pct : float
        Its absolute value ``100 |L − R| / mean(L, R)``.
    gait_asymmetry_pct : float
        Plotnik et al. (2007) gait asymmetry ``100 · |ln(swing_R / swing_L)|`` of the mean swing times.
    """

    n_steps: int
    n_steps_left: int
    n_steps_right: int
    n_steps_included: int
    n_steps_by_flag: Mapping[str, int]
    excluded_flags: tuple[str, ...]
    step_length_m: Sided
    stride_length_m: Sided
    step_time_s: Sided
    stride_time_s: Sided
    stance_pct: Sided
    swing_pct: Sided
    double_support_pct: Sided
    cadence_spm: float
    gait_speed_mps: float
    walking_time_s: float
    distance_m: float
    step_length_symmetry_index_pct: float
    step_length_asymmetry_pct: float
    step_time_symmetry_index_pct: float
    step_time_asymmetry_pct: float
    swing_time_symmetry_index_pct: float
    swing_time_asymmetry_pct: float
    gait_asymmetry_pct: float
    definitions: str = field(default="docs/metrics.md")

    def as_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (NaN → None; summaries as ``{"both": {"mean", "sd", "cv_pct", "n"}, …}``)."""
        return {f.name: _json(getattr(self, f.name)) for f in fields(self)}


def _phase_rows(
    hs: Mapping[Side, FloatArray], to: Mapping[Side, FloatArray], included_end: Mapping[Side, set[float]]
) -> list[tuple[Side, float, float, float, float]]:
    """Per gait cycle of each side: (side, stride time, stance, swing, double support), seconds."""
    rows: list[tuple[Side, float, float, float, float]] = []

    def inside(events: FloatArray, a: FloatArray, b: FloatArray) -> tuple[NDArray[np.intp], FloatArray]:
        """Per interval (a, b), open: how many of the sorted ``events`` lie in it, and the first of them."""
        lo = np.searchsorted(events, a, side="right")
        hi = np.searchsorted(events, b, side="left")
        first = (
            events[np.minimum(lo, max(events.shape[0] - 1, 0))]
            if events.shape[0]
            else np.full(a.shape, np.nan)
        )
        return hi - lo, first

    for side in SIDES:
        other: Side = "right" if side == "left" else "left"
        h = np.sort(np.asarray(hs[side], dtype=np.float64))
        a, b = h[:-1], h[1:]
        n_to, c = inside(np.sort(np.asarray(to[side], dtype=np.float64)), a, b)
        n_oto, ot = inside(np.sort(np.asarray(to[other], dtype=np.float64)), a, b)
        n_ohs, oh = inside(np.sort(np.asarray(hs[other], dtype=np.float64)), a, b)
        # a regular gait cycle: one event of each kind (no missed or extra events), in gait order
        regular = (n_to == 1) & (n_oto == 1) & (n_ohs == 1)
        regular &= (a < ot) & (ot < oh) & (oh < c) & (c < b)
        ends = included_end[side]
        for i in np.flatnonzero(regular):
            ai, bi, ci = float(a[i]), float(b[i]), float(c[i])
            if bi not in ends:
                continue
            rows.append((side, bi - ai, ci - ai, bi - ci, (float(ot[i]) - ai) + (ci - float(oh[i]))))
    return rows


def session_metrics(
    steps: Sequence[StepRow],
    toe_offs_s: Mapping[Side, ArrayLike] | None = None,
    *,
    exclude_flags: Collection[str] = DEFAULT_EXCLUDED_FLAGS,
) -> SessionMetrics:
    """Compute the session metrics of a step table.

    Parameters
    ----------
    steps : sequence of StepRow
        One row per heel strike, in time order (``side``, ``heel_strike_s``, ``duration_s``, ``length_m``,
        ``stride_m`` (NaN unless measured), ``bout``, ``flags``).
    toe_offs_s : mapping side → (k,) float, optional
        Toe-off times of each foot, s; without them the phase percentages are NaN.
    exclude_flags : collection of str
        Steps carrying any of these flags are counted but left out of the means.

    Returns
    -------
    SessionMetrics

    Raises
    ------
    SignalError
        Steps not in time order, or an unknown side.
    """
    excl = frozenset(exclude_flags)
    times = np.asarray([s.heel_strike_s for s in steps], dtype=np.float64)
    if times.size > 1 and np.any(np.diff(times) <= 0):
        raise SignalError("steps must be in strictly increasing heel-strike order")
    sides = np.asarray([str(s.side) for s in steps], dtype=str)
    if np.any((sides != "left") & (sides != "right")):
        raise SignalError("step side must be 'left' or 'right'")
    lengths = np.asarray([s.length_m for s in steps], dtype=np.float64)
    durations = np.asarray([s.duration_s for s in steps], dtype=np.float64)
    measured_stride = np.asarray([s.stride_m for s in steps], dtype=np.float64)
    bouts = np.asarray([s.bout for s in steps], dtype=np.int64)
    included = np.asarray([not (excl & frozenset(s.flags)) for s in steps], dtype=np.bool_)
    # a step whose share of its stride is unknown: in the overall figures, never in a per-side one
    split = np.asarray([bool(SPLIT_FLAGS & frozenset(s.flags)) for s in steps], dtype=np.bool_)
    by_flag: dict[str, int] = {}
    for s in steps:
        for f in s.flags:
            by_flag[f] = by_flag.get(f, 0) + 1

    inc = included & np.isfinite(lengths) & np.isfinite(durations)
    # Strides: step k and its predecessor k−1 (contralateral, same bout), both included.
    n = len(steps)
    stride_ok = np.zeros(n, dtype=np.bool_)
    stride_len = np.full(n, math.nan)
    stride_time = np.full(n, math.nan)
    for k in range(1, n):
        if inc[k] and inc[k - 1] and bouts[k] == bouts[k - 1] and sides[k] != sides[k - 1]:
            stride_ok[k] = True
            stride_len[k] = (
                measured_stride[k] if math.isfinite(measured_stride[k]) else lengths[k] + lengths[k - 1]
            )
            stride_time[k] = durations[k] + durations[k - 1]

    # Gait-cycle phases per side, for cycles whose two steps are included.
    if toe_offs_s is not None:
        hs = {sd: np.sort(times[sides == sd]) for sd in SIDES}
        to = {sd: np.sort(np.asarray(toe_offs_s.get(sd, []), dtype=np.float64)) for sd in SIDES}
        ends = {sd: {float(t) for t in times[stride_ok & (sides == sd)]} for sd in SIDES}
        phase = _phase_rows(hs, to, ends)
    else:
        phase = []
    ph_side = np.asarray([r[0] for r in phase], dtype=str)
    ph = np.asarray([r[1:] for r in phase], dtype=np.float64).reshape(-1, 4)
    stride_t, stance_t, swing_t, ds_t = ph.T
    stance_pct = Sided.of(100.0 * stance_t / stride_t, ph_side)
    swing_pct = Sided.of(100.0 * swing_t / stride_t, ph_side)
    ds_pct = Sided.of(100.0 * ds_t / stride_t, ph_side)
    if np.any(split & included):  # a double support needs both feet's events on one clock
        ds_pct = Sided.of(np.full(ds_t.shape, math.nan), ph_side)
    swing_l = Summary.of(swing_t[ph_side == "left"]).mean
    swing_r = Summary.of(swing_t[ph_side == "right"]).mean

    per_side = inc & ~split
    step_length = Sided.of(lengths[per_side], sides[per_side])
    step_time = Sided.of(durations[per_side], sides[per_side])
    if np.any(inc & split):
        # the overall step: half of each measured stride, length and time (the split's error cancels in the
        # pair; a single step's time spans the two clocks)
        step_length = Sided(Summary.of(0.5 * stride_len[stride_ok]), step_length.left, step_length.right)
        step_time = Sided(Summary.of(0.5 * stride_time[stride_ok]), step_time.left, step_time.right)
    walking = float(durations[inc].sum())
    distance = float(lengths[inc].sum())
    n_inc = int(inc.sum())
    sl_si = symmetry_index_pct(step_length.left.mean, step_length.right.mean)
    st_si = symmetry_index_pct(step_time.left.mean, step_time.right.mean)
    sw_si = symmetry_index_pct(swing_l, swing_r)
    ga = (
        100.0 * abs(math.log(swing_r / swing_l))
        if math.isfinite(swing_l) and math.isfinite(swing_r) and swing_l > 0 and swing_r > 0
        else math.nan
    )
    return SessionMetrics(
        n_steps=n,
        n_steps_left=int(np.sum(sides == "left")),
        n_steps_right=int(np.sum(sides == "right")),
        n_steps_included=n_inc,
        n_steps_by_flag=dict(sorted(by_flag.items())),
        excluded_flags=tuple(sorted(excl)),
        step_length_m=step_length,
        stride_length_m=Sided.of(stride_len[stride_ok], sides[stride_ok]),
        step_time_s=step_time,
        stride_time_s=Sided.of(stride_time[stride_ok], sides[stride_ok]),
        stance_pct=stance_pct,
        swing_pct=swing_pct,
        double_support_pct=ds_pct,
        cadence_spm=60.0 * n_inc / walking if walking > 0 else math.nan,
        gait_speed_mps=distance / walking if walking > 0 else math.nan,
        walking_time_s=walking,
        distance_m=distance,
        step_length_symmetry_index_pct=sl_si,
        step_length_asymmetry_pct=abs(sl_si),
        step_time_symmetry_index_pct=st_si,
        step_time_asymmetry_pct=abs(st_si),
        swing_time_symmetry_index_pct=sw_si,
        swing_time_asymmetry_pct=abs(sw_si),
        gait_asymmetry_pct=ga,
    )


@dataclass(frozen=True)
class SideConsistency:
    """Whether the left and right step lengths exchange their values inside a recording.

    A swap — a recording whose first part has the left steps shorter than the right ones and whose second
    part has them longer — is a labelling or estimation fault, not a gait: the session's asymmetry is then
    meaningless (the two parts cancel into a symmetric-looking mean). ``split_s`` and the four per-part means
    describe the strongest such split; they are NaN when no split qualifies.
    """

    swapped: bool
    split_s: float
    before_left_m: float
    before_right_m: float
    after_left_m: float
    after_right_m: float

    def as_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (NaN → None)."""
        return {f.name: _json(getattr(self, f.name)) for f in fields(self)}


def side_consistency(
    heel_strike_s: ArrayLike,
    length_m: ArrayLike,
    sides: ArrayLike,
    *,
    min_steps_per_side: int = 8,
    min_asymmetry_pct: float = 10.0,
    min_t: float = 4.0,
) -> SideConsistency:
    """Look for a point in the recording where the left and right step lengths exchange their order.

    Every split between two consecutive steps (in time order) is tried: on each side of it, the left and
    right means and their Welch t statistic. A split is a swap when the two parts disagree on which side is
    longer, each part with at least ``min_steps_per_side`` steps per side, a symmetry index of at least
    ``min_asymmetry_pct`` and ``|t| ≥ min_t`` (a steady asymmetry, or a symmetric walk with noise, never
    qualifies).

    Parameters
    ----------
    heel_strike_s : (k,) array_like of float
        The steps' heel-strike times, s (the steps that enter the means).
    length_m : (k,) array_like of float
        Their lengths, m (non-finite lengths are ignored).
    sides : (k,) array_like of str
        Their sides, ``"left"`` or ``"right"``.
    min_steps_per_side : int
        Steps each side needs in each part.
    min_asymmetry_pct : float
        Smallest symmetry index, %, in each part.
    min_t : float
        Smallest ``|t|`` (Welch) in each part.

    Returns
    -------
    SideConsistency
    """
    t = np.asarray(heel_strike_s, dtype=np.float64)
    v = np.asarray(length_m, dtype=np.float64)
    s = np.asarray(sides).astype(str)
    ok = np.isfinite(t) & np.isfinite(v)
    t, v, s = t[ok], v[ok], s[ok]
    order = np.argsort(t, kind="stable")
    t, v, s = t[order], v[order], s[order]
    nan = math.nan
    none = SideConsistency(False, nan, nan, nan, nan, nan)
    if t.size < 4 * min_steps_per_side:
        return none

    def prefix(mask: NDArray[np.bool_]) -> tuple[FloatArray, FloatArray, FloatArray]:
        x = np.where(mask, v, 0.0)
        zero = np.zeros(1)
        return (
            np.concatenate([zero, np.cumsum(mask.astype(np.float64))]),
            np.concatenate([zero, np.cumsum(x)]),
            np.concatenate([zero, np.cumsum(x * x)]),
        )

    def stats(n: FloatArray, s1: FloatArray, s2: FloatArray) -> tuple[FloatArray, FloatArray]:
        with np.errstate(invalid="ignore", divide="ignore"):
            mean = s1 / n
            var = np.maximum(s2 - n * mean * mean, 0.0) / (n - 1.0)
        return mean, var

    parts = {}
    for side in SIDES:
        n, s1, s2 = prefix(s == side)
        parts[side] = (
            stats(n, s1, s2),  # before split k: steps [0, k)
            stats(n[-1] - n, s1[-1] - s1, s2[-1] - s2),  # after: steps [k, end)
            n,
        )
    n_l, n_r = parts["left"][2], parts["right"][2]
    enough = (
        (n_l >= min_steps_per_side)
        & (n_r >= min_steps_per_side)
        & (n_l[-1] - n_l >= min_steps_per_side)
        & (n_r[-1] - n_r >= min_steps_per_side)
    )

    def part(i: int, n_left: FloatArray, n_right: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        (ml, vl), (mr, vr) = parts["left"][i], parts["right"][i]
        with np.errstate(invalid="ignore", divide="ignore"):
            tt = (ml - mr) / np.sqrt(vl / n_left + vr / n_right)
            si = 100.0 * (ml - mr) / (0.5 * (ml + mr))
        return tt, si, ml - mr

    t_b, si_b, _ = part(0, n_l, n_r)
    t_a, si_a, _ = part(1, n_l[-1] - n_l, n_r[-1] - n_r)
    flips = enough & (np.sign(t_b) * np.sign(t_a) < 0)
    flips &= (np.abs(si_b) >= min_asymmetry_pct) & (np.abs(si_a) >= min_asymmetry_pct)
    score = np.where(flips, np.minimum(np.abs(t_b), np.abs(t_a)), -np.inf)
    score = np.where(np.isfinite(score) | np.isneginf(score), score, -np.inf)
    k = int(np.argmax(score))
    if not np.isfinite(score[k]) or score[k] < min_t:
        return none
    (bl, _), (br, _) = parts["left"][0], parts["right"][0]
    (al, _), (ar, _) = parts["left"][1], parts["right"][1]
    return SideConsistency(
        True, float(0.5 * (t[k - 1] + t[k])), float(bl[k]), float(br[k]), float(al[k]), float(ar[k])
    )
