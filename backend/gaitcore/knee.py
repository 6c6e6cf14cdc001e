"""The knee-joint constraint: what the shank and thigh sensors of one leg tell about each other (pure math).

Both sensors of a leg sit on rigid segments joined at the knee, so both see the knee's acceleration. In the
sagittal plane (conventions: ``docs/conventions.md``), with ``r_s`` the knee → shank-sensor vector in the
shank sensor's frame, ``r_t`` the knee → thigh-sensor vector in the thigh sensor's frame, ``R(α)`` the
rotation by α and φ each sensor's orientation, the knee's specific force written from either sensor is::

    R(φ_s)(f_s − b_s) − d²/dt²[R(φ_s) r_s]  =  R(φ_t)(f_t − b_t) − d²/dt²[R(φ_t) r_t]      (inertial frame)

(``d²/dt²[R(φ) r]`` is the acceleration of the sensor relative to the knee: tangential + centripetal.) Gravity
cancels, and because the knee flexes (φ_t − φ_s varies by ~60° every stride) this fixes, with no gravity
model at all:

- both accelerometer biases **completely** (b_x and b_y of each sensor) — gravity alone fixes only the
  component along gravity, see :mod:`gaitcore.estimators.best`;
- the knee → sensor vectors ``r_s``, ``r_t`` in the sensors' own frames: their lengths are the sensors'
  distances from the knee, their directions the direction of the segment line **if the sensor sits on it**
  (a sensor strapped to the lateral side of the limb does, up to its anterior–posterior offset d from the
  joint line: an error ``atan(d / |r|)``, ≈ 3° for 1 cm at 20 cm);
- δ(t), the error of the relative angle φ_t − φ_s: the thigh's side is rotated by R(δ) (a rotation common
  to both sides is not observable, and not needed). φ_s is the shank's tilt estimate, φ_t − φ_s the integral
  of the two gyros' rate difference (exact over a stride; the tilt estimates' short errors differ between
  the sensors) offset to the estimates' median difference; δ(t) is a linear spline with knots every
  ``KNEE_FIT_DELTA_KNOT_S`` (the integral's slow drift), its knot-to-knot changes weakly penalised.

Both sides are smoothed by the same Gaussian g (σ = ``KNEE_FIT_SMOOTH_S``): ``g * [R(φ) f]`` on the left of
each term and ``g'' * R(φ)`` (the kernel's exact second derivative) on the lever arm, so no angular
acceleration is differentiated from samples — at 50 Hz a central-difference φ̈ of a swinging shank is far off
and biased the fit by several degrees. It is a Gauss–Newton fit of the 8 + K unknowns ``(r_s, r_t, b_s, b_t,
δ knots)`` over the walking samples (subsampled), with Cauchy weights narrowed from iteration to iteration
(``KNEE_FIT_CAUCHY``: transients at heel strike break the rigid-hinge model one-sidedly), samples excluded
while the leg yaws (a turn's centripetal acceleration is not in the planar model). The relation between two
sensors on a hinge is standard in IMU joint-position estimation (Seel, Raisch & Schauer, *Sensors* 2014);
this is its planar form with the biases and the relative angle added.

:func:`standing_tilts_rad` turns the fit into the leg's standing posture: each sensor's standing tilt from
its bias-corrected gravity direction and the segment direction ``r`` gives the **knee flexion while
standing**; the whole leg's lean (hip–ankle line) is left at 0, as before — see that function for why.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from gaitcore.conventions import Side
from gaitcore.estimators.base import MIN_STANDING_SAMPLES
from gaitcore.integrate import cumulative_integral
from gaitcore.jit import njit
from gaitcore.types import BoolArray, FloatArray, SegmentSignals, TiltEstimate

KNEE_FIT_MAX_SAMPLES = 15000
"""At most this many (evenly spread) walking samples enter the fit (a few minutes of gait are plenty)."""
KNEE_FIT_MIN_S = 4.0
"""Fewer usable walking samples than this many seconds' worth (3–4 strides): no fit."""
KNEE_FIT_ITERATIONS = 10
"""Gauss–Newton iterations at most (the Cauchy scale narrows over the first four; ten settle the biases)."""
KNEE_FIT_CAUCHY = (2.5, 0.35)
"""Scale of the Cauchy weights, in robust residual scales: the first weighted iteration's value (the first
solve is unweighted), halved each iteration down to the last one. Rigid segments on a hinge obey the constraint; heel-strike transients (the
skin and strap ringing against the bone), soft tissue and the tilts' short errors do not, and as one-sided
outliers a mild weighting lets them pull the biases; the fit follows the samples that hold the constraint.
Starting mild keeps it from locking on a wrong solution from x = 0."""
KNEE_FIT_DELTA_KNOT_S = 0.25
"""Knot spacing of δ(t), the correction of the relative angle (linear spline), s of fitted samples. The thigh's angle relative
to the shank comes from the two gyros (exact over a stride up to the integration rule, drifting slowly with
their residual biases, noise and out-of-plane motion); δ(t) takes up the drift (a constant δ leaves the
biases off). The knot block of the normal equations is tridiagonal (:func:`solve_bordered_tridiagonal`),
so their number costs little."""
KNEE_FIT_DELTA_PENALTY_MPS2 = 10.0
"""Penalty on δ's change between neighbouring knots, m/s² per rad: a change of Δ rad costs as much as one
sample's residual of ``KNEE_FIT_DELTA_PENALTY_MPS2 · Δ`` m/s²."""
KNEE_FIT_SMOOTH_S = 0.03
"""σ of the Gaussian applied to both sides of the constraint, s."""
KNEE_FIT_YAW_MAX_RADPS = 0.25
"""Samples where either sensor's rate about the vertical exceeds this (turns) are not used, rad/s."""
KNEE_FIT_MIN_RATE_RADPS = 0.2
"""Samples where the two segments are (nearly) still are not used: they carry no lever-arm information."""
KNEE_FIT_MAX_RESIDUAL_MPS2 = 0.2
"""A fit whose robust residual scale exceeds this is not used: rigid segments on a hinge, synchronised sensors
and good tilt estimates leave a few hundredths of a m/s²; soft tissue, a sliding knee or poor tilts leave
more, with fits not to be trusted."""
KNEE_FIT_SCORE_BLOCK_S = 1.0
"""The knee fit's standard errors sum the samples' scores over blocks of this much recording time (about a
stride: its samples' residuals are correlated), s; per-sample scores understate the errors."""
KNEE_FIT_MIN_SCORE_BLOCKS = 4
"""With fewer blocks than this the standard errors are not estimated (NaN)."""
KNEE_FIT_MAX_BIAS_MPS2 = 1.5
"""A fitted accelerometer bias larger than this (≈ 0.15 g; MEMS offsets are tens of mg) marks a poor fit."""
STANDING_KNEE_FLEXION_RANGE_DEG = (-8.0, 25.0)
"""Plausible knee flexion while standing (slight hyperextension … a flexed, e.g. Parkinsonian, posture); a fit
outside this range is not used."""


