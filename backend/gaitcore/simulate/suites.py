"""Fixed scenario suites: ``standard_suite`` (accuracy benchmark) and ``small_suite`` (unit tests)."""

from __future__ import annotations

from dataclasses import dataclass

from gaitcore.simulate.config import KIND_PRESETS, GaitKind, GaitScenario


@dataclass(frozen=True)
class _Body:
    label: str
    shank_m: tuple[float, float]
    thigh_m: tuple[float, float]
    hip_width_m: float
    heel_back_m: float
    ankle_height_m: float
    toe_forward_m: float

    @property
    def scale(self) -> float:
        return (sum(self.shank_m) + sum(self.thigh_m)) / (2 * (0.43 + 0.45))


_BODIES = {
    "s": _Body("small", (0.38, 0.38), (0.40, 0.40), 0.16, 0.050, 0.066, 0.150),
    "m": _Body("medium", (0.43, 0.43), (0.45, 0.45), 0.18, 0.055, 0.075, 0.170),
    "l": _Body("tall", (0.48, 0.48), (0.50, 0.50), 0.20, 0.060, 0.085, 0.190),
    "u": _Body("uneven", (0.44, 0.43), (0.46, 0.45), 0.18, 0.055, 0.075, 0.170),
}


def _scenario(
    name: str, kind: GaitKind, rate_hz: float, body: str, walk_m: float, **kw: object
) -> GaitScenario:
    b = _BODIES[body]
    preset = KIND_PRESETS[kind]
    extra = dict(kw)
    extra.setdefault("step_length_m", round(preset.step_length_m * b.scale, 3))
    return GaitScenario(
        name=f"{name}-{b.label}-{rate_hz:g}hz",
        sample_rate_hz=rate_hz,
        kind=kind,
        walk_distance_m=walk_m,
        shank_m=b.shank_m,
        thigh_m=b.thigh_m,
        hip_width_m=b.hip_width_m,
        heel_back_m=b.heel_back_m,
        ankle_height_m=b.ankle_height_m,
        toe_forward_m=b.toe_forward_m,
        **extra,  # type: ignore[arg-type]
    )


def _long(name: str, kind: GaitKind, rate_hz: float, body: str, walk_m: float, **kw: object) -> GaitScenario:
    return _scenario(name, kind, rate_hz, body, round(1.3 * walk_m, 1), **kw)


def standard_suite() -> list[GaitScenario]:
    """The fixed benchmark suite: 34 sessions, about 1400 steps.

    Normal, slow, fast, PD-like (freezing, shuffling), asymmetric, stumbling, backward and turning walks,
    each with standing at the start and the end, at 50, 100, 128 and 200 Hz and four body sizes.
    """
    out = [
        _long("normal-straight", "normal", 100, "m", 20.0),
        _long("normal-turn", "normal", 128, "s", 10.0, turns_deg=(180.0,)),
        _long("normal-turn", "normal", 50, "l", 10.0, turns_deg=(-180.0,)),
        _long("normal-straight", "normal", 200, "u", 15.0),
        _long("normal-turn", "normal", 100, "l", 8.0, turns_deg=(180.0,), standing_start_s=5.0),
        _long("normal-turn", "normal", 128, "m", 12.0, turns_deg=(-180.0,)),
        _long("slow-straight", "slow", 100, "m", 15.0),
        _long("slow-turn", "slow", 50, "s", 8.0, turns_deg=(180.0,)),
        _long("slow-turn", "slow", 200, "l", 10.0, turns_deg=(-180.0,)),
        _long("slow-straight", "slow", 128, "u", 12.0),
        _long("fast-straight", "fast", 128, "m", 20.0),
        _long("fast-turn", "fast", 100, "l", 12.0, turns_deg=(180.0,)),
        _long("fast-turn", "fast", 200, "s", 10.0, turns_deg=(-180.0,)),
        _long("fast-straight", "fast", 50, "m", 15.0),
        _long("pd-freeze", "pd", 100, "m", 8.0, turns_deg=(180.0,)),
        _long("pd-freeze2", "pd", 128, "s", 10.0, freezing_episodes=2),
        _long("pd-shuffle", "pd", 50, "m", 8.0, swing_clearance_m=0.015, contact_pitch_deg=0.5,
                  freezing_episodes=0, turns_deg=(-180.0,)),
        _long("pd-freeze", "pd", 200, "l", 8.0, turns_deg=(180.0,), freezing_duration_s=(2.0, 4.0)),
        _long("pd-mild", "pd", 100, "u", 10.0, step_length_m=0.45, cadence_spm=122.0,
                  freezing_episodes=0),
        _long("pd-severe", "pd", 128, "s", 6.0, step_length_m=0.25, cadence_spm=140.0,
                  swing_clearance_m=0.018, freezing_episodes=2),
        _long("asym-10", "asymmetric", 100, "m", 15.0, asymmetry_pct=10.0),
        _long("asym-20", "asymmetric", 128, "l", 10.0, asymmetry_pct=20.0, turns_deg=(180.0,)),
        _long("asym-neg15", "asymmetric", 50, "s", 12.0, asymmetry_pct=-15.0),
        _long("asym-25", "asymmetric", 200, "u", 10.0, asymmetry_pct=25.0, turns_deg=(-180.0,)),
        _long("stumble", "stumble", 100, "m", 20.0),
        _long("stumble", "stumble", 200, "l", 15.0, stumbles=3),
        _long("stumble-turn", "stumble", 128, "s", 10.0, stumbles=1, turns_deg=(180.0,)),
        _long("backward", "backward", 100, "m", 6.0),
        _long("backward", "backward", 128, "l", 5.0),
        _long("turns-out-back", "turns", 100, "m", 8.0),
        _long("turns-square", "turns", 128, "u", 5.0, turns_deg=(90.0, 90.0, 90.0)),
        _long("turns-zigzag", "turns", 50, "s", 4.0, turns_deg=(-90.0, 90.0, -90.0, 90.0)),
        _long("turns-tug", "turns", 200, "m", 3.0, turns_deg=(180.0,), turn_steps=4),
        _long("normal-long", "normal", 100, "m", 30.0, turns_deg=(180.0,)),
    ]  # fmt: skip
    return out


def small_suite() -> list[GaitScenario]:
    """A handful of short sessions (each under 30 s) covering every feature, for unit tests."""
    short = {"standing_start_s": 2.0, "standing_end_s": 1.5}
    return [
        _scenario("small-normal", "normal", 100, "m", 6.0, **short),
        _scenario("small-pd", "pd", 128, "s", 3.5, freezing_duration_s=(1.5, 2.0), **short),
        _scenario("small-turn", "turns", 100, "m", 3.0, turns_deg=(180.0,), **short),
        _scenario("small-stumble", "stumble", 200, "l", 7.0, stumbles=1, **short),
        _scenario("small-backward", "backward", 50, "m", 3.0, **short),
        _scenario("small-asym", "asymmetric", 50, "u", 6.0, asymmetry_pct=20.0, **short),
    ]
