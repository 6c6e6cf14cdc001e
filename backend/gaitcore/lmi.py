"""LMI gain design for the switched-gain tilt observer of Nouriani, McGovern & Rajamani (Section II).

Model (our conventions, ``docs/conventions.md``): state ``x = (φ, b_ax, b_ay, b_gz)``, input ``u = gyr_z``,

    ẋ = A x + B u,            A = [[0, 0, 0, −1], 0, 0, 0],  B = (1, 0, 0, 0)   (φ̇ = u − b_gz)
    y = C x + h(E x),         C = [[0, 1, 0, 0], [0, 0, 1, 0]],  E = (1, 0, 0, 0)
    h(φ) = (G sin φ, G cos φ)  (specific force; the paper's h with the sign flipped).

Observer ``x̂̇ = A x̂ + B u + L (y − C x̂ − h(E x̂))``; error ``x̃̇ = (A − L C) x̃ − L h̃`` with
``h̃_i = j_i · E x̃`` and ``M_i ≤ j_i ≤ N_i`` (sector bounds of ``∂h_i/∂φ`` over a region of φ).

Two formulations are offered:

``"printed"``
    The paper's LMI (24): the full 4-state model and a single S-procedure multiplier (the paper normalises it
    to 1 by rescaling P). It is **infeasible** in every region: for every constant Jacobian ``J`` in the
    sector, ``x̃ = (1, −j1, −j2, 0)`` satisfies ``(C + J E) x̃ = 0`` and ``A x̃ = 0`` — an unobservable mode
    with eigenvalue 0 that no gain moves, so ``V̇ ≤ −σ V`` cannot hold. :func:`design_gains` reports this with
    the solver status and a reason string naming the unobservable direction.
``"feasible"`` (default)
    One S-procedure multiplier per output (``λ_i ≥ 0``) and, per region, a reduced state: in R1/R3 (both
    outputs monotonic) the state ``(φ, b_ax, b_gz)`` with both outputs; in R2 (``h2`` not monotonic) the state
    ``(φ, b_gz)`` with ``y1`` only. The unestimated states keep zero rows in the embedded 4×2 gain.

The LMI in the variables ``P = Pᵀ ⪰ I`` (normalisation; the LMI is homogeneous), ``Y = P L`` and ``λ``::

    ⎡ AᵀP + PA − CᵀYᵀ − YC + σP − Σ λ_i M_i N_i EᵀE     −Y + Σ λ_i (M_i + N_i)/2 Eᵀe_iᵀ ⎤
    ⎣ (·)ᵀ                                              −diag(λ)                        ⎦  ⪯ −ε I

minimising ``‖Y‖_F`` (an upper bound on ``‖L‖`` since ``P ⪰ I``) keeps the gains small. The returned design is
re-verified with numpy only (``verified_margin``), and the forward-Euler error dynamics
``I + dt (A − L (C + J E))`` are checked at the recording's sample rate over a grid of ``J`` in the sector.
When that check fails, the region is re-solved with the discrete-time Lyapunov condition
``F_dᵀ P F_d ⪯ (1 − σ dt) P`` imposed at the sector's vertices (affine in ``P, Y`` after a Schur complement).

Gains depend only on the configuration and the sample rate: :func:`design_gains` caches them per process.
"""

from __future__ import annotations

import functools
import importlib
import itertools
import math
import time
from dataclasses import dataclass, field
from typing import Any, Final, Literal

import numpy as np
from numpy.typing import NDArray

from gaitcore.conventions import G_MPS2
from gaitcore.errors import ConfigurationError

FloatArray = NDArray[np.float64]
Formulation = Literal["feasible", "printed"]

N_STATES: Final = 4
"""Full state layout (φ, b_ax, b_ay, b_gz)."""
N_OUTPUTS: Final = 2
"""Outputs (y1, y2) = (acc_x, acc_y)."""
STATE_NAMES: Final = ("phi", "b_ax", "b_ay", "b_gz")

A_FULL: Final[FloatArray] = np.array(
    [[0.0, 0.0, 0.0, -1.0], [0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]]
)
"""State matrix (4, 4): φ̇ = u − b_gz, constant biases."""
C_FULL: Final[FloatArray] = np.array([[0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]])
"""Linear output part (2, 4): the accelerometer biases."""
E_FULL: Final[FloatArray] = np.array([[1.0, 0.0, 0.0, 0.0]])
"""Selector (1, 4) of the nonlinearity's argument φ."""