@dataclass(frozen=True)
class KneeFit:
    """Result of :func:`fit_knee_constraint` (all vectors in the sagittal sensor frames).

    Parameters
    ----------
    r_shank_m, r_thigh_m : (2,) float64
        Knee → shank sensor and knee → thigh sensor, m.
    bias_shank_mps2, bias_thigh_mps2 : (2,) float64
        Accelerometer biases (b_x, b_y) of the two sensors, m/s².
    delta_rad : float
        Mean of δ(t)'s knots: the correction of the relative angle taken as ``φ̂_s`` + the gyros' flexion
        integral + its median offset from ``φ̂_t − φ̂_s`` (so ≈ 0 when the estimates agree with the gyros), rad.
    residual_scale_mps2 : float
        Robust scale (1.4826 · median) of the fit's residual norm, m/s².
    n_samples : int
        Samples used.
    bias_shank_std_mps2, bias_thigh_std_mps2 : (2,) float64
        Standard errors of the two biases (b_x, b_y), m/s²: the fit's sandwich covariance with the scores
        summed over blocks of ``KNEE_FIT_SCORE_BLOCK_S`` (:func:`knee_bias_std_mps2`); NaN with fewer than
        ``KNEE_FIT_MIN_SCORE_BLOCKS`` blocks or an indefinite curvature.
    bias_fit_start_s, bias_fit_end_s : float
        Recording times of the first and the last fitted sample, s: the biases are the window's mean and the
        standard errors are those of that mean (:func:`gaitcore.uncertainty.bias_uncertainties` adds the
        drift of a bias at a later sample from it).
    """

    r_shank_m: FloatArray
    r_thigh_m: FloatArray
    bias_shank_mps2: FloatArray
    bias_thigh_mps2: FloatArray
    delta_rad: float
    residual_scale_mps2: float
    n_samples: int
    bias_shank_std_mps2: FloatArray
    bias_thigh_std_mps2: FloatArray
    bias_fit_start_s: float
    bias_fit_end_s: float

    @property
    def plausible(self) -> bool:
        """Residual scale within ``KNEE_FIT_MAX_RESIDUAL_MPS2`` and both biases within ``KNEE_FIT_MAX_BIAS_MPS2``."""
        return bool(
            self.residual_scale_mps2 <= KNEE_FIT_MAX_RESIDUAL_MPS2
            and float(np.hypot(*self.bias_shank_mps2)) <= KNEE_FIT_MAX_BIAS_MPS2
            and float(np.hypot(*self.bias_thigh_mps2)) <= KNEE_FIT_MAX_BIAS_MPS2
        )

    @property
    def shank_direction_rad(self) -> float:
        """Mounting angle ψ of the shank sensor if it sits on the knee–ankle line: r points distally, rad."""
        return math.atan2(-float(self.r_shank_m[0]), -float(self.r_shank_m[1]))

    @property
    def thigh_direction_rad(self) -> float:
        """Mounting angle ψ of the thigh sensor if it sits on the hip–knee line: r points proximally, rad."""
        return math.atan2(float(self.r_thigh_m[0]), float(self.r_thigh_m[1]))


KERNEL_HALF_WIDTH_SIGMAS = 6.0
"""The Gaussian pair is cut this many σ from its centre, so that the cut pair is still a function and its
second derivative (``Σ g''·y`` = ``Σ g·y''``); at 4σ the mismatch biased the knee fit even with perfect
inputs. The residual error at 50 Hz comes from the gyros' flexion integral at toe-off, not from the cut."""


def gaussian_kernels(sigma_s: float, dt_s: float) -> tuple[FloatArray, FloatArray]:
    """Sample a Gaussian g and its second derivative g'' as weights over a centred window.

    Applied over a window centred on a sample, g smooths a signal and g'' gives the second derivative of the
    same smoothed signal (exact for quadratics). The half-width h is ``KERNEL_HALF_WIDTH_SIGMAS`` σ.

    Parameters
    ----------
    sigma_s : float
        The Gaussian's standard deviation, s.
    dt_s : float
        The sample interval, s.

    Returns
    -------
    g : (2h + 1,) float64
        Smoothing weights, dimensionless (sum 1).
    g2 : (2h + 1,) float64
        Second-derivative weights, s⁻² (sum 0, ``Σ g''·t²/2 = 1``).
    """
    half = max(1, math.ceil(KERNEL_HALF_WIDTH_SIGMAS * sigma_s / dt_s))
    t = np.arange(-half, half + 1) * dt_s
    g = np.exp(-0.5 * (t / sigma_s) ** 2)
    g /= g.sum()
    g2 = g * (t * t / sigma_s**4 - 1.0 / sigma_s**2)
    g2 -= g2.mean()
    g2 /= 0.5 * float(np.sum(g2 * t * t))
    return np.asarray(g, dtype=np.float64), np.asarray(g2, dtype=np.float64)


@njit(cache=True, nogil=True, fastmath=True, error_model="numpy")
def _smoothed_terms_kernel(
    cos_phi: FloatArray,
    sin_phi: FloatArray,
    acc_mps2: FloatArray,
    idx: NDArray[np.int64],
    g: FloatArray,
    g2: FloatArray,
    out: FloatArray,
) -> None:  # pragma: no cover - compiled
    """At each sample of ``idx``: ``g * R(φ) f`` (2), ``g * (cos φ, sin φ)`` (2), ``g'' * (cos φ, sin φ)`` (2).

    ``cos_phi``, ``sin_phi`` are (n,) (computed once: each sample is in ~2h + 1 windows); ``out`` is (m, 6);
    windows are clipped at the ends of the recording (nearest sample repeated).
    """
    n = cos_phi.shape[0]
    half = g.shape[0] // 2
    for i in range(idx.shape[0]):
        k = idx[i]
        fx = 0.0
        fy = 0.0
        c0 = 0.0
        s0 = 0.0
        c2 = 0.0
        s2 = 0.0
        for j in range(-half, half + 1):
            q = min(max(k + j, 0), n - 1)
            c = cos_phi[q]
            s = sin_phi[q]
            w = g[j + half]
            w2 = g2[j + half]
            fx += w * (c * acc_mps2[q, 0] - s * acc_mps2[q, 1])
            fy += w * (s * acc_mps2[q, 0] + c * acc_mps2[q, 1])
            c0 += w * c
            s0 += w * s
            c2 += w2 * c
            s2 += w2 * s
        out[i, 0] = fx
        out[i, 1] = fy
        out[i, 2] = c0
        out[i, 3] = s0
        out[i, 4] = c2
        out[i, 5] = s2


