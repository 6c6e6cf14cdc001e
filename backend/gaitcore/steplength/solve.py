"""Steps from strides: the banded least-squares solve of the 2-sensor configuration (:func:`solve_alternating_steps`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from gaitcore.steplength.table import IntArray
from gaitcore.types import FloatArray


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
        """The weighted least-squares solution.

        With ``border = (c, d)`` the system is extended by one unknown a coupled to every row of the normal
        equations, ``[[N, c], [cᵀ, d]] [s; a] = [g; 0]`` (solved by its Schur complement; returns ``s`` and
        then ``a``, m + 1 values).
        """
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
    the stride errors, pinned by the anchors only). Measured effect: ``docs/observer.md``, "Measurements
    behind the code's constants".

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