_solve_counter = [0]


def lmi_solve_count() -> int:
    """Number of cvxpy solves performed in this process (for tests of the cache)."""
    return _solve_counter[0]


@dataclass(frozen=True)
class RegionSpec:
    """One constant-gain region of φ and what its observer uses.

    Parameters
    ----------
    name : str
        Label ("R1", "R2", "R3").
    lower_rad, upper_rad : float
        The interval of φ (rad) over which the sector bounds are taken and the certificate holds. Adjacent
        regions must overlap; the observer switches at the middle of the overlap with a hysteresis that must
        fit inside it, so the active gain's certificate covers φ̂ whenever that gain is in use.
    outputs : tuple of int
        Outputs used: indices into (y1, y2) = (acc_x, acc_y). Each must be monotonic on the interval.
    states : tuple of int
        Estimated states of the ``"feasible"`` formulation: indices into (φ, b_ax, b_ay, b_gz); must contain
        0 (φ). The ``"printed"`` formulation always uses all four.
    """

    name: str
    lower_rad: float
    upper_rad: float
    outputs: tuple[int, ...] = (0, 1)
    states: tuple[int, ...] = (0, 1, 3)

    def __post_init__(self) -> None:
        """Validate the fields."""
        if not (math.isfinite(self.lower_rad) and math.isfinite(self.upper_rad)):
            raise ConfigurationError(f"region {self.name}: bounds must be finite")
        if not self.lower_rad < self.upper_rad:
            raise ConfigurationError(f"region {self.name}: lower_rad must be < upper_rad")
        if not (-math.pi / 2 < self.lower_rad and self.upper_rad < math.pi / 2):
            raise ConfigurationError(f"region {self.name}: must lie inside (−90°, 90°) where y1 is monotonic")
        if not self.outputs or len(set(self.outputs)) != len(self.outputs) or not set(self.outputs) <= {0, 1}:
            raise ConfigurationError(f"region {self.name}: outputs must be distinct indices in {{0, 1}}")
        if tuple(sorted(self.outputs)) != self.outputs:
            raise ConfigurationError(f"region {self.name}: outputs must be sorted")
        if (
            0 not in self.states
            or len(set(self.states)) != len(self.states)
            or not set(self.states) <= {0, 1, 2, 3}
            or tuple(sorted(self.states)) != self.states
        ):
            raise ConfigurationError(
                f"region {self.name}: states must be sorted distinct indices in {{0..3}} containing 0"
            )


def _deg(x: float) -> float:
    return math.radians(x)


DEFAULT_REGIONS: Final[tuple[RegionSpec, ...]] = (
    RegionSpec("R1", _deg(-80.0), _deg(-6.0), outputs=(0, 1), states=(0, 1, 3)),
    RegionSpec("R2", _deg(-10.0), _deg(10.0), outputs=(0,), states=(0, 3)),
    RegionSpec("R3", _deg(6.0), _deg(80.0), outputs=(0, 1), states=(0, 1, 3)),
)
"""Default regions covering the shank/thigh range ±80°; switching at ±8° with up to ±2° hysteresis."""