@njit(cache=True, nogil=True, fastmath=True, error_model="numpy")
def _knee_residual_jacobian(
    terms_s: FloatArray,
    terms_t: FloatArray,
    x: FloatArray,
    knot: NDArray[np.int64],
    frac: FloatArray,
    k: int,
    jac: FloatArray,
    col: NDArray[np.int64],
    with_jacobian: bool,
) -> tuple[float, float]:  # pragma: no cover - compiled
    """The knee residual ``ρ`` (2) at fitted sample ``k`` and, ``with_jacobian``, its (2, 10) Jacobian.

    With ``M(c, s) = [[c, −s], [s, c]]`` built from the smoothed cos/sin of :func:`_smoothed_terms_kernel`,
    ``A = F − M₀ b − M₂ r`` per sensor and ``ρ = A_s − R(δ) A_t``; ``x = (r_s, r_t, b_s, b_t, c₀ … c_K−1)``
    with δ at sample k the linear spline ``(1 − frac_k)·c[knot_k] + frac_k·c[knot_k + 1]`` (K ≥ 2).
    ``jac``'s column i is the derivative by ``x[col[i]]`` (columns 0–7 the dense parameters, 8–9 the two
    knots of δ at k; ``col[8:]`` is written here, ``col[:8]`` must hold 0–7).
    """
    j0 = knot[k]
    fk = frac[k]
    delta = (1.0 - fk) * x[8 + j0] + fk * x[9 + j0]
    cd = math.cos(delta)
    sd = math.sin(delta)
    c0s, s0s, c2s, s2s = terms_s[k, 2], terms_s[k, 3], terms_s[k, 4], terms_s[k, 5]
    c0t, s0t, c2t, s2t = terms_t[k, 2], terms_t[k, 3], terms_t[k, 4], terms_t[k, 5]
    asx = terms_s[k, 0] - (c0s * x[4] - s0s * x[5]) - (c2s * x[0] - s2s * x[1])
    asy = terms_s[k, 1] - (s0s * x[4] + c0s * x[5]) - (s2s * x[0] + c2s * x[1])
    atx = terms_t[k, 0] - (c0t * x[6] - s0t * x[7]) - (c2t * x[2] - s2t * x[3])
    aty = terms_t[k, 1] - (s0t * x[6] + c0t * x[7]) - (s2t * x[2] + c2t * x[3])
    r0 = asx - (cd * atx - sd * aty)
    r1 = asy - (sd * atx + cd * aty)
    if not with_jacobian:
        return r0, r1
    # ∂ρ/∂r_s = −M₂,s ; ∂ρ/∂b_s = −M₀,s
    jac[0, 0] = -c2s
    jac[0, 1] = s2s
    jac[1, 0] = -s2s
    jac[1, 1] = -c2s
    jac[0, 4] = -c0s
    jac[0, 5] = s0s
    jac[1, 4] = -s0s
    jac[1, 5] = -c0s
    # ∂ρ/∂r_t = R(δ) M₂,t ; ∂ρ/∂b_t = R(δ) M₀,t
    jac[0, 2] = cd * c2t - sd * s2t
    jac[0, 3] = -cd * s2t - sd * c2t
    jac[1, 2] = sd * c2t + cd * s2t
    jac[1, 3] = -sd * s2t + cd * c2t
    jac[0, 6] = cd * c0t - sd * s0t
    jac[0, 7] = -cd * s0t - sd * c0t
    jac[1, 6] = sd * c0t + cd * s0t
    jac[1, 7] = -sd * s0t + cd * c0t
    # ∂ρ/∂δ = −R'(δ) A_t, R' = [[−sin, −cos], [cos, −sin]], spread on the two knots
    d0 = sd * atx + cd * aty
    d1 = -cd * atx + sd * aty
    jac[0, 8] = (1.0 - fk) * d0
    jac[1, 8] = (1.0 - fk) * d1
    jac[0, 9] = fk * d0
    jac[1, 9] = fk * d1
    col[8] = 8 + j0
    col[9] = 9 + j0
    return r0, r1


@njit(cache=True, nogil=True, fastmath=True, error_model="numpy")
def _knee_normal_equations(
    terms_s: FloatArray,
    terms_t: FloatArray,
    x: FloatArray,
    knot: NDArray[np.int64],
    frac: FloatArray,
    weight: FloatArray,
    normal_out: FloatArray,
    rhs_out: FloatArray,
    rnorm_out: FloatArray,
    accumulate: bool,
    inv_c2: float,
    block: NDArray[np.int64],
    scores_out: FloatArray,
) -> None:  # pragma: no cover - compiled
    """Gauss–Newton normal equations ``Σ w JᵀJ``, ``Σ w Jᵀρ`` of the knee residual at ``x``, and ``‖ρ‖``
    (only ``‖ρ‖`` without ``accumulate``); the residual and J: :func:`_knee_residual_jacobian`.

    For the standard errors (:func:`knee_bias_std_mps2`; the iterations pass 0 and empty arrays):

    - ``inv_c2 = 1/c²`` > 0 makes the matrix the Cauchy loss's curvature at fixed J,
      ``Σ (w JᵀJ − 2 w² / c² · Jᵀρ ρᵀJ)`` with ``w = 1 / (1 + ‖ρ‖²/c²)`` (the ``weight`` given) instead of
      the reweighted least squares' ``Σ w JᵀJ``;
    - with ``scores_out`` (G, p) and ``block`` (m,) given, each block's sum of the scores ``w Jᵀρ`` goes to
      its row (zeroed here).
    """  # noqa: D205 (a kernel's docstring is part of its digest)
    m = terms_s.shape[0]
    p = x.shape[0]
    if accumulate:
        for i in range(p):
            rhs_out[i] = 0.0
            for j in range(p):
                normal_out[i, j] = 0.0
    scores = scores_out.shape[0] > 0
    for g in range(scores_out.shape[0]):
        for i in range(scores_out.shape[1]):
            scores_out[g, i] = 0.0
    jac = np.empty((2, 10))
    gi = np.empty(10)
    col = np.empty(10, dtype=np.int64)
    for i in range(8):
        col[i] = i
    for k in range(m):
        r0, r1 = _knee_residual_jacobian(terms_s, terms_t, x, knot, frac, k, jac, col, accumulate)
        rnorm_out[k] = math.sqrt(r0 * r0 + r1 * r1)
        if not accumulate:
            continue
        wk = weight[k]
        for i in range(10):
            gi[i] = jac[0, i] * r0 + jac[1, i] * r1
        down = 2.0 * wk * wk * inv_c2
        for i in range(10):
            ci = col[i]
            rhs_out[ci] += wk * gi[i]
            if scores:
                scores_out[block[k], ci] += wk * gi[i]
            for j in range(10):
                normal_out[ci, col[j]] += (
                    wk * (jac[0, i] * jac[0, j] + jac[1, i] * jac[1, j]) - down * gi[i] * gi[j]
                )


