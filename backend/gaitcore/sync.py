"""Do the two shank sensors share a clock? A check from the gait events themselves.

After one foot's heel strike the other foot stays on the ground until its toe-off (double support, about a
tenth of the gait cycle on each side). If the right sensor's clock runs ``d`` seconds behind the left one,
every right event appears ``d`` late, so the double support after a left heel strike appears ``d`` longer and
the one after a right heel strike ``d`` shorter; beyond the double support both legs seem to swing at once,
which walking never does. Two separately started sensors (no common clock, or a recording cut per file) show
exactly this; the left/right step split and step times then cannot be trusted, while each foot's own
strides still can.

The offset is estimated as half the difference of the two median double supports, which assumes the two
double supports are equal in truth (true of healthy gait, approximately of pathological gait). A bias of the
toe-off detector shifts both double supports alike and cancels in the difference, so the verdict rests on
the difference, not on the sign of either double support. The estimate is reported, never applied, and the
verdict is a warning: a strongly asymmetric gait also makes the double supports unequal (``docs/observer.md``,
"Measurements behind the code's constants"), so only the recording's own word (separately started sensors)
flags the steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from gaitcore.errors import SignalError
from gaitcore.types import FloatArray


@dataclass(frozen=True)
class ClockCheckConfig:
    """Thresholds of :func:`check_shank_clocks`."""

    min_cycles: int = 6
    """Fewer gait cycles with both double supports than this: no verdict."""
    max_lag_s: float = 0.08
    """An estimated offset beyond this: the clocks very probably disagree. The two double supports would differ
    by twice this (160 ms), more than a whole double support of normal walking (≈ 100–120 ms). Set from that
    physiology, not fitted to recordings."""
    max_double_support_s: float = 0.6
    """Intervals longer than this from a heel strike to the other foot's toe-off are not a double support of
    walking (standing, freezing, a missed event) and are left out."""
    suspicious_lag_s: float = 0.04
    """An estimated offset beyond this (and within ``max_lag_s``) is reported as possible, not conclusive:
    an asymmetric gait has unequal double supports too."""


@dataclass(frozen=True)
class ClockCheck:
    """The verdict of :func:`check_shank_clocks`.

    Attributes
    ----------
    cycles : int
        Gait cycles that gave both double supports.
    double_support_after_left_s, double_support_after_right_s : float
        Medians of (right toe-off − left heel strike) and (left toe-off − right heel strike), s.
    both_swinging_fraction : float
        Fraction of the double supports that were negative (both legs swinging at once).
    right_lag_s : float
        Estimated lag of the right sensor's clock behind the left's, s (> 0: right events appear late).
    right_lag_se_s : float
        Its standard error from the spread of the double supports, s.
    disagree : bool or None
        True: the offset is beyond ``max_lag_s``, the clocks do not agree; False: consistent; None: too few
        cycles to tell.
    suspicious : bool
        An offset between ``suspicious_lag_s`` and ``max_lag_s``.
    """

    cycles: int
    double_support_after_left_s: float
    double_support_after_right_s: float
    both_swinging_fraction: float
    right_lag_s: float
    right_lag_se_s: float
    disagree: bool | None
    suspicious: bool

    def describe(self) -> str:
        """One sentence for a clinician's warning, in plain words.

        Which heel strikes are followed by the longer time on both feet, and how far the right sensor's clock
        would be off (the medians and the lag, for IT, are in the analysis' ``metrics.clocks``).
        """
        lag_ms = 1000.0 * self.right_lag_s
        longer, shorter = (
            ("left", "right")
            if self.double_support_after_left_s >= self.double_support_after_right_s
            else ("right", "left")
        )
        off = "behind" if lag_ms >= 0 else "ahead of"
        return (
            f"over {self.cycles} gait cycles, both feet stayed on the ground longer after the {longer} heel "
            f"strikes than after the {shorter} ones, as if the right sensor's clock ran ≈ {abs(lag_ms):.0f} ms "
            f"{off} the left's"
        )


def _double_supports(hs_s: FloatArray, other_to_s: FloatArray, max_s: float) -> FloatArray:
    """For each heel strike, the other foot's first toe-off after it minus the heel strike (may be < 0).

    A toe-off up to ``max_s`` *before* the heel strike counts too (it appears before when the clocks are off
    by more than the double support); intervals beyond ``max_s`` either way are dropped.
    """
    if hs_s.size == 0 or other_to_s.size == 0:
        return np.zeros(0)
    j = np.searchsorted(other_to_s, hs_s - max_s, side="left")
    valid = j < other_to_s.size
    out = np.full(hs_s.shape, math.nan)
    out[valid] = other_to_s[j[valid]] - hs_s[valid]
    out = out[np.isfinite(out)]
    return np.asarray(out[np.abs(out) <= max_s], dtype=np.float64)


def check_shank_clocks(
    heel_strikes_s: tuple[ArrayLike, ArrayLike],
    toe_offs_s: tuple[ArrayLike, ArrayLike],
    config: ClockCheckConfig = ClockCheckConfig(),
) -> ClockCheck:
    """Check that the left and right shank events are on one clock (see the module docstring).

    Parameters
    ----------
    heel_strikes_s : ((k_l,), (k_r,)) float
        Left and right heel-strike times, s, each sorted.
    toe_offs_s : ((m_l,), (m_r,)) float
        Left and right toe-off times, s, each sorted.
    config : ClockCheckConfig

    Returns
    -------
    ClockCheck

    Raises
    ------
    SignalError
        Times not one-dimensional or not sorted.
    """
    arrays = []
    for name, a in (
        ("left heel strikes", heel_strikes_s[0]),
        ("right heel strikes", heel_strikes_s[1]),
        ("left toe-offs", toe_offs_s[0]),
        ("right toe-offs", toe_offs_s[1]),
    ):
        v = np.asarray(a, dtype=np.float64)
        if v.ndim != 1:
            raise SignalError(f"{name}: expected a 1-D array of times, got shape {v.shape}")
        if v.size > 1 and np.any(np.diff(v) < 0):
            raise SignalError(f"{name}: times must be sorted")
        arrays.append(v)
    hs_l, hs_r, to_l, to_r = arrays
    ds_l = _double_supports(hs_l, to_r, config.max_double_support_s)  # after a left heel strike
    ds_r = _double_supports(hs_r, to_l, config.max_double_support_s)  # after a right heel strike
    cycles = int(min(ds_l.size, ds_r.size))
    if cycles == 0:
        return ClockCheck(0, math.nan, math.nan, math.nan, math.nan, math.nan, None, False)
    med_l, med_r = float(np.median(ds_l)), float(np.median(ds_r))
    lag = 0.5 * (med_l - med_r)
    # standard error of a median ≈ 1.2533 σ / √n, σ from the MAD
    spread = [1.4826 * float(np.median(np.abs(d - np.median(d)))) / math.sqrt(d.size) for d in (ds_l, ds_r)]
    se = 0.5 * 1.2533 * math.hypot(*spread)
    negative = float(np.mean(np.concatenate((ds_l, ds_r)) < 0.0))
    if cycles < config.min_cycles:
        return ClockCheck(cycles, med_l, med_r, negative, lag, se, None, False)
    disagree = abs(lag) > config.max_lag_s
    suspicious = not disagree and abs(lag) > config.suspicious_lag_s
    return ClockCheck(cycles, med_l, med_r, negative, lag, se, disagree, suspicious)