@dataclass(frozen=True)
class LmiDesignConfig:
    """Frozen configuration of the gain design (hashable: it is the cache key together with the rate).

    Parameters
    ----------
    regions : tuple of RegionSpec
        Sorted by ``lower_rad``; consecutive regions overlap.
    sigma_per_s : float
        Convergence rate σ of ``V̇ ≤ −σ V`` (1/s); the error decays at ``σ/2``. Paper: 0.45.
    formulation : {"feasible", "printed"}
        See the module docstring.
    strictness : float
        ε of the strict inequality ``S ⪯ −ε I`` (with ``P ⪰ I``).
    n_grid : int
        Grid points per output along the sector for the numerical checks (vertices always included).
    solver : str
        cvxpy solver name.
    """

    regions: tuple[RegionSpec, ...] = DEFAULT_REGIONS
    sigma_per_s: float = 0.45
    formulation: Formulation = "feasible"
    strictness: float = 1e-3
    n_grid: int = 9
    solver: str = "CLARABEL"

    def __post_init__(self) -> None:
        """Validate the fields."""
        if not self.regions:
            raise ConfigurationError("LmiDesignConfig: at least one region is required")
        for a, b in itertools.pairwise(self.regions):
            if not a.lower_rad < b.lower_rad:
                raise ConfigurationError("LmiDesignConfig: regions must be sorted by lower_rad")
            if not b.lower_rad < a.upper_rad:
                raise ConfigurationError(
                    f"LmiDesignConfig: regions {a.name} and {b.name} must overlap (room for hysteresis)"
                )
        if not (self.sigma_per_s >= 0.0 and math.isfinite(self.sigma_per_s)):
            raise ConfigurationError("LmiDesignConfig: sigma_per_s must be finite and >= 0")
        if self.formulation not in ("feasible", "printed"):
            raise ConfigurationError(f"LmiDesignConfig: unknown formulation {self.formulation!r}")
        if not self.strictness > 0.0:
            raise ConfigurationError("LmiDesignConfig: strictness must be > 0")
        if self.n_grid < 2:
            raise ConfigurationError("LmiDesignConfig: n_grid must be >= 2")

    @property
    def switch_boundaries_rad(self) -> tuple[float, ...]:
        """Switching thresholds between consecutive regions: the middle of each overlap, rad."""
        return tuple(0.5 * (b.lower_rad + a.upper_rad) for a, b in itertools.pairwise(self.regions))

    @property
    def overlap_half_widths_rad(self) -> tuple[float, ...]:
        """Half-width of each overlap, rad: the largest hysteresis the certificate allows."""
        return tuple(0.5 * (a.upper_rad - b.lower_rad) for a, b in itertools.pairwise(self.regions))


def _range_of(fun: Any, lower: float, upper: float, critical: list[float]) -> tuple[float, float]:
    pts = [lower, upper, *[c for c in critical if lower < c < upper]]
    vals = [float(fun(p)) for p in pts]
    return min(vals), max(vals)


def sector_bounds(lower_rad: float, upper_rad: float) -> tuple[FloatArray, FloatArray]:
    """Bounds ``M ≤ ∂h/∂φ ≤ N`` of ``h(φ) = (G sin φ, G cos φ)`` over ``[lower_rad, upper_rad]``.

    Parameters
    ----------
    lower_rad, upper_rad : float
        Interval of φ, rad.

    Returns
    -------
    M_mps2, N_mps2 : (2,) float64
        Lower and upper bounds of ``(G cos φ, −G sin φ)``, m/s² per rad.
    """
    k = range(-2, 3)
    j1 = _range_of(lambda p: G_MPS2 * math.cos(p), lower_rad, upper_rad, [i * math.pi for i in k])
    j2 = _range_of(
        lambda p: -G_MPS2 * math.sin(p), lower_rad, upper_rad, [math.pi / 2 + i * math.pi for i in k]
    )
    return np.array([j1[0], j2[0]]), np.array([j1[1], j2[1]])


@dataclass(frozen=True, eq=False)
class GainDesign:
    """Design result of one region.

    Parameters
    ----------
    region : RegionSpec
    formulation : {"feasible", "printed"}
    status : str
        cvxpy status of the final solve ("optimal", "infeasible", ...).
    success : bool
        Solver optimal, ``verified_margin < 0`` and ``discrete_spectral_radius < 1``.
    gain : (4, 2) float64
        Observer gain in the full layout (rows φ [rad/s per m/s²], b_ax, b_ay [1/s], b_gz [rad/s² per m/s²];
        columns y1, y2); zero rows/columns for unestimated states/unused outputs. Zeros on failure.
    lyapunov_matrix : (k, k) float64
        Lyapunov matrix over the reduced state ``state_indices`` (empty when the solve failed).
    multipliers : (m,) float64
        S-procedure multipliers λ per used output (the printed formulation repeats its single one).
    state_indices, output_indices : tuple of int
        Reduced state (into φ, b_ax, b_ay, b_gz) and used outputs (into y1, y2).
    sector_lower_mps2, sector_upper_mps2 : (m,) float64
        Sector bounds ``M_i, N_i`` of ``∂h_i/∂φ`` for the used outputs.
    verified_margin : float
        Largest eigenvalue of the LMI matrix evaluated with numpy from the returned P, L = P⁻¹Y and λ
        (< 0 certifies ``V̇ ≤ −σV``); NaN when no solution.
    lyapunov_grid_margin : float
        Largest eigenvalue of ``F_Jᵀ P + P F_J + σ P`` over the J grid (``F_J = A − L(C + J E)``); NaN if none.
    discrete_spectral_radius : float
        Largest spectral radius of ``I + dt F_J`` over the J grid at the design sample rate.
    discrete_lyapunov_margin : float
        Largest eigenvalue of ``F_dᵀ P F_d − P`` over the grid, normalised by ``λ_max(P)`` (< 0: V decreases
        every step for every Jacobian in the sector; convexity makes the vertices sufficient).
    discrete_constrained : bool
        True when the discrete-time condition had to be added to the LMI at this sample rate.
    reason : str
        Human-readable explanation (why it failed, or a summary of the certificate).
    """

    region: RegionSpec
    formulation: Formulation
    status: str
    success: bool
    gain: FloatArray
    lyapunov_matrix: FloatArray
    multipliers: FloatArray
    state_indices: tuple[int, ...]
    output_indices: tuple[int, ...]
    sector_lower_mps2: FloatArray
    sector_upper_mps2: FloatArray
    verified_margin: float
    lyapunov_grid_margin: float
    discrete_spectral_radius: float
    discrete_lyapunov_margin: float
    discrete_constrained: bool
    reason: str


