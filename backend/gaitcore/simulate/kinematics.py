"""Leg kinematics on a fine time grid: feet, hip, two-link inverse kinematics, heading and world positions.

Conventions (``docs/conventions.md``): unrolled sagittal frame x forward (facing), y up, z to the right;
tilt θ of a segment is the angle of its proximal→distal line from the downward vertical, positive with the
distal end forward, so the distal end sits at ``proximal + L·(sin θ, −cos θ)``. The world frame is the unrolled
frame turned by the heading h about +Y: ``p_world = o(t) + R_y(h) p_unrolled``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import cumulative_trapezoid
from scipy.ndimage import convolve1d, minimum_filter1d

from gaitcore.conventions import SIDES, Side
from gaitcore.errors import ConfigurationError
from gaitcore.simulate.config import GaitScenario
from gaitcore.simulate.plan import (
    HIP_SMOOTH_S,
    ROCKER_END_RATE,
    TREMBLE_HIP_M,
    TREMBLE_PITCH_RAD,
    Freeze,
    Plan,
    Stance,
    leg_reach_m,
    rocker_off,
)
from gaitcore.types import BoolArray, FloatArray

FINE_RATE_MIN_HZ = 1000.0
"""The internal grid runs at the smallest integer multiple of the output rate that is >= this."""


def smoothstep(u: FloatArray) -> FloatArray:
    """Quintic 0→1 ramp on [0, 1] with zero first and second derivatives at both ends (clipped outside)."""
    v = np.clip(u, 0.0, 1.0)
    return v * v * v * (10.0 - 15.0 * v + 6.0 * v * v)


def smoothstep_rate(u: FloatArray) -> FloatArray:
    """Derivative of :func:`smoothstep` with respect to ``u`` (zero outside [0, 1])."""
    v = np.clip(u, 0.0, 1.0)
    return 30.0 * v * v * (1.0 - v) ** 2


def _bump_early(u: FloatArray) -> FloatArray:
    """``s³(1−s)⁷`` scaled to a peak of 1 (at s = 0.3); C2 at both ends, zero outside [0, 1]."""
    v = np.clip(u, 0.0, 1.0)
    peak = 0.3**3 * 0.7**7
    out: FloatArray = v**3 * (1.0 - v) ** 7 / peak
    return out


def _bump(u: FloatArray) -> FloatArray:
    """``64 s³(1−s)³``: symmetric C2 bump with a peak of 1 at s = 1/2, zero outside [0, 1]."""
    v = np.clip(u, 0.0, 1.0)
    return 64.0 * v**3 * (1.0 - v) ** 3


@dataclass(frozen=True)
class FootGeometry:
    """Foot offsets with the foot flat, relative to the ankle, m.

    Heel ``(−heel_back_m, −ankle_height_m)`` and ball of the foot ``(toe_forward_m, −ankle_height_m)``.
    """

    heel_back_m: float
    ankle_height_m: float
    toe_forward_m: float

    def ankle_from_contact(self, heel_x_m: float, pitch_rad: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Ankle (x, y) of a foot on the ground whose flat-foot heel is at ``heel_x_m``, for pitch β.

        β ≥ 0 (toes up): the foot rotates about its heel; β < 0: about the ball of the foot.
        """
        c, s = np.cos(pitch_rad), np.sin(pitch_rad)
        hb, ha, tf = self.heel_back_m, self.ankle_height_m, self.toe_forward_m
        # heel pivot: A = heel − R(β)(−hb, −ha)
        hx = heel_x_m + hb * c - ha * s
        hy = hb * s + ha * c
        # toe pivot: A = toe − R(β)(tf, −ha), toe = (heel_x + hb + tf, 0)
        tx = heel_x_m + hb + tf - (tf * c + ha * s)
        ty = -(tf * s - ha * c)
        up = pitch_rad >= 0.0
        return np.where(up, hx, tx), np.where(up, hy, ty)

    def ankle_motion(
        self, heel_x_m: float, pitch_rad: float, rate_radps: float
    ) -> tuple[tuple[float, float], tuple[float, float], tuple[float, float]]:
        """Ankle position, velocity and acceleration of a grounded foot pitching at ``rate_radps`` (β̈ = 0)."""
        hb, ha, tf = self.heel_back_m, self.ankle_height_m, self.toe_forward_m
        if pitch_rad >= 0.0:
            pivot, r = (heel_x_m, 0.0), (-hb, -ha)
        else:
            pivot, r = (heel_x_m + hb + tf, 0.0), (tf, -ha)
        c, s = math.cos(pitch_rad), math.sin(pitch_rad)
        rot = (c * r[0] - s * r[1], s * r[0] + c * r[1])  # R(β) r
        drot = (-s * r[0] - c * r[1], c * r[0] - s * r[1])  # R'(β) r
        pos = (pivot[0] - rot[0], pivot[1] - rot[1])
        vel = (-drot[0] * rate_radps, -drot[1] * rate_radps)
        acc = (rot[0] * rate_radps**2, rot[1] * rate_radps**2)
        return pos, vel, acc

    def points(
        self, ankle_x: FloatArray, ankle_y: FloatArray, pitch_rad: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Heel and ball-of-foot positions ``(heel_x, heel_y, toe_x, toe_y)`` for a foot at the ankle."""
        c, s = np.cos(pitch_rad), np.sin(pitch_rad)
        hb, ha, tf = self.heel_back_m, self.ankle_height_m, self.toe_forward_m
        heel_x = ankle_x - hb * c + ha * s
        heel_y = ankle_y - hb * s - ha * c
        toe_x = ankle_x + tf * c + ha * s
        toe_y = ankle_y + tf * s - ha * c
        return heel_x, heel_y, toe_x, toe_y


def _pitch_profile(stance: Stance, t_s: FloatArray) -> FloatArray:
    beta = np.zeros_like(t_s)
    if stance.pitch_on_rad != 0.0 and math.isfinite(stance.t_on_s):
        u = (t_s - stance.t_on_s) / stance.on_rocker_s
        beta += stance.pitch_on_rad * rocker_off(1.0 - u)
    if stance.pitch_off_rad != 0.0 and math.isfinite(stance.t_off_s):
        t_ho = stance.t_off_s - stance.off_rocker_s
        beta += stance.pitch_off_rad * rocker_off((t_s - t_ho) / stance.off_rocker_s)
    return beta


def stance_pitch(stance: Stance, t_s: FloatArray, freezes: list[Freeze], side: Side) -> FloatArray:
    """Foot pitch β(t) of a stance phase (contact rocker → flat → off rocker, plus freezing tremble), rad."""
    beta = _pitch_profile(stance, t_s)
    phase0 = 0.0 if side == "left" else 0.5 * math.pi
    for fr in freezes:
        if fr.t_e <= stance.t_on_s or fr.t_s >= stance.t_off_s:
            continue
        tremble = np.sin(math.pi * fr.tremble_hz * (t_s - fr.t_s) + phase0) ** 2
        beta -= TREMBLE_PITCH_RAD * _freeze_envelope(fr, t_s) * tremble
    return beta


def _pitch_rate_at_lift(stance: Stance) -> float:
    """β̇ at lift-off (β̈ is 0 there)."""
    return stance.pitch_off_rad * ROCKER_END_RATE / stance.off_rocker_s


def _pitch_rate_at_contact(stance: Stance) -> float:
    """β̇ at initial contact (β̈ is 0 there)."""
    return -stance.pitch_on_rad * ROCKER_END_RATE / stance.on_rocker_s


def hermite5(
    p0: float, v0: float, a0: float, p1: float, v1: float, a1: float, dur: float, u: FloatArray
) -> FloatArray:
    """Quintic with position, rate and acceleration ``(p, v, a)`` given at u = 0 and u = 1 (time = u·dur)."""
    u2 = u * u
    u3 = u2 * u
    h0 = 1.0 - u3 * (10.0 - 15.0 * u + 6.0 * u2)
    h1 = u - u3 * (6.0 - 8.0 * u + 3.0 * u2)
    h2 = 0.5 * u2 - u3 * (1.5 - 1.5 * u + 0.5 * u2)
    h3 = u3 * (0.5 - u + 0.5 * u2)
    h4 = u3 * (-4.0 + 7.0 * u - 3.0 * u2)
    h5 = 1.0 - h0
    out: FloatArray = h0 * p0 + h5 * p1 + dur * (h1 * v0 + h4 * v1) + dur * dur * (h2 * a0 + h3 * a1)
    return out


def _freeze_envelope(fr: Freeze, t_s: FloatArray) -> FloatArray:
    ramp = min(0.25, (fr.t_e - fr.t_s) / 3.0)
    return smoothstep((t_s - fr.t_s) / ramp) * smoothstep((fr.t_e - t_s) / ramp)


def quintic_hermite(knots: list[tuple[float, float, bool]], t_s: FloatArray) -> FloatArray:
    """C2 interpolation through ``(t, x, at_rest)`` knots.

    Velocities are centred secants (0 at rest knots), accelerations 0 at every knot.
    """
    tk = np.array([k[0] for k in knots])
    xk = np.array([k[1] for k in knots])
    rest = np.array([k[2] for k in knots])
    if np.any(np.diff(tk) <= 0):
        raise ConfigurationError("simulate: hip knots are not strictly increasing (events overlap)")
    vk = np.zeros_like(xk)
    vk[1:-1] = (xk[2:] - xk[:-2]) / (tk[2:] - tk[:-2])
    vk[rest] = 0.0
    vk[0] = vk[-1] = 0.0
    idx = np.clip(np.searchsorted(tk, t_s, side="right") - 1, 0, len(tk) - 2)
    h = tk[idx + 1] - tk[idx]
    u = np.clip((t_s - tk[idx]) / h, 0.0, 1.0)
    u3 = u**3
    h0 = 1.0 - u3 * (10.0 - 15.0 * u + 6.0 * u * u)
    h5 = 1.0 - h0
    h1 = u - u3 * (6.0 - 8.0 * u + 3.0 * u * u)
    h4 = u3 * (-4.0 + 7.0 * u - 3.0 * u * u)
    out: FloatArray = h0 * xk[idx] + h5 * xk[idx + 1] + h * (h1 * vk[idx] + h4 * vk[idx + 1])
    return out


def _triweight_smooth(x: FloatArray, n_half: int) -> FloatArray:
    u = np.arange(-n_half, n_half + 1) / (n_half + 1.0)
    w = (1.0 - u * u) ** 3
    w /= w.sum()
    out: FloatArray = convolve1d(x, w, mode="nearest")
    return out


@dataclass(frozen=True)
class LegKinematics:
    """Fine-grid kinematics of one leg in the unrolled frame (all arrays ``(N,)``)."""

    hip_x_m: FloatArray
    hip_y_m: FloatArray
    knee_x_m: FloatArray
    knee_y_m: FloatArray
    ankle_x_m: FloatArray
    ankle_y_m: FloatArray
    heel_x_m: FloatArray
    heel_y_m: FloatArray
    toe_x_m: FloatArray
    toe_y_m: FloatArray
    pitch_rad: FloatArray
    thigh_tilt_rad: FloatArray
    shank_tilt_rad: FloatArray
    contact: BoolArray
    lateral_z_m: float


@dataclass(frozen=True)
class Kinematics:
    """Fine-grid kinematics of the whole session."""

    t_s: FloatArray
    fine_rate_hz: float
    decimation: int
    pad: int
    n_out: int
    legs: dict[Side, LegKinematics]
    heading_rad: FloatArray
    heading_rate_radps: FloatArray
    offset_x_m: FloatArray
    offset_z_m: FloatArray
    geometry: FootGeometry

    @property
    def out_index(self) -> np.ndarray:
        """Fine-grid indices of the output samples."""
        return self.pad + self.decimation * np.arange(self.n_out)


def _ground_clearance_lift(
    geom: FootGeometry, x: FloatArray, y: FloatArray, beta: FloatArray, u: FloatArray
) -> FloatArray:
    """Extra C2 ankle lift that keeps the heel and the ball of the swinging foot above the floor.

    Right after lift-off and right before contact the foot still rotates about its pivot, which can dip
    the pivot below the floor by a few millimetres; two end-weighted bumps scaled to the dip remove it.
    """
    lift = np.zeros_like(u)
    _, heel_y, _, toe_y = geom.points(x, y, beta)
    dip = np.maximum(0.0, -np.minimum(heel_y, toe_y))
    if u.size == 0 or dip.max() <= 0.0:
        return lift
    v = np.clip(u, 1e-9, 1.0 - 1e-9)
    early = v**3 * (1.0 - v) ** 7 / (0.3**3 * 0.7**7)
    late = v**7 * (1.0 - v) ** 3 / (0.7**7 * 0.3**3)
    first = v < 0.5
    # only where the bumps have some size (a dip within ~2 % of the swing ends is sub-millimetre)
    k_early = float(np.max(np.where(first & (early > 0.02), dip / early, 0.0), initial=0.0))
    k_late = float(np.max(np.where(~first & (late > 0.02), dip / late, 0.0), initial=0.0))
    lift += 1.02 * (min(k_early, 0.05) * early + min(k_late, 0.05) * late)
    return lift


def _foot(
    plan: Plan, side: Side, t: FloatArray, geom: FootGeometry
) -> tuple[FloatArray, FloatArray, FloatArray, BoolArray]:
    n = t.shape[0]
    ax = np.full(n, np.nan)
    ay = np.full(n, np.nan)
    pitch = np.zeros(n)
    contact = np.zeros(n, dtype=bool)
    for st in plan.stances[side]:
        i0 = int(np.searchsorted(t, st.t_on_s, side="left"))
        i1 = int(np.searchsorted(t, st.t_off_s, side="right"))
        if i1 <= i0:
            continue
        tt = t[i0:i1]
        beta = stance_pitch(st, tt, plan.freezes, side)
        x, y = geom.ankle_from_contact(st.heel_x_m, beta)
        ax[i0:i1], ay[i0:i1], pitch[i0:i1] = x, y, beta
        contact[i0:i1] = True
    stances = plan.stances[side]
    for k, sw in enumerate(plan.swings[side]):
        before, after = stances[k], stances[k + 1]
        rate_a = _pitch_rate_at_lift(before)
        rate_b = _pitch_rate_at_contact(after)
        pa, va, aa = geom.ankle_motion(before.heel_x_m, before.pitch_off_rad, rate_a)
        pb, vb, ab = geom.ankle_motion(after.heel_x_m, after.pitch_on_rad, rate_b)
        i0 = int(np.searchsorted(t, sw.t_a_s, side="right"))
        i1 = int(np.searchsorted(t, sw.t_b_s, side="left"))
        tt = t[i0:i1]
        dur = sw.t_b_s - sw.t_a_s
        u = (tt - sw.t_a_s) / dur
        x = hermite5(pa[0], va[0], aa[0], pb[0], vb[0], ab[0], dur, u)
        y = hermite5(pa[1], va[1], aa[1], pb[1], vb[1], ab[1], dur, u) + sw.clearance_m * _bump_early(u)
        if sw.trip is not None:
            b = _bump((tt - sw.trip.t_s) / sw.trip.dur_s)
            x += sw.trip.dx_m * b
            y += sw.trip.dy_m * b
        beta = hermite5(before.pitch_off_rad, rate_a, 0.0, after.pitch_on_rad, rate_b, 0.0, dur, u)
        y += _ground_clearance_lift(geom, x, y, beta, u)
        ax[i0:i1], ay[i0:i1] = x, y
        pitch[i0:i1] = beta
    if np.any(np.isnan(ax)):
        raise ConfigurationError("simulate: foot trajectory has gaps (inconsistent plan)")
    return ax, ay, pitch, contact


def compute_kinematics(scenario: GaitScenario, plan: Plan) -> Kinematics:
    """Evaluate the plan on the fine grid and solve the legs' inverse kinematics."""
    fs = scenario.sample_rate_hz
    m = max(1, math.ceil(FINE_RATE_MIN_HZ / fs - 1e-9))
    fine_hz = m * fs
    n_out = math.floor(plan.duration_s * fs + 1e-9) + 1
    n_half = max(2, round(0.5 * HIP_SMOOTH_S * fine_hz))
    pad = 3 * n_half + 8
    t = (np.arange(-pad, (n_out - 1) * m + pad + 1)) / fine_hz
    geom = FootGeometry(scenario.heel_back_m, scenario.ankle_height_m, scenario.toe_forward_m)

    feet = {s: _foot(plan, s, t, geom) for s in SIDES}

    # hip fore-aft position: C2 spline through the knots, plus the freezing tremble
    hip_x = quintic_hermite(plan.hip_knots, t)
    for fr in plan.freezes:
        hip_x += (
            TREMBLE_HIP_M * _freeze_envelope(fr, t) * np.sin(2.0 * math.pi * fr.tremble_hz * (t - fr.t_s))
        )

    # hip height: as high as both legs allow with the planned knee flexion, eroded and smoothed so that
    # it never exceeds what either leg can reach
    walking = (t >= plan.t_motion_s) & (t <= plan.t_rest_s)
    knee_walk = math.radians(plan.gait.stance_knee_flexion_deg)
    knee_stand = math.radians(scenario.standing_knee_flexion_deg)
    # legs of unequal length: the pelvis tilts sideways (each hip sits higher by its leg's extra reach)
    stand_reach = [leg_reach_m(scenario.thigh_m[i], scenario.shank_m[i], knee_stand) for i in range(2)]
    hip_offset = {s: stand_reach[i] - 0.5 * sum(stand_reach) for i, s in enumerate(SIDES)}
    cap = np.full(t.shape[0], np.inf)
    worst = np.inf
    for i, s in enumerate(SIDES):
        lt, ls = scenario.thigh_m[i], scenario.shank_m[i]
        ax, ay = feet[s][0], feet[s][1]
        reach = np.where(walking, leg_reach_m(lt, ls, knee_walk), leg_reach_m(lt, ls, knee_stand))
        dx = hip_x - ax
        room = reach**2 - dx**2
        worst = min(worst, float(np.min(room / reach**2)))
        cap = np.minimum(cap, ay + np.sqrt(np.maximum(room, 0.0)) - hip_offset[s])
    if worst < 0.3:
        raise ConfigurationError(
            f"GaitScenario {scenario.name!r}: steps are too long for the legs (shorten step_length_m)"
        )
    hip_mid_y = _triweight_smooth(minimum_filter1d(cap, size=2 * n_half + 1, mode="nearest"), n_half)

    legs: dict[Side, LegKinematics] = {}
    for i, s in enumerate(SIDES):
        lt, ls = scenario.thigh_m[i], scenario.shank_m[i]
        ax, ay, pitch, contact = feet[s]
        hip_y = hip_mid_y + hip_offset[s]
        vx, vy = ax - hip_x, ay - hip_y
        dist = np.minimum(np.hypot(vx, vy), (lt + ls) * (1.0 - 1e-9))
        theta_ha = np.arctan2(vx, -vy)
        alpha = np.arccos(np.clip((lt * lt + dist * dist - ls * ls) / (2.0 * lt * dist), -1.0, 1.0))
        theta_t = theta_ha + alpha
        kx = hip_x + lt * np.sin(theta_t)
        ky = hip_y - lt * np.cos(theta_t)
        theta_s = np.arctan2(ax - kx, -(ay - ky))
        hx, hy, tx, ty = geom.points(ax, ay, pitch)
        z = (-0.5 if s == "left" else 0.5) * scenario.hip_width_m
        legs[s] = LegKinematics(
            hip_x, hip_y, kx, ky, ax, ay, hx, hy, tx, ty, pitch, theta_t, theta_s, contact, z
        )

    # heading and the world offset that keeps the stance foot (the pivot) in place while turning
    heading = np.zeros(t.shape[0])
    rate = np.zeros(t.shape[0])
    for rp in plan.ramps:
        dur = rp.t_b_s - rp.t_a_s
        u = (t - rp.t_a_s) / dur
        heading += rp.delta_rad * smoothstep(u)
        rate += rp.delta_rad * smoothstep_rate(u) / dur
    off_x = np.zeros(t.shape[0])
    off_z = np.zeros(t.shape[0])
    if plan.ramps:
        w = {
            s: _triweight_smooth(legs[s].contact.astype(float), max(2, round(0.05 * fine_hz))) for s in SIDES
        }
        wsum = w["left"] + w["right"]
        # pivot on the part of the foot that is on the ground (heel in the contact rocker, ball of the foot in
        # the off rocker), weighted between the feet in double support
        grounded = {s: np.where(legs[s].pitch_rad >= 0.0, legs[s].heel_x_m, legs[s].toe_x_m) for s in SIDES}
        cx = (w["left"] * grounded["left"] + w["right"] * grounded["right"]) / wsum
        cz = (w["left"] * legs["left"].lateral_z_m + w["right"] * legs["right"].lateral_z_m) / wsum
        c, sn = np.cos(heading), np.sin(heading)
        # o' = −(dR/dt) c with R = R_y(h)
        dox = -rate * (-sn * cx + c * cz)
        doz = -rate * (-c * cx - sn * cz)
        off_x = cumulative_trapezoid(dox, t, initial=0.0)
        off_z = cumulative_trapezoid(doz, t, initial=0.0)
    return Kinematics(t, fine_hz, m, pad, n_out, legs, heading, rate, off_x, off_z, geom)


def derivative_at(x: FloatArray, idx: np.ndarray, dt_s: float, order: int) -> FloatArray:
    """Fourth-order central finite difference (first or second derivative) of ``x`` at indices ``idx``.

    ``x`` is ``(N,)`` or ``(N, k)``; ``idx`` at least two samples from either end.
    """
    xm2, xm1, x0, xp1, xp2 = x[idx - 2], x[idx - 1], x[idx], x[idx + 1], x[idx + 2]
    if order == 1:
        d1: FloatArray = (xm2 - 8.0 * xm1 + 8.0 * xp1 - xp2) / (12.0 * dt_s)
        return d1
    d2: FloatArray = (-xm2 + 16.0 * xm1 - 30.0 * x0 + 16.0 * xp1 - xp2) / (12.0 * dt_s * dt_s)
    return d2
