"""Frozen configurations of the walking simulator: sensor errors and gait scenarios.

Every field has a unit suffix. Gait fields left at ``None`` take the preset of the scenario's ``kind``
(see :data:`KIND_PRESETS`); explicit values override the preset.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Literal

from gaitcore.conventions import G_MPS2, MG_MPS2, RAD_PER_DEG
from gaitcore.errors import ConfigurationError

GaitKind = Literal["normal", "slow", "fast", "pd", "asymmetric", "stumble", "backward", "turns"]
GAIT_KINDS: tuple[GaitKind, ...] = (
    "normal",
    "slow",
    "fast",
    "pd",
    "asymmetric",
    "stumble",
    "backward",
    "turns",
)

MIN_SAMPLE_RATE_HZ = 50.0
MAX_SAMPLE_RATE_HZ = 200.0


@dataclass(frozen=True)
class SensorErrorConfig:
    """Error model of one IMU (defaults: Bosch BMI160-like, worn on the leg).

    Parameters
    ----------
    acc_bias_max_mps2, gyr_bias_max_radps : float
        Constant per-axis offsets are drawn uniformly in ``±max`` (default ±40 mg, ±3 °/s).
    acc_drift_mps2, gyr_drift_radps : float
        Peak amplitude of the slow per-axis bias drift (a sum of two low-frequency sinusoids with random
        periods in ``drift_period_s`` and random phases), added to the constant offset.
    drift_period_s : (float, float)
        Range of the drift periods, s.
    acc_noise_density_mps2_rthz, gyr_noise_density_radps_rthz : float
        White-noise densities (BMI160: 180 µg/√Hz, 0.007 °/s/√Hz); the per-sample standard deviation is
        ``density · sqrt(bandwidth)``.
    noise_bandwidth_hz : float or None
        Noise bandwidth; ``None`` means half the sample rate.
    saturate : bool
        Clip at the ranges below (clipped samples are recorded in the truth).
    acc_range_mps2, gyr_range_radps : float
        Full-scale ranges (default ±16 g, ±2000 °/s).
    impacts : bool
        Add a short damped transient to the accelerometers at every heel strike and at every trip.
    impact_shank_mps2, impact_thigh_mps2 : (float, float)
        Range of the transient's peak on the striking leg's shank and thigh (the other leg gets
        ``impact_contralateral_ratio`` of it).
    impact_contralateral_ratio : float
        Fraction of the impact seen by the sensors of the non-striking leg.
    impact_rise_s : (float, float)
        Range of the envelope's time to peak (the transient lasts about five times this, 20–60 ms). Without
        ``anti_alias`` it is floored at 0.6 / the sample rate (a crude stand-in for the sensor's filter).
    impact_freq_hz : (float, float)
        Range of the ringing frequency (without ``anti_alias``: capped at 0.3 × the sample rate).
    anti_alias : bool
        Model the sensor's output stage: the specific force, the angular rate and the impacts are computed on
        the simulator's internal grid (the smallest integer multiple of the sample rate >= 1 kHz), low-passed
        by the IMU's digital filter below and decimated to the sample rate; the impacts are drawn without the
        rise-time floor and the ringing cap. Off: the signals are point-sampled at the output rate (the
        behaviour of every figure before this option; noise, offsets and drift are added after either way).
    anti_alias_cutoff_ratio : float
        −3 dB cut-off of that filter as a fraction of the sample rate (default 0.4: Bosch BMI160 normal
        filter mode ≈ 0.40 × ODR for the accelerometer, 74.6 Hz at 200 Hz for the gyro; InvenSense
        MPU-6000/6050 DLPF 20–21 Hz for a 50 Hz output; sources in ``docs/observer.md``).
    anti_alias_order : int
        Order of the Butterworth low-pass (default 2; the datasheets give the bandwidth and delay, not the
        order).
    anti_alias_delay_compensated : bool
        Shift the filtered signals back by the filter's low-frequency group delay (whole internal samples):
        a sensor whose timestamps are corrected for its filter. Off (default): the causal filter's delay
        stays in the samples, as a sensor that stamps its output registers reports it.
    """

    acc_bias_max_mps2: float = 40.0 * MG_MPS2
    gyr_bias_max_radps: float = 3.0 * RAD_PER_DEG
    acc_drift_mps2: float = 3.0 * MG_MPS2
    gyr_drift_radps: float = 0.15 * RAD_PER_DEG
    drift_period_s: tuple[float, float] = (60.0, 600.0)
    acc_noise_density_mps2_rthz: float = 180e-6 * G_MPS2
    gyr_noise_density_radps_rthz: float = 0.007 * RAD_PER_DEG
    noise_bandwidth_hz: float | None = None
    saturate: bool = True
    acc_range_mps2: float = 16.0 * G_MPS2
    gyr_range_radps: float = 2000.0 * RAD_PER_DEG
    impacts: bool = True
    impact_shank_mps2: tuple[float, float] = (20.0, 50.0)
    impact_thigh_mps2: tuple[float, float] = (5.0, 15.0)
    impact_contralateral_ratio: float = 0.1
    impact_rise_s: tuple[float, float] = (0.005, 0.010)
    impact_freq_hz: tuple[float, float] = (15.0, 30.0)
    anti_alias: bool = False
    anti_alias_cutoff_ratio: float = 0.4
    anti_alias_order: int = 2
    anti_alias_delay_compensated: bool = False

    @classmethod
    def ideal(cls) -> SensorErrorConfig:
        """An error-free sensor: no offsets, drift, noise, impacts or saturation."""
        return cls(
            acc_bias_max_mps2=0.0,
            gyr_bias_max_radps=0.0,
            acc_drift_mps2=0.0,
            gyr_drift_radps=0.0,
            acc_noise_density_mps2_rthz=0.0,
            gyr_noise_density_radps_rthz=0.0,
            saturate=False,
            impacts=False,
        )

    def without_noise(self) -> SensorErrorConfig:
        """These errors without the white noise (the simulator draws it either way: the rest stays the same)."""
        return replace(self, acc_noise_density_mps2_rthz=0.0, gyr_noise_density_radps_rthz=0.0)

    def without_drift(self) -> SensorErrorConfig:
        """These errors without the slow bias drift: the offsets constant.

        Its periods and phases are drawn either way: the rest, noise included, stays the same.
        """
        return replace(self, acc_drift_mps2=0.0, gyr_drift_radps=0.0)

    def offsets_only(self) -> SensorErrorConfig:
        """These errors with their constant offsets only: no noise, drift or impacts.

        Saturation as it was: what a fit given perfect signals must recover exactly.
        """
        return replace(self.without_noise().without_drift(), impacts=False)

    def validate(self) -> None:
        """Raise :class:`ConfigurationError` when a field is out of range."""
        nonneg = {
            "acc_bias_max_mps2": self.acc_bias_max_mps2,
            "gyr_bias_max_radps": self.gyr_bias_max_radps,
            "acc_drift_mps2": self.acc_drift_mps2,
            "gyr_drift_radps": self.gyr_drift_radps,
            "acc_noise_density_mps2_rthz": self.acc_noise_density_mps2_rthz,
            "gyr_noise_density_radps_rthz": self.gyr_noise_density_radps_rthz,
            "impact_contralateral_ratio": self.impact_contralateral_ratio,
        }
        for name, value in nonneg.items():
            if not (math.isfinite(value) and value >= 0.0):
                raise ConfigurationError(
                    f"SensorErrorConfig.{name}: expected a finite value >= 0, got {value}"
                )
        if not (self.acc_range_mps2 > 0 and self.gyr_range_radps > 0):
            raise ConfigurationError("SensorErrorConfig: saturation ranges must be > 0")
        if self.noise_bandwidth_hz is not None and not self.noise_bandwidth_hz > 0:
            raise ConfigurationError(f"noise_bandwidth_hz: expected > 0, got {self.noise_bandwidth_hz}")
        for name in (
            "drift_period_s",
            "impact_shank_mps2",
            "impact_thigh_mps2",
            "impact_rise_s",
            "impact_freq_hz",
        ):
            lo, hi = getattr(self, name)
            if not (0.0 <= lo <= hi and math.isfinite(hi)):
                raise ConfigurationError(
                    f"SensorErrorConfig.{name}: expected 0 <= low <= high, got {(lo, hi)}"
                )
        if not (0.05 <= self.anti_alias_cutoff_ratio < 0.5):
            raise ConfigurationError(
                f"anti_alias_cutoff_ratio: expected within [0.05, 0.5), got {self.anti_alias_cutoff_ratio}"
            )
        if self.anti_alias_order not in (1, 2, 3, 4):
            raise ConfigurationError(f"anti_alias_order: expected 1–4, got {self.anti_alias_order}")
        if self.drift_period_s[0] <= 0 or self.impact_rise_s[0] <= 0 or self.impact_freq_hz[0] <= 0:
            raise ConfigurationError(
                "SensorErrorConfig: drift periods, impact rise times and frequencies must be > 0"
            )


@dataclass(frozen=True)
class GaitPreset:
    """Gait parameters of one scenario kind (the values a ``None`` field of :class:`GaitScenario` takes)."""

    cadence_spm: float
    step_length_m: float
    stance_fraction: float
    swing_clearance_m: float
    contact_pitch_deg: float
    off_pitch_deg: float
    stance_knee_flexion_deg: float
    heel_rocker_fraction: float
    toe_rocker_fraction: float
    step_length_cv: float
    step_time_cv: float
    impact_scale: float
    freezing_episodes: int
    stumbles: int
    asymmetry_pct: float
    backward: bool
    turns_deg: tuple[float, ...]
    turn_steps: int
    turn_step_factor: float


_PRESET_FIELDS: tuple[str, ...] = tuple(f.name for f in fields(GaitPreset))

_NORMAL = GaitPreset(
    cadence_spm=110.0,
    step_length_m=0.68,
    stance_fraction=0.60,
    swing_clearance_m=0.05,
    contact_pitch_deg=15.0,
    off_pitch_deg=-60.0,
    stance_knee_flexion_deg=10.0,
    heel_rocker_fraction=0.16,
    toe_rocker_fraction=0.55,
    step_length_cv=0.03,
    step_time_cv=0.02,
    impact_scale=1.0,
    freezing_episodes=0,
    stumbles=0,
    asymmetry_pct=0.0,
    backward=False,
    turns_deg=(),
    turn_steps=3,
    turn_step_factor=0.5,
)

KIND_PRESETS: dict[str, GaitPreset] = {
    "normal": _NORMAL,
    "slow": replace(
        _NORMAL,
        cadence_spm=95.0,
        step_length_m=0.56,
        stance_fraction=0.63,
        swing_clearance_m=0.045,
        contact_pitch_deg=12.0,
        off_pitch_deg=-50.0,
        stance_knee_flexion_deg=10.0,
        impact_scale=0.7,
    ),
    "fast": replace(
        _NORMAL,
        cadence_spm=122.0,
        step_length_m=0.78,
        stance_fraction=0.58,
        swing_clearance_m=0.06,
        contact_pitch_deg=18.0,
        off_pitch_deg=-65.0,
        stance_knee_flexion_deg=10.0,
        impact_scale=1.3,
    ),
    "pd": replace(
        _NORMAL,
        cadence_spm=130.0,
        step_length_m=0.36,
        stance_fraction=0.66,
        swing_clearance_m=0.025,
        contact_pitch_deg=3.0,
        off_pitch_deg=-20.0,
        stance_knee_flexion_deg=15.0,
        heel_rocker_fraction=0.10,
        toe_rocker_fraction=0.30,
        step_length_cv=0.08,
        step_time_cv=0.04,
        impact_scale=0.5,
        freezing_episodes=1,
        turn_steps=5,
        turn_step_factor=0.6,
    ),
    "asymmetric": replace(_NORMAL, asymmetry_pct=15.0),
    "stumble": replace(_NORMAL, stumbles=2),
    "backward": replace(
        _NORMAL,
        cadence_spm=96.0,
        step_length_m=0.40,
        stance_fraction=0.65,
        swing_clearance_m=0.05,
        contact_pitch_deg=-8.0,
        off_pitch_deg=15.0,
        heel_rocker_fraction=0.14,
        toe_rocker_fraction=0.30,
        step_length_cv=0.05,
        stance_knee_flexion_deg=16.0,
        impact_scale=0.6,
        backward=True,
    ),
    "turns": replace(_NORMAL, turns_deg=(180.0, 180.0)),
}
"""Presets per kind. ``contact_pitch_deg``/``off_pitch_deg`` are the foot pitch (toes up > 0) at initial
contact and at lift-off; backward walking lands on the toes (negative) and lifts off the heel (positive)."""


@dataclass(frozen=True)
class GaitScenario:
    """One simulated session: standing, walking (with turns, freezing, stumbles …), standing.

    Parameters
    ----------
    name : str
        Label of the session.
    sample_rate_hz : float
        Output sample rate, within [50, 200] Hz.
    kind : {"normal", "slow", "fast", "pd", "asymmetric", "stumble", "backward", "turns"}
        Selects the gait preset used for every ``None`` field below.
    walk_distance_m : float
        Length of each straight stretch of walking (measured along the footholds), m.
    turns_deg : tuple of float or None
        Heading change at the end of each straight stretch but the last (positive = turn left); the walk has
        ``len(turns_deg) + 1`` stretches. ``()`` is a straight walk.
    turn_steps : int or None
        Steps taken during each turn.
    turn_step_factor : float or None
        Length of a turning step relative to a straight one.
    cadence_spm : float or None
        Steps per minute.
    step_length_m : float or None
        Mean heel-to-heel step length of straight steps, m.
    step_length_cv, step_time_cv : float or None
        Step-to-step coefficients of variation.
    stance_fraction : float or None
        Stance duration as a fraction of the stride (0.5–0.8).
    swing_clearance_m : float or None
        Extra ankle lift in swing above the straight line between lift-off and contact, m.
    contact_pitch_deg, off_pitch_deg : float or None
        Foot pitch (toes up > 0) at initial contact and at lift-off.
    stance_knee_flexion_deg : float or None
        Knee flexion the hip height is planned for during walking (the knee flexes more wherever the
        geometry needs it).
    standing_knee_flexion_deg : float
        Knee flexion while standing.
    heel_rocker_fraction, toe_rocker_fraction : float or None
        Durations of the contact→foot-flat and heel-off→lift-off rockers, as fractions of the step time.
    impact_scale : float or None
        Scales the heel-strike transients (soft PD and backward contacts are weaker).
    standing_start_s, standing_end_s : float
        Quiet standing at the start and at the end, s (the truth ``standing`` mask covers exactly these).
    standing_lean_max_deg : float
        Standing posture leans by a random angle within ± this (recorded in the truth tilts).
    freezing_episodes : int or None
        Freezing-of-gait episodes (trembling in place, no progression).
    freezing_duration_s : (float, float)
        Range of an episode's duration, s.
    tremble_hz : (float, float)
        Range of the trembling frequency, Hz.
    stumbles : int or None
        Trips: the swing foot is caught mid-swing, then a quick short step and a quick recovery step.
    asymmetry_pct : float or None
        Left steps are longer than right steps by this percentage (negative: right longer).
    backward : bool or None
        Walk backward (progression in −X of the facing direction; tilt conventions stay anatomical).
    shank_m, thigh_m : (float, float)
        Segment lengths (left, right), knee→ankle and hip→knee, m.
    hip_width_m : float
        Distance between the hip joint centres, m.
    heel_back_m, ankle_height_m, toe_forward_m : float
        Foot geometry with the foot flat: the heel is ``heel_back_m`` behind and ``ankle_height_m`` below the
        ankle; the ball of the foot (toe pivot) is ``toe_forward_m`` ahead of and ``ankle_height_m`` below it.
    shank_sensor_fraction, thigh_sensor_fraction : (float, float)
        Range of the sensor position along the segment from the proximal joint, as a fraction of its length.
    sensor_skin_offset_m : (float, float)
        Lateral distance of the shank and thigh sensors from the leg's plane, m.
    sensor_anterior_offset_m : (float, float)
        Distance of the shank and thigh sensors in front of their segment line (hip–knee, knee–ankle) within
        the sagittal plane, m (negative: behind it). 0: on the line, where the knee → sensor direction is the
        segment's.
    mounting_max_deg : float or None
        Largest angle of the random 3-D rotation from the sensor axes to the sagittal sensor frame; ``None``
        means any orientation (uniform on SO(3)).
    mounting_min_offplane_deg : float
        Rejects mountings where a sensor axis lies within this angle of the lateral axis (so the sagittal
        plane is not a sensor plane). Use 0 to allow aligned mountings.
    mounting_psi_max_deg : float
        The in-plane mounting angle ψ is uniform in ± this.
    errors : SensorErrorConfig
        Sensor error model.
    """

    name: str
    sample_rate_hz: float = 100.0
    kind: GaitKind = "normal"
    walk_distance_m: float = 10.0
    turns_deg: tuple[float, ...] | None = None
    turn_steps: int | None = None
    turn_step_factor: float | None = None
    cadence_spm: float | None = None
    step_length_m: float | None = None
    step_length_cv: float | None = None
    step_time_cv: float | None = None
    stance_fraction: float | None = None
    swing_clearance_m: float | None = None
    contact_pitch_deg: float | None = None
    off_pitch_deg: float | None = None
    stance_knee_flexion_deg: float | None = None
    standing_knee_flexion_deg: float = 4.0
    heel_rocker_fraction: float | None = None
    toe_rocker_fraction: float | None = None
    impact_scale: float | None = None
    standing_start_s: float = 3.0
    standing_end_s: float = 3.0
    standing_lean_max_deg: float = 2.0
    freezing_episodes: int | None = None
    freezing_duration_s: tuple[float, float] = (1.0, 4.0)
    tremble_hz: tuple[float, float] = (4.0, 7.0)
    stumbles: int | None = None
    asymmetry_pct: float | None = None
    backward: bool | None = None
    shank_m: tuple[float, float] = (0.43, 0.43)
    thigh_m: tuple[float, float] = (0.45, 0.45)
    hip_width_m: float = 0.18
    heel_back_m: float = 0.055
    ankle_height_m: float = 0.075
    toe_forward_m: float = 0.17
    shank_sensor_fraction: tuple[float, float] = (0.4, 0.6)
    thigh_sensor_fraction: tuple[float, float] = (0.4, 0.6)
    sensor_skin_offset_m: tuple[float, float] = (0.05, 0.08)
    sensor_anterior_offset_m: tuple[float, float] = (0.0, 0.0)
    mounting_max_deg: float | None = None
    mounting_min_offplane_deg: float = 10.0
    mounting_psi_max_deg: float = 20.0
    errors: SensorErrorConfig = field(default_factory=SensorErrorConfig)

    def gait(self) -> GaitPreset:
        """The gait parameters in effect: the kind's preset with every explicit field applied."""
        if self.kind not in KIND_PRESETS:
            raise ConfigurationError(f"kind: expected one of {GAIT_KINDS}, got {self.kind!r}")
        base = KIND_PRESETS[self.kind]
        overrides = {k: getattr(self, k) for k in _PRESET_FIELDS if getattr(self, k) is not None}
        return replace(base, **overrides)

    def validate(self) -> None:
        """Raise :class:`ConfigurationError` when the scenario cannot be simulated."""
        fs = self.sample_rate_hz
        if not (math.isfinite(fs) and MIN_SAMPLE_RATE_HZ <= fs <= MAX_SAMPLE_RATE_HZ):
            raise ConfigurationError(
                f"sample_rate_hz: expected within [{MIN_SAMPLE_RATE_HZ:g}, {MAX_SAMPLE_RATE_HZ:g}] Hz, got {fs}"
            )
        g = self.gait()
        checks: list[tuple[str, bool]] = [
            ("walk_distance_m > 0", self.walk_distance_m > 0),
            ("cadence_spm within [40, 200]", 40.0 <= g.cadence_spm <= 200.0),
            ("step_length_m within [0.1, 1.2]", 0.1 <= g.step_length_m <= 1.2),
            ("stance_fraction within [0.52, 0.8]", 0.52 <= g.stance_fraction <= 0.8),
            ("swing_clearance_m within [0, 0.3]", 0.0 <= g.swing_clearance_m <= 0.3),
            ("|contact_pitch_deg| <= 30", abs(g.contact_pitch_deg) <= 30.0),
            ("|off_pitch_deg| <= 70", abs(g.off_pitch_deg) <= 70.0),
            ("stance_knee_flexion_deg within [0, 45]", 0.0 <= g.stance_knee_flexion_deg <= 45.0),
            ("standing_knee_flexion_deg within [1, 30]", 1.0 <= self.standing_knee_flexion_deg <= 30.0),
            ("rocker fractions > 0 and sum < 0.9", g.heel_rocker_fraction > 0 and g.toe_rocker_fraction > 0
             and g.heel_rocker_fraction + g.toe_rocker_fraction < 0.9),
            ("step cvs within [0, 0.3]", 0.0 <= g.step_length_cv <= 0.3 and 0.0 <= g.step_time_cv <= 0.3),
            ("standing_start_s >= 0.5", self.standing_start_s >= 0.5),
            ("standing_end_s >= 0.5", self.standing_end_s >= 0.5),
            ("standing_lean_max_deg within [0, 10]", 0.0 <= self.standing_lean_max_deg <= 10.0),
            ("freezing_episodes >= 0", g.freezing_episodes >= 0),
            ("freezing_duration_s within [0.5, 20]", 0.5 <= self.freezing_duration_s[0] <= self.freezing_duration_s[1] <= 20.0),
            ("tremble_hz within [1, 12]", 1.0 <= self.tremble_hz[0] <= self.tremble_hz[1] <= 12.0),
            ("stumbles >= 0", g.stumbles >= 0),
            ("|asymmetry_pct| <= 60", abs(g.asymmetry_pct) <= 60.0),
            ("turn_steps >= 1", g.turn_steps >= 1),
            ("turn_step_factor within [0.2, 1]", 0.2 <= g.turn_step_factor <= 1.0),
            ("|turns_deg| <= 360", all(abs(t) <= 360.0 for t in g.turns_deg)),
            ("no turns while walking backward", not (g.backward and g.turns_deg)),
            ("segment lengths within [0.2, 0.7] m",
             all(0.2 <= v <= 0.7 for v in (*self.shank_m, *self.thigh_m))),
            ("hip_width_m within [0.05, 0.4]", 0.05 <= self.hip_width_m <= 0.4),
            ("foot geometry within (0, 0.3] m",
             all(0 < v <= 0.3 for v in (self.heel_back_m, self.ankle_height_m, self.toe_forward_m))),
            ("sensor fractions within [0.1, 0.9]",
             all(0.1 <= v <= 0.9 for v in (*self.shank_sensor_fraction, *self.thigh_sensor_fraction))
             and self.shank_sensor_fraction[0] <= self.shank_sensor_fraction[1]
             and self.thigh_sensor_fraction[0] <= self.thigh_sensor_fraction[1]),
            ("sensor_skin_offset_m within [0, 0.2]", all(0 <= v <= 0.2 for v in self.sensor_skin_offset_m)),
            ("sensor_anterior_offset_m within [-0.1, 0.1]", all(abs(v) <= 0.1 for v in self.sensor_anterior_offset_m)),
            ("mounting_max_deg within [0, 180]", self.mounting_max_deg is None or 0 <= self.mounting_max_deg <= 180),
            ("mounting_min_offplane_deg within [0, 45]", 0.0 <= self.mounting_min_offplane_deg <= 45.0),
            ("mounting_psi_max_deg within [0, 180]", 0.0 <= self.mounting_psi_max_deg <= 180.0),
        ]  # fmt: skip
        for what, ok in checks:
            if not ok:
                raise ConfigurationError(f"GaitScenario {self.name!r}: expected {what}")
        if (
            self.mounting_max_deg is not None
            and self.mounting_min_offplane_deg > 0
            and self.mounting_max_deg < self.mounting_min_offplane_deg + 1.0
        ):
            raise ConfigurationError(
                "mounting_max_deg must exceed mounting_min_offplane_deg (or set mounting_min_offplane_deg=0)"
            )
        self.errors.validate()