@dataclass(frozen=True, eq=False)
class SwitchedGains:
    """Gains of all regions for one configuration at one sample rate (cached by :func:`design_gains`).

    Parameters
    ----------
    config : LmiDesignConfig
    sample_rate_hz : float
    designs : tuple of GainDesign
        One per region, in the order of ``config.regions``.
    design_time_s : float
        Wall time of the design (solves + checks), s.
    """

    config: LmiDesignConfig
    sample_rate_hz: float
    designs: tuple[GainDesign, ...]
    design_time_s: float = field(default=0.0)

    @property
    def success(self) -> bool:
        """True when every region is certified (continuous and discrete)."""
        return all(d.success for d in self.designs)

    @property
    def reason(self) -> str:
        """Concatenated reasons of the failed regions ("" when all succeeded)."""
        return "; ".join(f"{d.region.name}: {d.reason}" for d in self.designs if not d.success)

    def gain_stack(self) -> FloatArray:
        """Gains of all regions, (K, 4, 2) float64, C-contiguous (a fresh copy)."""
        return np.ascontiguousarray(np.stack([d.gain for d in self.designs]))


# --------------------------------------------------------------------------------------------- matrices


def _reduced_matrices(
    spec: RegionSpec, formulation: Formulation
) -> tuple[tuple[int, ...], tuple[int, ...], FloatArray, FloatArray, FloatArray]:
    states = (0, 1, 2, 3) if formulation == "printed" else spec.states
    outputs = spec.outputs
    S = list(states)
    out_idx = list(outputs)
    A = A_FULL[np.ix_(S, S)]
    C = C_FULL[np.ix_(out_idx, S)]
    E = E_FULL[:, S]
    return states, outputs, A, C, E


def _jacobian_grid(M: FloatArray, N: FloatArray, n_grid: int) -> list[FloatArray]:
    axes = [np.linspace(lo, hi, n_grid) for lo, hi in zip(M, N, strict=True)]
    return [np.array(p, dtype=np.float64).reshape(-1, 1) for p in itertools.product(*axes)]


def unobservable_directions(A: FloatArray, C_J: FloatArray, tol: float = 1e-9) -> FloatArray:
    """Basis of the unobservable subspace of ``(A, C_J)``.

    Parameters
    ----------
    A : (k, k) float64
    C_J : (m, k) float64
        Linearised output matrix ``C + J E``.

    Returns
    -------
    (k, r) float64
        Orthonormal basis (r = 0 when observable).
    """
    k = A.shape[0]
    blocks = [C_J]
    for _ in range(k - 1):
        blocks.append(blocks[-1] @ A)
    obs = np.vstack(blocks)
    _, s, vt = np.linalg.svd(obs)
    scale = max(1.0, float(s[0]) if s.size else 1.0)
    rank = int(np.sum(s > tol * scale))
    return np.ascontiguousarray(vt[rank:].T)


