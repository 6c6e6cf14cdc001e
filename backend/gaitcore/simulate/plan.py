"""The gait plan: footholds, event times, turns, freezes and trips of one session (no signals yet).

All positions here are in the *unrolled* sagittal frame: x along the body's facing direction accumulated
over the whole walk (turns are applied later as a heading), y up, feet facing +x. Backward walking places
footholds at decreasing x.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from gaitcore.conventions import Side, other_side
from gaitcore.errors import ConfigurationError
from gaitcore.simulate.config import GaitPreset, GaitScenario

HIP_SMOOTH_S = 0.2
"""Width of the erosion window and of the smoothing kernel used for the hip height, s."""
STANDING_MARGIN_S = HIP_SMOOTH_S + 0.04
"""Gap between the end of a truth standing period and the first motion (so standing is exactly static)."""
TREMBLE_PITCH_RAD = math.radians(2.5)
"""Peak heel lift (foot pitch) of the alternating trembling during freezing."""
TREMBLE_HIP_M = 0.003
"""Amplitude of the hip's fore-aft trembling during freezing."""
HIP_AT_STRIKE = 0.63
"""Fore-aft hip position at a heel strike, as a fraction of the way from the trailing to the leading foot."""
TRIP_DX_M = 0.045
"""How far the tripped foot is held back (against the progression) mid-swing."""
TRIP_DY_M = 0.012
"""How far the tripped foot is thrown up."""


ROCKER_END_RATE = 1.2
"""Normalised pitch rate with which the off rocker ends (lift-off) and the contact rocker starts, so the foot
leaves and meets the ground rotating (about −350 °/s at a normal lift-off, −250 °/s at heel strike)."""


def rocker_off(u: NDArray[np.float64]) -> NDArray[np.float64]:
    """0→1 on [0, 1]: zero rate and curvature at 0, rate ``ROCKER_END_RATE`` and zero curvature at 1."""
    v = np.clip(u, 0.0, 1.0)
    k = ROCKER_END_RATE
    out: NDArray[np.float64] = v**3 * ((10.0 - 4.0 * k) + v * ((7.0 * k - 15.0) + v * (6.0 - 3.0 * k)))
    return out


@dataclass
class Stance:
    """A foot on the ground from ``t_on_s`` (initial contact) to ``t_off_s`` (lift-off)."""

    side: Side
    t_on_s: float
    t_off_s: float
    heel_x_m: float
    pitch_on_rad: float
    pitch_off_rad: float
    on_rocker_s: float
    off_rocker_s: float


@dataclass
class Trip:
    """Mid-swing perturbation of a foot: held back by ``dx_m`` and lifted by ``dy_m`` over ``dur_s``."""

    t_s: float
    dur_s: float
    dx_m: float
    dy_m: float


@dataclass
class Swing:
    """A foot in the air from ``t_a_s`` (lift-off) to ``t_b_s`` (next contact)."""

    side: Side
    t_a_s: float
    t_b_s: float
    clearance_m: float
    trip: Trip | None = None


@dataclass
class PlannedStep:
    """One step: ``side`` strikes at ``t_hs_s`` after swinging from ``t_lift_s``."""

    side: Side
    t_hs_s: float
    t_lift_s: float
    planned_length_m: float
    turning: bool
    stumble: bool
    backward: bool
    transition: bool


@dataclass
class Freeze:
    """Freezing episode: trembling in place from ``t_s`` to ``t_e``."""

    t_s: float
    t_e: float
    tremble_hz: float


@dataclass
class HeadingRamp:
    """Heading change ``delta_rad`` (smooth quintic) from ``t_a_s`` to ``t_b_s``."""

    t_a_s: float
    t_b_s: float
    delta_rad: float


