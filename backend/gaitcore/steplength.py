"""Step length for the three sensor configurations of the reference paper (Section III), heel-to-heel.

A *step* runs from one heel strike to the next contralateral heel strike and is named by the side that
strikes at its end (``docs/conventions.md``). Its length is what a clinical walkway reports: the distance
along the direction of progression from the trailing foot's heel print to the leading foot's heel print.

Configurations
--------------
* **4 sensors** (both shanks and thighs), :func:`geometry_step_lengths`: the leg geometry of eqs. (31)–(33)
  at the heel strike gives the ankle-to-ankle distance; :func:`heel_correction_m` adds the foot geometry.
  The paper's eq. (33) adds four sine terms because its angles are measured positive in opposite directions
  on the two legs; with our θ (positive = distal end forward on both legs) it is a difference::

      ankle_lead − ankle_trail = L_t,lead sin θ_t,lead + L_s,lead sin θ_s,lead
                                 − L_t,trail sin θ_t,trail − L_s,trail sin θ_s,trail

  (both hips at the same sagittal position; the hips' lateral separation does not enter the sagittal plane).
* **3 sensors** (both shanks, one thigh), :func:`three_sensor_step_lengths`: the missing thigh is predicted by
  :func:`predict_missing_thigh_rad` (eqs. 34–35: a 4th-order polynomial fitted to the measured thigh's swing,
  shifted to the other leg's swing; in stance the shank angle plus the measured leg's knee offset), then the
  4-sensor geometry is used.
* **2 sensors** (both shanks), :func:`integrated_step_lengths`: the de-biased specific force is rotated into
  the inertial frame, gravity is removed and the horizontal acceleration is integrated twice over each foot's
  movement (paper III-A), from one foot-flat phase to the next, where the ankle is still and the sensor
  rotates about it (the ankle → sensor vector is fitted per recording, :func:`fit_ankle_lever_m`). That
  gives each foot's *stride* (previous heel print to new heel print); steps are recovered by
  :func:`solve_alternating_steps`.

Foot model
----------
The heel print of a foot pitched by β (toes up > 0) relative to its ankle joint: a foot resting on its heel
(β ≥ 0: leading foot at heel strike) has its heel at ``ankle + R(β)·(−d_heel, −h_ankle)``; a foot resting on
the ball of the foot (β < 0: trailing foot whose heel has lifted, rotating about the MTP joints) left its
heel print one heel-to-MTP length behind the MTP joints, ``X_ankle + a cos β + h sin β − (a + d)``. The two
agree at β = 0 (foot flat: heel print ``d`` behind the ankle). The pitch is the shank tilt plus a nominal
ankle angle (dorsiflexion > 0), a config field of :class:`FootModel` for each foot.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Final, Literal, get_args

import numpy as np
from numpy.polynomial import polynomial as npoly
from numpy.typing import ArrayLike, NDArray

from gaitcore.anthropometry import SegmentLengths
from gaitcore.conventions import G_MPS2, SIDES, Location, Side, location, other_side
from gaitcore.errors import ConfigurationError, NotEnoughGaitError, SignalError
from gaitcore.integrate import cumulative_integral
from gaitcore.jit import njit
from gaitcore.types import BoolArray, FloatArray, SegmentSignals, TiltEstimate

IntArray = NDArray[np.int64]

StepFlag = Literal[
    "turning",
    "not_converged",
    "implausible_length",
    "clipped",
    "gyro_clipped",
    "irregular",
    "stumble",
    "bout_start",
    "weak_anchor",
    "backward",
    "unsynchronised",
    "freezing",
]
"""Quality flags a step can carry (steps are flagged, never dropped):

* ``turning`` — a sample of the step's window is in the turning mask (the planar model does not hold);
* ``not_converged`` — the tilt estimator had not converged somewhere in the window;
* ``implausible_length`` — length outside the plausible bounds or a robust outlier of the session;
* ``clipped`` — a clipped (saturated) sample of any channel lies in the window (the accelerometer's
  impacts saturate on ±2 g sensors at nearly every heel strike: the tilt, from the gyro, survives that, a
  double integration of the acceleration does not);
* ``gyro_clipped`` — a *gyroscope* sample saturated in the window: the integrated tilt is wrong from there;
* ``irregular`` — duration a robust outlier of the session, or the heel strikes do not alternate;
* ``stumble`` — reserved for an upstream stumble detector (set by the caller);
* ``bout_start`` — first heel strike of a walking bout (gait initiation; no contralateral start);
* ``weak_anchor`` — 2-sensor only: the step's bout has no standing start to anchor the step/stride split;
* ``backward`` — backward step (length reported positive along the direction of progression);
* ``unsynchronised`` — the recording says the two shank sensors have no common clock: which part of a
  stride is this foot's step is not known. In the 2-sensor configuration the step still counts in the
  overall means and the foot's strides, not in the per-side step means (:data:`SPLIT_FLAGS`); the geometry
  configurations, which read both legs at one instant, exclude it;
* ``freezing`` — the step lies in a freezing-of-gait episode (:mod:`gaitcore.fog`). Informational until the
  detector holds on patients it was not trained on (leave-one-patient-out today: AUC 0.86, % time frozen
  ICC 0.19, one held-out patient called 70–80 % frozen against 5–12 %): excluding its steps would move the
  step-length means by an unvalidated amount.