def lmi_matrix(
    A: FloatArray,
    C: FloatArray,
    E: FloatArray,
    P: FloatArray,
    L: FloatArray,
    multipliers: FloatArray,
    M: FloatArray,
    N: FloatArray,
    sigma_per_s: float,
) -> FloatArray:
    """The S-procedure LMI matrix evaluated numerically (numpy only).

    Parameters
    ----------
    A : (k, k); C : (m, k); E : (1, k); P : (k, k); L : (k, m); multipliers, M, N : (m,)
    sigma_per_s : float

    Returns
    -------
    (k + m, k + m) float64, symmetric. Negative definite certifies ``V̇ ≤ −σV`` in the sector.
    """
    m = C.shape[0]
    F = A - L @ C
    s11 = F.T @ P + P @ F + sigma_per_s * P
    s12 = -P @ L
    for i in range(m):
        e_i = np.zeros((1, m))
        e_i[0, i] = 1.0
        s11 = s11 - multipliers[i] * M[i] * N[i] * (E.T @ E)
        s12 = s12 + multipliers[i] * 0.5 * (M[i] + N[i]) * (E.T @ e_i)
    S = np.block([[s11, s12], [s12.T, -np.diag(multipliers)]])
    return np.asarray(0.5 * (S + S.T), dtype=np.float64)


# ------------------------------------------------------------------------------------------------ solve


@dataclass(frozen=True, eq=False)
class _Solution:
    status: str
    P: FloatArray | None
    Y: FloatArray | None
    multipliers: FloatArray | None


def _solve(
    A: FloatArray,
    C: FloatArray,
    E: FloatArray,
    M: FloatArray,
    N: FloatArray,
    sigma_per_s: float,
    single_multiplier: bool,
    strictness: float,
    solver: str,
    discrete_dt_s: float | None,
) -> _Solution:
    cp: Any = importlib.import_module("cvxpy")

    _solve_counter[0] += 1
    k, m = A.shape[0], C.shape[0]
    P = cp.Variable((k, k), symmetric=True)
    Y = cp.Variable((k, m))
    lam = cp.Variable(1 if single_multiplier else m, nonneg=True)
    lams = [lam[0] if single_multiplier else lam[i] for i in range(m)]
    s11 = A.T @ P + P @ A - C.T @ Y.T - Y @ C + sigma_per_s * P
    s12 = -Y
    for i in range(m):
        e_i = np.zeros((1, m))
        e_i[0, i] = 1.0
        s11 = s11 - lams[i] * (M[i] * N[i]) * (E.T @ E)
        s12 = s12 + lams[i] * (0.5 * (M[i] + N[i])) * (E.T @ e_i)
    s22 = -cp.diag(cp.hstack(lams))
    S = cp.bmat([[s11, s12], [s12.T, s22]])
    constraints = [P >> np.eye(k), 0.5 * (S + S.T) << -strictness * np.eye(k + m)]
    if discrete_dt_s is not None:
        dt = discrete_dt_s
        for J in _jacobian_grid(M, N, 2):  # vertices suffice: the Schur form is affine in J
            C_J = C + J @ E
            PF = P + dt * (P @ A - Y @ C_J)
            D = cp.bmat([[(1.0 - sigma_per_s * dt) * P, PF.T], [PF, P]])
            constraints.append(0.5 * (D + D.T) >> strictness * dt * np.eye(2 * k))
    problem = cp.Problem(cp.Minimize(cp.norm(Y, "fro")), constraints)
    try:
        problem.solve(solver=solver)
    except cp.error.SolverError as exc:
        return _Solution(f"solver_error: {exc}", None, None, None)
    status = str(problem.status)
    if status not in ("optimal", "optimal_inaccurate") or P.value is None or Y.value is None:
        return _Solution(status, None, None, None)
    lam_v = np.asarray(lam.value, dtype=np.float64).reshape(-1)
    lam_full = np.full(m, lam_v[0]) if single_multiplier else lam_v
    return _Solution(
        status,
        np.asarray(0.5 * (P.value + P.value.T), dtype=np.float64),
        np.asarray(Y.value, dtype=np.float64).reshape(k, m),
        np.maximum(lam_full, 0.0),
    )


@functools.lru_cache(maxsize=128)
def _solve_cached(
    spec: RegionSpec,
    formulation: Formulation,
    sigma_per_s: float,
    strictness: float,
    solver: str,
    discrete_dt_s: float | None,
) -> _Solution:
    _, _, A, C, E = _reduced_matrices(spec, formulation)
    M, N = sector_bounds(spec.lower_rad, spec.upper_rad)
    out_idx = list(spec.outputs)
    return _solve(
        A,
        C,
        E,
        M[out_idx],
        N[out_idx],
        sigma_per_s,
        formulation == "printed",
        strictness,
        solver,
        discrete_dt_s,
    )


