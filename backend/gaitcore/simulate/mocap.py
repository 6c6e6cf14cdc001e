"""Mocap-driven IMU synthesis, and the walk's truth from the same markers.

The signals skin-mounted shank and thigh IMUs would report during a recorded walk.

Input: optical marker trajectories in the lab frame (z up, any horizontal orientation), mm or m. Every
coordinate is smoothed with a cubic smoothing spline (``scipy.interpolate.make_smoothing_spline``) whose
penalty is set from a cut-off frequency (half gain at ``smoothing_cutoff_hz``: ``lam = 1 / (dt ω_c⁴)``);
the splines are evaluated at the output rate, so resampling (100 Hz, 50 Hz, …) needs no second filter.

Sensor model: each segment has an anatomical frame — proximal axis from the distal to the proximal joint
centre, lateral axis (to the subject's right) from the wand marker's offset from that line, anterior axis
``e_p × e_z`` — the frame of ``docs/conventions.md`` at ψ = 0. The sensor sits ``sensor_fraction`` of the
way down the segment and a few cm off its line (laterally and anteriorly, as real straps sit), rotated by a
random mounting ``M`` (``v_segment = M v_sensor``, the simulator's ``sensor_to_sagittal``). Its
accelerometer reads the specific force ``Rᵀ (p̈ + G ẑ)`` of that point (gravity along the lab's −z), its gyro
the body rate ``vee(Rᵀ Ṙ)``; derivatives are central differences of the splines over ±1 ms (the rate: the
rotation vector of ``R(t−h)ᵀ R(t+h)`` over 2h). Constant
per-axis biases and white noise come from the config's seed; the heel-strike transient, which the smoothed
markers cannot carry, is the simulator's model added at the truth's heel strikes (``impacts``).

Truth: heel strikes and toe-offs by Bonci et al. (2022, Front. Bioeng. Biotechnol. 10:868928) — Zeni et al.'s
(2008) heel/toe-to-pelvis extrema along the walking direction bracket each event, refined to the heel's 3-D
speed falling below 0.5 × the walking speed (strike) and the toe's rising above 0.8 × (toe-off). Heel prints
are the heel marker's horizontal position when it is slowest in early stance; steps are measured along the
walking direction, strides as the horizontal distance between a foot's successive prints (a walkway's
definitions). Tilts are the joint-centre lines projected on the plane of the walking direction and the
vertical; the walking direction is the pelvis heading (ASIS midpoint minus PSIS midpoint) low-passed at
``heading_cutoff_hz`` so the pelvis' own rotation within a stride stays out of it, and turns are where it
changes faster than ``turn_rate_dps``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Literal

import numpy as np
from scipy.interpolate import BSpline, make_smoothing_spline
from scipy.signal import butter, find_peaks, sosfiltfilt
from scipy.spatial.transform import Rotation

from gaitcore.conventions import G_MPS2, LEG_LOCATIONS, MG_MPS2, RAD_PER_DEG, SIDES, Side
from gaitcore.errors import ConfigurationError, SignalError
from gaitcore.simulate.config import MAX_SAMPLE_RATE_HZ, MIN_SAMPLE_RATE_HZ
from gaitcore.simulate.recording import SimulatedSensor
from gaitcore.types import BoolArray, FloatArray

DIFF_STEP_S = 1e-3
"""Half-width of the central differences taken on the splines, s."""

MARKERS_PER_SIDE = ("HJC", "KJC", "AJC", "THI", "TIB", "HEE", "TOE")
PELVIS_MARKERS = ("LASI", "RASI", "LPSI", "RPSI")
REQUIRED_MARKERS: tuple[str, ...] = (
    *(f"{p}{m}" for p in ("L", "R") for m in MARKERS_PER_SIDE),
    *PELVIS_MARKERS,
)
"""Vicon Plug-in-Gait names: joint centres, thigh/tibia wands, heel and toe, pelvis."""

HS_SPEED_FRACTION = 0.5
"""Bonci et al. (2022): initial contact when the heel's 3-D speed falls below this × the walking speed."""
TO_SPEED_FRACTION = 0.8
"""Bonci et al. (2022): foot-off when the forefoot's 3-D speed rises above this × the walking speed."""
EVENT_SEARCH_S = 0.2
"""The speed crossing is searched this far either side of the Zeni event, s."""
_SEGMENT_MARKERS = {"thigh": ("HJC", "KJC", "THI"), "shank": ("KJC", "AJC", "TIB")}
"""Segment → (proximal joint centre, distal joint centre, wand marker) suffixes."""
ZENI_PROMINENCE_M = 0.05
"""A Zeni extremum must stand out by this much (rejects standing sway), m."""