@dataclass
class Plan:
    """Everything the kinematics need, with exact event times."""

    stances: dict[Side, list[Stance]]
    swings: dict[Side, list[Swing]]
    steps: list[PlannedStep]
    freezes: list[Freeze]
    ramps: list[HeadingRamp]
    hip_knots: list[tuple[float, float, bool]]
    trips: list[tuple[float, Side]]
    direction: float
    t_motion_s: float
    t_rest_s: float
    standing_end_start_s: float
    duration_s: float
    lean_rad: tuple[float, float]
    gait: GaitPreset
    impact_scale: float = 1.0


@dataclass
class _Spec:
    side: Side
    length_m: float
    step_s: float
    turning: bool = False
    stumble: str = ""  # "", "trip", "recovery"
    freeze_s: float = 0.0
    transition: bool = False
    clearance_scale: float = 1.0
    turn_index: int = -1


def _heel_shift(specs: list[_Spec], k: int, t_hs: float, g: GaitPreset, scenario: GaitScenario) -> float:
    """Forward shift of the other foot's heel at ``t_hs`` caused by its off rocker (0 if it is flat)."""
    pitch_off = math.radians(g.off_pitch_deg)
    if k + 1 >= len(specs) or specs[k + 1].freeze_s > 0 or pitch_off >= 0:
        return 0.0
    nxt = specs[k + 1]
    off_rocker = g.toe_rocker_fraction * nxt.step_s
    t_lift = t_hs + (2.0 * g.stance_fraction - 1.0) * nxt.step_s
    u = (t_hs - (t_lift - off_rocker)) / off_rocker
    beta = pitch_off * float(rocker_off(np.array([u]))[0])
    return (scenario.heel_back_m + scenario.toe_forward_m) * (1.0 - math.cos(beta))


def leg_reach_m(thigh_m: float, shank_m: float, knee_flexion_rad: float) -> float:
    """Hip–ankle distance of a leg whose knee is flexed by ``knee_flexion_rad`` (law of cosines), m."""
    return math.sqrt(thigh_m**2 + shank_m**2 + 2.0 * thigh_m * shank_m * math.cos(knee_flexion_rad))