def _fmt(v: FloatArray) -> str:
    return "(" + ", ".join(f"{x:+.3f}" for x in v) + ")"


def _design_region(spec: RegionSpec, config: LmiDesignConfig, sample_rate_hz: float) -> GainDesign:
    formulation = config.formulation
    states, outputs, A, C, E = _reduced_matrices(spec, formulation)
    M_all, N_all = sector_bounds(spec.lower_rad, spec.upper_rad)
    out_idx = list(outputs)
    M, N = M_all[out_idx], N_all[out_idx]
    k, m = A.shape[0], C.shape[0]
    dt = 1.0 / sample_rate_hz

    def failed(status: str, reason: str, lam: FloatArray | None = None) -> GainDesign:
        return GainDesign(
            region=spec,
            formulation=formulation,
            status=status,
            success=False,
            gain=np.zeros((N_STATES, N_OUTPUTS)),
            lyapunov_matrix=np.zeros((0, 0)),
            multipliers=np.zeros(m) if lam is None else lam,
            state_indices=states,
            output_indices=outputs,
            sector_lower_mps2=M,
            sector_upper_mps2=N,
            verified_margin=math.nan,
            lyapunov_grid_margin=math.nan,
            discrete_spectral_radius=math.nan,
            discrete_lyapunov_margin=math.nan,
            discrete_constrained=False,
            reason=reason,
        )

    if np.any((M < 0.0) & (N > 0.0)):
        bad = [f"y{o + 1}" for o, lo, hi in zip(outputs, M, N, strict=True) if lo < 0.0 < hi]
        return failed(
            "not_solved",
            f"{', '.join(bad)} not monotonic on [{spec.lower_rad:.3f}, "
            f"{spec.upper_rad:.3f}] rad (∂h/∂φ changes sign), so no sector certificate exists",
        )

    # Structural pre-check (PBH): an unobservable mode at a constant Jacobian rules out V̇ ≤ −σV.
    J_mid = (0.5 * (M + N)).reshape(-1, 1)
    unobs = unobservable_directions(A, C + J_mid @ E)
    structural = ""
    if unobs.shape[1] > 0:
        # The unobservable direction with the largest φ component (φ-normalised when it has one).
        v = unobs @ unobs[0, :]
        if abs(v[0]) < 1e-9:
            v = unobs[:, 0]
        v = v / (v[0] if abs(v[0]) >= 1e-9 else v[int(np.argmax(np.abs(v)))])
        d = np.zeros(N_STATES)
        d[list(states)] = v
        structural = (
            f"unobservable mode: for the constant Jacobian J = {_fmt(J_mid.ravel())} m/s² in the sector, the "
            f"direction x̃ = {_fmt(d)} in (φ, b_ax, b_ay, b_gz) (unobservable subspace of dimension "
            f"{unobs.shape[1]}) has (C + J E) x̃ = 0 and A x̃ = 0 (eigenvalue 0,"
            " the same for every gain L), so V̇ ≤ −σV cannot hold for σ ≥ 0 — the outputs used cannot separate"
            " the angle from the accelerometer biases (one gravity vector: 2 equations, 3 unknowns)"
        )

    sol = _solve_cached(spec, formulation, config.sigma_per_s, config.strictness, config.solver, None)
    discrete_constrained = False
    if sol.P is None:
        why = structural or "the LMI has no solution with this sector and σ"
        label = "printed LMI (24)" if formulation == "printed" else "LMI"
        return failed(sol.status, f"{label} infeasible (solver {config.solver}: {sol.status}); {why}")

    def checks(s: _Solution) -> tuple[FloatArray, FloatArray, float, float, float, float]:
        assert s.P is not None
        assert s.Y is not None
        assert s.multipliers is not None
        P = s.P
        L = np.asarray(np.linalg.solve(P, s.Y), dtype=np.float64)
        margin = float(
            np.max(np.linalg.eigvalsh(lmi_matrix(A, C, E, P, L, s.multipliers, M, N, config.sigma_per_s)))
        )
        grid_margin = -math.inf
        rho = 0.0
        d_margin = -math.inf
        p_max = float(np.max(np.linalg.eigvalsh(P)))
        for J in _jacobian_grid(M, N, config.n_grid):
            F = A - L @ (C + J @ E)
            grid_margin = max(
                grid_margin, float(np.max(np.linalg.eigvalsh(F.T @ P + P @ F + config.sigma_per_s * P)))
            )
            Fd = np.eye(k) + dt * F
            rho = max(rho, float(np.max(np.abs(np.linalg.eigvals(Fd)))))
            d_margin = max(d_margin, float(np.max(np.linalg.eigvalsh(Fd.T @ P @ Fd - P))) / p_max)
        return P, L, margin, grid_margin, rho, d_margin

    P, L, margin, grid_margin, rho, d_margin = checks(sol)
    if not (rho < 1.0 and d_margin < 0.0):
        sol_d = _solve_cached(spec, formulation, config.sigma_per_s, config.strictness, config.solver, dt)
        if sol_d.P is not None:
            sol = sol_d
            discrete_constrained = True
            P, L, margin, grid_margin, rho, d_margin = checks(sol)
    assert sol.multipliers is not None
    gain = np.zeros((N_STATES, N_OUTPUTS))
    gain[np.ix_(list(states), list(outputs))] = L
    success = sol.status == "optimal" and margin < 0.0 and rho < 1.0
    if success:
        reason = (
            f"certified: V̇ ≤ −{config.sigma_per_s:g}V for ∂h/∂φ in [{_fmt(M)}, {_fmt(N)}] m/s²; "
            f"LMI max eigenvalue {margin:.3g}; discrete spectral radius {rho:.6f} at {sample_rate_hz:g} Hz"
        )
    else:
        reason = (
            f"not certified: status {sol.status}, LMI max eigenvalue {margin:.3g}, discrete spectral radius "
            f"{rho:.6f} at {sample_rate_hz:g} Hz"
        )
    return GainDesign(
        region=spec,
        formulation=formulation,
        status=sol.status,
        success=success,
        gain=gain,
        lyapunov_matrix=P,
        multipliers=sol.multipliers,
        state_indices=states,
        output_indices=outputs,
        sector_lower_mps2=M,
        sector_upper_mps2=N,
        verified_margin=margin,
        lyapunov_grid_margin=grid_margin,
        discrete_spectral_radius=rho,
        discrete_lyapunov_margin=d_margin,
        discrete_constrained=discrete_constrained,
        reason=reason,
    )