@dataclass(frozen=True)
class MocapImuConfig:
    """What to synthesise and how (all draws come from ``seed``).

    Parameters
    ----------
    seed : int
        Seed of ``numpy.random.default_rng`` (placements, mountings, biases, noise).
    sample_rate_hz : float
        Output rate, Hz (within the simulator's [50, 200]).
    locations : tuple of str
        Segments that carry a sensor (of ``left_shank``, ``right_shank``, ``left_thigh``, ``right_thigh``).
    smoothing_cutoff_hz : float
        Half-gain frequency of the markers' smoothing spline, Hz.
    sensor_fraction : (float, float)
        Range of the sensor's position down the segment, from the proximal joint centre (fraction of its length).
    offset_m : (float, float)
        Range of the sensor's distance from the joint-centre line, m.
    offset_direction_deg : (float, float)
        Range of the direction of that offset around the segment: 0° lateral (outward), 90° anterior.
    mounting_max_deg : float or None
        The mounting rotation's angle from the segment frame is uniform up to this; ``None``: any orientation.
    mounting_min_offplane_deg : float
        Rejects mountings with a sensor axis within this angle of the segment's lateral axis (0: allow them).
    acc_bias_max_mps2, gyr_bias_max_radps : float
        Constant per-axis offsets are uniform in ± these (default ±40 mg, ±3 °/s, as the simulator's BMI160).
    acc_noise_density_mps2_rthz, gyr_noise_density_radps_rthz : float
        White-noise densities over half the sample rate (BMI160: 180 µg/√Hz, 0.007 °/s/√Hz).
    heading_cutoff_hz : float
        Low-pass of the pelvis heading that gives the walking direction, Hz.
    turn_rate_dps : float
        The walking direction turning faster than this is a turn, °/s.
    lateral_axis : "pelvis" or "wand"
        Where the segment frames' lateral axis comes from. ``"wand"``: the thigh/tibia wand marker's offset
        from the joint-centre line, frame by frame. ``"pelvis"`` (default): the pelvis' lateral axis made normal
        to the segment line, turned about it by the segment's median wand angle — the wand sets the static
        orientation, the pelvis the axial motion. Why: in S03-Trial-Walk-1 the left tibia wand moves 5 cm
        against the knee centre within a stride and its frame spins at 600 °/s about the shank in swing, which
        a strapped sensor does not (the pelvis frame: ≤ 250 °/s, in the turn).
    impacts : bool
        Add the heel-strike transient the markers cannot carry (their smoothing removes it): the simulator's
        model (:mod:`gaitcore.simulate.core`) — a damped 15–30 Hz oscillation with a 5–10 ms rise, mostly along
        the segment, at every heel strike of the truth; drawn from its own stream of ``seed``.
    impact_shank_mps2, impact_thigh_mps2 : (float, float)
        Range of the transient's peak on the striking leg's shank and thigh, m/s².
    impact_contralateral_ratio : float
        Fraction of it on the other leg's sensors.
    pelvis_sensor : bool
        Also a sensor on the sacrum (location ``"sacrum"``): the pelvis' rigid frame from its four markers
        (Plug-in-Gait's: lateral axis LASI → RASI, anterior axis from the PSIS to the ASIS midpoint made normal
        to it),
        the sensor ``pelvis_offset_m`` behind the PSIS midpoint, with the leg sensors' error model (a random
        mounting rotation, biases, noise; no heel-strike transient) drawn from its own stream of ``seed``: the
        leg sensors are the same with it or without it.
    pelvis_offset_m : (float, float)
        Range of the sensor's distance behind the PSIS midpoint (skin and the sensor's half thickness), m.
    pelvis_frame : {"plug_in_gait", "psis_midline"}
        The frame the sacrum sensor is rigid in: Plug-in-Gait's (above; the hip joint centres are rigid in it:
        the best case), or one whose anterior axis is the PSIS → ASIS midline and lateral axis LASI → RASI made
        normal to it — it turns with the PSIS markers' skin motion (1.24× as much on S03-Trial-Walk-1): a
        pessimistic bound for a sensor on the skin over the sacrum.
    """

    seed: int = 0
    sample_rate_hz: float = 100.0
    locations: tuple[str, ...] = LEG_LOCATIONS
    smoothing_cutoff_hz: float = 12.0
    sensor_fraction: tuple[float, float] = (0.35, 0.6)
    offset_m: tuple[float, float] = (0.02, 0.04)
    offset_direction_deg: tuple[float, float] = (0.0, 90.0)
    mounting_max_deg: float | None = None
    mounting_min_offplane_deg: float = 10.0
    acc_bias_max_mps2: float = 40.0 * MG_MPS2
    gyr_bias_max_radps: float = 3.0 * RAD_PER_DEG
    acc_noise_density_mps2_rthz: float = 180e-6 * G_MPS2
    gyr_noise_density_radps_rthz: float = 0.007 * RAD_PER_DEG
    heading_cutoff_hz: float = 0.5
    turn_rate_dps: float = 20.0
    lateral_axis: Literal["pelvis", "wand"] = "pelvis"
    impacts: bool = True
    impact_shank_mps2: tuple[float, float] = (20.0, 50.0)
    impact_thigh_mps2: tuple[float, float] = (5.0, 15.0)
    impact_contralateral_ratio: float = 0.1
    pelvis_sensor: bool = False
    pelvis_offset_m: tuple[float, float] = (0.01, 0.03)
    pelvis_frame: Literal["plug_in_gait", "psis_midline"] = "plug_in_gait"

    def validate(self) -> None:
        """Raise :class:`ConfigurationError` naming the first field out of range."""
        fs = self.sample_rate_hz
        checks: list[tuple[str, bool]] = [
            (f"sample_rate_hz within [{MIN_SAMPLE_RATE_HZ:g}, {MAX_SAMPLE_RATE_HZ:g}]",
             math.isfinite(fs) and MIN_SAMPLE_RATE_HZ <= fs <= MAX_SAMPLE_RATE_HZ),
            ("locations: distinct leg locations, at least one",
             bool(self.locations) and len(set(self.locations)) == len(self.locations)
             and all(loc in LEG_LOCATIONS for loc in self.locations)),
            ("smoothing_cutoff_hz within [2, 40]", 2.0 <= self.smoothing_cutoff_hz <= 40.0),
            ("sensor_fraction within [0.1, 0.9], low <= high",
             0.1 <= self.sensor_fraction[0] <= self.sensor_fraction[1] <= 0.9),
            ("offset_m within [0, 0.15], low <= high", 0.0 <= self.offset_m[0] <= self.offset_m[1] <= 0.15),
            ("offset_direction_deg within [-180, 180], low <= high",
             -180.0 <= self.offset_direction_deg[0] <= self.offset_direction_deg[1] <= 180.0),
            ("mounting_max_deg within [0, 180]",
             self.mounting_max_deg is None or 0.0 <= self.mounting_max_deg <= 180.0),
            ("mounting_min_offplane_deg within [0, 45]", 0.0 <= self.mounting_min_offplane_deg <= 45.0),
            ("biases and noise densities finite and >= 0",
             all(math.isfinite(v) and v >= 0.0 for v in (
                 self.acc_bias_max_mps2, self.gyr_bias_max_radps,
                 self.acc_noise_density_mps2_rthz, self.gyr_noise_density_radps_rthz))),
            ("heading_cutoff_hz within (0, 5]", 0.0 < self.heading_cutoff_hz <= 5.0),
            ("turn_rate_dps > 0", self.turn_rate_dps > 0.0),
            ("lateral_axis 'pelvis' or 'wand'", self.lateral_axis in ("pelvis", "wand")),
            ("impact ranges within [0, 200] m/s², low <= high",
             all(0.0 <= lo <= hi <= 200.0 for lo, hi in (self.impact_shank_mps2, self.impact_thigh_mps2))),
            ("impact_contralateral_ratio within [0, 1]", 0.0 <= self.impact_contralateral_ratio <= 1.0),
            ("pelvis_offset_m within [0, 0.1], low <= high",
             0.0 <= self.pelvis_offset_m[0] <= self.pelvis_offset_m[1] <= 0.1),
            ("pelvis_frame 'plug_in_gait' or 'psis_midline'", self.pelvis_frame in ("plug_in_gait", "psis_midline")),
        ]  # fmt: skip
        for what, ok in checks:
            if not ok:
                raise ConfigurationError(f"MocapImuConfig: expected {what}")


