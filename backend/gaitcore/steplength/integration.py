"""The 2-sensor configuration: step lengths from the shanks' double integration.

Inertial acceleration, double integration between foot-flat phases, the ankle lever fit, strides, and the
steps recovered from them (:func:`integrated_step_lengths`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from gaitcore.anthropometry import SegmentLengths
from gaitcore.conventions import G_MPS2, SIDES, Side, other_side
from gaitcore.errors import ConfigurationError, SignalError
from gaitcore.integrate import cumulative_integral
from gaitcore.jit import njit
from gaitcore.steplength.foot import FootModel, heel_forward_of_ankle_m
from gaitcore.steplength.solve import solve_alternating_steps
from gaitcore.steplength.table import IntArray, StepLength, _as_index_array, step_windows
from gaitcore.types import BoolArray, FloatArray, SegmentSignals, TiltEstimate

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
        detected toe-offs are imprecise enough to put these windows in the wrong phase). Ends fall back
        towards ``"strike"`` where the toe-offs are unknown; a standing period counts as foot flat.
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
        """Validate the fields."""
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
    """``Ω(t)`` and ``R(φ(t))`` as (n, 2, 2).

    The sensor's velocity relative to a fixed pivot is ``Ω ρ`` and its position ``R(φ) ρ`` (ρ: pivot → sensor
    in the sensor frame).
    """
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
    over the second minus over the first (see :func:`ankle_strides_m`)."""  # noqa: D205, D209 (a kernel's docstring is part of its digest)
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