def solve_bordered_tridiagonal(
    matrix: FloatArray, rhs: FloatArray, n_dense: int, *, require_spd: bool = False
) -> FloatArray:
    """Solve ``matrix · x = rhs`` for a symmetric matrix whose trailing block is tridiagonal.

    The knee fit's normal equations: ``n_dense`` parameters coupled to everything, then the spline knots of δ,
    each coupled only to its neighbours (a sample touches two knots, the penalty links neighbours). Schur
    complement on the dense block with a tridiagonal solve of the knot block
    (:func:`_spd_tridiagonal_solve_kernel`): O(p) instead of the dense solve's O(p³) — at 0.25 s knots, 120 s
    of walking gives ~500 knots.

    Parameters
    ----------
    matrix : (p, p) float64
        Symmetric; its block from row/column ``n_dense`` on is tridiagonal.
    rhs : (p,) or (p, r) float64
        One or r right-hand sides.
    n_dense : int
        Size of the leading dense block.
    require_spd : bool
        The matrix must be positive definite: its Schur complement is solved by Cholesky, which refuses an
        indefinite one (the knot block's LDLᵀ already does).

    Returns
    -------
    (p,) or (p, r) float64
        The solution, of ``rhs``'s shape (units: those of ``rhs`` over the matrix's).

    Raises
    ------
    numpy.linalg.LinAlgError
        A singular system (or a knot block that is not positive definite, which normal equations with the
        penalty always are unless singular).
    """
    a = matrix[:n_dense, :n_dense]
    b = matrix[:n_dense, n_dense:]
    c = matrix[n_dense:, n_dense:]
    solved = np.ascontiguousarray(np.column_stack([b.T, rhs[n_dense:]]), dtype=np.float64)
    if not _spd_tridiagonal_solve_kernel(np.diagonal(c).copy(), np.diagonal(c, 1).copy(), solved):
        raise np.linalg.LinAlgError("the knot block of the knee fit's normal equations is singular")
    c_inv_bt = solved[:, :n_dense]
    c_inv_rk = solved[:, n_dense] if rhs.ndim == 1 else solved[:, n_dense:]
    schur = a - b @ c_inv_bt
    reduced = rhs[:n_dense] - b @ c_inv_rk
    if require_spd:
        lower = np.linalg.cholesky(0.5 * (schur + schur.T))  # LinAlgError if not positive definite
        x_a = np.linalg.solve(lower.T, np.linalg.solve(lower, reduced))
    else:
        x_a = np.linalg.solve(schur, reduced)
    return np.concatenate([x_a, c_inv_rk - c_inv_bt @ x_a])


SPD_PIVOT_RTOL = 1e-13
"""A pivot of the tridiagonal LDLᵀ at most this fraction of its diagonal entry: the block is singular."""


@njit(cache=True, nogil=True)
def _spd_tridiagonal_solve_kernel(diag: FloatArray, off: FloatArray, rhs: FloatArray) -> bool:
    """Solve ``T · X = rhs`` in place for a symmetric positive definite tridiagonal T; False if it is not.

    LDLᵀ without pivoting — stable for SPD matrices (LAPACK's ``dptsv`` does the same). Written out rather
    than ``scipy.linalg.solve_banded``: on the 4-sensor path it was the only use of ``scipy.linalg``, whose
    import is a noticeable part of an hour's analysis; ``tests/core/test_knee.py`` checks it against the
    dense solve and scipy's banded one.

    Parameters
    ----------
    diag : (p,) float64
        The diagonal; overwritten by the pivots D.
    off : (p − 1,) float64
        The super- (= sub-) diagonal; overwritten by the factor L's sub-diagonal.
    rhs : (p, r) float64
        Right-hand sides; overwritten by the solution.
    """
    p, r = rhs.shape
    for i in range(p):  # factor: D_i = a_i − l_{i−1} e_{i−1}, l_{i−1} = e_{i−1} / D_{i−1}
        a = diag[i]
        if i > 0:
            li = off[i - 1] / diag[i - 1]
            off[i - 1] = li
            diag[i] = a - li * li * diag[i - 1]
            for j in range(r):  # forward substitution L y = b
                rhs[i, j] -= li * rhs[i - 1, j]
        if not (diag[i] > SPD_PIVOT_RTOL * abs(a)) or not math.isfinite(diag[i]):
            return False
    for i in range(p - 1, -1, -1):  # D z = y, then Lᵀ x = z
        for j in range(r):
            rhs[i, j] /= diag[i]
            if i < p - 1:
                rhs[i, j] -= off[i] * rhs[i + 1, j]
    return True


def _rate(signals: SegmentSignals, estimate: TiltEstimate) -> FloatArray:
    bias = np.nan_to_num(estimate.bias_gyr_z_radps, nan=0.0)
    return np.asarray(signals.gyr_z_radps - bias, dtype=np.float64)