@dataclass(frozen=True)
class MocapTruth:
    """What the markers say about the walk, on the output clock (t = 0 at the first marker frame).

    Parameters
    ----------
    tilt_rad : mapping location → (n,) float64
        Sagittal tilt θ of each segment (joint-centre line, conventions' sign) at the output samples.
    heel_strikes_s, toe_offs_s : mapping side → (k,) float64
        Initial contacts and foot-offs per foot, s.
    heel_prints_m : mapping side → (k, 2) float64
        Lab-horizontal (x, y) heel print of each heel strike, m.
    step_lengths_m : mapping side → (k,) float64
        Step ending at each heel strike: this print minus the other foot's latest print, along the walking
        direction, m (NaN when the other foot has no print yet).
    stride_lengths_m : mapping side → (k,) float64
        Horizontal distance from this foot's previous print, m (NaN for its first).
    hip_leads_m : mapping side → (k,) float64
        How far this foot's hip joint centre is ahead of the other's along the walking direction at each of its
        heel strikes, m (the pelvis' rotation; positive: the leading leg's hip ahead).
    walking_heading_rad : (n,) float64
        Walking direction (low-passed pelvis heading) in the lab's horizontal plane, from +x toward +y, rad.
    pelvis_heading_rad : (n,) float64
        The pelvis heading itself (its rotation within a stride included), rad.
    turning : (n,) bool
        Samples inside a turn.
    turns_s : tuple of (start, end)
        The turns as time windows, s.
    floor_slope_deg : float
        Slope of the plane through the heel prints (the lab's z is taken as vertical), deg.
    """

    tilt_rad: Mapping[str, FloatArray]
    heel_strikes_s: Mapping[str, FloatArray]
    toe_offs_s: Mapping[str, FloatArray]
    heel_prints_m: Mapping[str, FloatArray]
    step_lengths_m: Mapping[str, FloatArray]
    stride_lengths_m: Mapping[str, FloatArray]
    hip_leads_m: Mapping[str, FloatArray]
    walking_heading_rad: FloatArray
    pelvis_heading_rad: FloatArray
    turning: BoolArray
    turns_s: tuple[tuple[float, float], ...]
    floor_slope_deg: float


@dataclass(frozen=True)
class MocapImus:
    """Synthesised sensors and the markers' truth, on one clock.

    The sensors are the simulator's :class:`SimulatedSensor`, ψ = 0: the whole mounting is in
    ``sensor_to_sagittal``.
    """

    config: MocapImuConfig
    time_s: FloatArray
    sample_rate_hz: float
    sensors: Mapping[str, SimulatedSensor]
    truth: MocapTruth
    segment_lengths_m: Mapping[str, float]
    offsets_m: Mapping[str, tuple[float, float]]
    """Location → (lateral, anterior) offset of the sensor from the segment line, m."""


class _Markers:
    """Smoothing splines of every marker coordinate, evaluated in m."""

    def __init__(self, markers: Mapping[str, FloatArray], rate_hz: float, cutoff_hz: float) -> None:
        n = next(iter(markers.values())).shape[0]
        self.t_s: FloatArray = np.arange(n) / rate_hz
        lam = 1.0 / ((1.0 / rate_hz) * (2.0 * math.pi * cutoff_hz) ** 4)
        self._splines: dict[str, list[BSpline]] = {
            name: [make_smoothing_spline(self.t_s, xyz[:, k], lam=lam) for k in range(3)]
            for name, xyz in markers.items()
        }

    def at(self, name: str, t_s: FloatArray, nu: int = 0) -> FloatArray:
        """Position (or its ``nu``-th derivative) of marker ``name`` at ``t_s``, ``(len(t), 3)``."""
        return np.stack([s(t_s, nu) for s in self._splines[name]], axis=1)