"""

STEP_FLAGS: Final[tuple[StepFlag, ...]] = get_args(StepFlag)

INFORMATIONAL_FLAGS: Final[frozenset[StepFlag]] = frozenset({"backward", "weak_anchor", "freezing"})
"""Flags that describe a step without doubting its length (a backward walk, a 2-sensor bout without a
standing start, a freezing episode the detector is not yet validated for): they never keep a step out of the
means."""

SPLIT_FLAGS: Final[frozenset[StepFlag]] = frozenset({"unsynchronised"})
"""Flags under which a 2-sensor step's share of its stride is unknown: the step counts in the overall mean
(as half its stride) and the strides, never in a per-side step mean or a left/right comparison."""

_DEG: Final = math.pi / 180.0


# ------------------------------------------------------------------------------------------ step table


@dataclass(frozen=True)
class StepLength:
    """One step: where it starts and ends, its heel-to-heel length and its quality flags.

    Parameters
    ----------
    side : {"left", "right"}
        The side that strikes at the end of the step.
    heel_strike_idx : int
        Sample index of the heel strike ending the step.
    start_idx : int
        Sample index of the contralateral heel strike starting it (−1 at a bout start).
    heel_strike_s : float
        Time of the heel strike, s.
    duration_s : float
        Step time, s (NaN at a bout start).
    length_m : float
        Heel-to-heel step length along the direction of progression, m (NaN when it cannot be computed).
    ankle_length_m : float
        Ankle-to-ankle distance along the direction of progression, m (NaN when not computed).
    stride_m : float
        Displacement of the striking foot's heel print since its previous heel strike, m (NaN when unknown;
        the 2-sensor method measures it, the geometry methods leave it to the metrics).
    bout : int
        Walking-bout number (0, 1, …); a new bout starts after a pause longer than ``max_step_s``.
    flags : frozenset of str
        Quality flags (see :data:`StepFlag`).
    """

    side: Side
    heel_strike_idx: int
    start_idx: int
    heel_strike_s: float
    duration_s: float
    length_m: float = math.nan
    ankle_length_m: float = math.nan
    stride_m: float = math.nan
    bout: int = 0
    flags: frozenset[str] = field(default_factory=frozenset)

    def with_flags(self, *flags: str) -> StepLength:
        """A copy with ``flags`` added."""
        return self.with_lengths(self.length_m, flags=flags)

    def with_lengths(
        self,
        length_m: float,
        ankle_length_m: float | None = None,
        stride_m: float | None = None,
        flags: Iterable[str] = (),
    ) -> StepLength:
        """A copy with these lengths (None: as they are) and ``flags`` added.

        The step table's loops copy every step of a recording (6 600 in an hour), so this is built field by
        field (≈ 2.5 µs) rather than by :func:`dataclasses.replace` (≈ 6 µs), which looks the fields up by
        name on every call; a test holds it equal to ``replace`` on every field.
        """
        return StepLength(
            self.side,
            self.heel_strike_idx,
            self.start_idx,
            self.heel_strike_s,
            self.duration_s,
            length_m,
            self.ankle_length_m if ankle_length_m is None else ankle_length_m,
            self.stride_m if stride_m is None else stride_m,
            self.bout,
            self.flags | frozenset(flags) if flags else self.flags,
        )


_NO_FLAGS: Final[frozenset[str]] = frozenset()
_BOUT_START: Final[frozenset[str]] = frozenset({"bout_start"})
_IRREGULAR: Final[frozenset[str]] = frozenset({"irregular"})


def _as_index_array(name: str, values: ArrayLike, n: int | None = None) -> IntArray:
    arr = np.asarray(values)
    if arr.ndim != 1:
        raise SignalError(f"{name}: expected a 1-D array of sample indices, got shape {arr.shape}")
    if arr.size and not np.issubdtype(arr.dtype, np.integer):
        raise SignalError(f"{name}: expected integer sample indices, got dtype {arr.dtype}")
    out = arr.astype(np.int64)
    if out.size > 1 and np.any(np.diff(out) <= 0):
        raise SignalError(f"{name}: sample indices must be strictly increasing")
    if out.size and (out[0] < 0 or (n is not None and out[-1] >= n)):
        raise SignalError(f"{name}: sample indices out of range [0, {n})")
    return out


def step_windows(
    heel_strikes_idx: Mapping[Side, ArrayLike],
    sample_rate_hz: float,
    *,
    max_step_s: float = 2.5,
    n_samples: int | None = None,
) -> tuple[StepLength, ...]:
    """Build the step table (without lengths) from the heel strikes of both feet.

    Every heel strike ends one step. It starts at the latest heel strike before it (normally the
    contralateral one); if that is older than ``max_step_s`` (or there is none) the heel strike starts a new
    bout and carries ``bout_start``; if it is on the same side the step carries ``irregular`` (a missed
    contralateral heel strike).

    Parameters
    ----------
    heel_strikes_idx : mapping side → (k,) int
        Sorted heel-strike sample indices of each foot (a common time base).
    sample_rate_hz : float
    max_step_s : float
        Longest step, s; longer pauses split the walk into bouts.
    n_samples : int, optional
        Length of the recording, to validate the indices.

    Returns
    -------
    tuple of StepLength
        Sorted by heel strike; ``length_m`` is NaN.

    Raises
    ------
    SignalError
        Indices not integer, not increasing or out of range; both feet striking on the same sample.
    """
    if not sample_rate_hz > 0:
        raise SignalError(f"sample_rate_hz: expected > 0, got {sample_rate_hz}")
    events: list[tuple[int, Side]] = []
    for side in SIDES:
        hs = _as_index_array(f"heel_strikes_idx[{side!r}]", heel_strikes_idx.get(side, []), n_samples)
        events += [(int(i), side) for i in hs]
    events.sort()
    if any(a[0] == b[0] for a, b in itertools.pairwise(events)):
        raise SignalError("both feet strike on the same sample")
    max_gap = max_step_s * sample_rate_hz
    steps: list[StepLength] = []
    bout = -1
    prev: tuple[int, Side] | None = None
    nan = math.nan
    for idx, side in events:  # (positional: the hour's 6 600 steps, see StepLength.with_lengths)
        if prev is None or idx - prev[0] > max_gap:
            bout += 1
            steps.append(
                StepLength(side, idx, -1, idx / sample_rate_hz, nan, nan, nan, nan, bout, _BOUT_START)
            )
        else:
            flags = _IRREGULAR if prev[1] == side else _NO_FLAGS
            duration_s = (idx - prev[0]) / sample_rate_hz
            steps.append(
                StepLength(side, idx, prev[0], idx / sample_rate_hz, duration_s, nan, nan, nan, bout, flags)
            )
        prev = (idx, side)
    return tuple(steps)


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
    trail = other_side(lead_side)
    s_l, t_l, s_t, t_t = (
        np.asarray(v, dtype=np.float64)
        for v in (theta_shank_lead_rad, theta_thigh_lead_rad, theta_shank_trail_rad, theta_thigh_trail_rad)
    )
    out = (
        lengths.thigh_m(lead_side) * np.sin(t_l)
        + lengths.shank_m(lead_side) * np.sin(s_l)
        - lengths.thigh_m(trail) * np.sin(t_t)
        - lengths.shank_m(trail) * np.sin(s_t)
    )
    return np.asarray(out, dtype=np.float64)


def ankle_height_difference_m(
    theta_shank_lead_rad: ArrayLike,
    theta_thigh_lead_rad: ArrayLike,
    theta_shank_trail_rad: ArrayLike,
    theta_thigh_trail_rad: ArrayLike,
    lengths: SegmentLengths,
    lead_side: Side,
) -> FloatArray:
    """Height of the leading ankle above the trailing ankle (paper eq. 32), m; a plausibility check.

    ``L_t,trail cos θ_t,trail + L_s,trail cos θ_s,trail − L_t,lead cos θ_t,lead − L_s,lead cos θ_s,lead``.
    """
    trail = other_side(lead_side)
    s_l, t_l, s_t, t_t = (
        np.asarray(v, dtype=np.float64)
        for v in (theta_shank_lead_rad, theta_thigh_lead_rad, theta_shank_trail_rad, theta_thigh_trail_rad)
    )
    out = (
        lengths.thigh_m(trail) * np.cos(t_t)
        + lengths.shank_m(trail) * np.cos(s_t)
        - lengths.thigh_m(lead_side) * np.cos(t_l)
        - lengths.shank_m(lead_side) * np.cos(s_l)
    )
    return np.asarray(out, dtype=np.float64)


@dataclass(frozen=True)
class FootModel:
    """Foot pitch at a heel strike, for the heel correction (ankle-to-ankle → heel-to-heel).

    The pitch β of a foot (toes up > 0) is its shank tilt θ_s plus the ankle angle (dorsiflexion > 0; 0 when
    the foot is perpendicular to the shank). Shank/thigh sensors do not measure the ankle, so:

    Parameters
    ----------
    lead_ankle_angle_rad : float
        Nominal ankle angle of the *leading* foot at its heel strike. The ankle is close to neutral at
        initial contact (Winter 2009; Perry & Burnfield 2010: about 0°, slightly dorsiflexed in a heel-first
        landing), so the foot lands pitched toes-up by about its shank tilt. Default 0.1 rad (≈ 6°).
    trail_ankle_angle_rad : float
        Nominal ankle angle of the *trailing* foot at the contralateral heel strike (≈ 50 % of its gait
        cycle, terminal stance / pre-swing): the heel has lifted and the foot rolls about the MTP joints with
        the ankle near its peak dorsiflexion (≈ 10–20° relative to a foot perpendicular to the shank).
        Default 0.25 rad (≈ 14°). Used when ``trail_pitch="nominal"`` (or as the fallback).
    trail_pitch : {"height", "nominal"}
        ``"height"`` (default, needs both thighs): both feet are on the (level) floor at a heel strike, so the
        leg geometry's vertical ankle-to-ankle difference (paper eq. 32) fixes how far the trailing heel has
        lifted; the trailing pitch is solved from it (:func:`trailing_pitch_from_height_rad`).
        ``"nominal"``: ``θ_s,trail + trail_ankle_angle_rad``.
    trail_height_std_m, trail_pitch_std_rad : float
        ``trail_pitch="height"``: how far the ankle height implied by the leg geometry is trusted (the foot
        dimensions entered for the patient, good to a cm or two, and the tilts' ankle-height difference) and
        how far the nominal pitch ``θ_s,trail + trail_ankle_angle_rad`` is (ankle angles at terminal stance
        vary from person to person and with speed). The pitch is the most probable under both
        (:func:`trailing_pitch_rad`). When the heel has lifted far, the ankle height barely changes with the
        pitch (the foot nears upright over its ball) and the exact inversion turns a 2 cm error in the
        entered ankle-to-MTP length into a pitch 15° off and steps 3 cm long (simulated fast walking); the
        nominal pitch then weighs in. ``trail_height_std_m = 0``: the exact inversion.
    reference : {"print", "heel"}
        ``"print"`` (default): the heel *print* (where the heel stood on the floor, as a walkway sees it; a
        foot on its ball left its heel print one heel-to-MTP length behind the MTP joints).
        ``"heel"``: the heel's instantaneous position (``ankle + R(β)·(−d, −h)``) even when lifted.
    """

    lead_ankle_angle_rad: float = 0.1
    trail_ankle_angle_rad: float = 0.25
    trail_pitch: Literal["height", "nominal"] = "height"
    trail_height_std_m: float = 0.01
    trail_pitch_std_rad: float = math.radians(15.0)
    reference: Literal["print", "heel"] = "print"

    def __post_init__(self) -> None:
        for name in ("lead_ankle_angle_rad", "trail_ankle_angle_rad"):
            value = float(getattr(self, name))
            if not (math.isfinite(value) and abs(value) <= math.radians(45.0)):
                raise ConfigurationError(f"FootModel.{name}: expected |angle| <= 45°, got {value!r} rad")
        if not (math.isfinite(self.trail_height_std_m) and self.trail_height_std_m >= 0.0):
            raise ConfigurationError(
                f"FootModel.trail_height_std_m: expected a finite value >= 0, got {self.trail_height_std_m!r}"
            )
        if not (math.isfinite(self.trail_pitch_std_rad) and self.trail_pitch_std_rad > 0.0):
            raise ConfigurationError(
                f"FootModel.trail_pitch_std_rad: expected a finite value > 0, got {self.trail_pitch_std_rad!r}"
            )
        if self.reference not in ("print", "heel"):
            raise ConfigurationError(
                f"FootModel.reference: expected 'print' or 'heel', got {self.reference!r}"
            )
        if self.trail_pitch not in ("height", "nominal"):
            raise ConfigurationError(
                f"FootModel.trail_pitch: expected 'height' or 'nominal', got {self.trail_pitch!r}"
            )


def ankle_height_above_floor_m(foot_pitch_rad: ArrayLike, lengths: SegmentLengths) -> FloatArray:
    """Height of the ankle joint above the floor for a foot on the floor pitched β, m.

    β ≥ 0 (on the heel): ``d sin β + h cos β``; β < 0 (on the ball): ``−a sin β + h cos β``.
    """
    beta = np.asarray(foot_pitch_rad, dtype=np.float64)
    d, h, a = lengths.heel_behind_ankle_m, lengths.ankle_height_m, lengths.ankle_to_mtp_m
    out = np.where(beta >= 0.0, d * np.sin(beta), -a * np.sin(beta)) + h * np.cos(beta)
    return np.asarray(out, dtype=np.float64)


def trailing_pitch_from_height_rad(ankle_height_m: ArrayLike, lengths: SegmentLengths) -> FloatArray:
    """Pitch of a foot on its ball whose ankle is ``ankle_height_m`` above the floor (heel lifted), rad.

    Inverts ``y = −a sin β + h cos β = R cos(β + γ)`` with ``R = √(a² + h²)``, ``γ = atan2(a, h)``:
    ``β = arccos(y / R) − γ``, clipped to ``[−γ, 0]`` (an ankle lower than with the foot flat gives 0).

    Parameters
    ----------
    ankle_height_m : array_like
        Ankle height above the floor, m.
    lengths : SegmentLengths

    Returns
    -------
    float64 array, rad (≤ 0)
    """
    y = np.asarray(ankle_height_m, dtype=np.float64)
    a, h = lengths.ankle_to_mtp_m, lengths.ankle_height_m
    R, gamma = math.hypot(a, h), math.atan2(a, h)
    beta = np.arccos(np.clip(y / R, -1.0, 1.0)) - gamma
    return np.asarray(np.clip(beta, -gamma, 0.0), dtype=np.float64)


TRAILING_PITCH_GRID = 33
"""Coarse candidate pitches of :func:`trailing_pitch_rad` over ``[−γ, 0]`` (about 2° apart), refined by
Newton steps."""
TRAILING_PITCH_REFINE = 6
"""Newton steps after the coarse grid (each with a halving line search)."""


def trailing_pitch_rad(
    ankle_height_m: ArrayLike,
    nominal_pitch_rad: ArrayLike,
    lengths: SegmentLengths,
    height_std_m: float,
    pitch_std_rad: float,
) -> FloatArray:
    """Pitch of a foot on its ball from its ankle height and a nominal pitch, each with its uncertainty, rad.

    The β in ``[−γ, 0]`` (:func:`trailing_pitch_from_height_rad`) minimising
    ``((y(β) − y) / σ_y)² + ((β − β_nom) / σ_β)²`` with ``y(β) = −a sin β + h cos β = R cos(β + γ)``
    (:func:`ankle_height_above_floor_m`): the exact inversion where the height pins the pitch down, drawn
    towards the nominal pitch where it does not (near ``−γ``, ``dy/dβ → 0``). The best of a coarse grid,
    then Newton steps. ``σ_y = 0``: the exact inversion.

    Parameters
    ----------
    ankle_height_m, nominal_pitch_rad : array_like
        Ankle height above the floor (m) and the nominal pitch (rad), broadcast together.
    lengths : SegmentLengths
    height_std_m : float
        σ_y, m (≥ 0).
    pitch_std_rad : float
        σ_β, rad (> 0).

    Returns
    -------
    float64 array (broadcast shape), rad (≤ 0)
    """
    y, nominal = np.broadcast_arrays(
        np.asarray(ankle_height_m, dtype=np.float64), np.asarray(nominal_pitch_rad, dtype=np.float64)
    )
    if height_std_m <= 0.0:
        return trailing_pitch_from_height_rad(y, lengths)
    a, h = lengths.ankle_to_mtp_m, lengths.ankle_height_m
    R, gamma = math.hypot(a, h), math.atan2(a, h)
    wy, wb = 1.0 / height_std_m**2, 1.0 / pitch_std_rad**2

    def objective(b: FloatArray, y_: FloatArray, nominal_: FloatArray) -> FloatArray:
        return np.asarray(wy * (R * np.cos(b + gamma) - y_) ** 2 + wb * (b - nominal_) ** 2)

    grid = np.linspace(-gamma, 0.0, TRAILING_PITCH_GRID)
    beta = grid[np.argmin(objective(grid, y[..., None], nominal[..., None]), axis=-1)]
    cost = objective(beta, y, nominal)
    for _ in range(TRAILING_PITCH_REFINE):  # Newton (Gauss–Newton where not convex), steps that lower it kept
        height = R * np.cos(beta + gamma)
        dy = -R * np.sin(beta + gamma)  # dy/dβ; d²y/dβ² = −height
        grad = wy * (height - y) * dy + wb * (beta - nominal)
        curv = wy * (dy * dy - (height - y) * height) + wb
        curv = np.where(curv > 0.0, curv, wy * dy * dy + wb)
        step = grad / curv
        for scale in (1.0, 0.5, 0.25):
            trial = np.clip(beta - scale * step, -gamma, 0.0)
            trial_cost = objective(trial, y, nominal)
            better = trial_cost < cost
            beta, cost = np.where(better, trial, beta), np.where(better, trial_cost, cost)
            step = np.where(better, 0.0, step)
    beta = np.where(np.isfinite(y) & np.isfinite(nominal), beta, np.nan)  # no data: no pitch
    return np.asarray(beta, dtype=np.float64)


def heel_forward_of_ankle_m(
    foot_pitch_rad: ArrayLike, lengths: SegmentLengths, reference: Literal["print", "heel"] = "print"
) -> FloatArray:
    """Forward position of the heel (print) relative to the ankle joint centre, for a foot pitched β.

    ``"heel"``: ``−d cos β + h sin β`` (the X of ``R(β)·(−d, −h)``). ``"print"``: the same for β ≥ 0 (foot
    on its heel); for β < 0 (foot on its ball, pivoting about the MTP joints ``a`` ahead of the ankle)
    ``a cos β + h sin β − (a + d)``.

    Parameters
    ----------
    foot_pitch_rad : array_like
        Foot pitch β (toes up > 0), rad.
    lengths : SegmentLengths
        Supplies ``d = heel_behind_ankle_m``, ``h = ankle_height_m``, ``a = ankle_to_mtp_m``.
    reference : {"print", "heel"}

    Returns
    -------
    float64 array (shape of ``foot_pitch_rad``), m (negative: the heel is behind the ankle)
    """
    beta = np.asarray(foot_pitch_rad, dtype=np.float64)
    d, h, a = lengths.heel_behind_ankle_m, lengths.ankle_height_m, lengths.ankle_to_mtp_m
    heel = -d * np.cos(beta) + h * np.sin(beta)
    if reference == "heel":
        return np.asarray(heel, dtype=np.float64)
    on_ball = a * np.cos(beta) + h * np.sin(beta) - (a + d)
    return np.asarray(np.where(beta >= 0.0, heel, on_ball), dtype=np.float64)


def heel_correction_m(
    theta_shank_lead_rad: ArrayLike,
    theta_shank_trail_rad: ArrayLike,
    lengths: SegmentLengths,
    foot: FootModel | None = None,
    *,
    ankle_height_difference_m: ArrayLike | None = None,
) -> FloatArray:
    """Heel-to-heel minus ankle-to-ankle distance at a heel strike (add it to :func:`ankle_to_ankle_m`).

    The leading foot is pitched ``β_lead = θ_s,lead + lead_ankle_angle_rad``. The trailing foot is pitched
    ``θ_s,trail + trail_ankle_angle_rad`` (``trail_pitch="nominal"`` or no height difference given), or —
    ``trail_pitch="height"`` with ``ankle_height_difference_m`` — by the pitch that puts its ankle at the
    height the leg geometry implies, ``height(β_lead) − Δy`` above the floor, weighed against the nominal
    one (:func:`trailing_pitch_rad`). The correction is the
    difference of the two heel offsets (:func:`heel_forward_of_ankle_m`). Two flat feet give 0.

    Parameters
    ----------
    theta_shank_lead_rad, theta_shank_trail_rad : array_like
        Shank tilts at the heel strike, rad.
    lengths : SegmentLengths
    foot : FootModel, optional
    ankle_height_difference_m : array_like, optional
        Leading ankle height minus trailing ankle height (:func:`ankle_height_difference_m`), m.

    Returns
    -------
    float64 array (broadcast shape), m
    """
    foot = FootModel() if foot is None else foot
    beta_lead = np.asarray(theta_shank_lead_rad, dtype=np.float64) + foot.lead_ankle_angle_rad
    beta_trail = np.asarray(theta_shank_trail_rad, dtype=np.float64) + foot.trail_ankle_angle_rad
    if foot.trail_pitch == "height" and ankle_height_difference_m is not None:
        dy = np.asarray(ankle_height_difference_m, dtype=np.float64)
        beta_trail = trailing_pitch_rad(
            ankle_height_above_floor_m(beta_lead, lengths) - dy,
            beta_trail,
            lengths,
            foot.trail_height_std_m,
            foot.trail_pitch_std_rad,
        )
    lead = heel_forward_of_ankle_m(beta_lead, lengths, foot.reference)
    trail = heel_forward_of_ankle_m(beta_trail, lengths, foot.reference)
    return np.asarray(lead - trail, dtype=np.float64)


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
    """Height of each hip joint above the mean of the two when both feet stand on the floor, m.

    Legs of unequal length tilt the pelvis sideways (a leg-length discrepancy shows as pelvic obliquity in
    standing): the longer leg's hip sits higher by the difference of ``thigh + shank``. Equal legs give 0.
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

    Returns
    -------
    tuple of StepLength
        One per heel strike, with ``length_m`` (heel-to-heel) and ``ankle_length_m``; structural flags only
        (call :func:`flag_steps` for the quality flags).
    """
    theta, n = _tilts(tilt_rad, ("left_shank", "right_shank", "left_thigh", "right_thigh"))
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
        dy = ankle_height_difference_m(s_l, t_l, s_t, t_t, lengths, lead) + (hip[lead] - hip[trail])
        ankle[sel] = a
        heel[sel] = a + heel_correction_m(s_l, s_t, lengths, foot, ankle_height_difference_m=dy)
    out: list[StepLength] = []
    for step, a_m, h_m in zip(steps, ankle.tolist(), heel.tolist(), strict=True):
        if bw.get((step.side, step.heel_strike_idx), False):
            out.append(step.with_lengths(-h_m, -a_m, flags=("backward",)))
        else:
            out.append(step.with_lengths(h_m, a_m))
    return tuple(out)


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
        strikes are found within a few ms, toe-offs (which the swing models need) much less precisely
        (measured on the simulated suite: the 3-sensor step error 4.7 % → 4.0 %).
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
        full, heel_strikes_idx, sample_rate_hz, lengths, foot=foot, backward=backward, max_step_s=max_step_s
    )
    return steps, location(missing_side, "thigh"), predicted


def fuse_step_lengths(
    geometry: Sequence[StepLength], integrated: Sequence[StepLength], weight: float = 0.5
) -> tuple[StepLength, ...]:
    """The 3-sensor configuration's steps: the geometry's, averaged with the shanks' double integration.

    Two estimates of the same step whose errors come from different places — the geometry's from the
    predicted thigh (the symmetry assumption), the integration's from the strides and their left/right
    split — so their mean is better than either (measured on the simulated suite, three draws, 2026-12-22:
    the 3-sensor step error 2.90 / 2.73 / 3.04 % → 2.46 / 2.25 / 2.52 %, and 2.52 / 2.30 / 2.62 % with
    ``weight`` 0.3, 2.55 / 2.39 / 2.54 % with 0.7). A step is fused when both estimates are finite and in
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
    """
    back = {(st.side, st.heel_strike_idx) for st in geometry if "backward" in st.flags}
    return tuple(
        st.with_lengths(-st.length_m, flags=("backward",)) if (st.side, st.heel_strike_idx) in back else st
        for st in integrated
    )


# ------------------------------------------------------------------------- 2 sensors: integration


def inertial_acceleration_mps2(
    acc_mps2: FloatArray, phi_rad: FloatArray, bias_acc_mps2: FloatArray | None = None
) -> FloatArray:
    """Acceleration of the sensor in the inertial sagittal frame (paper eqs. 29–30), gravity removed.

    ``a = R(φ)·(f − b) − (0, G)`` with ``f`` the sagittal specific force ``(acc_x, acc_y)``.

    Parameters
    ----------
    acc_mps2 : (n, 2) or (n, 3) float64
        Specific force in the sagittal sensor frame (only x and y are used), m/s².
    phi_rad : (n,) float64
        Sensor orientation φ = θ + ψ, rad.
    bias_acc_mps2 : (n, 2) or (2,) float64, optional
        Accelerometer biases (b_ax, b_ay) to remove; NaN entries count as 0.

    Returns
    -------
    (n, 2) float64
        (a_X forward, a_Y up), m/s².
    """
    f = np.asarray(acc_mps2, dtype=np.float64)[:, :2]
    phi = np.asarray(phi_rad, dtype=np.float64)
    if phi.shape != (f.shape[0],):
        raise SignalError(f"phi_rad: expected shape ({f.shape[0]},), got {phi.shape}")
    if bias_acc_mps2 is not None:
        f = f - np.nan_to_num(np.asarray(bias_acc_mps2, dtype=np.float64), nan=0.0)
    c, s = np.cos(phi), np.sin(phi)
    a_x = c * f[:, 0] - s * f[:, 1]
    a_y = s * f[:, 0] + c * f[:, 1] - G_MPS2
    return np.column_stack([a_x, a_y])


IntegrationMethod = Literal["paper", "zupt"]


def integrate_displacement_m(
    acc_mps2: FloatArray,
    sample_rate_hz: float,
    method: IntegrationMethod = "zupt",
    *,
    initial_velocity_mps: float = 0.0,
    final_velocity_mps: float = 0.0,
) -> tuple[float, FloatArray]:
    """Double-integrate one window of acceleration (trapezoidal rule) to a displacement.

    Parameters
    ----------
    acc_mps2 : (m,) float64
        Acceleration along one inertial axis over the window, first to last sample inclusive, m/s².
    sample_rate_hz : float
    method : {"paper", "zupt"}
        ``"paper"``: velocity starts at ``initial_velocity_mps`` (0: the paper's zero initial velocity) and is
        integrated freely. ``"zupt"``: additionally, the velocity's drift is removed linearly over the window
        so that it ends at ``final_velocity_mps`` (zero-velocity update at both ends); this removes a
        constant acceleration bias exactly.
    initial_velocity_mps, final_velocity_mps : float
        Boundary velocities, m/s.

    Returns
    -------
    displacement_m : float
        Position at the last sample minus position at the first, m.
    velocity_mps : (m,) float64
        The (corrected) velocity over the window, m/s.
    """
    a = np.asarray(acc_mps2, dtype=np.float64)
    if a.ndim != 1 or a.shape[0] < 2:
        raise SignalError(f"acc_mps2: expected at least 2 samples in a 1-D window, got shape {a.shape}")
    dt = 1.0 / sample_rate_hz
    v = np.concatenate([[0.0], np.cumsum(0.5 * (a[1:] + a[:-1]) * dt)]) + initial_velocity_mps
    if method == "zupt":
        ramp = np.linspace(0.0, 1.0, a.shape[0])
        v = v - (v[-1] - final_velocity_mps) * ramp
    elif method != "paper":
        raise ConfigurationError(f"integration method: expected 'paper' or 'zupt', got {method!r}")
    x = float(np.sum(0.5 * (v[1:] + v[:-1]) * dt))
    return x, v


@dataclass(frozen=True)
class IntegrationConfig:
    """Configuration of the 2-sensor (integration) step length.

    Parameters
    ----------
    method : {"paper", "zupt"}
        The older windows only (not ``"ankle"``), see :func:`integrate_displacement_m`. ``"paper"``
        (default): integrate from the known initial velocity, end free. ``"zupt"``: also force the velocity
        at the end of the window (removes a constant residual accelerometer bias exactly, but spreads the
        velocity error of a heel-strike transient over the whole window).
    window : {"ankle", "flat_to_flat", "flat_to_strike", "strike_to_strike"}
        ``"ankle"`` (default): each foot's stride runs from the foot-flat interval after one of its heel
        strikes (:func:`foot_flat_intervals`; at a bout start the end of standing) to the one after the next,
        through the swing; its boundary condition is the physical one of a flat foot — the *ankle* is still,
        the sensor rotates about it (``v = Ω ρ``, ρ fitted per recording by :func:`fit_ankle_lever_m`) — and
        its displacement is the ankle's, which equals the heel print's (foot flat at both ends), wherever the
        sensor sits on the shank (:func:`ankle_strides_m`). Neither toe-offs nor the foot model enter.
        The older windows, all on the sensor: ``"strike_to_strike"`` (the paper): from the previous
        contralateral heel strike (the foot in terminal stance, heel lifted: its pitch is the nominal
        ``θ_s + trail_ankle_angle_rad``) to its own heel strike (pitch ``θ_s + lead_ankle_angle_rad``, and the
        foot is slapping down about its heel, so its velocity is not known). ``"flat_to_strike"``: start at the
        contralateral toe-off before the swing, when the foot is flat and its ankle still (the lever arm to
        the heel print and the sensor's velocity are then exact). ``"flat_to_flat"`` (default): also end at the
        contralateral toe-off after the heel strike, foot flat again (the default before ``"ankle"``; the
        detected toe-offs are −160 … +70 ms off, which put these windows in the wrong phase: 37.7 % MAE on
        the standard suite). Ends fall back towards ``"strike"`` where the toe-offs are unknown; a standing
        period counts as foot flat.
    boundary_velocity : {"pivot", "zero"}
        Velocity of the shank *sensor* at the window ends. ``"zero"``: the paper's assumption. ``"pivot"``
        (default): the sensor moves with the shank's rotation about the still ankle (foot flat:
        ``v_X = −θ̇·r·cos θ``, exact) or, at a heel strike, about the heel with the ankle locked
        (``v_X = −θ̇·(r cos θ + d sin β + h cos β)``, an underestimate while the foot slaps down); θ̇ from
        the de-biased gyro.
    smoothness : float
        Weight of the prior ``s_k ≈ s_{k−2}`` relative to the stride equations (see
        :func:`solve_alternating_steps`).
    symmetry : float
        Weight of the weak prior ``s_k ≈ s_{k−1}``; decides the left/right split only when nothing else does.
    constant_asymmetry : float
        Weight of the prior that an anchored bout's left/right difference is constant (``s_k − s_{k−1}`` of
        alternating sign about the bout's own mean difference, an unknown; see
        :func:`solve_alternating_steps`); 0: the ``symmetry`` prior instead.
    anchor_weight : float
        Weight of the standing-start anchor equation.
    max_first_step_s : float
        Longest window from the end of standing to a bout's first heel strike, s.
    max_step_s : float
        See :func:`step_windows`.
    lever : {"fit", "given"}
        ``"ankle"`` window: the ankle → sensor vector ρ fitted from the foot-flat phases (default; falls back
        to ``"given"`` when the fit is implausible: shorter than 3 cm or longer than 70 cm, or fewer than 4
        intervals) or the given ``sensor_to_ankle_m`` along the shank's axis.
    flat_fractions : (float, float)
        Foot-flat interval after a heel strike, as fractions of the stride time (:func:`foot_flat_intervals`).
    standing_interval_s : float
        At most this much of the standing before a bout is used as the first foot's still interval, s.
    end_anchor : bool
        A bout that ends in standing closes with the feet side by side: its last step is anchored at 0 like
        the first one at its standing start (:func:`solve_alternating_steps`).
    strike_reset : bool
        Allow a velocity jump J at the heel strike (fitted with the other unknowns, prior J ≈ 0): the
        impact transient is not trusted to integrate to the shank's true velocity change (real sensors clip
        there, and soft tissue rings).
    strike_jump_prior : float
        Weight of the prior J ≈ 0, relative to one sample's ankle-velocity equation.
    """

    method: IntegrationMethod = "paper"
    window: Literal["ankle", "flat_to_flat", "flat_to_strike", "strike_to_strike"] = "ankle"
    boundary_velocity: Literal["pivot", "zero"] = "pivot"
    lever: Literal["fit", "given"] = "fit"
    flat_fractions: tuple[float, float] = (0.12, 0.26)
    standing_interval_s: float = 0.3
    end_anchor: bool = True
    strike_reset: bool = True
    strike_jump_prior: float = 1.0
    smoothness: float = 0.2
    symmetry: float = 0.02
    constant_asymmetry: float = 0.2
    anchor_weight: float = 3.0
    max_first_step_s: float = 2.5
    max_step_s: float = 2.5

    def __post_init__(self) -> None:
        if self.method not in ("zupt", "paper"):
            raise ConfigurationError(f"method: expected 'zupt' or 'paper', got {self.method!r}")
        if self.window not in ("ankle", "flat_to_flat", "flat_to_strike", "strike_to_strike"):
            raise ConfigurationError(
                "window: expected 'ankle', 'flat_to_flat', 'flat_to_strike' or 'strike_to_strike', "
                f"got {self.window!r}"
            )
        if self.lever not in ("fit", "given"):
            raise ConfigurationError(f"lever: expected 'fit' or 'given', got {self.lever!r}")
        a, b = self.flat_fractions
        if not (0.0 <= a < b <= 0.6):
            raise ConfigurationError(
                f"flat_fractions: expected 0 <= a < b <= 0.6 (of the stride time), got {self.flat_fractions!r}"
            )
        if not (math.isfinite(self.standing_interval_s) and self.standing_interval_s > 0.0):
            raise ConfigurationError(f"standing_interval_s: expected > 0, got {self.standing_interval_s!r}")
        if self.boundary_velocity not in ("zero", "pivot"):
            raise ConfigurationError(
                f"boundary_velocity: expected 'zero' or 'pivot', got {self.boundary_velocity!r}"
            )
        for name in (
            "smoothness",
            "symmetry",
            "constant_asymmetry",
            "anchor_weight",
            "max_first_step_s",
            "max_step_s",
            "strike_jump_prior",
        ):
            value = float(getattr(self, name))
            if not (math.isfinite(value) and value >= 0.0):
                raise ConfigurationError(
                    f"IntegrationConfig.{name}: expected a finite value >= 0, got {value}"
                )
        if self.symmetry <= 0.0:
            raise ConfigurationError("IntegrationConfig.symmetry must be > 0 (it keeps the solve well posed)")


@dataclass(frozen=True)
class _BandedRows:
    """Least-squares equations ``ca·s[ia] + cb·s[ib] = rhs`` with ``ia − ib ∈ {0, 1, 2}``."""

    ia: IntArray
    ca: FloatArray
    ib: IntArray
    cb: FloatArray
    rhs: FloatArray
    m: int

    def solve(self, weight: FloatArray, border: tuple[FloatArray, float] | None = None) -> FloatArray:
        """The weighted least-squares solution; with ``border = (c, d)`` the system is extended by one
        unknown a coupled to every row of the normal equations, ``[[N, c], [cᵀ, d]] [s; a] = [g; 0]``
        (solved by its Schur complement; returns ``s`` and then ``a``, m + 1 values)."""
        from scipy.linalg import solveh_banded

        w2 = weight * weight
        ab = np.zeros((3, self.m))  # upper banded form: ab[2 + i − j, j] = N[i, j]
        g = np.zeros(self.m)
        np.add.at(ab[2], self.ia, w2 * self.ca * self.ca)
        np.add.at(ab[2], self.ib, w2 * self.cb * self.cb)
        off = self.ia - self.ib
        for lag in (1, 2):
            sel = off == lag
            np.add.at(ab[2 - lag], self.ia[sel], (w2 * self.ca * self.cb)[sel])
        same = off == 0  # a single unknown stored twice (cb = 0): nothing off the diagonal
        np.add.at(ab[2], self.ia[same], 2.0 * (w2 * self.ca * self.cb)[same])
        np.add.at(g, self.ia, w2 * self.ca * self.rhs)
        np.add.at(g, self.ib, w2 * self.cb * self.rhs)
        ab[2] += 1e-12 * max(1.0, float(ab[2].max()))
        if border is None:
            return np.asarray(solveh_banded(ab, g), dtype=np.float64)
        c, d = border
        both = solveh_banded(ab, np.column_stack([g, c]))  # N⁻¹ g, N⁻¹ c
        a = -float(c @ both[:, 0]) / (d - float(c @ both[:, 1]))
        return np.asarray(np.append(both[:, 0] - a * both[:, 1], a), dtype=np.float64)


def solve_alternating_steps(
    strides_m: ArrayLike,
    *,
    anchor_m: float | None = None,
    stride_weights: ArrayLike | None = None,
    smoothness: float = 0.2,
    symmetry: float = 0.02,
    anchor_weight: float = 3.0,
    end_anchor_m: float | None = None,
    constant_asymmetry: float = 0.0,
) -> FloatArray:
    """Steps ``s_0 … s_N`` of one bout from the strides of alternating feet (regularised least squares).

    Each foot's stride (its heel print's displacement) spans two steps: ``D_k = s_k + s_{k−1}`` for k ≥ 1.
    The strides alone leave the alternating mode ``s_k + (−1)^k e`` undetermined (a left/right split);
    it is fixed by a standing start, where both feet stand side by side so that the first swinging foot's
    displacement *is* the first step (``s_0 = D_0 = anchor_m``). Minimised::

        anchor_weight² (s_0 − D_0)² + Σ_k w_k² (s_k + s_{k−1} − D_k)²
        + smoothness² Σ_k (s_k − s_{k−2})² + symmetry² Σ_k (s_k − s_{k−1})²

    The smoothness prior (a foot's step resembles its previous one) stops stride errors from accumulating
    in the alternating mode along the bout; it is not applied to the bout's first (gait initiation) and
    last (possibly closing) steps, which differ from the others by nature. The weak symmetry prior decides
    the split when there is no anchor.

    With an anchor and ``constant_asymmetry`` > 0, the symmetry prior of the bout's inner steps is replaced
    by ``constant_asymmetry² Σ_k (s_k − s_{k−1} − (−1)^k a)²`` with ``a`` a free unknown (a weak prior
    ``a ≈ 0`` of weight ``ASYMMETRY_PRIOR`` keeps it defined): the left/right difference is the bout's own,
    held constant, instead of pulled towards zero. Each stride's error then splits between its two steps
    instead of carrying on into the split of every later step (the alternating mode is a random walk of
    the stride errors, pinned by the anchors only). On the simulated suite (three draws, 2026-12-22) the
    2-sensor step error fell from 3.6 / 3.9 / 3.8 % to 3.0 / 3.0 / 2.8 %, the per-foot standard deviation
    of the steps from 1.36–1.40× the truth's to 0.94–1.00×, and the asymmetric sessions keep their
    left/right differences (+14.3 cm → +14.0; a symmetry prior of the same weight gave +4.1).

    Parameters
    ----------
    strides_m : (N+1,) float64
        ``D_k`` for k = 0 … N; ``D_0`` is ignored (use ``anchor_m``).
    anchor_m : float, optional
        First step from a standing start; None when the bout did not start from standing.
    stride_weights : (N+1,) float64, optional
        ``w_k`` (0 drops an unreliable stride, e.g. in a turn); default 1.
    smoothness, symmetry, anchor_weight : float
    end_anchor_m : float, optional
        Last step of a bout that closes in standing (≈ 0: the feet side by side).
    constant_asymmetry : float
        See above; 0 (default here; ``IntegrationConfig`` sets it): the symmetry prior throughout.

    Returns
    -------
    (N+1,) float64
        Step lengths, m.
    """
    d = np.asarray(strides_m, dtype=np.float64)
    m = d.shape[0]
    if m == 0:
        return np.zeros(0)
    w = np.ones(m) if stride_weights is None else np.asarray(stride_weights, dtype=np.float64)
    w = np.where(np.isfinite(d), w, 0.0)
    d = np.nan_to_num(d, nan=0.0)
    # Every equation has one or two unknowns k and k−1 or k−2: the normal equations are banded (width 2)
    # and solved in O(m) (a 1-hour bout has thousands of steps).
    ia: list[int] = []
    ca: list[float] = []
    ib: list[int] = []
    cb: list[float] = []
    rhs: list[float] = []
    wt: list[float] = []

    def add(coefs: dict[int, float], value: float, weight: float) -> None:
        if weight <= 0.0:
            return
        (i0, c0), *rest = sorted(coefs.items(), reverse=True)
        ia.append(i0)
        ca.append(c0)
        ib.append(rest[0][0] if rest else i0)
        cb.append(rest[0][1] if rest else 0.0)
        rhs.append(value)
        wt.append(weight)

    anchored = False
    if anchor_m is not None and math.isfinite(anchor_m):
        add({0: 1.0}, anchor_m, anchor_weight)
        anchored = True
    if end_anchor_m is not None and math.isfinite(end_anchor_m) and m >= 2:
        add({m - 1: 1.0}, end_anchor_m, anchor_weight)
        anchored = True
    free = anchored and constant_asymmetry > 0.0 and m >= 4
    # the free asymmetry a: its column of the normal equations (c) and diagonal (d), from the rows below
    c_col = np.zeros(m)
    d_aa = ASYMMETRY_PRIOR**2
    for k in range(1, m):
        add({k: 1.0, k - 1: 1.0}, float(d[k]), float(w[k]))
        if free and 2 <= k <= m - 2:
            # s_k − s_{k−1} − σ_k a = 0, σ_k = (−1)^k: the a-part goes to the border
            sigma = 1.0 if k % 2 == 0 else -1.0
            add({k: 1.0, k - 1: -1.0}, 0.0, constant_asymmetry)
            w2 = constant_asymmetry**2
            c_col[k] -= w2 * sigma
            c_col[k - 1] += w2 * sigma
            d_aa += w2
        else:
            add({k: 1.0, k - 1: -1.0}, 0.0, symmetry)
        if 3 <= k <= m - 2:  # not across the bout's first (initiation) or last (closing) step
            add({k: 1.0, k - 2: -1.0}, 0.0, smoothness)
    if not wt or (m == 1 and (anchor_m is None or not math.isfinite(anchor_m))):
        return np.full(m, math.nan)
    rows = _BandedRows(np.asarray(ia), np.asarray(ca), np.asarray(ib), np.asarray(cb), np.asarray(rhs), m)
    if free:
        return np.asarray(rows.solve(np.asarray(wt), (c_col, d_aa))[:m], dtype=np.float64)
    return np.asarray(rows.solve(np.asarray(wt)), dtype=np.float64)


ASYMMETRY_PRIOR = 1e-3
"""Weight of the prior a ≈ 0 on a bout's free left/right difference (:func:`solve_alternating_steps`): only
keeps the system defined; 1 m of asymmetry costs as much as 1 mm of stride misfit."""


def foot_flat_intervals(
    heel_strikes_idx: ArrayLike,
    n_samples: int,
    sample_rate_hz: float,
    fractions: tuple[float, float] = (0.12, 0.26),
    max_stride_s: float = 5.0,
) -> IntArray:
    """The foot-flat interval after each heel strike of one foot: ``[HS + a·T, HS + b·T]``.

    From loading response to heel-off (about 8 % … 30–50 % of the gait cycle, the later in slow and
    shuffling gait; Perry & Burnfield 2010) the foot lies flat and its ankle is still: the shank rotates
    about the stationary ankle. ``(a, b)`` is a conservative sub-interval of it; ``T`` is the foot's stride
    time (to its next heel strike, else its previous stride's, else the median).

    Parameters
    ----------
    heel_strikes_idx : (k,) int
        Sorted heel strikes of one foot.
    n_samples : int
    sample_rate_hz : float
    fractions : (float, float)
        ``(a, b)``, fractions of the stride time after the heel strike.
    max_stride_s : float
        Longer intervals between heel strikes are not strides (a pause).

    Returns
    -------
    (k, 2) int64
        First and last sample of each interval (inclusive); ``(-1, -1)`` where it does not fit the recording.
    """
    hs = np.asarray(heel_strikes_idx, dtype=np.int64)
    out = np.full((hs.shape[0], 2), -1, dtype=np.int64)
    if hs.size == 0:
        return out
    d = np.diff(hs).astype(np.float64)
    ok = d <= max_stride_s * sample_rate_hz
    median = float(np.median(d[ok])) if ok.any() else 1.1 * sample_rate_hz
    nxt = np.full(hs.shape[0], math.nan)
    nxt[:-1] = np.where(ok, d, math.nan)
    prev = np.full(hs.shape[0], math.nan)
    prev[1:] = np.where(ok, d, math.nan)
    stride = np.where(np.isfinite(nxt), nxt, np.where(np.isfinite(prev), prev, median))
    a = hs + np.round(fractions[0] * stride).astype(np.int64)
    b = hs + np.round(fractions[1] * stride).astype(np.int64)
    fits = (b < n_samples) & (b - a >= 2)
    out[fits, 0] = a[fits]
    out[fits, 1] = b[fits]
    return out


def _rotation_terms(phi_rad: FloatArray, rate_radps: FloatArray) -> tuple[FloatArray, FloatArray]:
    """``Ω(t)`` and ``R(φ(t))`` as (n, 2, 2): the sensor's velocity relative to a fixed pivot is ``Ω ρ`` and
    its position ``R(φ) ρ`` (ρ: pivot → sensor in the sensor frame)."""
    c, s = np.cos(phi_rad), np.sin(phi_rad)
    rot = np.empty((phi_rad.shape[0], 2, 2))
    rot[:, 0, 0], rot[:, 0, 1], rot[:, 1, 0], rot[:, 1, 1] = c, -s, s, c
    omega = np.empty_like(rot)  # φ̇ · R(φ) · J, J = [[0, −1], [1, 0]]
    omega[:, 0, 0], omega[:, 0, 1] = -s * rate_radps, -c * rate_radps
    omega[:, 1, 0], omega[:, 1, 1] = c * rate_radps, -s * rate_radps
    return omega, rot


@dataclass(frozen=True)
class AnkleLeverFit:
    """The ankle → sensor vector of one shank sensor, fitted from its foot-flat phases.

    Parameters
    ----------
    rho_m : (2,) float64
        Ankle → sensor in the sagittal sensor frame (x, y), m; its length is the sensor's distance from the
        ankle (in the sagittal projection).
    residual_mps : float
        RMS of the remaining ankle velocity over the (weighted) foot-flat samples, m/s.
    intervals_used : int
        Foot-flat intervals with a substantial weight.
    """

    rho_m: FloatArray
    residual_mps: float
    intervals_used: int

    @property
    def distance_m(self) -> float:
        """Sensor-to-ankle distance, m."""
        return float(np.hypot(self.rho_m[0], self.rho_m[1]))


def fit_ankle_lever_m(
    acc_inertial_mps2: FloatArray,
    phi_rad: FloatArray,
    rate_radps: FloatArray,
    intervals_idx: IntArray,
    sample_rate_hz: float,
    *,
    iterations: int = 4,
) -> AnkleLeverFit | None:
    """Fit the ankle → sensor vector ρ from the foot-flat phases (the ankle is still there).

    During foot flat the shank rotates about the stationary ankle, so the sensor's velocity is
    ``v(t) = Ω(t) ρ = φ̇ R(φ) J ρ`` (ρ constant in the sensor frame). The measured velocity is the integrated
    inertial acceleration ``V(t)`` plus an unknown constant per interval; a per-interval linear trend also
    absorbs a slowly varying acceleration error (residual bias, tilt). Minimised over ρ::

        Σ_intervals w_j Σ_t∈j ‖P_j (V(t) − Ω(t) ρ)‖²      (P_j: removes a constant and a linear trend)

    so ρ is fixed by how the sensor's velocity *changes* with the shank's rate within foot flat (the
    tangential acceleration ``φ̈ ρ`` and the rotation of ``φ̇ ρ``), without differentiating the gyro. Cauchy
    weights per interval (iteratively reweighted) drop intervals where the foot was not flat (a stumble, a
    turn, a shuffle).

    Parameters
    ----------
    acc_inertial_mps2 : (n, 2) float64
        Sensor acceleration in the inertial sagittal frame, gravity removed, m/s².
    phi_rad : (n,) float64
        Sensor orientation φ, rad.
    rate_radps : (n,) float64
        Sagittal rate φ̇ (de-biased gyro), rad/s.
    intervals_idx : (k, 2) int
        Foot-flat intervals (first, last sample inclusive); rows with −1 are skipped.
    sample_rate_hz : float
    iterations : int
        Reweighting passes.

    Returns
    -------
    AnkleLeverFit or None
        None with fewer than 4 usable intervals.
    """
    iv = np.asarray(intervals_idx, dtype=np.int64).reshape(-1, 2)
    iv = iv[(iv[:, 0] >= 0) & (iv[:, 1] - iv[:, 0] >= 3)]
    if iv.shape[0] < 4:
        return None
    dt = 1.0 / sample_rate_hz
    vel = cumulative_integral(np.asarray(acc_inertial_mps2, dtype=np.float64), dt)
    omega, _ = _rotation_terms(
        np.asarray(phi_rad, dtype=np.float64), np.asarray(rate_radps, dtype=np.float64)
    )
    lens = iv[:, 1] - iv[:, 0] + 1
    group = np.repeat(np.arange(iv.shape[0]), lens)
    idx = np.repeat(iv[:, 0], lens) + (np.arange(int(lens.sum())) - np.repeat(np.cumsum(lens) - lens, lens))
    t = idx.astype(np.float64)
    k = iv.shape[0]

    def detrend(x: FloatArray) -> FloatArray:
        cnt = np.bincount(group, minlength=k).astype(np.float64)
        tc = t - (np.bincount(group, t, k) / cnt)[group]
        tt = np.bincount(group, tc * tc, k)
        xc = x - (np.bincount(group, x, k) / cnt)[group]
        slope = np.bincount(group, tc * xc, k) / np.maximum(tt, 1e-12)
        return np.asarray(xc - slope[group] * tc, dtype=np.float64)

    # Rows: x and y components of every interval sample; columns ρ_x, ρ_y.
    cols = np.stack(
        [np.concatenate([detrend(omega[idx, comp, j]) for comp in (0, 1)]) for j in (0, 1)], axis=1
    )
    rhs = np.concatenate([detrend(vel[idx, comp]) for comp in (0, 1)])
    rows_group = np.concatenate([group, group])
    w = np.ones(k)
    rho = np.zeros(2)
    res = rhs
    for _ in range(max(1, iterations)):
        sw = np.sqrt(w[rows_group])
        rho, *_ = np.linalg.lstsq(cols * sw[:, None], rhs * sw, rcond=None)
        res = rhs - cols @ rho
        per = np.sqrt(np.bincount(rows_group, res * res, k) / np.bincount(rows_group, minlength=k))
        scale = max(2.0 * float(np.median(per)), 1e-6)
        w = 1.0 / (1.0 + (per / scale) ** 2)
    used = int(np.sum(w > 0.5))
    rms = float(np.sqrt(np.sum(w[rows_group] * res * res) / np.sum(w[rows_group])))
    return AnkleLeverFit(np.asarray(rho, dtype=np.float64), rms, used)


@njit(cache=True, nogil=True, fastmath=True, error_model="numpy")
def _ankle_strides_kernel(
    vel: FloatArray,
    pos: FloatArray,
    pivot_v: FloatArray,
    lever_x: FloatArray,
    pairs: IntArray,
    strikes: IntArray,
    jump_prior: float,
    dt: float,
    out: FloatArray,
) -> None:
    """Per row of ``pairs``: least squares for (v0, c[, J]) over both still intervals, then the ankle's mean X
    over the second minus over the first (see :func:`ankle_strides_m`)."""
    n = vel.shape[0]
    for j in range(pairs.shape[0]):
        a0, a1, b0, b1 = pairs[j, 0], pairs[j, 1], pairs[j, 2], pairs[j, 3]
        if not (0 <= a0 <= a1 < b0 <= b1 < n):
            out[j] = np.nan
            continue
        hs = strikes[j]
        jump = a1 < hs < b0
        N = np.zeros((3, 3))
        r = np.zeros(3)
        for part in range(2):
            lo, hi = (a0, a1) if part == 0 else (b0, b1)
            for k in range(lo, hi + 1):
                tau = (k - a0) * dt
                y = pivot_v[k] - (vel[k] - vel[a0])
                x2 = 1.0 if (jump and k >= hs) else 0.0
                N[0, 0] += 1.0
                N[0, 1] += tau
                N[1, 1] += tau * tau
                N[0, 2] += x2
                N[1, 2] += tau * x2
                N[2, 2] += x2 * x2
                r[0] += y
                r[1] += tau * y
                r[2] += x2 * y
        N[1, 0], N[2, 0], N[2, 1] = N[0, 1], N[0, 2], N[1, 2]
        if jump:
            N[2, 2] += jump_prior * jump_prior
            sol = np.linalg.solve(N, r)
            v0, c, jmp = sol[0], sol[1], sol[2]
        else:
            det = N[0, 0] * N[1, 1] - N[0, 1] * N[0, 1]
            v0 = (r[0] * N[1, 1] - N[0, 1] * r[1]) / det
            c = (N[0, 0] * r[1] - N[0, 1] * r[0]) / det
            jmp = 0.0
        mean_x = np.zeros(2)
        for part in range(2):
            lo, hi = (a0, a1) if part == 0 else (b0, b1)
            acc = 0.0
            for k in range(lo, hi + 1):
                tk = (k - a0) * dt
                x = pos[k] - pos[a0] - vel[a0] * tk + v0 * tk + 0.5 * c * tk * tk - lever_x[k]
                if jump and k > hs:
                    x += jmp * (k - hs) * dt
                acc += x
            mean_x[part] = acc / (hi - lo + 1)
        out[j] = mean_x[1] - mean_x[0]


def ankle_strides_m(
    acc_inertial_mps2: FloatArray,
    phi_rad: FloatArray,
    rate_radps: FloatArray,
    rho_m: FloatArray,
    pairs_idx: IntArray,
    sample_rate_hz: float,
    strike_idx: ArrayLike | None = None,
    jump_prior: float = 0.0,
) -> FloatArray:
    """Forward displacement of the ankle between two still (foot-flat or standing) intervals of the same foot.

    The sensor's velocity is integrated from the first interval through the swing to the second; its two
    unknowns — the starting velocity and a constant acceleration error (residual bias, tilt) — are fixed by
    least squares so that the *ankle's* velocity ``v − Ω ρ`` is zero over both intervals (the physical
    boundary condition of a foot lying flat: rotation about the still ankle, not a still sensor). The ankle
    is the sensor minus ``R(φ) ρ``; its displacement is the difference of its mean position over the two
    intervals, i.e. the stride of the heel print (foot flat at both ends), wherever the sensor sits.

    Parameters
    ----------
    acc_inertial_mps2 : (n, 2) float64
        Inertial sagittal acceleration, gravity removed, m/s² (only the forward component is used).
    phi_rad, rate_radps : (n,) float64
        φ and φ̇ of the sensor.
    rho_m : (2,) float64
        Ankle → sensor in the sensor frame, m (:func:`fit_ankle_lever_m`).
    pairs_idx : (m, 4) int
        ``(a0, a1, b0, b1)``: the first interval ``[a0, a1]`` and the second ``[b0, b1]`` (inclusive).
    sample_rate_hz : float
    strike_idx : (m,) int, optional
        The heel strike between the two intervals of each row: the velocity may jump there by J (a third
        unknown; the impact transient is not trusted to integrate to the true velocity change).
    jump_prior : float
        Weight of the prior ``J ≈ 0`` relative to one sample's velocity equation (0: J free).

    Returns
    -------
    (m,) float64
        Ankle displacement along X, m (NaN for malformed rows).
    """
    dt = 1.0 / sample_rate_hz
    a = np.asarray(acc_inertial_mps2, dtype=np.float64)[:, 0]
    vel = cumulative_integral(a, dt)
    pos = cumulative_integral(vel, dt)
    omega, rot = _rotation_terms(
        np.asarray(phi_rad, dtype=np.float64), np.asarray(rate_radps, dtype=np.float64)
    )
    rho = np.asarray(rho_m, dtype=np.float64)
    pivot_v = omega[:, 0, :] @ rho  # sensor's X velocity about a still ankle
    lever_x = rot[:, 0, :] @ rho  # sensor − ankle along X
    pairs = np.asarray(pairs_idx, dtype=np.int64).reshape(-1, 4)
    strikes = None if strike_idx is None else np.asarray(strike_idx, dtype=np.int64).reshape(-1)
    out = np.full(pairs.shape[0], math.nan)
    _ankle_strides_kernel(
        np.ascontiguousarray(vel),
        np.ascontiguousarray(pos),
        np.ascontiguousarray(pivot_v),
        np.ascontiguousarray(lever_x),
        np.ascontiguousarray(pairs),
        np.full(pairs.shape[0], -1, dtype=np.int64) if strikes is None else np.ascontiguousarray(strikes),
        float(jump_prior),
        dt,
        out,
    )
    return out


def _standing_interval(stand: BoolArray, end: int, lookback: int, length: int) -> tuple[int, int] | None:
    """The last run of standing samples before ``end`` (within ``lookback``), at most ``length`` long."""
    lo = max(0, end - lookback)
    still = np.flatnonzero(stand[lo:end])
    if still.size == 0:
        return None
    last = lo + int(still[-1])
    first = last
    while first > max(lo, last - length + 1) and stand[first - 1]:
        first -= 1
    return (first, last) if last - first >= 2 else None


def _ankle_anchored_strides(
    steps: Sequence[StepLength],
    acc_xy: Mapping[Side, FloatArray],
    phi: Mapping[Side, FloatArray],
    rate: Mapping[Side, FloatArray],
    estimates: Mapping[Side, TiltEstimate],
    sensor_to_ankle_m: Mapping[Side, float],
    stand: BoolArray,
    bad: BoolArray,
    fs: float,
    cfg: IntegrationConfig,
    strides: FloatArray,
    anchored: BoolArray,
    weights: FloatArray,
) -> None:
    """Fill ``strides``/``anchored``/``weights`` for ``window="ankle"`` (see :class:`IntegrationConfig`)."""
    n = stand.shape[0]
    hs_by_side = {
        s: np.asarray([st.heel_strike_idx for st in steps if st.side == s], np.int64) for s in SIDES
    }
    flats: dict[Side, dict[int, tuple[int, int]]] = {}
    rho: dict[Side, FloatArray] = {}
    for s in SIDES:
        iv = foot_flat_intervals(hs_by_side[s], n, fs, cfg.flat_fractions, 2.0 * cfg.max_step_s)
        flats[s] = {int(h): (int(a), int(b)) for h, (a, b) in zip(hs_by_side[s], iv, strict=True) if a >= 0}
        psi = float(estimates[s].mounting_angle_rad)
        given = sensor_to_ankle_m[s] * np.array([math.sin(psi), math.cos(psi)])
        fit = fit_ankle_lever_m(acc_xy[s], phi[s], rate[s], iv, fs) if cfg.lever == "fit" else None
        plausible = fit is not None and 0.03 <= fit.distance_m <= 0.7 and fit.intervals_used >= 4
        rho[s] = fit.rho_m if plausible and fit is not None else given
    median_stride = {
        s: float(np.median(d))
        if (d := np.diff(hs_by_side[s])[np.diff(hs_by_side[s]) <= 2.0 * cfg.max_step_s * fs]).size
        else fs
        for s in SIDES
    }
    lookback = round(cfg.max_first_step_s * fs)
    still_len = max(3, round(cfg.standing_interval_s * fs))
    last_hs: dict[tuple[int, Side], int] = {}
    pairs: dict[Side, list[tuple[int, tuple[int, int, int, int]]]] = {s: [] for s in SIDES}
    strikes: dict[Side, list[int]] = {s: [] for s in SIDES}
    for i, st in enumerate(steps):
        s, end = st.side, st.heel_strike_idx
        prev_own = last_hs.get((st.bout, s), -1)
        last_hs[(st.bout, s)] = end
        after = flats[s].get(end)
        if after is None:
            continue
        if prev_own < 0:  # the foot's first swing of the bout: from standing, if any
            before = _standing_interval(stand, end, lookback, still_len)
            if before is None:
                continue
            anchored[i] = "bout_start" in st.flags
            if st.start_idx >= 0 and before[1] < st.start_idx:
                # The second foot to move stood flat while the first one swung, until its heel rose (about
                # a quarter of a stride before the other foot's first heel strike): one still interval.
                heel_off = st.start_idx - round(cfg.flat_fractions[1] * median_stride[s])
                before = (before[0], max(before[1], heel_off))
        else:
            before = flats[s].get(prev_own)
            if before is None:
                continue
        if before[1] >= after[0]:
            continue
        pairs[s].append((i, (before[0], before[1], after[0], after[1])))
        strikes[s].append(end)
        if "irregular" in st.flags or bad[before[0] : after[1] + 1].any():
            weights[i] = 0.0
    for s in SIDES:
        if not pairs[s]:
            continue
        rows = np.asarray([p for _, p in pairs[s]], dtype=np.int64)
        got = ankle_strides_m(
            acc_xy[s],
            phi[s],
            rate[s],
            rho[s],
            rows,
            fs,
            strikes[s] if cfg.strike_reset else None,
            jump_prior=cfg.strike_jump_prior,
        )
        strides[np.asarray([i for i, _ in pairs[s]])] = got


def integrated_step_lengths(
    signals: Mapping[Side, SegmentSignals],
    estimates: Mapping[Side, TiltEstimate],
    heel_strikes_idx: Mapping[Side, ArrayLike],
    lengths: SegmentLengths,
    sensor_to_ankle_m: Mapping[Side, float],
    *,
    toe_offs_idx: Mapping[Side, ArrayLike] | None = None,
    standing: BoolArray | None = None,
    unreliable: BoolArray | None = None,
    foot: FootModel | None = None,
    config: IntegrationConfig | None = None,
    tilt_rad: Mapping[Side, FloatArray] | None = None,
) -> tuple[StepLength, ...]:
    """2-sensor step lengths by double integration of each shank's horizontal acceleration (paper III-A).

    With the default ``config.window="ankle"``: each foot's stride is the displacement of its *ankle* between
    two still intervals — the foot-flat phase after consecutive heel strikes, or the standing before a bout
    — integrated through the swing with the sensor's velocity ``Ω ρ`` about the still ankle as the boundary
    condition, ρ fitted per recording (:func:`fit_ankle_lever_m`, :func:`ankle_strides_m`). Steps follow
    from the strides by :func:`solve_alternating_steps` per bout, anchored by the standing start
    (first step = first stride) and, when the bout ends in standing, by the closing step (feet side by
    side). The description below is that of the older windows (``"flat_to_flat"`` etc.).

    For each heel strike of foot s, the de-biased, de-tilted horizontal acceleration of shank s
    (:func:`inertial_acceleration_mps2`) is integrated twice over the foot's movement — from the foot-flat
    contralateral toe-off or the previous contralateral heel strike (``config.window_start``), or at a bout
    start from the last standing sample — to the heel strike, giving the sensor's displacement. The lever arm
    turns it into the heel print's displacement (the stride ``D``)::

        D = Δx_sensor + [r sin θ + heel(β)]_end − [r sin θ + heel(β)]_start

    with ``r`` the sensor-to-ankle distance along the shank, θ the shank tilt and β the foot pitch (0 with
    the foot flat or standing, ``θ + lead/trail_ankle_angle_rad`` at a heel strike, :class:`FootModel`).
    Steps follow from the strides by :func:`solve_alternating_steps` per bout, anchored by a standing start.

    Parameters
    ----------
    signals : mapping side → SegmentSignals
        Both shanks' sagittal signals (a common time base).
    estimates : mapping side → TiltEstimate
        Their tilt estimates: φ, the accelerometer biases (removed; NaN counts as 0) and the gyro bias.
    heel_strikes_idx : mapping side → (k,) int
    lengths : SegmentLengths
        Supplies the foot geometry.
    sensor_to_ankle_m : mapping side → float
        Distance of each shank sensor from the ankle joint along the shank, m.
    toe_offs_idx : mapping side → (k,) int, optional
        Toe-offs per foot (for ``window_start="foot_flat"``).
    standing : (n,) bool, optional
        Quiet standing samples; a bout whose first step starts from standing is anchored.
    unreliable : (n,) bool, optional
        Samples (turning, clipping) whose strides get zero weight in the solve.
    foot : FootModel, optional
    config : IntegrationConfig, optional
    tilt_rad : mapping side → (n,) float64, optional
        Shank θ for the lever arm (default: ``estimates[side].tilt_rad``).

    Returns
    -------
    tuple of StepLength
        ``length_m`` (heel-to-heel), ``stride_m`` (the integrated heel-print displacement), flags
        ``bout_start``, ``irregular``, ``weak_anchor`` as applicable.
    """
    cfg = IntegrationConfig() if config is None else config
    foot = FootModel() if foot is None else foot
    for side in SIDES:
        if side not in signals or side not in estimates:
            raise ConfigurationError(f"2-sensor configuration needs both shanks; {side} is missing")
        if side not in sensor_to_ankle_m or not (0.0 <= sensor_to_ankle_m[side] <= 0.7):
            raise ConfigurationError(f"sensor_to_ankle_m[{side!r}]: expected a distance in [0, 0.7] m")
    fs = signals["left"].sample_rate_hz
    n = signals["left"].n_samples
    if signals["right"].n_samples != n:
        raise SignalError("left and right shank signals must share a time base (same length)")
    acc: dict[Side, FloatArray] = {}
    acc_xy: dict[Side, FloatArray] = {}
    phi: dict[Side, FloatArray] = {}
    theta: dict[Side, FloatArray] = {}
    rate: dict[Side, FloatArray] = {}
    for side in SIDES:
        est = estimates[side]
        acc_xy[side] = inertial_acceleration_mps2(signals[side].acc_mps2, est.phi_rad, est.bias_acc_mps2)
        acc[side] = acc_xy[side][:, 0]
        phi[side] = np.asarray(est.phi_rad, dtype=np.float64)
        theta[side] = np.asarray(est.tilt_rad if tilt_rad is None else tilt_rad[side], dtype=np.float64)
        rate[side] = signals[side].gyr_z_radps - np.nan_to_num(est.bias_gyr_z_radps, nan=0.0)
    to = {
        side: _as_index_array(f"toe_offs_idx[{side!r}]", (toe_offs_idx or {}).get(side, []), n)
        for side in SIDES
    }
    stand = np.zeros(n, dtype=np.bool_) if standing is None else np.asarray(standing, dtype=np.bool_)
    bad = np.zeros(n, dtype=np.bool_) if unreliable is None else np.asarray(unreliable, dtype=np.bool_)
    steps = list(step_windows(heel_strikes_idx, fs, max_step_s=cfg.max_step_s, n_samples=n))
    d, h = lengths.heel_behind_ankle_m, lengths.ankle_height_m
    pivot = cfg.boundary_velocity == "pivot"
    last_hs: dict[tuple[int, Side], int] = {}

    def standing_start(end: int) -> int | None:
        lo = max(0, end - round(cfg.max_first_step_s * fs))
        still = np.flatnonzero(stand[lo:end])
        return None if still.size == 0 else lo + int(still[-1])

    next_hs = [
        next((later.heel_strike_idx for later in steps[i + 1 :] if later.side != st.side), n)
        for i, st in enumerate(steps)
    ]
    strides = np.full(len(steps), math.nan)
    anchored = np.zeros(len(steps), dtype=np.bool_)
    weights = np.ones(len(steps))
    if cfg.window == "ankle":
        _ankle_anchored_strides(
            steps, acc_xy, phi, rate, estimates, sensor_to_ankle_m, stand, bad, fs, cfg,
            strides, anchored, weights,
        )  # fmt: skip
    for i, st in enumerate(steps if cfg.window != "ankle" else ()):
        s, end = st.side, st.heel_strike_idx
        prev_own = last_hs.get((st.bout, s), -1)
        last_hs[(st.bout, s)] = end
        r = sensor_to_ankle_m[s]
        th = theta[s]
        first_move = prev_own < 0  # this foot's first swing of the bout: it starts from standing, if any
        still = standing_start(end) if first_move else None
        if first_move and still is None and "bout_start" in st.flags:
            continue  # no standing before a bout's first step: no window
        other_to = to[other_side(s)]
        if still is not None:
            start = still
            anchored[i] = "bout_start" in st.flags
            start_print = r * math.sin(th[start]) - d  # standing: foot flat, ankle still
            v0 = 0.0
        else:
            start = st.start_idx
            cand = other_to[(other_to > prev_own) & (other_to < start)]
            if cfg.window != "strike_to_strike" and cand.size:
                start = int(cand[-1])
                start_print = r * math.sin(th[start]) - d
            else:
                beta0 = th[start] + foot.trail_ankle_angle_rad
                start_print = r * math.sin(th[start]) + float(
                    heel_forward_of_ankle_m(beta0, lengths, "print")
                )
            v0 = -rate[s][start] * r * math.cos(th[start]) if pivot else 0.0
        # End: the contralateral toe-off (or the start of standing) after the heel strike, foot flat.
        stop = end
        if cfg.window == "flat_to_flat":
            nxt = next_hs[i]
            cand = other_to[(other_to > end) & (other_to < nxt)]
            if cand.size:
                stop = int(cand[0])
            else:
                flat = np.flatnonzero(stand[end : min(n, end + round(cfg.max_first_step_s * fs))])
                stop = end + int(flat[0]) if flat.size else end
        if stop > end:
            end_print = r * math.sin(th[stop]) - d
            v1 = -rate[s][stop] * r * math.cos(th[stop]) if pivot else 0.0
        else:
            beta1 = th[end] + foot.lead_ankle_angle_rad
            end_print = r * math.sin(th[end]) + float(heel_forward_of_ankle_m(beta1, lengths, "print"))
            v1 = (
                -rate[s][end] * (r * math.cos(th[end]) + d * math.sin(beta1) + h * math.cos(beta1))
                if pivot
                else 0.0
            )
        if stop - start < 2:
            continue
        dx, _ = integrate_displacement_m(
            acc[s][start : stop + 1], fs, cfg.method, initial_velocity_mps=v0, final_velocity_mps=v1
        )
        strides[i] = dx + end_print - start_print
        if bad[start : stop + 1].any() or "irregular" in st.flags:
            weights[i] = 0.0

    # A bout that ends in standing closes with the feet side by side: its last step is ~0 (heel prints level).
    closing = np.zeros(len(steps), dtype=np.bool_)
    if cfg.end_anchor:
        look = round(cfg.max_first_step_s * fs)
        for i, st in enumerate(steps):
            last_of_bout = i + 1 == len(steps) or steps[i + 1].bout != st.bout
            if last_of_bout and stand[st.heel_strike_idx : min(n, st.heel_strike_idx + look)].any():
                closing[i] = True
    # Solve per chain: a bout, split where heel strikes do not alternate.
    chains: list[list[int]] = []
    for i, st in enumerate(steps):
        if "bout_start" in st.flags or "irregular" in st.flags or not chains:
            chains.append([i])
        else:
            chains[-1].append(i)
    solved = np.full(len(steps), math.nan)
    weak = np.zeros(len(steps), dtype=np.bool_)
    for chain in chains:
        idx = np.asarray(chain)
        anchor = float(strides[idx[0]]) if anchored[idx[0]] else None
        solved[idx] = solve_alternating_steps(
            strides[idx],
            anchor_m=anchor,
            end_anchor_m=0.0 if closing[idx[-1]] else None,
            stride_weights=weights[idx],
            smoothness=cfg.smoothness,
            symmetry=cfg.symmetry,
            anchor_weight=cfg.anchor_weight,
            constant_asymmetry=cfg.constant_asymmetry,
        )
        if anchor is None:
            weak[idx] = True
    out: list[StepLength] = []
    for i, st in enumerate(steps):
        out.append(
            st.with_lengths(
                float(solved[i]), stride_m=float(strides[i]), flags=("weak_anchor",) if weak[i] else ()
            )
        )
    return tuple(out)


# ----------------------------------------------------------------------------------- quality flags


@dataclass(frozen=True)
class FlagConfig:
    """Thresholds of :func:`flag_steps`.

    Parameters
    ----------
    length_bounds_m : (float, float)
        Plausible step lengths, m; outside → ``implausible_length``.
    robust_z : float
        A step length or duration whose modified z-score ``0.6745·|x − median| / MAD`` (Iglewicz & Hoaglin
        1993) exceeds this is an outlier (``implausible_length`` / ``irregular``).
    min_mad_m, min_mad_s : float
        Floors of the MAD, so that a very regular session does not flag centimetre deviations.
    """

    length_bounds_m: tuple[float, float] = (0.05, 1.2)
    robust_z: float = 3.5
    min_mad_m: float = 0.02
    min_mad_s: float = 0.03


def _robust_outliers(values: FloatArray, z: float, min_mad: float) -> BoolArray:
    finite = np.isfinite(values)
    out = np.zeros(values.shape, dtype=np.bool_)
    if finite.sum() < 4:
        return out
    med = float(np.median(values[finite]))
    mad = max(float(np.median(np.abs(values[finite] - med))), min_mad)
    out[finite] = 0.6745 * np.abs(values[finite] - med) / mad > z
    return out


def flag_steps(
    steps: Sequence[StepLength],
    *,
    turning: BoolArray | None = None,
    converged: BoolArray | None = None,
    clipped: BoolArray | None = None,
    gyro_clipped: BoolArray | None = None,
    config: FlagConfig | None = None,
) -> tuple[StepLength, ...]:
    """Add the quality flags to a step table (steps are flagged, never dropped).

    A mask flag is set when any sample of the step's window (after its starting heel strike up to and
    including its own; for a bout start, the median step duration before the heel strike) is turning /
    not converged / clipped.

    Parameters
    ----------
    steps : sequence of StepLength
    turning : (n,) bool, optional
        True while the body turns.
    converged : (n,) bool, optional
        True where the tilt estimator has converged (False → ``not_converged``).
    clipped : (n,) bool, optional
        True at clipped (saturated) samples of any channel of any sensor used.
    gyro_clipped : (n,) bool, optional
        True where a gyroscope channel of a sensor used saturated (→ ``gyro_clipped``).
    config : FlagConfig, optional

    Returns
    -------
    tuple of StepLength
    """
    cfg = FlagConfig() if config is None else config
    if not steps:
        return ()
    durations = np.asarray(
        [s.heel_strike_idx - s.start_idx for s in steps if s.start_idx >= 0], dtype=np.float64
    )
    median_len = int(np.median(durations)) if durations.size else 0
    lengths = np.asarray([s.length_m for s in steps], dtype=np.float64)
    step_s = np.asarray([s.duration_s for s in steps], dtype=np.float64)
    # Outliers judged among steps of regular structure only (not bout starts).
    regular = np.asarray(["bout_start" not in s.flags for s in steps])
    len_out = np.zeros(len(steps), dtype=np.bool_)
    len_out[regular] = _robust_outliers(lengths[regular], cfg.robust_z, cfg.min_mad_m)
    dur_out = _robust_outliers(step_s, cfg.robust_z, cfg.min_mad_s)
    lo, hi = cfg.length_bounds_m
    # Window [a, b) of each step; "any bad sample in it" from prefix counts of the bad samples.
    hs = np.asarray([s.heel_strike_idx for s in steps], dtype=np.int64)
    start = np.asarray([s.start_idx for s in steps], dtype=np.int64)
    win_a = np.where(start >= 0, start + 1, np.maximum(0, hs - median_len))
    win_b = hs + 1
    mask_hits: list[tuple[str, NDArray[np.bool_]]] = []
    for mask, name, bad_value in (
        (turning, "turning", True),
        (converged, "not_converged", False),
        (clipped, "clipped", True),
        (gyro_clipped, "gyro_clipped", True),
    ):
        if mask is None:
            continue
        bad = np.asarray(mask, dtype=np.bool_) == bad_value
        counts = np.concatenate(([0], np.cumsum(bad, dtype=np.int64)))
        m = bad.shape[0]
        a, b = np.minimum(win_a, m), np.minimum(win_b, m)
        mask_hits.append((name, counts[b] > counts[a]))
    out: list[StepLength] = []
    for i, st in enumerate(steps):
        new = [name for name, hit in mask_hits if hit[i]]
        if not (math.isfinite(st.length_m) and lo <= st.length_m <= hi) or len_out[i]:
            new.append("implausible_length")
        if dur_out[i]:
            new.append("irregular")
        out.append(st.with_flags(*new) if new else st)
    return tuple(out)
