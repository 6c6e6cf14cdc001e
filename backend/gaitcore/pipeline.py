"""One session's analysis, end to end: calibration → tilt/bias estimation → gait events → step length → metrics.

Pure: arrays in, a :class:`SessionAnalysis` out. The CLI (``gaitlab analyze``), the web worker and the benches
all call :func:`analyze_session`, so the three see exactly the same numbers.

Sensor configurations (paper Section III):

- ``2``: shanks only — double integration of the de-biased, de-tilted acceleration (III-A);
- ``3``: shanks + one thigh — the other thigh predicted from the measured one (III-C; by default timed by heel
  strikes over the whole gait cycle, :class:`gaitcore.steplength.ThighPredictionConfig`);
- ``4``: shanks + thighs — leg geometry, eqs. (31)–(33) (III-B), with the pelvic obliquity of unequal legs.

All three add the heel correction (heel-to-heel, what a clinical walkway reports; see
:class:`gaitcore.steplength.FootModel`).

With an estimator that ``uses_knee_constraint`` (``"best"``), each leg with both sensors gets the knee-joint
constraint fitted (:mod:`gaitcore.knee`): the estimator receives the full accelerometer biases, and the
mounting angles come from the measured standing posture (knee flexion, lean) instead of θ = 0 per segment.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np

from gaitcore import ALGORITHM_VERSION
from gaitcore.anthropometry import SegmentLengths
from gaitcore.calibration import (
    SensorCalibration,
    SensorMasks,
    calibrate_sensor_with_masks,
    mirror_about_y,
    resolve_leg_sign,
    resolve_shank_pair_sign,
    to_segment_signals,
)
from gaitcore.conventions import PELVIS_LOCATIONS, SIDES, Location, Side, location, other_side
from gaitcore.errors import ConfigurationError, NotEnoughGaitError, SignalError
from gaitcore.estimators.base import (
    MIN_STANDING_SAMPLES,
    TiltEstimator,
    get_estimator,
    leading_motion_samples,
)
from gaitcore.events import (
    EventConfig,
    IntArray,
    ShankEvents,
    detect_shank_events,
    detect_turning,
    drop_simultaneous_heel_strikes,
    yaw_rate_radps,
)
from gaitcore.fog import FogConfig, FogModel, FreezingResult, detect_freezing
from gaitcore.knee import (
    MIN_STANDING_S,
    THIGH_AXIS_YAW_WINDOW_S,
    KneeFit,
    StandingPosture,
    circular_mean_rad,
    common_lean_rad,
    fit_knee_constraint,
    segment_tilts_from_posture_rad,
    standing_posture,
    thigh_axes_rad,
    thigh_mirrored,
)
from gaitcore.metrics import (
    GEOMETRY_EXCLUDED_FLAGS,
    INTEGRATION_EXCLUDED_FLAGS,
    SessionMetrics,
    session_metrics,
)
from gaitcore.parallel import map_concurrently
from gaitcore.steplength import (
    FootModel,
    IntegrationConfig,
    PelvisSensorConfig,
    StepLength,
    backward_like,
    check_pelvis_sensor,
    flag_steps,
    fuse_step_lengths,
    geometry_step_lengths,
    integrated_step_lengths,
    pelvis_sensor_yaw_rate_radps,
    pelvis_yaw_rad,
    three_sensor_step_lengths,
    typical_stride_s,
)
from gaitcore.sync import ClockCheck, ClockCheckConfig, check_shank_clocks
from gaitcore.types import BoolArray, FloatArray, Segment, SegmentSignals, TiltEstimate

SensorCount = Literal[2, 3, 4]
MIN_STEPS = 4
MIN_SAMPLE_RATE_HZ = 40.0


@dataclass(frozen=True)
class SensorInput:
    """One leg sensor's stream on the session's common, uniform time base, in the sensor's own axes.

    Parameters
    ----------
    acc_mps2 : (n, 3) float64
        Specific force, m/s².
    gyr_radps : (n, 3) float64
        Angular rate, rad/s.
    clipped : (n,) bool, optional
        Samples where any axis saturated.
    gyro_clipped : (n,) bool, optional
        Samples where a gyroscope axis saturated (a subset of ``clipped``).
    calibration : SensorCalibration, optional
        A known sensor → sagittal rotation (e.g. the simulator's truth); estimated from the data when None.
    """

    acc_mps2: FloatArray
    gyr_radps: FloatArray
    clipped: BoolArray | None = None
    gyro_clipped: BoolArray | None = None
    calibration: SensorCalibration | None = None


@dataclass(frozen=True)
class AnalysisConfig:
    """What to compute and how.

    Parameters
    ----------
    sensors : {"auto", 2, 3, 4}
        Sensor configuration; ``"auto"`` picks the richest one the recording supports (4 > 3 > 2).
    thigh : {"left", "right"}, optional
        The measured thigh of the 3-sensor configuration (``None``: the one present).
    method : str
        Tilt/bias estimator (``"paper"``, ``"best"``, or any name in the estimator registry).
    integration : {"zupt", "paper"}
        Only for the older 2-sensor windows (``IntegrationConfig.window`` other than the default ``"ankle"``,
        whose boundary conditions are the ankle's): zero velocity at both ends, or the paper's zero initial
        velocity.
    heel_model : bool
        Report heel-to-heel (True) or the paper's ankle-to-ankle geometry (False).
    shank_sensor_from_knee_fraction : float
        Where the shank sensor sits (fraction of the shank length below the knee) when not measured: the
        2-sensor configuration fits the ankle → sensor vector from the foot-flat phases and falls back to
        this only when that fit is implausible.
    convergence_s : float
        Steps earlier than this after the start of the recording are flagged ``not_converged``.
    gyro_clip_recovery_s : float
        After a saturated gyroscope sample the integrated tilt is wrong until gravity corrects it in the next
        stance: steps up to this long after one are flagged ``gyro_clipped`` too, s (about one stride).
    three_sensor_integration_weight : float
        3 sensors: each step is the geometry's (the predicted thigh) averaged with the shanks' double
        integration at this weight (:func:`gaitcore.steplength.fuse_step_lengths`; 0 = the geometry alone).
    shank_clocks : {"check", "shared", "separate"}
        Whether the two shank sensors share a clock: ``"check"`` tests it from the gait events
        (:mod:`gaitcore.sync`), ``"separate"`` is what the recording says (separately started sensors), and
        ``"shared"`` trusts it without the check. ``"separate"`` flags every step ``unsynchronised``; the check
        alone only warns (a strongly asymmetric gait looks the same).
    pelvis_sensor : bool
        3 and 4 sensors: when ``sensors`` has a pelvis-worn sensor (a location of
        :data:`gaitcore.conventions.PELVIS_LOCATIONS`) on the legs' clock, the pelvis' rotation about the vertical
        χ comes from its gyro projected on its own vertical (:func:`gaitcore.steplength.pelvis_sensor_yaw_rate_radps`,
        :func:`gaitcore.steplength.pelvis_yaw_rad`), and the leading hip's lead at each heel strike is added to
        the leg geometry (default True). Not used, with a warning, when ``shank_clocks="separate"`` (no common
        clock), when the shank clock check says the shanks very probably do not share one, when the sensor is
        unusable (shape, non-finite samples, no gravity), or when its yaw rate does not follow the legs' with
        the sign and clock χ assumes (:func:`gaitcore.steplength.check_pelvis_sensor`). Its clipping masks
        flag the steps like the legs'. :attr:`SessionAnalysis.pelvis_yaw_source` says which source gave χ.
    pelvis_rotation : bool
        3 and 4 sensors without a usable pelvis sensor: χ from the measured thighs' yaw rates instead. False
        (default): both hips at one sagittal position (the paper). Off by default because a real thigh's yaw is
        not the pelvis' (the hip rotates too): the correction holds on the mocap-driven synthesis, whose thighs
        turn with the pelvis by construction, and not on real thigh sensors (``docs/observer.md``, "The pelvis'
        rotation in the geometry").
    pelvis : PelvisSensorConfig
        How the pelvis sensor's yaw rate is made.
    thigh_axes : bool
        4 sensors, a method with the knee constraint: each thigh's mounting angle ψ from its two joints (the hip
        as the two thighs' common point, the knee from the knee fit; :func:`gaitcore.knee.thigh_axes_rad`)
        instead of θ = 0 while standing or the knee → sensor line, right whatever the sensor's offset from the
        segment line. False (default): off, because it improves the thighs' tilt but not the steps on the
        mocap-driven synthesis, and real thigh sensors fail its gates (``docs/observer.md``, "Measurements
        behind the code's constants", ``gaitcore.pipeline``).
    events : EventConfig
    clocks : ClockCheckConfig
    fog_model : FogModel, optional
        The freezing-of-gait model (the application passes the shipped one, :mod:`gaitlab.analyses.fog_model`);
        None: no freezing detection. Its version enters the algorithm version.
    fog : FogConfig
        The detector's windows and episode rules (minimum duration, merge gap).
    """

    sensors: Literal["auto", 2, 3, 4] = "auto"
    thigh: Side | None = None
    method: str = "best"
    integration: Literal["zupt", "paper"] = "zupt"
    heel_model: bool = True
    shank_sensor_from_knee_fraction: float = 0.5
    convergence_s: float = 2.0
    gyro_clip_recovery_s: float = 1.5
    three_sensor_integration_weight: float = 0.5
    shank_clocks: Literal["check", "shared", "separate"] = "check"
    pelvis_sensor: bool = True
    pelvis_rotation: bool = False
    pelvis: PelvisSensorConfig = field(default_factory=PelvisSensorConfig)
    thigh_axes: bool = False
    events: EventConfig = field(default_factory=EventConfig)
    clocks: ClockCheckConfig = field(default_factory=ClockCheckConfig)
    fog_model: FogModel | None = None
    fog: FogConfig = field(default_factory=FogConfig)

    def __post_init__(self) -> None:
        """Validate the fields."""
        w = self.three_sensor_integration_weight
        if not (math.isfinite(w) and 0.0 <= w <= 1.0):
            raise ConfigurationError(f"three_sensor_integration_weight: expected a value in [0, 1], got {w}")
        if self.shank_clocks not in ("check", "shared", "separate"):
            raise ConfigurationError(
                f"shank_clocks: expected 'check', 'shared' or 'separate', got {self.shank_clocks!r}"
            )


@dataclass(frozen=True)
class SegmentResult:
    """Per-segment outputs: the signals the estimator saw, its estimate and the tilt θ reported."""

    location: Location
    calibration: SensorCalibration | None
    signals: SegmentSignals | None
    estimate: TiltEstimate | None
    tilt_rad: FloatArray
    predicted: bool = False
    """True for the 3-sensor configuration's missing thigh (its tilt is the polynomial prediction)."""


@dataclass(frozen=True)
class SessionAnalysis:
    """Everything one analysis produced."""

    algorithm_version: str
    sensors: SensorCount
    thigh: Side | None
    method: str
    sample_rate_hz: float
    time_s: FloatArray
    segments: Mapping[Location, SegmentResult]
    shank_events: Mapping[Side, ShankEvents]
    steps: tuple[StepLength, ...]
    turning: BoolArray
    metrics: SessionMetrics
    warnings: tuple[str, ...]
    clock_check: ClockCheck | None = None
    """Whether the shank events are on one clock (:mod:`gaitcore.sync`); None when not checked."""
    knee_fits: Mapping[Side, KneeFit] = field(default_factory=dict)
    """The legs' plausible knee-constraint fits (their biases, with standard errors, are those sensors'
    accelerometer start values; :mod:`gaitcore.knee`); empty without a measured thigh or for methods that do
    not use the constraint."""
    freezing: FreezingResult | None = None
    """Freezing-of-gait probability and episodes (:mod:`gaitcore.fog`); None without a model."""
    pelvis_yaw_source: str | None = None
    """Which source gave the pelvis' rotation χ in the 3-/4-sensor geometry: a pelvis sensor's location
    (``"lumbar"``, ``"sacrum"``, ``"pelvis"``), ``"thighs"`` (the opt-in ``AnalysisConfig.pelvis_rotation``), or
    None (not used: both hips at one sagittal position)."""
    pelvis_yaw_rad: FloatArray | None = None
    """(n,) χ, rad (counter-clockwise from above > 0: the right hip ahead); None when not used."""

    @property
    def heel_strikes_s(self) -> dict[Side, FloatArray]:
        """Heel-strike times per side, s."""
        return {s: self.time_s[self.shank_events[s].heel_strike_idx] for s in SIDES}


def resolve_configuration(
    locations: set[str], sensors: Literal["auto", 2, 3, 4], thigh: Side | None
) -> tuple[SensorCount, Side | None]:
    """Pick the configuration: validate that the needed sensors are present.

    Parameters
    ----------
    locations : set of str
        The recording's sensor locations.
    sensors : {"auto", 2, 3, 4}
        The configuration asked for (``AnalysisConfig.sensors``; ``"auto"``: the richest one present).
    thigh : {"left", "right"}, optional
        The 3-sensor configuration's measured thigh (``AnalysisConfig.thigh``).

    Returns
    -------
    n_sensors : {2, 3, 4}
    thigh : {"left", "right"} or None
        The measured thigh of the 3-sensor configuration; None otherwise.

    Raises
    ------
    ConfigurationError
        A sensor the chosen configuration needs is missing (the message names it).
    """
    for shank in ("left_shank", "right_shank"):
        if shank not in locations:
            raise ConfigurationError(
                f"sensor {shank!r} is missing: every configuration needs both shanks (found: {sorted(locations)})"
            )
    thighs = [s for s in SIDES if location(s, "thigh") in locations]
    if sensors == "auto":
        if len(thighs) == 2 and thigh is None:
            return 4, None
        if thighs:
            return 3, thigh if thigh is not None else thighs[0]
        return 2, None
    if sensors == 4:
        missing = [location(s, "thigh") for s in SIDES if s not in thighs]
        if missing:
            raise ConfigurationError(f"4-sensor configuration: sensor {missing[0]!r} is missing")
        return 4, None
    if sensors == 3:
        chosen = thigh if thigh is not None else (thighs[0] if thighs else None)
        if chosen is None or chosen not in thighs:
            want = location(chosen, "thigh") if chosen else "left_thigh or right_thigh"
            raise ConfigurationError(f"3-sensor configuration: sensor {want!r} is missing")
        return 3, chosen
    if sensors == 2:
        return 2, None
    raise ConfigurationError(f"sensors: expected 'auto', 2, 3 or 4, got {sensors!r}")


def _needed_locations(n: SensorCount, thigh: Side | None) -> list[Location]:
    locs: list[Location] = ["left_shank", "right_shank"]
    if n == 4:
        locs += ["left_thigh", "right_thigh"]
    elif n == 3 and thigh is not None:
        locs.append(location(thigh, "thigh"))
    return locs


def analyze_session(
    time_s: FloatArray,
    sample_rate_hz: float,
    sensors: Mapping[str, SensorInput],
    lengths: SegmentLengths,
    config: AnalysisConfig = AnalysisConfig(),
) -> SessionAnalysis:
    """Analyse one walking session.

    Parameters
    ----------
    time_s : (n,) float64
        Common uniform time base of every sensor, s.
    sample_rate_hz : float
        Its rate, ≥ 40 Hz.
    sensors : mapping location → SensorInput
        Leg sensors by location, and optionally a pelvis-worn sensor (``AnalysisConfig.pelvis_sensor``); other
        locations are ignored.
    lengths : SegmentLengths
        The patient's segment lengths and foot geometry.
    config : AnalysisConfig

    Returns
    -------
    SessionAnalysis

    Raises
    ------
    ConfigurationError
        A needed sensor is missing, or an unknown method.
    SignalError
        Bad shapes, non-finite values, sample rate too low.
    NotEnoughGaitError
        Fewer than 4 steps were found.
    CalibrationError
        A sensor's sagittal plane cannot be found (e.g. it is not on a leg).
    """
    session = _session(time_s, sample_rate_hz, sensors, lengths, config)
    calibrated = _calibrate(session)
    signals = _segment_signals(session, calibrated)
    knees = _fit_knees(session, calibrated, signals)
    estimated = _estimate_segments(session, knees)
    gait = _gait_events(session, estimated)
    clocks = _check_clocks(session, gait)
    pelvis = _pelvis_rotation(session, estimated, gait, clocks.check)
    stepped = _step_lengths(session, estimated, gait, pelvis, calibrated.shanks_mirrored)
    steps = _flag_and_fuse(session, estimated, gait, pelvis, stepped.steps, clocks.unsynchronised)
    freezing, steps = _flag_freezing(session, steps)
    metrics = _metrics(session, gait, steps)
    # The four stages that warn return their warnings in their results; said in stage order, each once.
    warnings = (*estimated.warnings, *clocks.warnings, *pelvis.warnings, *stepped.warnings)
    return SessionAnalysis(
        algorithm_version=ALGORITHM_VERSION
        if freezing is None
        else f"{ALGORITHM_VERSION}+{freezing.model_version}",
        sensors=session.n_sensors,
        thigh=session.thigh,
        method=config.method,
        sample_rate_hz=sample_rate_hz,
        time_s=time_s,
        segments=stepped.segments,
        shank_events=gait.events,
        steps=steps,
        turning=gait.turning,
        metrics=metrics,
        warnings=tuple(dict.fromkeys(warnings)),
        clock_check=clocks.check,
        knee_fits=knees.fits,
        freezing=freezing,
        pelvis_yaw_source=pelvis.source,
        pelvis_yaw_rad=pelvis.yaw_rad,
    )


@dataclass(frozen=True)
class _Session:
    """The validated inputs every stage reads: the streams, the resolved configuration and the estimator."""

    time_s: FloatArray
    sample_rate_hz: float
    sensors: Mapping[str, SensorInput]
    lengths: SegmentLengths
    config: AnalysisConfig
    n_sensors: SensorCount
    thigh: Side | None
    needed: tuple[Location, ...]
    """The analysed leg sensors, shanks first (the order of every per-sensor result)."""
    estimator: TiltEstimator

    @property
    def n_samples(self) -> int:
        """Samples on the common time base."""
        return int(self.time_s.shape[0])

    @property
    def concurrent(self) -> bool:
        """Whether the estimator may run on several sensors at once.

        ``thread_safe = True``: no shared state, e.g. no lazily built caches; otherwise one sensor after the
        other.
        """
        return bool(getattr(self.estimator, "thread_safe", False))

    def given(self, loc: str) -> bool:
        """Whether the caller gave ``loc``'s calibration (trusted as it is: no sign check, no mirroring)."""
        return self.sensors[loc].calibration is not None


@dataclass(frozen=True)
class _Calibrated:
    """Stage 1: each sensor's sagittal frame, with the forward/backward sign resolved."""

    calibrations: Mapping[Location, SensorCalibration]
    """Before the knee stage's thigh mirroring: the stages after it read ``_Knees.calibrations``."""
    masks: Mapping[Location, SensorMasks | None]
    """The standing/moving masks found while calibrating; None for a calibration the caller gave."""
    shanks_mirrored: bool
    """2 sensors: the shanks' frames were turned round to the facing direction (a backward walk)."""


@dataclass(frozen=True)
class _Knees:
    """Stage 3: the knee-constraint fits, with the signals and calibrations they may have changed."""

    signals: dict[Location, SegmentSignals]
    calibrations: dict[Location, SensorCalibration]
    fits: dict[Side, KneeFit]
    """The legs' plausible fits; empty for methods without the constraint or without a measured thigh."""
    thigh_axes_rad: dict[Side, float]
    """The thighs' mounting angles from their two joints (``AnalysisConfig.thigh_axes``); usually empty."""


@dataclass(frozen=True)
class _Estimated:
    """Stage 4: each sensor's tilt estimate, yaw rate and (shanks) gait events."""

    results: Mapping[Location, SegmentResult]
    yaw_radps: Mapping[Location, FloatArray]
    """(n,) each sensor's rate about the vertical, rad/s."""
    shank_events: Mapping[Side, ShankEvents]
    """As detected, before :func:`gaitcore.events.drop_simultaneous_heel_strikes`."""
    warnings: tuple[str, ...]
    """The calibrations' warnings, and each sensor's without a standing period, in sensor order."""


@dataclass(frozen=True)
class _Gait:
    """Stage 5: the gait events both legs agree on, and the turns."""

    events: dict[Side, ShankEvents]
    heel_strikes: dict[Side, IntArray]
    toe_offs: dict[Side, IntArray]
    """The detected toe-offs only (the undetected, −1, left out)."""
    backward: dict[Side, BoolArray]
    """Per heel strike: the swing before it went backward."""
    turning: BoolArray


@dataclass(frozen=True)
class _PelvisRotation:
    """Stage 7 (3 and 4 sensors): the pelvis' rotation about the vertical and its source; None: not used."""

    yaw_rad: FloatArray | None = None
    source: str | None = None
    warnings: tuple[str, ...] = ()
    """Why a pelvis-worn sensor present was not used."""


@dataclass(frozen=True)
class _Clocks:
    """Stage 6: the shank clock check (None: the recording says the clock is shared) and its verdict."""

    check: ClockCheck | None
    unsynchronised: bool
    """The recording says the sensors have no common clock: the steps are flagged ``unsynchronised``."""
    warnings: tuple[str, ...]


@dataclass(frozen=True)
class _Steps:
    """Stage 8: the configuration's steps and the segment results (3 sensors: with the predicted thigh)."""

    steps: tuple[StepLength, ...]
    segments: dict[Location, SegmentResult]
    warnings: tuple[str, ...]


def _session(
    time_s: FloatArray,
    sample_rate_hz: float,
    sensors: Mapping[str, SensorInput],
    lengths: SegmentLengths,
    config: AnalysisConfig,
) -> _Session:
    """Validate the inputs and resolve the configuration and the estimator (the errors of :func:`analyze_session`)."""
    n = int(time_s.shape[0])
    if sample_rate_hz < MIN_SAMPLE_RATE_HZ:
        raise SignalError(
            f"sample rate {sample_rate_hz:.1f} Hz is below the minimum of {MIN_SAMPLE_RATE_HZ:.0f} Hz"
        )
    n_sensors, thigh = resolve_configuration(set(sensors), config.sensors, config.thigh)
    needed = _needed_locations(n_sensors, thigh)
    estimator = get_estimator(config.method)
    for loc in needed:
        raw = sensors[loc]
        if raw.acc_mps2.shape != (n, 3) or raw.gyr_radps.shape != (n, 3):
            raise SignalError(f"{loc}: expected acc and gyro of shape ({n}, 3) on the common time base")
    return _Session(
        time_s, sample_rate_hz, sensors, lengths, config, n_sensors, thigh, tuple(needed), estimator
    )


def _calibrate(session: _Session) -> _Calibrated:
    """Stage 1: calibrate each sensor, then resolve the forward/backward sign of its sagittal frame.

    The per-sensor sign of z assumes forward walking; with both sensors of a leg the knee constraint fixes it
    (backward walking), and with the shanks only their mean walking tilt does.
    """
    sensors, rate_hz = session.sensors, session.sample_rate_hz

    def calibrate(loc: Location) -> tuple[SensorCalibration, SensorMasks | None]:
        raw = sensors[loc]
        if raw.calibration is not None:
            return raw.calibration, None
        return calibrate_sensor_with_masks(raw.acc_mps2, raw.gyr_radps, rate_hz, _segment(loc))

    # The sensors are independent up to the leg-sign check: they run concurrently (the heavy parts are
    # numpy and nogil numba kernels, which release the GIL).
    calibrated = map_concurrently(calibrate, session.needed)
    calibrations: dict[Location, SensorCalibration] = {
        loc: c for loc, (c, _) in zip(session.needed, calibrated, strict=True)
    }
    masks: dict[Location, SensorMasks | None] = {
        loc: m for loc, (_, m) in zip(session.needed, calibrated, strict=True)
    }
    _resolve_leg_signs(session, calibrations, masks)
    shanks_mirrored = _resolve_shank_pair_sign(session, calibrations, masks)
    return _Calibrated(calibrations, masks, shanks_mirrored)


def _resolve_leg_signs(
    session: _Session,
    calibrations: dict[Location, SensorCalibration],
    masks: Mapping[Location, SensorMasks | None],
) -> None:
    """The legs with both sensors: the knee constraint's forward/backward sign, in place (and the lone shank's)."""
    sensors = session.sensors

    def leg_sign(side: Side) -> tuple[Side, SensorCalibration, SensorCalibration, bool] | None:
        shank_loc, thigh_loc = location(side, "shank"), location(side, "thigh")
        if shank_loc not in calibrations or thigh_loc not in calibrations:
            return None
        if session.given(shank_loc) or session.given(thigh_loc):
            return None
        m_shank, m_thigh = masks[shank_loc], masks[thigh_loc]
        shank_cal, thigh_cal, flipped = resolve_leg_sign(
            calibrations[shank_loc],
            calibrations[thigh_loc],
            sensors[shank_loc].acc_mps2,
            sensors[thigh_loc].acc_mps2,
            sensors[shank_loc].gyr_radps,
            sensors[thigh_loc].gyr_radps,
            session.sample_rate_hz,
            None if m_shank is None or m_thigh is None else (m_shank, m_thigh),
        )
        return side, shank_cal, thigh_cal, flipped

    flipped_legs: list[Side] = []
    checked_legs: list[Side] = []
    for resolved in map_concurrently(leg_sign, SIDES):
        if resolved is not None:
            side, shank_cal, thigh_cal, flipped = resolved
            calibrations[location(side, "shank")], calibrations[location(side, "thigh")] = (
                shank_cal,
                thigh_cal,
            )
            checked_legs.append(side)
            if flipped:
                flipped_legs.append(side)
    # A leg whose sign the knee could not check — the 3-sensor configuration's leg without a thigh, or one
    # whose thigh's calibration the caller gave — walks the same way as the checked one, and the
    # swing-asymmetry sign both started from fails for both alike when the patient walks backward: its
    # shank (unless the caller calibrated it too) follows the checked leg's correction.
    lone = location(other_side(checked_legs[0]), "shank") if len(checked_legs) == 1 else None
    if flipped_legs and lone is not None and lone in calibrations and not session.given(lone):
        calibrations[lone] = mirror_about_y(
            calibrations[lone],
            f"forward/backward sign taken from the {flipped_legs[0]} leg's knee constraint (walking backward?)",
        )


def _resolve_shank_pair_sign(
    session: _Session,
    calibrations: dict[Location, SensorCalibration],
    masks: Mapping[Location, SensorMasks | None],
) -> bool:
    """2 sensors (no knee to check): the shanks' mean walking tilt tells a backward walk's mirrored frames.

    Updates ``calibrations`` in place; returns whether the frames were turned round.
    """
    shanks = [location(s, "shank") for s in SIDES]
    m_l, m_r = (masks.get(loc) for loc in shanks)
    if not (
        session.n_sensors == 2
        and all(loc in calibrations and not session.given(loc) for loc in shanks)
        and m_l is not None
        and m_r is not None
    ):
        return False
    cal_l, cal_r, mirrored = resolve_shank_pair_sign(
        calibrations[shanks[0]],
        calibrations[shanks[1]],
        session.sensors[shanks[0]].acc_mps2,
        session.sensors[shanks[1]].acc_mps2,
        m_l.moving & m_r.moving,
        session.sample_rate_hz,
    )
    calibrations[shanks[0]], calibrations[shanks[1]] = cal_l, cal_r
    return mirrored


def _signals(
    session: _Session,
    calibrations: Mapping[Location, SensorCalibration],
    masks: Mapping[Location, SensorMasks | None],
    loc: Location,
) -> SegmentSignals:
    """One sensor's stream in its sagittal frame (``calibrations[loc]``), with its standing mask."""
    raw = session.sensors[loc]
    m = masks[loc]
    return to_segment_signals(
        raw.acc_mps2, raw.gyr_radps, session.time_s, session.sample_rate_hz, _segment(loc), calibrations[loc],
        standing=None if m is None else m.standing,
    )  # fmt: skip


def _segment_signals(session: _Session, calibrated: _Calibrated) -> dict[Location, SegmentSignals]:
    """Stage 2: every needed sensor's stream in its sagittal frame."""

    def signals(loc: Location) -> SegmentSignals:
        return _signals(session, calibrated.calibrations, calibrated.masks, loc)

    return dict(zip(session.needed, map_concurrently(signals, session.needed), strict=True))


def _fit_knees(
    session: _Session, calibrated: _Calibrated, signals: Mapping[Location, SegmentSignals]
) -> _Knees:
    """Stage 3: with an estimator that ``uses_knee_constraint``, the legs' knee-constraint fits.

    A sensor without standing takes its leg partner's first (:func:`_share_leg_standing`), and a thigh mirrored
    against its shank is flipped (its calibration and signals replaced) unless the caller gave a thigh's
    calibration.
    """
    signals = dict(signals)
    calibrations = dict(calibrated.calibrations)
    if not bool(getattr(session.estimator, "uses_knee_constraint", False)):
        return _Knees(signals, calibrations, {}, {})
    _share_leg_standing(signals)

    def mirror_thigh(side: Side) -> SegmentSignals:
        loc = location(side, "thigh")
        calibrations[loc] = mirror_about_y(
            calibrations[loc],
            "sagittal frame mirrored: the knee hyperextended with the thigh's own sign (its swing is too "
            "small to tell forward from backward)",
        )
        return replace(_signals(session, calibrations, calibrated.masks, loc), standing=signals[loc].standing)

    mirrorable = all(not session.given(loc) for loc in session.needed if loc.endswith("thigh"))
    lengths = session.lengths
    fits, thigh_axes = _knee_fits(
        signals, session.estimator, session.concurrent,
        {s: lengths.thigh_m(s) for s in SIDES} if session.config.thigh_axes else None,
        mirror_thigh if mirrorable else None,
    )  # fmt: skip
    return _Knees(signals, calibrations, fits, thigh_axes)


def _estimate_segments(session: _Session, knees: _Knees) -> _Estimated:
    """Stage 4: each sensor's tilt, yaw rate and (shanks) gait events.

    The tilt with the knee fit's accelerometer biases; then the mounting angles from the standing posture,
    and the calibration warnings.
    """
    bias: dict[Location, FloatArray] = {}
    for side, fit in knees.fits.items():
        bias[location(side, "shank")] = fit.bias_shank_mps2
        bias[location(side, "thigh")] = fit.bias_thigh_mps2

    def estimate_and_events(loc: Location) -> tuple[SegmentResult, FloatArray, ShankEvents | None]:
        # Each sensor's chain in one task, no barrier between estimating and finding the events (the threads
        # stay busy); the yaw rate and the events need neither the mounting angle nor the other sensors.
        sig = knees.signals[loc]
        b = bias.get(loc)
        # with the knee constraint's accelerometer bias, across gravity too (``uses_knee_constraint`` contract)
        est = (
            session.estimator.estimate(sig) if b is None else session.estimator.estimate(sig, acc_bias_mps2=b)  # type: ignore[call-arg]
        )
        res = SegmentResult(loc, knees.calibrations[loc], sig, est, est.tilt_rad)
        yaw = yaw_rate_radps(sig.gyr_radps, est.phi_rad)
        ev = None
        if loc.endswith("shank"):
            ev = detect_shank_events(
                session.sensors[loc].acc_mps2,
                _sagittal_rate(res),
                session.sample_rate_hz,
                session.config.events,
            )
        return res, yaw, ev

    needed = session.needed
    chains = (
        map_concurrently(estimate_and_events, needed)
        if session.concurrent
        else [estimate_and_events(loc) for loc in needed]
    )
    results = {loc: res for loc, (res, _, _) in zip(needed, chains, strict=True)}
    events = {_side(loc): ev for loc, (_, _, ev) in zip(needed, chains, strict=True) if ev is not None}
    if knees.fits or knees.thigh_axes_rad:
        _mounting_from_posture(results, knees.fits, session.lengths, knees.thigh_axes_rad)
    warnings: list[str] = []
    for loc, res in results.items():
        warnings += [f"{loc}: {w}" for w in knees.calibrations[loc].warnings]
        if res.estimate is not None and not res.estimate.mounting_from_standing:
            warnings.append(f"{loc}: no standing period; mounting angle assumed 0")
    yaw = {loc: y for loc, (_, y, _) in zip(needed, chains, strict=True)}
    return _Estimated(results, yaw, events, tuple(warnings))


def _gait_events(session: _Session, estimated: _Estimated) -> _Gait:
    """Stage 5: the heel strikes both shanks agree on, the detected toe-offs, the backward steps and the turns."""
    events = drop_simultaneous_heel_strikes(estimated.shank_events)
    return _Gait(
        events=events,
        heel_strikes={side: events[side].heel_strike_idx for side in SIDES},
        toe_offs={side: events[side].toe_off_idx[events[side].toe_off_idx >= 0] for side in SIDES},
        backward={side: events[side].swing_sign < 0 for side in SIDES},
        turning=detect_turning(
            list(estimated.yaw_radps.values()), session.sample_rate_hz, session.config.events
        ),
    )


def _pelvis_rotation(
    session: _Session,
    estimated: _Estimated,
    gait: _Gait,
    clock_check: ClockCheck | None,
) -> _PelvisRotation:
    """Stage 7 (3 and 4 sensors): the pelvis' rotation about the vertical.

    From a pelvis-worn sensor, or (opt-in ``AnalysisConfig.pelvis_rotation``) from the measured thighs; none
    otherwise.
    """
    if session.n_sensors not in (3, 4):
        return _PelvisRotation()
    rate_hz = session.sample_rate_hz
    stride_s = typical_stride_s(gait.heel_strikes, rate_hz)
    legs_yaw = np.mean(list(estimated.yaw_radps.values()), axis=0)
    warnings: list[str] = []
    pelvis_yaw = _pelvis_sensor_yaw(
        session.sensors, session.n_samples, rate_hz, session.config, warnings, legs_yaw, stride_s, clock_check
    )
    if pelvis_yaw is not None:
        source, rate = pelvis_yaw
        return _PelvisRotation(pelvis_yaw_rad([rate], rate_hz, stride_s), source, tuple(warnings))
    if session.config.pelvis_rotation:
        thigh_yaw = [yaw for loc, yaw in estimated.yaw_radps.items() if loc.endswith("thigh")]
        return _PelvisRotation(pelvis_yaw_rad(thigh_yaw, rate_hz, stride_s), "thighs", tuple(warnings))
    return _PelvisRotation(warnings=tuple(warnings))


def _integrated_steps(session: _Session, estimated: _Estimated, gait: _Gait) -> tuple[StepLength, ...]:
    """The shanks' double integration (the 2-sensor step lengths, and the 3-sensor second estimate)."""
    config, lengths = session.config, session.lengths
    shank_sides = {s: estimated.results[location(s, "shank")] for s in SIDES}
    return integrated_step_lengths(
        {s: r.signals for s, r in shank_sides.items() if r.signals is not None},
        {s: r.estimate for s, r in shank_sides.items() if r.estimate is not None},
        gait.heel_strikes,
        lengths,
        {s: (1.0 - config.shank_sensor_from_knee_fraction) * lengths.shank_m(s) for s in SIDES},
        toe_offs_idx=gait.toe_offs,
        standing=_all_standing(estimated.results),
        unreliable=gait.turning,  # a turn's strides are not straight-line displacements
        foot=FootModel() if config.heel_model else None,
        config=IntegrationConfig(method=config.integration),
        tilt_rad={s: r.tilt_rad for s, r in shank_sides.items()},
    )


def _step_lengths(
    session: _Session,
    estimated: _Estimated,
    gait: _Gait,
    pelvis: _PelvisRotation,
    shanks_mirrored: bool,
) -> _Steps:
    """Stage 8: the steps of the configuration, and the segment results.

    4 sensors: leg geometry; 3: with the other thigh predicted (added to the segment results, with a warning);
    2: the shanks' double integration (``shanks_mirrored``: ``_Calibrated.shanks_mirrored``).
    """
    results = dict(estimated.results)
    foot = FootModel() if session.config.heel_model else None
    tilts = {loc: r.tilt_rad for loc, r in estimated.results.items()}
    rate_hz, lengths = session.sample_rate_hz, session.lengths
    if session.n_sensors == 4:
        steps = geometry_step_lengths(
            tilts, gait.heel_strikes, rate_hz, lengths, foot=foot, backward=gait.backward,
            pelvis_yaw_rad=pelvis.yaw_rad,
        )  # fmt: skip
        return _Steps(steps, results, ())
    if session.n_sensors == 3:
        steps, missing, predicted = three_sensor_step_lengths(
            tilts,
            gait.heel_strikes,
            gait.toe_offs,
            rate_hz,
            lengths,
            foot=foot,
            backward=gait.backward,
            pelvis_yaw_rad=pelvis.yaw_rad,
        )
        results[missing] = SegmentResult(missing, None, None, None, predicted, predicted=True)
        predicted_warning = (
            f"{missing}: predicted from the other leg's thigh (a symmetric gait assumed): a left/right "
            "difference in step length comes out partly lost — 4 sensors measure it"
        )
        return _Steps(steps, results, (predicted_warning,))
    steps = _integrated_steps(session, estimated, gait)
    if shanks_mirrored:
        # frames turned round to the facing direction: a backward step's displacement is negative; it is
        # reported positive along the direction of progression and flagged, as the geometry does
        back = {(s, int(i)) for s in SIDES for i in gait.heel_strikes[s][gait.backward[s]]}
        steps = tuple(
            st.with_lengths(-st.length_m, -st.ankle_length_m, -st.stride_m, flags=("backward",))
            if (st.side, st.heel_strike_idx) in back
            else st
            for st in steps
        )
    return _Steps(steps, results, ())


def _clip_masks(session: _Session, pelvis: _PelvisRotation) -> tuple[BoolArray, BoolArray]:
    """(clipped, gyro_clipped), each (n,): any sensor the steps depend on saturated.

    The gyro's mask is extended by ``AnalysisConfig.gyro_clip_recovery_s`` and included in ``clipped``.
    """
    needed, sensors, config = session.needed, session.sensors, session.config
    n, sample_rate_hz, yaw_source = session.n_samples, session.sample_rate_hz, pelvis.source
    clipped = np.zeros(n, dtype=np.bool_)
    gyro_clipped = np.zeros(n, dtype=np.bool_)
    # the pelvis sensor's saturation corrupts the pelvis yaw χ, so the steps' too when it supplies it
    clip_sources: list[str] = list(needed)
    if yaw_source in PELVIS_LOCATIONS:
        clip_sources.append(yaw_source)
    for name in clip_sources:
        if sensors[name].clipped is not None:
            clipped |= np.asarray(sensors[name].clipped, dtype=np.bool_)
        if sensors[name].gyro_clipped is not None:
            gyro_clipped |= np.asarray(sensors[name].gyro_clipped, dtype=np.bool_)
    gyro_clipped = _extend_forward(gyro_clipped, round(config.gyro_clip_recovery_s * sample_rate_hz))

    clipped |= gyro_clipped
    return clipped, gyro_clipped


def _flag_and_fuse(
    session: _Session,
    estimated: _Estimated,
    gait: _Gait,
    pelvis: _PelvisRotation,
    steps: tuple[StepLength, ...],
    unsynchronised: bool,
) -> tuple[StepLength, ...]:
    """Stage 9: flag the steps, and with 3 sensors fuse them with the shanks' double integration.

    The flags: turning, not converged, clipped, unsynchronised.
    """
    config = session.config
    converged = session.time_s - session.time_s[0] >= config.convergence_s
    clipped, gyro_clipped = _clip_masks(session, pelvis)

    def flagged(table: tuple[StepLength, ...]) -> tuple[StepLength, ...]:
        return flag_steps(
            table, turning=gait.turning, converged=converged, clipped=clipped, gyro_clipped=gyro_clipped
        )

    steps = flagged(steps)
    if unsynchronised:
        steps = tuple(st.with_flags("unsynchronised") for st in steps)
    if session.n_sensors == 3 and config.three_sensor_integration_weight > 0.0:
        # both shanks are measured: their double integration is a second, independent estimate of each
        # step, fused where both are in the means (each flagged on its own first)
        second = flagged(backward_like(_integrated_steps(session, estimated, gait), steps))
        steps = fuse_step_lengths(steps, second, config.three_sensor_integration_weight)
    return steps


def _metrics(session: _Session, gait: _Gait, steps: tuple[StepLength, ...]) -> SessionMetrics:
    """Stage 11: the session's metrics over the steps in the means (at least ``MIN_STEPS`` steps found)."""
    if len(steps) < MIN_STEPS:
        raise NotEnoughGaitError(
            f"found {len(steps)} steps; at least {MIN_STEPS} are needed (is this a walking recording?)"
        )
    toe_off_s = {side: session.time_s[gait.toe_offs[side]] for side in SIDES}
    return session_metrics(
        steps,
        toe_off_s,
        exclude_flags=INTEGRATION_EXCLUDED_FLAGS if session.n_sensors == 2 else GEOMETRY_EXCLUDED_FLAGS,
    )


def _pelvis_sensor_yaw(
    sensors: Mapping[str, SensorInput],
    n: int,
    sample_rate_hz: float,
    config: AnalysisConfig,
    warnings: list[str],
    legs_yaw_radps: FloatArray,
    stride_s: float,
    clock_check: ClockCheck | None,
) -> tuple[str, FloatArray] | None:
    """(location, yaw rate (n,) rad/s) of the first pelvis-worn sensor present, or None.

    None: none, not wanted, or — each with a warning — not on the legs' clock (the recording says so, or the
    shank clock check says the shanks very probably do not share one), unusable (shape, non-finite, no
    gravity), or its yaw rate does not follow the legs' mean ``legs_yaw_radps``
    (:func:`gaitcore.steplength.check_pelvis_sensor`: a sign flip, a clock out of step).
    """
    loc = next((p for p in PELVIS_LOCATIONS if p in sensors), None)
    if loc is None or not config.pelvis_sensor:
        return None
    unused = f"{loc}: the pelvis sensor is not used for the pelvis' rotation"
    if config.shank_clocks == "separate":
        warnings.append(f"{unused}: the sensors were recorded without a common clock")
        return None
    if clock_check is not None and clock_check.disagree:
        warnings.append(
            f"{unused}: the shank sensors very probably do not share a clock, so it may not either"
        )
        return None
    raw = sensors[loc]
    try:
        if raw.acc_mps2.shape != (n, 3) or raw.gyr_radps.shape != (n, 3):
            raise SignalError(f"expected acc and gyro of shape ({n}, 3) on the common time base")
        for mask in (raw.clipped, raw.gyro_clipped):
            if mask is not None and np.shape(mask) != (n,):
                raise SignalError(f"expected clipping masks of shape ({n},)")
        rate = pelvis_sensor_yaw_rate_radps(raw.acc_mps2, raw.gyr_radps, sample_rate_hz, config.pelvis)
    except SignalError as e:
        warnings.append(f"{unused} ({e})")
        return None
    check = check_pelvis_sensor(rate, legs_yaw_radps, sample_rate_hz, stride_s, config.pelvis)
    if not check.passed:
        warnings.append(
            f"{unused}: {check.reason} — is it mounted or imported with an axis flipped, or started on another "
            "clock? The steps are computed without it"
        )
        return None
    return loc, rate


def _flag_freezing(
    session: _Session, steps: tuple[StepLength, ...]
) -> tuple[FreezingResult | None, tuple[StepLength, ...]]:
    """Stage 10: freezing of gait from the raw shank streams, and the steps inside an episode flagged ``freezing``.

    A step is inside when its heel strike is, or at least half of its samples (contralateral heel strike to
    its own) are: the heel strikes found in trembling in place are not steps of walking.
    """
    config, sensors = session.config, session.sensors
    if config.fog_model is None:
        return None, steps
    raw = {loc: (sensors[loc].acc_mps2, sensors[loc].gyr_radps) for loc in ("left_shank", "right_shank")}
    freezing = detect_freezing(raw, session.sample_rate_hz, config.fog_model, config.fog)
    if not freezing.episodes:
        return freezing, steps
    counts = np.concatenate(([0], np.cumsum(freezing.frozen, dtype=np.int64)))
    out = []
    for st in steps:
        start = st.start_idx if st.start_idx >= 0 else st.heel_strike_idx
        inside = int(counts[st.heel_strike_idx + 1] - counts[start])
        frozen = freezing.frozen[st.heel_strike_idx] or 2 * inside >= st.heel_strike_idx + 1 - start
        out.append(st.with_flags("freezing") if frozen else st)
    return freezing, tuple(out)


def _check_clocks(session: _Session, gait: _Gait) -> _Clocks:
    """Stage 6: the shank clock check, and whether the steps are ``unsynchronised``.

    ``unsynchronised``: the recording says the sensors have no common clock. With its warning, or one when the
    check doubts a clock the recording calls common.
    """
    time_s, config = session.time_s, session.config
    heel_strikes, toe_offs = gait.heel_strikes, gait.toe_offs
    if config.shank_clocks == "shared":
        return _Clocks(None, False, ())
    check = check_shank_clocks(
        (time_s[heel_strikes["left"]], time_s[heel_strikes["right"]]),
        (time_s[toe_offs["left"]], time_s[toe_offs["right"]]),
        config.clocks,
    )
    split_note = (
        "each foot's strides are reported, the left/right step split and double support are not "
        "(the 2-sensor configuration gives them per foot; the 3- and 4-sensor geometry needs one clock)"
    )
    if config.shank_clocks == "separate":
        detail = f" ({check.describe()})" if check.cycles else ""
        return _Clocks(
            check, True, (f"the shank sensors were recorded without a common clock{detail}: {split_note}",)
        )
    if check.disagree or check.suspicious:
        # Not conclusive from the signals alone: the toe-off detector is too coarse for the flight-phase test,
        # and a strongly asymmetric gait has unequal double supports too (``gaitcore.sync``). A warning, not a
        # verdict; the steps are flagged only when the recording says so.
        strength = "very probably do" if check.disagree else "may"
        doubt = (
            f"the shank sensors {strength} not share a clock, or the gait is strongly asymmetric: "
            f"{check.describe()}; if the sensors were started separately, the left/right step split, step times "
            "and double support are not to be trusted (each foot's strides are)"
        )
        return _Clocks(check, False, (doubt,))
    return _Clocks(check, False, ())


KNEE_FIT_WINDOW_WALKING_S = 120.0
"""The knee constraint is fitted on the leading part of the recording that holds this much walking."""


def _share_leg_standing(signals: dict[Location, SegmentSignals]) -> None:
    """A sensor without a standing period of its own takes its leg partner's (in place).

    The leg stands still as a whole; PD tremor or a loose strap can keep one sensor from looking quiet (cf.
    :func:`gaitcore.calibration.resolve_leg_sign`, which borrows the partner's standing for the frame too).
    The standing start values — the gyro bias above all — matter for the whole estimate, not only for ψ.
    """
    for side in SIDES:
        shank, thigh = signals.get(location(side, "shank")), signals.get(location(side, "thigh"))
        if shank is None or thigh is None:
            continue
        pair = (shank, thigh)
        need = max(MIN_STANDING_SAMPLES, round(MIN_STANDING_S * shank.sample_rate_hz))
        count = [0 if p.standing is None else int(np.count_nonzero(p.standing)) for p in pair]
        for i, seg in enumerate(("shank", "thigh")):
            partner = pair[1 - i].standing
            if count[i] < need <= count[1 - i] and partner is not None:
                signals[location(side, seg)] = replace(  # type: ignore[arg-type]
                    pair[i], standing=np.asarray(partner, dtype=np.bool_).copy()
                )


def _knee_fits(
    signals: dict[Location, SegmentSignals],
    estimator: TiltEstimator,
    concurrent: bool,
    thigh_length_m: Mapping[Side, float] | None,
    mirror_thigh: Callable[[Side], SegmentSignals] | None = None,
) -> tuple[dict[Side, KneeFit], dict[Side, float]]:
    """The plausible knee-constraint fits (:mod:`gaitcore.knee`) of the legs with both sensors.

    With ``thigh_length_m`` and both legs measured, also the thighs' mounting angles from their two joints
    (:func:`gaitcore.knee.thigh_axes_rad`; ``AnalysisConfig.thigh_axes``).

    Fitted on a leading window (``KNEE_FIT_WINDOW_WALKING_S`` of walking) with a first tilt estimate of that
    window: the constraint needs the tilts, the tilt estimate then needs the fit's biases (a long recording
    costs one extra estimate of a couple of minutes per sensor). Before the fit, a thigh whose frame is
    mirrored against its shank's (:func:`gaitcore.knee.thigh_mirrored`) is handed to ``mirror_thigh``, which
    flips it and returns its new signals (``signals`` is updated in place; None: no check).
    """
    legs = [s for s in SIDES if location(s, "shank") in signals and location(s, "thigh") in signals]
    locs = [location(s, seg) for s in legs for seg in ("shank", "thigh")]
    if not locs:
        return {}, {}
    # One window per leg, the same samples for both sensors (the constraint pairs them sample by sample):
    # long enough that each of them holds the wanted walking.
    segments: tuple[Segment, Segment] = ("shank", "thigh")
    window_samples: dict[Side, int] = {}
    windows: dict[Location, SegmentSignals] = {}
    for side in legs:
        pair = {seg: signals[location(side, seg)] for seg in segments}
        window_samples[side] = max(
            leading_motion_samples(p.gyr_z_radps, p.sample_rate_hz, KNEE_FIT_WINDOW_WALKING_S)
            for p in pair.values()
        )
        for seg, sig in pair.items():
            windows[location(side, seg)] = sig.head(window_samples[side])

    def run(loc: Location) -> TiltEstimate:
        return estimator.estimate(windows[loc])

    first = dict(
        zip(locs, map_concurrently(run, locs) if concurrent else [run(x) for x in locs], strict=True)
    )
    if mirror_thigh is not None:
        for side in legs:
            sh, th = location(side, "shank"), location(side, "thigh")
            standing = windows[sh].standing
            walking = (
                np.ones(windows[sh].n_samples, dtype=np.bool_)
                if standing is None
                else ~np.asarray(standing, dtype=np.bool_)
            )
            if thigh_mirrored(first[sh].tilt_rad, first[th].tilt_rad, walking):
                signals[th] = mirror_thigh(side)
                windows[th] = signals[th].head(window_samples[side])
                first[th] = run(th)

    def fit(side: Side) -> KneeFit | None:
        sh, th = location(side, "shank"), location(side, "thigh")
        return fit_knee_constraint(windows[sh], first[sh], windows[th], first[th])

    fitted = map_concurrently(fit, legs) if concurrent else [fit(side) for side in legs]
    plausible = {side: f for side, f in zip(legs, fitted, strict=True) if f is not None and f.plausible}
    if thigh_length_m is None or len(legs) < 2:
        return plausible, {}
    # The thighs' axes: the knee and the hips from fits that leave out turns only (not each segment's yaw
    # within a stride), used for their geometry, not their biases (docs/observer.md, "Segment tilt on real walking")
    n = min(window_samples.values())
    lt, rt = location("left", "thigh"), location("right", "thigh")

    def geometry(which: str) -> KneeFit | None:
        if which == "hips":
            return fit_knee_constraint(
                windows[lt].head(n), _head_estimate(first[lt], n), windows[rt].head(n),
                _head_estimate(first[rt], n), yaw_window_s=THIGH_AXIS_YAW_WINDOW_S,
            )  # fmt: skip
        sh, th = location(which, "shank"), location(which, "thigh")  # type: ignore[arg-type]
        return fit_knee_constraint(
            windows[sh], first[sh], windows[th], first[th], yaw_window_s=THIGH_AXIS_YAW_WINDOW_S
        )

    parts = ["hips", *legs]
    geo = dict(
        zip(
            parts,
            map_concurrently(geometry, parts) if concurrent else [geometry(p) for p in parts],
            strict=True,
        )
    )
    hips = geo.pop("hips")
    knees: dict[Side, KneeFit] = {s: f for s in legs if (f := geo[s]) is not None}
    return plausible, ({} if hips is None else thigh_axes_rad(knees, hips, thigh_length_m))


def _head_estimate(est: TiltEstimate, n: int) -> TiltEstimate:
    """The estimate's first ``n`` samples (as :meth:`SegmentSignals.head`)."""
    if n >= est.phi_rad.shape[0]:
        return est
    return replace(
        est, phi_rad=est.phi_rad[:n], bias_acc_mps2=est.bias_acc_mps2[:n], bias_gyr_z_radps=est.bias_gyr_z_radps[:n],
        region=est.region[:n], residual_mps2=est.residual_mps2[:n],
    )  # fmt: skip


def _mounting_from_posture(
    results: dict[Location, SegmentResult],
    fits: Mapping[Side, KneeFit],
    lengths: SegmentLengths,
    thigh_axes: Mapping[Side, float] | None = None,
) -> None:
    """Replace the standing mounting angles by ones from the measured standing posture, in place.

    The estimators take ψ from standing assuming θ = 0 for every segment. For each leg with a knee fit and a
    standing period (:func:`~gaitcore.knee.standing_posture`), the standing knee flexion κ and lean follow;
    the lean shared by the legs (:func:`~gaitcore.knee.common_lean_rad`) and each leg's own κ give each
    segment's standing tilt θ₀, and ``ψ = circmean(φ̂ over standing) − θ₀``. A leg without a posture of its
    own (3 sensors: the shank whose thigh is not measured) stands like the other leg (the same κ and lean:
    quiet standing is symmetric). A thigh whose segment line is known from its two joints (``thigh_axes``,
    :func:`~gaitcore.knee.thigh_axes_rad`) takes ψ from it — whatever the sensor's offset from the line, which
    the knee → sensor direction of the posture assumes 0 — and the posture uses it for the thigh's standing
    tilt. Nothing else changes without any posture; a sensor without a standing period keeps its ψ.
    """
    axes = thigh_axes or {}
    _mounting_from_standing_posture(results, fits, lengths, axes)
    for side, psi in axes.items():
        res = results.get(location(side, "thigh"))
        if res is None or res.estimate is None or res.predicted or not res.estimate.mounting_from_standing:
            continue
        est = replace(res.estimate, mounting_angle_rad=psi)
        results[res.location] = replace(res, estimate=est, tilt_rad=est.tilt_rad)


def _mounting_from_standing_posture(
    results: dict[Location, SegmentResult],
    fits: Mapping[Side, KneeFit],
    lengths: SegmentLengths,
    thigh_axes: Mapping[Side, float],
) -> None:
    """The posture part of :func:`_mounting_from_posture`, in place."""
    postures: dict[Side, StandingPosture] = {}
    for side, fit in fits.items():
        shank, thigh = results[location(side, "shank")], results[location(side, "thigh")]
        if shank.signals is None or thigh.signals is None:
            continue
        posture = standing_posture(
            fit, shank.signals, thigh.signals, lengths.shank_m(side), lengths.thigh_m(side),
            thigh_axes.get(side),
        )  # fmt: skip
        if posture is not None:
            postures[side] = posture
    if not postures:
        return
    lean = common_lean_rad(list(postures.values()))
    for side in SIDES:
        own = postures.get(side)
        ref = own if own is not None else next(iter(postures.values()))
        th_shank, th_thigh = segment_tilts_from_posture_rad(
            ref.knee_flexion_rad, lean, lengths.shank_m(side), lengths.thigh_m(side)
        )
        segments: tuple[tuple[Segment, float], ...] = (("shank", th_shank), ("thigh", th_thigh))
        for seg, theta0 in segments:
            res = results.get(location(side, seg))
            if res is None or res.estimate is None or res.signals is None or res.predicted:
                continue
            if own is not None:
                standing = own.standing
            elif (
                res.signals.standing is not None
                and int(np.count_nonzero(res.signals.standing)) >= MIN_STANDING_SAMPLES
            ):
                standing = np.asarray(res.signals.standing, dtype=np.bool_)
            else:
                continue
            psi = circular_mean_rad(res.estimate.phi_rad[standing]) - theta0
            est = replace(res.estimate, mounting_angle_rad=psi, mounting_from_standing=True)
            results[res.location] = replace(res, estimate=est, tilt_rad=est.tilt_rad)


def _extend_forward(mask: BoolArray, n_samples: int) -> BoolArray:
    """``mask`` with every True run extended by ``n_samples`` samples after its end."""
    if n_samples <= 0 or not mask.any():
        return mask
    counts = np.concatenate(([0], np.cumsum(mask, dtype=np.int64)))
    idx = np.arange(mask.shape[0])
    return np.asarray(counts[idx + 1] > counts[np.maximum(idx - n_samples, 0)], dtype=np.bool_)


def _side(loc: str) -> Side:
    return "left" if loc.startswith("left") else "right"


def _segment(loc: str) -> Segment:
    return "shank" if loc.endswith("shank") else "thigh"


def _sagittal_rate(result: SegmentResult) -> FloatArray:
    """The sagittal rate with the estimated gyro bias removed."""
    if result.signals is None or result.estimate is None:
        raise ConfigurationError(f"{result.location}: no measured signals")
    # Methods that do not estimate the gyro bias report NaN for it: use the raw rate then.
    return result.signals.gyr_z_radps - np.nan_to_num(result.estimate.bias_gyr_z_radps, nan=0.0)


def _all_standing(results: Mapping[Location, SegmentResult]) -> BoolArray | None:
    masks = [
        r.signals.standing
        for r in results.values()
        if r.signals is not None and r.signals.standing is not None
    ]
    if not masks:
        return None
    out = masks[0].copy()
    for m in masks[1:]:
        out &= m
    return out


def missing_thigh(thigh: Side | None) -> Location | None:
    """The location whose tilt the 3-sensor configuration predicts.

    Parameters
    ----------
    thigh : {"left", "right"}, optional
        The measured thigh.

    Returns
    -------
    Location or None
        The other leg's thigh; None without a measured thigh.
    """
    return None if thigh is None else location(other_side(thigh), "thigh")


__all__ = [
    "AnalysisConfig",
    "SegmentResult",
    "SensorInput",
    "SessionAnalysis",
    "analyze_session",
    "missing_thigh",
    "resolve_configuration",
]