def _checked_markers(markers: Mapping[str, FloatArray], units: str) -> dict[str, FloatArray]:
    if units not in ("mm", "m"):
        raise ConfigurationError(f"units: expected 'mm' or 'm', got {units!r}")
    missing = [m for m in REQUIRED_MARKERS if m not in markers]
    if missing:
        raise SignalError(f"markers: missing {', '.join(missing)} (needed: {', '.join(REQUIRED_MARKERS)})")
    scale = 1e-3 if units == "mm" else 1.0
    out: dict[str, FloatArray] = {}
    n = None
    for name in REQUIRED_MARKERS:
        xyz = np.asarray(markers[name], dtype=np.float64)
        if xyz.ndim != 2 or xyz.shape[1] != 3:
            raise SignalError(f"marker {name}: expected shape (n, 3), got {xyz.shape}")
        if n is None:
            n = xyz.shape[0]
        if xyz.shape[0] != n:
            raise SignalError(f"marker {name}: {xyz.shape[0]} frames, the others have {n}")
        bad = int(np.count_nonzero(~np.isfinite(xyz).all(axis=1)))
        if bad:
            raise SignalError(f"marker {name}: {bad} frames are not finite (fill the gaps first)")
        out[name] = xyz * scale
    assert n is not None
    if n < 200:
        raise SignalError(f"markers: {n} frames; need at least 200")
    return out


def _unit(v: FloatArray) -> FloatArray:
    norm = np.linalg.norm(v, axis=-1, keepdims=True)
    out: FloatArray = v / norm
    return out