def _freeze(design: GainDesign) -> GainDesign:
    for arr in (
        design.gain,
        design.lyapunov_matrix,
        design.multipliers,
        design.sector_lower_mps2,
        design.sector_upper_mps2,
    ):
        arr.setflags(write=False)
    return design


@functools.lru_cache(maxsize=64)
def _design_gains_cached(config: LmiDesignConfig, sample_rate_hz: float) -> SwitchedGains:
    t0 = time.perf_counter()
    designs = tuple(_freeze(_design_region(spec, config, sample_rate_hz)) for spec in config.regions)
    return SwitchedGains(config, sample_rate_hz, designs, time.perf_counter() - t0)


def design_gains(config: LmiDesignConfig | None = None, sample_rate_hz: float = 100.0) -> SwitchedGains:
    """Design (or fetch from the per-process cache) the switched gains for ``config`` at ``sample_rate_hz``.

    Parameters
    ----------
    config : LmiDesignConfig, optional
        Defaults to ``LmiDesignConfig()`` (feasible formulation, σ = 0.45, regions ±80°).
    sample_rate_hz : float
        The recording's sample rate, Hz (the discrete-time check depends on it).

    Returns
    -------
    SwitchedGains
        The same object for the same (config, rate) within a process. Infeasible regions are reported with
        ``success=False`` and a reason (the ``"printed"`` formulation always is); nothing is raised for them.

    Raises
    ------
    ConfigurationError
        When ``sample_rate_hz`` is not a positive finite number.
    """
    if not (math.isfinite(sample_rate_hz) and sample_rate_hz > 0.0):
        raise ConfigurationError(f"sample_rate_hz must be positive and finite, got {sample_rate_hz}")
    return _design_gains_cached(config if config is not None else LmiDesignConfig(), float(sample_rate_hz))