def make_plan(scenario: GaitScenario, rng: np.random.Generator) -> Plan:
    """Draw the session's steps and events from ``rng`` (deterministic for a given generator state)."""
    g = scenario.gait()
    dirn = -1.0 if g.backward else 1.0
    step0_s = 60.0 / g.cadence_spm
    asym = g.asymmetry_pct / 200.0
    first: Side = "left" if rng.random() < 0.5 else "right"

    def side_len(side: Side, base: float) -> float:
        return base * (1.0 + asym) if side == "left" else base * (1.0 - asym)

    def jitter(cv: float) -> float:
        return float(np.clip(1.0 + cv * rng.standard_normal(), 1.0 - 3.0 * cv, 1.0 + 3.0 * cv))

    # ---- 1. step specs (lengths and durations), straight stretches and turns --------------------------
    specs: list[_Spec] = []
    heel = {"left": 0.0, "right": 0.0}
    side = first
    n_stretches = len(g.turns_deg) + 1
    start = 0.0
    for j in range(n_stretches):
        target = start + scenario.walk_distance_m
        while True:
            length = side_len(side, g.step_length_m) * jitter(g.step_length_cv)
            if not specs:
                length *= 0.75
            new_heel = heel[other_side(side)] + length
            if specs and new_heel > target + 0.25 * length:
                break
            specs.append(_Spec(side, length, step0_s * jitter(g.step_time_cv), transition=not specs))
            heel[side] = new_heel
            side = other_side(side)
        if j < n_stretches - 1:
            for _ in range(g.turn_steps):
                length = side_len(side, g.step_length_m * g.turn_step_factor) * jitter(g.step_length_cv)
                specs.append(
                    _Spec(side, length, 1.15 * step0_s * jitter(g.step_time_cv), turning=True, turn_index=j)
                )
                heel[side] = heel[other_side(side)] + length
                side = other_side(side)
            start = max(heel.values())
    closing = float(rng.uniform(-0.02, 0.02))
    specs.append(_Spec(side, closing, 1.1 * step0_s, transition=True, clearance_scale=0.6))

    # ---- 2. stumbles and freezes on straight steps ------------------------------------------------------
    n_events = g.stumbles + g.freezing_episodes
    if n_events:
        candidates = [
            k
            for k in range(3, len(specs) - 3)
            if not any(specs[i].turning or specs[i].transition for i in range(k - 1, k + 2))
        ]
        chosen: list[int] = []
        for k in rng.permutation(candidates):
            if all(abs(int(k) - c) >= 4 for c in chosen):
                chosen.append(int(k))
            if len(chosen) == n_events:
                break
        if len(chosen) < n_events:
            raise ConfigurationError(
                f"GaitScenario {scenario.name!r}: the walk is too short for {g.stumbles} stumbles and "
                f"{g.freezing_episodes} freezing episodes (increase walk_distance_m)"
            )
        order = rng.permutation(n_events)
        for rank, k in zip(order, chosen, strict=True):
            if rank < g.stumbles:
                specs[k].stumble = "trip"
                specs[k].length_m *= 0.6
                specs[k].step_s *= 0.8
                specs[k + 1].stumble = "recovery"
                specs[k + 1].length_m *= 0.85
                specs[k + 1].step_s *= 0.75
            else:
                lo, hi = scenario.freezing_duration_s
                specs[k].freeze_s = float(rng.uniform(lo, hi))

    # ---- 3. times, footholds, hip knots ----------------------------------------------------------------
    geom_dh = scenario.heel_back_m
    knee_stand = math.radians(scenario.standing_knee_flexion_deg)
    reach_stand = 0.5 * sum(
        leg_reach_m(scenario.thigh_m[i], scenario.shank_m[i], knee_stand) for i in range(2)
    )
    lean_lim = math.radians(scenario.standing_lean_max_deg)
    lean0 = float(rng.uniform(-lean_lim, lean_lim))
    lean1 = float(rng.uniform(-lean_lim, lean_lim))

    t_motion = scenario.standing_start_s + STANDING_MARGIN_S
    # hip x at rest: the whole leg (hip → ankle) tilts by the lean θ, i.e. the ankle sits at hip + D sin θ
    x0 = geom_dh - reach_stand * math.sin(lean0)
    knots: list[tuple[float, float, bool]] = [(-1e3, x0, True), (t_motion, x0, True)]
    stance_open: dict[Side, Stance] = {
        s: Stance(s, -math.inf, math.nan, 0.0, 0.0, 0.0, 0.0, 0.0) for s in ("left", "right")
    }
    stances: dict[Side, list[Stance]] = {"left": [], "right": []}
    swings: dict[Side, list[Swing]] = {"left": [], "right": []}
    steps: list[PlannedStep] = []
    freezes: list[Freeze] = []
    trips: list[tuple[float, Side]] = []
    turn_windows: dict[int, list[float]] = {}
    heel = {"left": 0.0, "right": 0.0}
    ds_frac = 2.0 * g.stance_fraction - 1.0
    pitch_on = math.radians(g.contact_pitch_deg)
    pitch_off = math.radians(g.off_pitch_deg)
    t_prev = math.nan
    prev_on_rocker = 0.0
    for k, sp in enumerate(specs):
        step_s = sp.step_s
        ds = ds_frac * step_s
        swing_s = step_s - ds
        on_rocker = g.heel_rocker_fraction * step_s
        off_rocker = g.toe_rocker_fraction * step_s
        if k == 0:
            t_lift = t_motion + 0.35 + off_rocker
        elif sp.freeze_s > 0:
            lo_hz, hi_hz = scenario.tremble_hz
            t_fs = t_prev + max(ds, prev_on_rocker + 0.05)
            t_fe = t_fs + sp.freeze_s
            freezes.append(Freeze(t_fs, t_fe, float(rng.uniform(lo_hz, hi_hz))))
            lead = other_side(sp.side)
            x_f = 0.5 * (heel["left"] + heel["right"]) + geom_dh + 0.1 * (heel[lead] - heel[sp.side])
            knots += [(t_fs, x_f, True), (t_fe, x_f, True)]
            t_lift = t_fe + off_rocker
        else:
            t_lift = t_prev + ds
        st = stance_open[sp.side]
        st.t_off_s = t_lift
        st.pitch_off_rad = pitch_off * (0.5 if k == 0 else 1.0)  # gait initiation: a gentle first push-off
        st.off_rocker_s = off_rocker
        avail = st.t_off_s - st.t_on_s
        if st.on_rocker_s + st.off_rocker_s > 0.9 * avail:
            scale = 0.9 * avail / (st.on_rocker_s + st.off_rocker_s)
            st.on_rocker_s *= scale
            st.off_rocker_s *= scale
        stances[sp.side].append(st)
        t_hs = t_lift + swing_s
        trip = None
        if sp.stumble == "trip":
            dur = min(0.1, 0.45 * swing_s)
            trip = Trip(t_lift + 0.3 * swing_s, dur, -dirn * TRIP_DX_M, TRIP_DY_M)
            trips.append((trip.t_s + 0.3 * dur, sp.side))
        swings[sp.side].append(
            Swing(
                sp.side,
                t_lift,
                t_hs,
                g.swing_clearance_m * sp.clearance_scale * (0.6 if k == 0 else 1.0) * jitter(0.05),
                trip,
            )
        )
        # place the foot so that the heel-to-heel distance *at this heel strike* is the planned length: the
        # other heel may already be rising (rotating about the ball of its foot) and so moved forward
        new_heel = heel[other_side(sp.side)] + _heel_shift(specs, k, t_hs, g, scenario) + dirn * sp.length_m
        heel[sp.side] = new_heel
        stance_open[sp.side] = Stance(sp.side, t_hs, math.nan, new_heel, pitch_on, 0.0, on_rocker, 0.0)
        steps.append(
            PlannedStep(
                sp.side, t_hs, t_lift, sp.length_m, sp.turning, bool(sp.stumble), g.backward, sp.transition
            )
        )
        if sp.turning:
            win = turn_windows.setdefault(sp.turn_index, [t_lift, t_hs])
            win[1] = t_hs
        if k < len(specs) - 1:
            # the hip is ~63 % of the way from the trailing to the leading foot at a heel strike
            trail = heel[other_side(sp.side)]
            knots.append((t_hs, trail + HIP_AT_STRIKE * (new_heel - trail) + geom_dh, False))
        t_prev = t_hs
        prev_on_rocker = on_rocker

    t_rest = t_prev + max(0.45 * step0_s, prev_on_rocker + 0.1)
    x1 = 0.5 * (heel["left"] + heel["right"]) + geom_dh - reach_stand * math.sin(lean1)
    standing_end_start = t_rest + STANDING_MARGIN_S
    duration = standing_end_start + scenario.standing_end_s
    knots += [(t_rest, x1, True), (duration + 1e3, x1, True)]
    for s in ("left", "right"):
        st = stance_open[s]
        st.t_off_s = math.inf
        st.pitch_off_rad = 0.0
        stances[s].append(st)

    ramps = [
        HeadingRamp(win[0], win[1], math.radians(g.turns_deg[j])) for j, win in sorted(turn_windows.items())
    ]
    return Plan(
        stances=stances,
        swings=swings,
        steps=steps,
        freezes=freezes,
        ramps=ramps,
        hip_knots=knots,
        trips=trips,
        direction=dirn,
        t_motion_s=t_motion,
        t_rest_s=t_rest,
        standing_end_start_s=standing_end_start,
        duration_s=duration,
        lean_rad=(lean0, lean1),
        gait=g,
        impact_scale=g.impact_scale,
    )