def _wand_frames(mk: _Markers, side: Side, segment: str, t_s: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Proximal joint centre ``(n, 3)`` and rotation segment→lab ``(n, 3, 3)`` (columns e_a, e_p, e_z).

    The lateral axis from the wand marker's offset from the joint-centre line (the wand is on the lateral
    side).
    """
    p = side[0].upper()
    prox, dist, wand = _SEGMENT_MARKERS[segment]
    o = mk.at(p + prox, t_s)
    e_p = _unit(o - mk.at(p + dist, t_s))
    w = mk.at(p + wand, t_s) - o
    out = _unit(w - np.sum(w * e_p, axis=1, keepdims=True) * e_p)
    e_z = out if side == "right" else -out
    return o, np.stack([np.cross(e_p, e_z), e_p, e_z], axis=2)


def _pelvis_frames(
    mk: _Markers, walk: _Walk, side: Side, segment: str, t_s: FloatArray, static_rad: float
) -> tuple[FloatArray, FloatArray]:
    """As :func:`_wand_frames`, with the lateral axis from the pelvis.

    The lateral axis is the pelvis' right-pointing horizontal axis made normal to the segment line and turned
    about it by the segment's median wand angle ``static_rad``.
    """
    p = side[0].upper()
    prox, dist, _ = _SEGMENT_MARKERS[segment]
    o = mk.at(p + prox, t_s)
    e_p = _unit(o - mk.at(p + dist, t_s))
    h = walk.pelvis_heading_spline(t_s)
    right = np.stack([np.sin(h), -np.cos(h), np.zeros_like(h)], axis=1)
    e_z = _unit(right - np.sum(right * e_p, axis=1, keepdims=True) * e_p)
    if static_rad != 0.0:  # rotation by static_rad about e_p: e_z → cos·e_z + sin·(e_p × e_z)
        e_z = math.cos(static_rad) * e_z + math.sin(static_rad) * np.cross(e_p, e_z)
    return o, np.stack([np.cross(e_p, e_z), e_p, e_z], axis=2)


def _sacrum_frames(
    mk: _Markers, t_s: FloatArray, frame: str = "plug_in_gait"
) -> tuple[FloatArray, FloatArray]:
    """PSIS midpoint ``(n, 3)`` and the pelvis' rotation body→lab ``(n, 3, 3)``, as Plug-in-Gait builds it.

    Columns anterior, up, right (the segment frames' order): the lateral axis along LASI → RASI, the anterior
    axis from the PSIS to the ASIS midpoint made normal to it. The hip joint centres are rigid in this frame (on
    S03-Trial-Walk-1 their line turns with the ASIS line: slope 1.000, r 1.000); the PSIS midline turns 1.24×
    as much (the PSIS markers' skin motion). ``frame="psis_midline"``: the midline PSIS → ASIS midpoint is the
    anterior axis, LASI → RASI made normal to it the lateral one (``MocapImuConfig.pelvis_frame``).
    """
    front = 0.5 * (mk.at("LASI", t_s) + mk.at("RASI", t_s))
    back = 0.5 * (mk.at("LPSI", t_s) + mk.at("RPSI", t_s))
    lateral = mk.at("RASI", t_s) - mk.at("LASI", t_s)
    if frame == "psis_midline":
        e_a = _unit(front - back)
        e_z = _unit(lateral - np.sum(lateral * e_a, axis=1, keepdims=True) * e_a)
    else:
        e_z = _unit(lateral)
        a = front - back
        e_a = _unit(a - np.sum(a * e_z, axis=1, keepdims=True) * e_z)
    return back, np.stack([e_a, np.cross(e_z, e_a), e_z], axis=2)


def _static_wand_angle(mk: _Markers, walk: _Walk, side: Side, segment: str) -> float:
    """Median angle about the segment line from the pelvis' lateral axis to the wand's, rad."""
    t = mk.t_s
    _, Rw = _wand_frames(mk, side, segment, t)
    _, Rp = _pelvis_frames(mk, walk, side, segment, t, 0.0)
    # angle of the wand's e_z in the pelvis frame's (e_z, e_a) plane, positive toward e_a
    ang = np.arctan2(np.sum(Rw[:, :, 2] * Rp[:, :, 0], axis=1), np.sum(Rw[:, :, 2] * Rp[:, :, 2], axis=1))
    return float(np.median(ang))


def _random_mounting(cfg: MocapImuConfig, rng: np.random.Generator) -> FloatArray:
    """Sensor→segment rotation; rejects mountings with a sensor axis near the lateral axis."""
    limit = math.cos(math.radians(cfg.mounting_min_offplane_deg))
    for _ in range(200):
        if cfg.mounting_max_deg is None:
            q = rng.standard_normal(4)
            w, x, y, z = q / np.linalg.norm(q)
        else:
            axis = rng.standard_normal(3)
            axis /= np.linalg.norm(axis)
            half = 0.5 * float(rng.uniform(0.0, math.radians(cfg.mounting_max_deg)))
            w, (x, y, z) = math.cos(half), math.sin(half) * axis
        M = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
            ]
        )
        if cfg.mounting_min_offplane_deg == 0.0 or np.max(np.abs(M[2, :])) <= limit:
            return M
    raise ConfigurationError("mounting: could not draw a rotation satisfying mounting_min_offplane_deg")


def rigid_body_imu(
    pose: Callable[[FloatArray], tuple[FloatArray, FloatArray]],
    r_body_m: FloatArray,
    t_s: FloatArray,
    step_s: float = DIFF_STEP_S,
) -> tuple[FloatArray, FloatArray]:
    """Ideal IMU on a moving rigid body: specific force and body rate in the body frame.

    ``pose(t) -> (origin (n, 3), R (n, 3, 3) body→lab)``; the sensor sits at ``r_body_m`` in the body frame;
    the lab's z is up, so gravity is ``−G ẑ``. Derivatives are central differences over ``±step_s``.

    Returns
    -------
    acc_mps2 : (n, 3) — ``Rᵀ (p̈ + G ẑ)``, m/s²;  gyr_radps : (n, 3) — ``vee(Rᵀ Ṙ)``, rad/s.
    The rate is the rotation vector of ``R(t−h)ᵀ R(t+h)`` over 2h.
    """
    positions, rotations = [], []
    for k in (-1, 0, 1):
        o, R = pose(t_s + k * step_s)
        positions.append(o + np.einsum("nij,j->ni", R, r_body_m))
        rotations.append(R)
    acc_lab = (positions[0] - 2.0 * positions[1] + positions[2]) / step_s**2
    acc_lab[:, 2] += G_MPS2
    acc = np.einsum("nji,nj->ni", rotations[1], acc_lab)
    # body rate: the rotation vector of R(t−h)ᵀ R(t+h) over 2h (exact for a constant rate)
    relative = np.einsum("nji,njk->nik", rotations[0], rotations[2])
    gyr = Rotation.from_matrix(relative).as_rotvec() / (2.0 * step_s)
    return acc, gyr


def _impacts(
    cfg: MocapImuConfig,
    rng: np.random.Generator,
    heel_strikes_s: Mapping[str, FloatArray],
    side: Side,
    segment: str,
    M: FloatArray,
    time_s: FloatArray,
) -> FloatArray:
    """Heel-strike transients in the sensor frame, ``(n, 3)`` (the simulator's envelope and directions)."""
    out = np.zeros((time_s.shape[0], 3))
    if not cfg.impacts:
        return out
    fs = cfg.sample_rate_hz
    lo, hi = cfg.impact_shank_mps2 if segment == "shank" else cfg.impact_thigh_mps2
    outward = 1.0 if side == "right" else -1.0
    events = sorted((float(t), s) for s in SIDES for t in heel_strikes_s[s])
    for t_e, ev_side in events:
        amp = float(rng.uniform(lo, hi)) * (1.0 if ev_side == side else cfg.impact_contralateral_ratio)
        rise = max(float(rng.uniform(0.005, 0.010)), 0.6 / fs)
        freq = min(float(rng.uniform(15.0, 30.0)), 0.3 * fs)
        direction = np.array([-0.35, 1.0, 0.12 * outward]) + 0.1 * rng.standard_normal(3)
        direction /= np.linalg.norm(direction)
        i0 = int(np.searchsorted(time_s, t_e, side="left"))
        i1 = int(np.searchsorted(time_s, t_e + 8.0 * rise, side="right"))
        if i1 <= i0:
            continue
        tau = time_s[i0:i1] - t_e
        shape = amp * (tau / rise) * np.exp(1.0 - tau / rise) * np.cos(2.0 * math.pi * freq * tau)
        out[i0:i1] += shape[:, None] * (M.T @ direction)[None, :]
    return out


def _lowpass(x: FloatArray, rate_hz: float, cutoff_hz: float) -> FloatArray:
    sos = butter(2, cutoff_hz, fs=rate_hz, output="sos")
    out: FloatArray = sosfiltfilt(sos, x)
    return out


def _windows(mask: BoolArray, t_s: FloatArray) -> tuple[tuple[float, float], ...]:
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    return tuple((float(t_s[a]), float(t_s[b])) for a, b in zip(starts, ends, strict=True))


def _crossing(t_s: FloatArray, speed: FloatArray, threshold: float, falling: bool) -> float:
    """First time in ``t_s`` where ``speed`` crosses ``threshold`` (downward if ``falling``), interpolated."""
    above = speed > threshold
    hits = np.flatnonzero(above[:-1] & ~above[1:]) if falling else np.flatnonzero(~above[:-1] & above[1:])
    if hits.size == 0:
        return math.nan
    i = int(hits[0])
    frac = (threshold - speed[i]) / (speed[i + 1] - speed[i])
    return float(t_s[i] + frac * (t_s[i + 1] - t_s[i]))


class _Walk:
    """The walking direction, the pelvis speed and the per-foot events on the markers' own clock."""

    def __init__(self, mk: _Markers, rate_hz: float, cfg: MocapImuConfig) -> None:
        t = mk.t_s
        self.mk, self.rate_hz = mk, rate_hz
        front = 0.5 * (mk.at("LASI", t) + mk.at("RASI", t))
        back = 0.5 * (mk.at("LPSI", t) + mk.at("RPSI", t))
        fwd = front - back
        self.pelvis_heading = np.unwrap(np.arctan2(fwd[:, 1], fwd[:, 0]))
        self.heading = _lowpass(self.pelvis_heading, rate_hz, cfg.heading_cutoff_hz)
        self.heading_spline = make_smoothing_spline(t, self.heading, lam=1e-12)
        self.pelvis_heading_spline = make_smoothing_spline(t, self.pelvis_heading, lam=1e-12)
        self.pelvis_spline = [
            make_smoothing_spline(t, 0.5 * (front + back)[:, k], lam=1e-12) for k in range(2)
        ]
        v = np.stack([s(t, 1) for s in self.pelvis_spline], axis=1)
        self.pelvis_speed = np.linalg.norm(v, axis=1)
        rate = np.gradient(self.heading, t)
        self.turning = np.abs(rate) > math.radians(cfg.turn_rate_dps)

    def forward(self, t_s: FloatArray) -> FloatArray:
        h = self.heading_spline(t_s)
        return np.stack([np.cos(h), np.sin(h), np.zeros_like(h)], axis=1)

    def walking_speed(self, t_event: float) -> float:
        """Mean horizontal pelvis speed over the second around an event, m/s."""
        t = self.mk.t_s
        sel = np.abs(t - t_event) <= 0.5
        return float(np.mean(self.pelvis_speed[sel]))

    def events(self, side: Side) -> tuple[FloatArray, FloatArray]:
        """Heel strikes and toe-offs of one foot (Bonci et al.'s refinement of Zeni et al.'s events), s."""
        mk, t = self.mk, self.mk.t_s
        p = side[0].upper()
        f = self.forward(t)
        pelvis = np.stack([s(t) for s in self.pelvis_spline], axis=1)
        heel = np.sum((mk.at(p + "HEE", t)[:, :2] - pelvis) * f[:, :2], axis=1)
        toe = np.sum((mk.at(p + "TOE", t)[:, :2] - pelvis) * f[:, :2], axis=1)
        distance = max(1, int(0.4 * self.rate_hz))
        zeni_hs, _ = find_peaks(heel, prominence=ZENI_PROMINENCE_M, distance=distance)
        zeni_to, _ = find_peaks(-toe, prominence=ZENI_PROMINENCE_M, distance=distance)
        hs = self._refine(p + "HEE", t[zeni_hs], HS_SPEED_FRACTION, falling=True)
        to = self._refine(p + "TOE", t[zeni_to], TO_SPEED_FRACTION, falling=False)
        return self._landings(p + "HEE", hs, to), to

    def _landings(self, marker: str, hs: FloatArray, to: FloatArray) -> FloatArray:
        """Adds the strike of a swing that ends without a Zeni peak (the closing step, feet brought together).

        The strike is where the heel's speed falls below the threshold after a toe-off that no strike follows.
        """
        t_end = float(self.mk.t_s[-1])
        extra = []
        for k, t_off in enumerate(to):
            t_next = float(to[k + 1]) if k + 1 < to.shape[0] else t_end
            if np.any((hs > t_off) & (hs < t_next)):
                continue
            grid = np.arange(t_off + 0.1, min(t_next, t_off + 1.5, t_end), 1e-3)
            if grid.shape[0] < 2:
                continue
            speed = np.linalg.norm(self.mk.at(marker, grid, 1), axis=1)
            t_hs = _crossing(grid, speed, HS_SPEED_FRACTION * self.walking_speed(float(t_off)), falling=True)
            if math.isfinite(t_hs):
                extra.append(t_hs)
        return np.sort(np.concatenate([hs, np.array(extra, dtype=np.float64)]))

    def _refine(self, marker: str, t_zeni: FloatArray, fraction: float, falling: bool) -> FloatArray:
        out = []
        t0, t1 = float(self.mk.t_s[0]), float(self.mk.t_s[-1])
        for tz in t_zeni:
            grid = np.arange(max(t0, tz - EVENT_SEARCH_S), min(t1, tz + EVENT_SEARCH_S), 1e-3)
            speed = np.linalg.norm(self.mk.at(marker, grid, 1), axis=1)
            threshold = fraction * self.walking_speed(float(tz))
            if falling:  # the last fall below the threshold before the heel's slowest instant
                stop = int(np.argmin(speed))
                above = speed[: stop + 1] > threshold
                hits = np.flatnonzero(above[:-1] & ~above[1:])
                te = math.nan
                if hits.size:
                    i = int(hits[-1])
                    frac = (threshold - speed[i]) / (speed[i + 1] - speed[i])
                    te = float(grid[i] + frac * 1e-3)
            else:
                te = _crossing(grid, speed, threshold, falling=False)
            out.append(te if math.isfinite(te) else float(tz))
        return np.array(out, dtype=np.float64)


def _prints(
    walk: _Walk, side: Side, heel_strikes_s: FloatArray, toe_offs_s: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Heel print of each strike and the rest print before the first one, ``((k, 2), (2,) or NaN)``.

    A print is the horizontal heel position where the heel is slowest before its next toe-off; the rest print
    is the standing foot's.
    """
    mk, t = walk.mk, walk.mk.t_s
    name = side[0].upper() + "HEE"
    prints = np.empty((heel_strikes_s.shape[0], 2))
    for k, ths in enumerate(heel_strikes_s):
        later_to = toe_offs_s[toe_offs_s > ths]
        end = min(ths + 0.4, float(later_to[0]) if later_to.size else ths + 0.4, float(t[-1]))
        grid = np.linspace(ths, end, 200)
        speed = np.linalg.norm(mk.at(name, grid, 1), axis=1)
        prints[k] = mk.at(name, grid[int(np.argmin(speed)) : int(np.argmin(speed)) + 1])[0, :2]
    first_move = float(toe_offs_s[0]) if toe_offs_s.size else float(t[-1])
    standing = t < first_move - 0.1
    rest = np.full(2, np.nan)
    if np.any(standing):
        rest = np.median(mk.at(name, t[standing])[:, :2], axis=0)
    return prints, rest


def _steps(
    walk: _Walk,
    hs: Mapping[str, FloatArray],
    prints: Mapping[str, FloatArray],
    rest: Mapping[str, FloatArray],
) -> tuple[dict[str, FloatArray], dict[str, FloatArray]]:
    steps: dict[str, FloatArray] = {}
    strides: dict[str, FloatArray] = {}
    for side in SIDES:
        other = "right" if side == "left" else "left"
        n = hs[side].shape[0]
        step = np.full(n, np.nan)
        stride = np.full(n, np.nan)
        for k in range(n):
            t = float(hs[side][k])
            earlier = np.flatnonzero(hs[other] < t)
            ref = prints[other][earlier[-1]] if earlier.size else rest[other]
            f = walk.forward(np.array([t]))[0, :2]
            step[k] = float(np.dot(prints[side][k] - ref, f))
            if k > 0:
                stride[k] = float(np.linalg.norm(prints[side][k] - prints[side][k - 1]))
        steps[side], strides[side] = step, stride
    return steps, strides


def _floor_slope_deg(mk: _Markers, hs: Mapping[str, FloatArray]) -> float:
    pts = []
    for side in SIDES:
        if hs[side].size:
            pts.append(mk.at(side[0].upper() + "HEE", hs[side] + 0.1))
    xyz = np.concatenate(pts) if pts else np.zeros((0, 3))
    if xyz.shape[0] < 3:
        return math.nan
    A = np.column_stack([xyz[:, 0], xyz[:, 1], np.ones(xyz.shape[0])])
    (gx, gy, _), *_ = np.linalg.lstsq(A, xyz[:, 2], rcond=None)
    return math.degrees(math.atan(math.hypot(gx, gy)))


def synthesize_imus(
    markers: Mapping[str, FloatArray],
    marker_rate_hz: float,
    units: Literal["mm", "m"],
    config: MocapImuConfig,
) -> MocapImus:
    """The IMU signals of skin-mounted leg sensors during a marker-recorded walk, and its truth.

    Parameters
    ----------
    markers : mapping name → (n, 3)
        Plug-in-Gait markers (:data:`REQUIRED_MARKERS`) in the lab frame with z up, gap-free.
    marker_rate_hz : float
        The markers' frame rate, Hz.
    units : "mm" or "m"
        The markers' unit.
    config : MocapImuConfig
        Rates, placements, mountings, errors and the seed.

    Returns
    -------
    MocapImus
        Sensors sampled at ``config.sample_rate_hz`` from t = 0 (the first marker frame) to the last frame,
        with the truth on the same clock.

    Raises
    ------
    SignalError, ConfigurationError
        A marker missing, misshapen or with gaps; a config field out of range (the message names it).
    """
    config.validate()
    if not (math.isfinite(marker_rate_hz) and 20.0 <= marker_rate_hz <= 2000.0):
        raise ConfigurationError(f"marker_rate_hz: expected within [20, 2000], got {marker_rate_hz}")
    xyz = _checked_markers(markers, units)
    mk = _Markers(xyz, marker_rate_hz, config.smoothing_cutoff_hz)
    fs = config.sample_rate_hz
    duration = float(mk.t_s[-1])
    time_s = np.arange(math.floor(duration * fs + 1e-9) + 1) / fs
    rng = np.random.default_rng(config.seed)
    walk = _Walk(mk, marker_rate_hz, config)
    hs: dict[str, FloatArray] = {}
    to: dict[str, FloatArray] = {}
    prints: dict[str, FloatArray] = {}
    rest: dict[str, FloatArray] = {}
    for foot in SIDES:
        hs[foot], to[foot] = walk.events(foot)
        prints[foot], rest[foot] = _prints(walk, foot, hs[foot], to[foot])
    impact_rng = np.random.default_rng((config.seed, 1))  # its own stream: impacts on or off, the rest alike

    sensors: dict[str, SimulatedSensor] = {}
    lengths: dict[str, float] = {}
    offsets: dict[str, tuple[float, float]] = {}
    tilt: dict[str, FloatArray] = {}
    f_out = walk.forward(time_s)
    for loc in LEG_LOCATIONS:
        side: Side = "left" if loc.startswith("left") else "right"
        segment = "shank" if loc.endswith("shank") else "thigh"
        p = side[0].upper()
        prox, dist = ("HJC", "KJC") if segment == "thigh" else ("KJC", "AJC")
        d = mk.at(p + dist, time_s) - mk.at(p + prox, time_s)
        tilt[loc] = np.arctan2(np.sum(d * f_out, axis=1), -d[:, 2])
        lengths[loc] = float(np.median(np.linalg.norm(d, axis=1)))
        if loc not in config.locations:
            continue
        along = float(rng.uniform(*config.sensor_fraction)) * lengths[loc]
        off = float(rng.uniform(*config.offset_m))
        ang = math.radians(float(rng.uniform(*config.offset_direction_deg)))
        lateral, anterior = off * math.cos(ang), off * math.sin(ang)
        outward = 1.0 if side == "right" else -1.0
        r_body = np.array([anterior, -along, outward * lateral])
        M = _random_mounting(config, rng)

        static = _static_wand_angle(mk, walk, side, segment) if config.lateral_axis == "pelvis" else 0.0

        def pose(
            t: FloatArray, side: Side = side, segment: str = segment, static: float = static
        ) -> tuple[FloatArray, FloatArray]:
            if config.lateral_axis == "wand":
                return _wand_frames(mk, side, segment, t)
            return _pelvis_frames(mk, walk, side, segment, t, static)

        acc_seg, gyr_seg = rigid_body_imu(pose, r_body, time_s)
        sensors[loc] = _measured(
            loc, acc_seg, gyr_seg, M, config, rng, time_s,
            impact=_impacts(config, impact_rng, hs, side, segment, M, time_s),
            distance_from_joint_m=along, lateral_offset_m=lateral, anterior_offset_m=anterior,
        )  # fmt: skip
        offsets[loc] = (lateral, anterior)

    if config.pelvis_sensor:
        sensors["sacrum"] = _sacrum_sensor(mk, config, time_s)
        offsets["sacrum"] = (0.0, -float(sensors["sacrum"].distance_from_joint_m))

    steps, strides = _steps(walk, hs, prints, rest)
    turning = np.interp(time_s, mk.t_s, walk.turning.astype(np.float64)) > 0.5
    truth = MocapTruth(
        tilt_rad=tilt,
        heel_strikes_s=hs,
        toe_offs_s=to,
        heel_prints_m=prints,
        step_lengths_m=steps,
        stride_lengths_m=strides,
        hip_leads_m={side: _hip_leads_m(mk, walk, side, hs[side]) for side in SIDES},
        walking_heading_rad=np.interp(time_s, mk.t_s, walk.heading),
        pelvis_heading_rad=np.interp(time_s, mk.t_s, walk.pelvis_heading),
        turning=turning,
        turns_s=_windows(turning, time_s),
        floor_slope_deg=_floor_slope_deg(mk, hs),
    )
    return MocapImus(
        config=config,
        time_s=time_s,
        sample_rate_hz=fs,
        sensors=sensors,
        truth=truth,
        segment_lengths_m=lengths,
        offsets_m=offsets,
    )


def _hip_leads_m(mk: _Markers, walk: _Walk, side: Side, t_s: FloatArray) -> FloatArray:
    """``side``'s HJC minus the other's along the walking direction at ``t_s``, m."""
    p, q = ("L", "R") if side == "left" else ("R", "L")
    if t_s.size == 0:
        return np.zeros(0)
    d = mk.at(p + "HJC", t_s) - mk.at(q + "HJC", t_s)
    return np.asarray(np.sum(d * walk.forward(t_s), axis=1), dtype=np.float64)


def _measured(
    loc: str,
    acc_seg: FloatArray,
    gyr_seg: FloatArray,
    M: FloatArray,
    config: MocapImuConfig,
    rng: np.random.Generator,
    time_s: FloatArray,
    *,
    impact: FloatArray | None,
    distance_from_joint_m: float,
    lateral_offset_m: float,
    anterior_offset_m: float,
) -> SimulatedSensor:
    """A sensor's readings from its segment-frame specific force and rate (n, 3).

    Turned into its axes by ``M`` (``v_sensor = Mᵀ v_segment``), plus ``impact`` (n, 3) (sensor axes, its own
    stream; None: none), a constant bias per axis
    and white noise (``config``'s densities), all but the impacts drawn from ``rng`` (bias acc, bias gyro,
    noise acc, noise gyro: one order for every sensor, so a draw is reproducible).
    """
    n, fs = time_s.shape[0], config.sample_rate_hz
    acc_bias = np.broadcast_to(rng.uniform(-1, 1, 3) * config.acc_bias_max_mps2, (n, 3)).copy()
    gyr_bias = np.broadcast_to(rng.uniform(-1, 1, 3) * config.gyr_bias_max_radps, (n, 3)).copy()
    bw = math.sqrt(0.5 * fs)
    shock = np.zeros((n, 3)) if impact is None else impact
    acc = (
        acc_seg @ M + shock + acc_bias + config.acc_noise_density_mps2_rthz * bw * rng.standard_normal((n, 3))
    )
    gyr = gyr_seg @ M + gyr_bias + config.gyr_noise_density_radps_rthz * bw * rng.standard_normal((n, 3))
    return SimulatedSensor(
        location=loc,
        acc_mps2=acc,
        gyr_radps=gyr,
        sensor_to_sagittal=M,
        mounting_angle_rad=0.0,
        acc_bias_mps2=acc_bias,
        gyr_bias_radps=gyr_bias,
        clipped=np.zeros(n, dtype=bool),
        distance_from_joint_m=distance_from_joint_m,
        time_s=time_s,
        sample_rate_hz=fs,
        impact_acc_mps2=shock,
        lateral_offset_m=lateral_offset_m,
        anterior_offset_m=anterior_offset_m,
    )


def _sacrum_sensor(mk: _Markers, config: MocapImuConfig, time_s: FloatArray) -> SimulatedSensor:
    """The sacrum sensor of ``config.pelvis_sensor``, from its own random stream."""
    rng = np.random.default_rng((config.seed, 2))
    behind = float(rng.uniform(*config.pelvis_offset_m))
    M = _random_mounting(config, rng)
    acc_seg, gyr_seg = rigid_body_imu(
        lambda t: _sacrum_frames(mk, t, config.pelvis_frame), np.array([-behind, 0.0, 0.0]), time_s
    )
    return _measured(
        "sacrum", acc_seg, gyr_seg, M, config, rng, time_s,
        impact=None, distance_from_joint_m=behind, lateral_offset_m=0.0, anterior_offset_m=-behind,
    )  # fmt: skip