def _yaw_rate(signals: SegmentSignals, phi_rad: FloatArray) -> FloatArray:
    """Rate about the vertical (gravity's direction ``(sin φ, cos φ, 0)`` in the sagittal frame), rad/s."""
    g = signals.gyr_radps
    return np.asarray(g[:, 0] * np.sin(phi_rad) + g[:, 1] * np.cos(phi_rad), dtype=np.float64)


def _moving_mean(x: FloatArray, width: int) -> FloatArray:
    """Centred running mean over ``width`` samples (shorter at the ends), (n,)."""
    c = np.concatenate(([0.0], np.cumsum(x, dtype=np.float64)))
    n = x.shape[0]
    i = np.arange(n)
    lo, hi = np.maximum(i - width // 2, 0), np.minimum(i - width // 2 + width, n)
    return np.asarray((c[hi] - c[lo]) / (hi - lo), dtype=np.float64)


HYPEREXTENSION_DEG = 10.0
"""Knee flexion ``θ_thigh − θ_shank`` below −this is hyperextension, which walking barely ever shows, deg."""
MIRRORED_MIN_FRACTION = 0.05
"""The leg's walking samples in hyperextension above which the thigh's sign is questioned."""
MIRRORED_RATIO = 0.5
"""…and the thigh is taken as mirrored when mirroring it leaves at most this fraction of them."""


def thigh_mirrored(theta_shank_rad: FloatArray, theta_thigh_rad: FloatArray, walking: BoolArray) -> bool:
    """Whether one leg's thigh frame is mirrored against its shank frame (its φ has the wrong sign).

    The per-sensor sign of the sagittal axis comes from each sensor's own swing asymmetry
    (:func:`gaitcore.calibration.calibrate_sensor`), which a thigh of small, shuffling swings does not
    show (``docs/observer.md``, "A thigh mirrored against its shank"); the leg-sign check
    (:func:`gaitcore.calibration.resolve_leg_sign`) flips shank and thigh together only. A thigh mirrored
    alone reads θ backward where it is forward: the knee then "hyperextends" (``θ_thigh − θ_shank <
    −HYPEREXTENSION_DEG``) on a good part of the walk, and its own heel strikes find it behind the body.
    True when more than ``MIRRORED_MIN_FRACTION`` of the walking samples hyperextend and the mirrored thigh
    (θ → −θ) cuts that to at most ``MIRRORED_RATIO`` of it.

    Parameters
    ----------
    theta_shank_rad, theta_thigh_rad : (n,) float64
        The leg's segment tilts (same samples), rad.
    walking : (n,) bool
        The samples to judge (the leg moving, not standing).

    Returns
    -------
    bool
    """
    if int(np.count_nonzero(walking)) < 10:
        return False
    ts, tt = theta_shank_rad[walking], theta_thigh_rad[walking]
    limit = -math.radians(HYPEREXTENSION_DEG)
    as_is = float(np.mean(tt - ts < limit))
    mirrored = float(np.mean(-tt - ts < limit))
    return as_is > MIRRORED_MIN_FRACTION and mirrored <= MIRRORED_RATIO * as_is


def fit_knee_constraint(
    shank: SegmentSignals,
    shank_estimate: TiltEstimate,
    thigh: SegmentSignals,
    thigh_estimate: TiltEstimate,
    yaw_window_s: float = 0.0,
) -> KneeFit | None:
    """Fit the knee-joint constraint of one leg (see the module docstring).

    The same planar constraint holds for any two sensors on rigid segments that share a point in the sagittal
    projection: :func:`thigh_axes_rad` fits it to the two thighs, whose common point is the hips (the pelvis).

    Parameters
    ----------
    shank, thigh : SegmentSignals
        The two sensors of one leg on a common time base, in their sagittal sensor frames.
    shank_estimate, thigh_estimate : TiltEstimate
        Their tilt estimates (φ̂ and the gyro bias are used).
    yaw_window_s : float
        0 (the default): samples whose own yaw rate exceeds ``KNEE_FIT_YAW_MAX_RADPS`` are not used. > 0: the
        yaw rate is first averaged over this window, s, so that only turns are left out, not the segments'
        rotation about the vertical within a stride (which on real walking exceeds the limit on most straight
        samples; ``docs/observer.md``).

    Returns
    -------
    KneeFit or None
        None with less than ``KNEE_FIT_MIN_S`` of usable samples or a singular fit.
    """
    n = shank.n_samples
    min_samples = max(20, round(KNEE_FIT_MIN_S * shank.sample_rate_hz))
    if thigh.n_samples != n or n < min_samples:
        return None
    dt = 1.0 / shank.sample_rate_hz
    ws, wt = _rate(shank, shank_estimate), _rate(thigh, thigh_estimate)
    use: BoolArray = (np.abs(ws) + np.abs(wt)) > KNEE_FIT_MIN_RATE_RADPS
    for sig in (shank, thigh):
        if sig.standing is not None:
            use &= ~np.asarray(sig.standing, dtype=np.bool_)
    for sig, est in ((shank, shank_estimate), (thigh, thigh_estimate)):
        yaw = _yaw_rate(sig, est.phi_rad)
        if yaw_window_s > 0.0:
            yaw = _moving_mean(yaw, max(1, round(yaw_window_s * sig.sample_rate_hz)))
        use &= np.abs(yaw) < KNEE_FIT_YAW_MAX_RADPS
    g, g2 = gaussian_kernels(KNEE_FIT_SMOOTH_S, dt)
    # no sample whose smoothing window runs off either end of the window given (its terms would repeat the
    # end sample: on a recording cut while walking, residuals of several m/s² there)
    half = g.shape[0] // 2
    use[:half] = False
    use[max(0, n - half) :] = False
    idx = np.flatnonzero(use).astype(np.int64)
    if idx.size < min_samples:
        return None
    if idx.size > KNEE_FIT_MAX_SAMPLES:
        idx = np.ascontiguousarray(idx[:: math.ceil(idx.size / KNEE_FIT_MAX_SAMPLES)])
    m = idx.size
    terms = []
    # The shank's tilt for the shank; the thigh's from it and the gyros' difference (the knee's flexion rate),
    # its offset the estimates' median difference: the estimates' short errors are not the same on the two
    # sensors, the gyros' difference is exact over a stride (its slow drift is δ's).
    phi_s = np.ascontiguousarray(shank_estimate.phi_rad, dtype=np.float64)
    flexion = cumulative_integral(wt - ws, dt)
    rel = (np.asarray(thigh_estimate.phi_rad) - phi_s - flexion)[idx]
    offset = float(np.median(np.angle(np.exp(1j * (rel - rel[0]))))) + float(rel[0])  # wrapped near rel[0]
    phi_t = np.ascontiguousarray(phi_s + flexion + offset)
    for phi_in, sig in ((phi_s, shank), (phi_t, thigh)):
        out = np.empty((m, 6))
        _smoothed_terms_kernel(
            np.cos(phi_in), np.sin(phi_in),
            np.ascontiguousarray(sig.acc_mps2[:, :2], dtype=np.float64),
            idx, g, g2, out,
        )  # fmt: skip
        terms.append(out)
    # δ(t): a linear spline with knots every KNEE_FIT_DELTA_KNOT_S of fitted samples (gaps — standing, turns —
    # take no knots, so their number stays bounded by KNEE_FIT_MAX_SAMPLES however long the window is)
    sub = max(1, int(np.median(np.diff(idx)))) if m > 1 else 1
    pos = np.arange(m, dtype=np.float64) * (sub * dt / KNEE_FIT_DELTA_KNOT_S)
    n_knots = max(2, math.ceil(float(pos[-1])) + 1)
    knot = np.minimum(np.floor(pos).astype(np.int64), n_knots - 2)
    frac = pos - knot
    p = 8 + n_knots
    # the penalty λ² Σ (c_{j+1} − c_j)²: λ² DᵀD on the knots, tridiagonal (added to the normal equations in place)
    lam2 = KNEE_FIT_DELTA_PENALTY_MPS2**2
    x = np.zeros(p)  # (r_s, r_t, b_s, b_t, δ knots)
    weight = np.ones(m)
    no_block, no_scores = np.zeros(0, dtype=np.int64), np.empty((0, 0))
    rnorm = np.empty(m)
    normal = np.empty((p, p))
    rhs = np.empty(p)
    scale = math.nan
    c_first, c_last = KNEE_FIT_CAUCHY
    c = math.inf  # the Cauchy scale of the current weights (none yet)
    for it in range(KNEE_FIT_ITERATIONS):
        _knee_normal_equations(
            terms[0], terms[1], x, knot, frac, weight, normal, rhs, rnorm, True, 0.0, no_block, no_scores
        )
        d = np.diff(x[8:])
        rhs[9:] += lam2 * d  # + λ² DᵀD c
        rhs[8:-1] -= lam2 * d
        add_difference_penalty(normal, 8, lam2)
        try:
            step = solve_bordered_tridiagonal(normal, -rhs, 8)
        except np.linalg.LinAlgError:
            return None
        x += step
        if c == c_last and float(np.max(np.abs(step))) < 1e-5:  # settled under the final weights
            break
        _knee_normal_equations(
            terms[0], terms[1], x, knot, frac, weight, normal, rhs, rnorm, False, 0.0, no_block, no_scores
        )
        scale = 1.4826 * float(np.median(rnorm)) + 1e-6
        c = max(c_last, c_first * 0.5**it)
        weight = 1.0 / (1.0 + (rnorm / (c * scale)) ** 2)
    if not np.all(np.isfinite(x)):
        return None
    # standard errors at the solution, the weights from its residuals
    _knee_normal_equations(
        terms[0], terms[1], x, knot, frac, weight, normal, rhs, rnorm, False, 0.0, no_block, no_scores
    )
    c_scale = c * scale
    weight = 1.0 / (1.0 + (rnorm / c_scale) ** 2)
    std = knee_bias_std_mps2(terms, x, knot, frac, weight, c_scale, lam2, idx.astype(np.float64) * dt)
    return KneeFit(
        r_shank_m=x[0:2].copy(),
        r_thigh_m=x[2:4].copy(),
        bias_shank_mps2=x[4:6].copy(),
        bias_thigh_mps2=x[6:8].copy(),
        delta_rad=float(np.mean(x[8:])),
        residual_scale_mps2=scale,
        n_samples=int(m),
        bias_shank_std_mps2=std[0:2],
        bias_thigh_std_mps2=std[2:4],
        bias_fit_start_s=float(shank.time_s[idx[0]]),
        bias_fit_end_s=float(shank.time_s[idx[-1]]),
    )


THIGH_AXIS_YAW_WINDOW_S = 1.0
"""For the thigh axes' fits the yaw rate is averaged over about a stride before ``KNEE_FIT_YAW_MAX_RADPS``
applies (:func:`fit_knee_constraint`'s ``yaw_window_s``): turns stay out, the segments' rotation within a
stride does not take most of a straight walk with it."""
THIGH_AXIS_LENGTH_TOL = 0.1
"""A thigh axis is used only when the fitted hip–knee distance is within this fraction of the thigh's length
(a check independent of the fits: their two points must lie one thigh apart)."""
THIGH_AXIS_MAX_RESIDUAL_MPS2 = 1.0
"""…and both fits' robust residual scales are within this (a tenth of g): beyond it the two sensors do not
move as rigid segments sharing a point. Looser than ``KNEE_FIT_MAX_RESIDUAL_MPS2``, which guards the biases:
the geometry survives a residual that the biases do not (``docs/observer.md``)."""


def thigh_axes_rad(
    knees: Mapping[Side, KneeFit], hips: KneeFit, thigh_length_m: Mapping[Side, float]
) -> dict[Side, float]:
    """Each thigh sensor's mounting angle ψ from its two joints, rad (sides that pass the length check).

    The knee fit gives the knee in the thigh sensor's frame; the same constraint fitted to the two thighs
    (:func:`fit_knee_constraint` with the left thigh as its first sensor, the right as its second: the hips
    share the pelvis and, in the sagittal projection, one point) gives the hip. The hip − knee vector is the
    segment line in the sensor frame whatever the sensor's offset from it, where the knee → sensor
    direction (:attr:`KneeFit.thigh_direction_rad`) is off by ``atan(anterior offset / distance)``.

    Parameters
    ----------
    knees : mapping side → KneeFit
        Each leg's knee fit (shank first, thigh second).
    hips : KneeFit
        The two thighs' fit (left first, right second).
    thigh_length_m : mapping side → float
        Thigh lengths, m.

    Returns
    -------
    dict side → float
        ψ of the thighs whose fits are within ``THIGH_AXIS_MAX_RESIDUAL_MPS2`` and whose hip–knee distance
        is within ``THIGH_AXIS_LENGTH_TOL`` of the thigh's length.
    """
    hip = {"left": -np.asarray(hips.r_shank_m), "right": -np.asarray(hips.r_thigh_m)}
    out: dict[Side, float] = {}
    if not hips.residual_scale_mps2 <= THIGH_AXIS_MAX_RESIDUAL_MPS2:
        return out
    for side, fit in knees.items():
        if not fit.residual_scale_mps2 <= THIGH_AXIS_MAX_RESIDUAL_MPS2:
            continue
        u = hip[side] + np.asarray(fit.r_thigh_m)  # hip − knee, knee = −r_thigh
        length = thigh_length_m[side]
        if abs(float(np.hypot(u[0], u[1])) - length) <= THIGH_AXIS_LENGTH_TOL * length:
            out[side] = math.atan2(float(u[0]), float(u[1]))
    return out


def add_difference_penalty(normal: FloatArray, first: int, penalty: float) -> None:
    """Add a first-difference penalty ``penalty · DᵀD`` to the trailing block of normal equations, in place.

    The knee fit's ``λ² Σ (c_{j+1} − c_j)²`` on δ's knots (tridiagonal).

    Parameters
    ----------
    normal : (p, p) float64
        The normal-equation matrix, modified in place.
    first : int
        Row/column where the penalised block (the knots) starts.
    penalty : float
        λ², in the unit of the matrix's entries.
    """
    kk = np.arange(first, normal.shape[0])
    diag = np.full(kk.size, 2.0 * penalty)
    diag[[0, -1]] = penalty
    normal[kk, kk] += diag
    normal[kk[:-1], kk[1:]] -= penalty
    normal[kk[1:], kk[:-1]] -= penalty


def knee_bias_std_mps2(
    terms: list[FloatArray],
    x: FloatArray,
    knot: NDArray[np.int64],
    frac: FloatArray,
    weight: FloatArray,
    cauchy_scale_mps2: float,
    penalty: float,
    time_s: FloatArray,
) -> FloatArray:
    """Standard errors of the knee fit's four biases ``(b_s, b_t)``, (4,) m/s² (NaN: too few blocks).

    The M-estimator's sandwich ``A⁻¹ B A⁻¹`` at the solution ``x`` under the final weights: A the Cauchy
    loss's curvature (with the δ penalty, a prior), B the outer products of the weighted scores ``Σ w Jᵀρ`` summed
    over blocks of ``KNEE_FIT_SCORE_BLOCK_S`` of recording time, × G/(G − 1) for G blocks (cluster-robust
    standard errors). A plain ``σ² A⁻¹`` treats the samples as independent; the knee's residuals are not:
    the smoothing, a stride's impact and a tilt error run over many samples, and a block of about a stride
    holds them, so a stumble or a noisy stretch widens the interval as it should.

    Parameters
    ----------
    terms : [(m, 6), (m, 6)] float64
        The shank's and thigh's smoothed terms (:func:`_smoothed_terms_kernel`).
    x, knot, frac, weight
        The fit's parameters (p,), the δ spline's knot (m,) and fraction (m,), the final Cauchy weights (m,).
    cauchy_scale_mps2 : float
        The final Cauchy scale c (the weights are ``1 / (1 + ‖ρ‖²/c²)``), m/s².
    penalty : float
        λ² of the δ penalty ``λ² Σ (c_{j+1} − c_j)²``.
    time_s : (m,) float64
        The fitted samples' times, s (increasing).
    """
    block = np.floor((time_s - time_s[0]) / KNEE_FIT_SCORE_BLOCK_S).astype(np.int64)
    _, block = np.unique(block, return_inverse=True)
    n_blocks = int(block.max()) + 1
    if n_blocks < KNEE_FIT_MIN_SCORE_BLOCKS:
        return np.full(4, math.nan)
    p = x.shape[0]
    scores = np.empty((n_blocks, p))
    normal, rhs, rnorm = np.empty((p, p)), np.empty(p), np.empty(knot.shape[0])
    _knee_normal_equations(
        terms[0], terms[1], x, knot, frac, weight, normal, rhs, rnorm, True,
        1.0 / cauchy_scale_mps2**2, block.astype(np.int64), scores,
    )  # fmt: skip
    add_difference_penalty(normal, 8, penalty)
    try:
        # the Cauchy loss bends down for large residuals: an indefinite curvature has no sandwich
        influence = solve_bordered_tridiagonal(normal, np.ascontiguousarray(scores.T), 8, require_spd=True)[
            4:8
        ]
    except np.linalg.LinAlgError:
        return np.full(4, math.nan)
    variance = np.einsum("ig,ig->i", influence, influence) * (n_blocks / (n_blocks - 1))
    return np.asarray(np.sqrt(variance), dtype=np.float64)


STANDING_LEAN_MAX_DEG = 8.0
"""A leg whose hip–ankle line leans more than this while standing (from the segment directions) is not used
for the lean (a sensor far off its segment line, or a poor fit)."""
STANDING_LEAN_SPREAD_MAX_DEG = 4.0
"""Both legs stand with the same lean (feet side by side); legs disagreeing by more than this: lean left at 0."""


@dataclass(frozen=True)
class StandingPosture:
    """One leg's standing posture from :func:`standing_posture`.

    Parameters
    ----------
    knee_flexion_rad : float
        Knee flexion κ = θ_thigh − θ_shank while standing, rad.
    lean_rad : float
        Tilt of the hip–ankle line while standing, rad (same sign convention as θ).
    standing : (n,) bool
        The standing samples both sensors share (what the posture is the mean of).
    fit : KneeFit
    """

    knee_flexion_rad: float
    lean_rad: float
    standing: BoolArray
    fit: KneeFit


def thigh_offset_from_hip_ankle_line_rad(knee_flexion_rad: float, shank_m: float, thigh_m: float) -> float:
    """Angle α between the thigh and the hip–ankle line: ``atan2(L_s sin κ, L_t + L_s cos κ)``.

    Parameters
    ----------
    knee_flexion_rad : float
        Knee flexion κ, rad.
    shank_m, thigh_m : float
        Segment lengths L_s, L_t, m.

    Returns
    -------
    float
        α, rad.
    """
    return math.atan2(shank_m * math.sin(knee_flexion_rad), thigh_m + shank_m * math.cos(knee_flexion_rad))


def segment_tilts_from_posture_rad(
    knee_flexion_rad: float, lean_rad: float, shank_m: float, thigh_m: float
) -> tuple[float, float]:
    """Segment tilts of a leg whose hip–ankle line leans by ``lean_rad`` with the knee flexed by κ.

    ``θ_thigh = lean + α``, ``θ_shank = θ_thigh − κ`` (α from :func:`thigh_offset_from_hip_ankle_line_rad`).

    Parameters
    ----------
    knee_flexion_rad : float
        Knee flexion κ, rad.
    lean_rad : float
        Lean of the hip–ankle line from the vertical (positive: the ankle forward), rad.
    shank_m, thigh_m : float
        Segment lengths, m.

    Returns
    -------
    theta_shank_rad, theta_thigh_rad : float
        θ of the shank and of the thigh, rad.
    """
    th_thigh = lean_rad + thigh_offset_from_hip_ankle_line_rad(knee_flexion_rad, shank_m, thigh_m)
    return th_thigh - knee_flexion_rad, th_thigh


MIN_STANDING_S = 1.0


def standing_of_leg(shank: SegmentSignals, thigh: SegmentSignals) -> BoolArray | None:
    """The leg's standing samples, from its two sensors' standing masks.

    Those both sensors found quiet, or — when they share less than ``MIN_STANDING_S`` — those either found
    quiet (a leg stands still as a whole; PD tremor or a loose strap can keep one sensor from looking quiet,
    cf. :func:`gaitcore.calibration.resolve_leg_sign`).

    Parameters
    ----------
    shank, thigh : SegmentSignals
        The leg's two sensors on a common time base (n samples).

    Returns
    -------
    (n,) bool or None
        The standing samples; None when neither sensor has ``MIN_STANDING_S`` of them.
    """
    masks = [np.asarray(m, dtype=np.bool_) for m in (shank.standing, thigh.standing) if m is not None]
    if not masks:
        return None
    need = max(MIN_STANDING_SAMPLES, round(MIN_STANDING_S * shank.sample_rate_hz))
    both = masks[0] & masks[-1]
    if int(np.count_nonzero(both)) >= need:
        return both
    either = masks[0] | masks[-1]
    return either if int(np.count_nonzero(either)) >= need else None


def standing_posture(
    fit: KneeFit,
    shank: SegmentSignals,
    thigh: SegmentSignals,
    shank_length_m: float,
    thigh_length_m: float,
    thigh_direction_rad: float | None = None,
) -> StandingPosture | None:
    """The leg's standing knee flexion and lean, from the knee fit and the standing gravity direction.

    Each sensor's standing tilt is ``atan2(f̄ − b)`` (mean standing specific force, with the knee fit's bias,
    so the across-gravity bias that standing alone cannot see is removed) minus its segment direction
    (:attr:`KneeFit.shank_direction_rad`, :attr:`KneeFit.thigh_direction_rad`). Their difference is the knee
    flexion κ; the lean of the hip–ankle line follows from the triangle hip–knee–ankle (α).

    Parameters
    ----------
    fit : KneeFit
    shank, thigh : SegmentSignals
        With their ``standing`` masks (:func:`standing_of_leg`).
    shank_length_m, thigh_length_m : float
        Segment lengths, m.
    thigh_direction_rad : float, optional
        The thigh's segment direction in its sensor frame when known from its two joints
        (:func:`thigh_axes_rad`), rad; otherwise the knee → sensor direction.

    Returns
    -------
    StandingPosture or None
        None for a fit that is not :attr:`KneeFit.plausible`, without common standing samples, with
        implausible lever arms (a sensor farther from the knee than its segment is long) or a knee flexion
        outside ``STANDING_KNEE_FLEXION_RANGE_DEG``.
    """
    if not fit.plausible:
        return None
    standing = standing_of_leg(shank, thigh)
    if standing is None:
        return None
    for r, length in ((fit.r_shank_m, shank_length_m), (fit.r_thigh_m, thigh_length_m)):
        if not 0.02 <= float(np.hypot(r[0], r[1])) <= length:
            return None
    f_s = shank.acc_mps2[standing, :2].mean(axis=0) - fit.bias_shank_mps2
    f_t = thigh.acc_mps2[standing, :2].mean(axis=0) - fit.bias_thigh_mps2
    th_s = math.atan2(float(f_s[0]), float(f_s[1])) - fit.shank_direction_rad
    thigh_dir = fit.thigh_direction_rad if thigh_direction_rad is None else thigh_direction_rad
    th_t = math.atan2(float(f_t[0]), float(f_t[1])) - thigh_dir
    kappa = math.remainder(th_t - th_s, 2.0 * math.pi)
    lo, hi = STANDING_KNEE_FLEXION_RANGE_DEG
    if not math.radians(lo) <= kappa <= math.radians(hi):
        return None
    lean = math.remainder(
        th_t - thigh_offset_from_hip_ankle_line_rad(kappa, shank_length_m, thigh_length_m), 2 * math.pi
    )
    return StandingPosture(knee_flexion_rad=kappa, lean_rad=lean, standing=standing, fit=fit)


def common_lean_rad(postures: list[StandingPosture]) -> float:
    """The standing lean shared by the legs: the mean of their leans, 0 when implausible or inconsistent.

    Quiet standing with the feet side by side leans both legs together; a leg leaning more than
    ``STANDING_LEAN_MAX_DEG``, or legs disagreeing by more than ``STANDING_LEAN_SPREAD_MAX_DEG``, point at a
    sensor far off its segment line or a poor fit: then the estimators' assumption (no lean) is kept.

    Parameters
    ----------
    postures : list of StandingPosture
        The legs' standing postures (:func:`standing_posture`).

    Returns
    -------
    float
        The lean, rad (0 without postures, or when implausible or inconsistent).
    """
    leans = [p.lean_rad for p in postures]
    if not leans or max(abs(v) for v in leans) > math.radians(STANDING_LEAN_MAX_DEG):
        return 0.0
    if max(leans) - min(leans) > math.radians(STANDING_LEAN_SPREAD_MAX_DEG):
        return 0.0
    return float(np.mean(leans))


def circular_mean_rad(x: FloatArray) -> float:
    """Circular mean of angles.

    Parameters
    ----------
    x : (n,) float64
        Angles, rad.

    Returns
    -------
    float
        ``atan2(mean sin x, mean cos x)``, rad, in [−π, π].
    """
    return math.atan2(float(np.sin(x).mean()), float(np.cos(x).mean()))
