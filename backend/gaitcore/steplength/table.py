"""The step table: :class:`StepLength`, its quality flags, :func:`step_windows` and :func:`flag_steps`."""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Final, Literal, get_args

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gaitcore.conventions import SIDES, Side
from gaitcore.errors import SignalError
from gaitcore.types import BoolArray, FloatArray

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
  detector holds on patients it was not trained on (leave-one-patient-out today, ``bench/README.md``:
  episode sensitivity 61 %, % time frozen ICC 0.84, up to 28 points off on a trial): excluding its steps
  would move the step-length means by an unvalidated amount.
"""

STEP_FLAGS: Final[tuple[StepFlag, ...]] = get_args(StepFlag)

INFORMATIONAL_FLAGS: Final[frozenset[StepFlag]] = frozenset({"backward", "weak_anchor", "freezing"})
"""Flags that describe a step without doubting its length (a backward walk, a 2-sensor bout without a
standing start, a freezing episode the detector is not yet validated for): they never keep a step out of the
means."""

SPLIT_FLAGS: Final[frozenset[StepFlag]] = frozenset({"unsynchronised"})
"""Flags under which a 2-sensor step's share of its stride is unknown: the step counts in the overall mean
(as half its stride) and the strides, never in a per-side step mean or a left/right comparison."""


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
