"""χ from a pelvis-worn sensor (:func:`gaitcore.steplength.pelvis_sensor_yaw_rate_radps`): an analytic oracle of a
sensor mounted any way turning about the vertical, the pipeline's choice of source and its clock rule, our
simulator (no pelvis rotation: a pelvis sensor must change nothing), and simulate-then-estimate on the
Vicon-driven synthesis (the lead against the markers' hip joint centres; skips without ../shared)."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from gaitcore.anthropometry import segment_lengths_from_height
from gaitcore.conventions import G_MPS2, PELVIS_LOCATIONS
from gaitcore.errors import ConfigurationError, SignalError
from gaitcore.metrics import GEOMETRY_EXCLUDED_FLAGS
from gaitcore.pipeline import AnalysisConfig, SensorInput, analyze_session
from gaitcore.simulate import GaitScenario, simulate
from gaitcore.steplength import (
    PelvisSensorConfig,
    check_pelvis_sensor,
    pelvis_sensor_yaw_rate_radps,
    pelvis_yaw_rad,
    typical_stride_s,
)
from gaitcore.types import FloatArray

FS = 100.0
STRIDE_S = 1.1


def _rot_z(angle: FloatArray) -> FloatArray:
    c, s = np.cos(angle), np.sin(angle)
    R = np.zeros((angle.shape[0], 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 1, 0], R[:, 1, 1], R[:, 2, 2] = c, -s, s, c, 1.0
    return R


def _rot_x(angle: FloatArray) -> FloatArray:
    c, s = np.cos(angle), np.sin(angle)
    R = np.zeros((angle.shape[0], 3, 3))
    R[:, 0, 0], R[:, 1, 1], R[:, 1, 2], R[:, 2, 1], R[:, 2, 2] = 1.0, c, -s, s, c
    return R


def _pelvis_sensor(
    heading: FloatArray, mounting: FloatArray, acc_lab: FloatArray, roll: FloatArray | None = None
) -> tuple[FloatArray, FloatArray]:
    """Specific force and body rate of a sensor whose body → lab rotation is ``Rz(h) · Rx(roll) · M`` (lab z up),
    accelerating by ``acc_lab`` (n, 3); rates by central differences of the rotations."""
    n = heading.shape[0]
    R_body = _rot_z(heading) @ (_rot_x(roll) if roll is not None else np.eye(3)) @ mounting
    f_lab = acc_lab + np.array([0.0, 0.0, G_MPS2])
    acc = np.einsum("nji,nj->ni", R_body, f_lab)
    rel = np.einsum("nji,njk->nik", R_body[:-2], R_body[2:])  # R(t−h)ᵀ R(t+h)
    gyr = np.zeros((n, 3))
    gyr[1:-1] = Rotation.from_matrix(rel).as_rotvec() * FS / 2.0
    gyr[0], gyr[-1] = gyr[1], gyr[-2]
    return acc, gyr


# ------------------------------------------------------------------------------------- analytic oracle


@pytest.mark.parametrize("seed", range(8))
def test_a_sensor_mounted_any_way_turning_about_the_vertical_gives_its_yaw_rate(seed: int) -> None:
    """Any mounting (upside down included), a pelvis oscillating ±6° about the vertical at the stride frequency
    on a slow turn, walking's horizontal accelerations (1.5 m/s² at the step frequency, 0.8 at the stride's):
    the projected rate is ḣ within 1 % of its range, and χ within 0.1°."""
    rng = np.random.default_rng(seed)
    mounting = Rotation.random(random_state=seed).as_matrix()
    t = np.arange(round(20.0 * FS)) / FS
    f = 1.0 / STRIDE_S
    amp = math.radians(6.0)
    heading = 0.05 * t + amp * np.sin(2 * math.pi * f * t + rng.uniform(0, 2 * math.pi))
    rate = np.gradient(heading, 1.0 / FS)
    acc_lab = np.zeros((t.shape[0], 3))
    acc_lab[:, 0] = 1.5 * np.sin(2 * math.pi * 2 * f * t)
    acc_lab[:, 1] = 0.8 * np.sin(2 * math.pi * f * t + 1.0)
    acc_lab[:, 2] = 2.0 * np.sin(2 * math.pi * 2 * f * t + 0.5)
    acc, gyr = _pelvis_sensor(heading, mounting, acc_lab)
    yaw = pelvis_sensor_yaw_rate_radps(acc, gyr, FS)
    inner = slice(round(2 * FS), -round(2 * FS))  # the low-pass' ends
    span = float(np.ptp(rate))
    assert np.max(np.abs(yaw[inner] - rate[inner])) < 0.01 * span
    psi = pelvis_yaw_rad([yaw], FS, STRIDE_S)
    psi_true = pelvis_yaw_rad([rate], FS, STRIDE_S)
    assert np.max(np.abs(psi[inner] - psi_true[inner])) < math.radians(0.1)


def test_a_rolling_pelvis_leaves_psi_within_the_documented_tolerance() -> None:
    """Obliquity ±5° at the stride frequency, a quarter cycle from the yaw: the vertical (the mean specific
    force) is right on average, the roll's rate projects with sin(roll) — χ within 0.5° of ±6°."""
    mounting = Rotation.from_euler("xyz", [20.0, -35.0, 170.0], degrees=True).as_matrix()
    t = np.arange(round(20.0 * FS)) / FS
    w = 2 * math.pi / STRIDE_S
    heading = math.radians(6.0) * np.sin(w * t)
    roll = math.radians(5.0) * np.cos(w * t)
    acc, gyr = _pelvis_sensor(heading, mounting, np.zeros((t.shape[0], 3)), roll)
    psi = pelvis_yaw_rad([pelvis_sensor_yaw_rate_radps(acc, gyr, FS)], FS, STRIDE_S)
    psi_true = pelvis_yaw_rad([np.gradient(heading, 1.0 / FS)], FS, STRIDE_S)
    inner = slice(round(2 * FS), -round(2 * FS))
    assert np.max(np.abs(psi[inner] - psi_true[inner])) < math.radians(0.5)


def test_bad_pelvis_sensor_input_is_refused() -> None:
    acc = np.tile([0.0, 0.0, G_MPS2], (500, 1))
    with pytest.raises(SignalError):
        pelvis_sensor_yaw_rate_radps(acc, np.zeros((500, 2)), FS)
    bad = acc.copy()
    bad[10, 0] = np.nan
    with pytest.raises(SignalError):
        pelvis_sensor_yaw_rate_radps(bad, np.zeros((500, 3)), FS)
    with pytest.raises(SignalError):  # no gravity: not an accelerometer in m/s²
        pelvis_sensor_yaw_rate_radps(np.zeros((500, 3)), np.zeros((500, 3)), FS)
    with pytest.raises(ConfigurationError):
        PelvisSensorConfig(vertical_cutoff_hz=0.0)


# ------------------------------------------------------------ our simulator: no pelvis rotation, no change


def _simulator_pelvis(rec: object, seed: int = 3, extra_yaw_rad: FloatArray | None = None) -> SensorInput:
    """A sacrum sensor on our simulator's walk: the hips' midpoint's acceleration and the walk's heading (its
    pelvis faces the walking direction: turns only) plus ``extra_yaw_rad`` (a rotation about the vertical through
    the hips' midpoint, counter-clockwise from above > 0), any mounting, BMI160-like biases and noise."""
    rng = np.random.default_rng(seed)
    hips = 0.5 * (rec.joints_world_m["left_hip"] + rec.joints_world_m["right_hip"])  # type: ignore[attr-defined]
    fs = rec.sample_rate_hz  # type: ignore[attr-defined]
    acc_world = np.gradient(np.gradient(hips, 1.0 / fs, axis=0), 1.0 / fs, axis=0)
    # the simulator's world: X forward, Y up, Z right; the heading turns about +Y (positive = left)
    h = rec.heading_rad  # type: ignore[attr-defined]
    if extra_yaw_rad is not None:
        h = h + extra_yaw_rad
    c, s = np.cos(h), np.sin(h)
    Ry = np.zeros((h.shape[0], 3, 3))
    Ry[:, 0, 0], Ry[:, 0, 2], Ry[:, 1, 1], Ry[:, 2, 0], Ry[:, 2, 2] = c, s, 1.0, -s, c
    M = Rotation.random(random_state=seed).as_matrix()
    R = Ry @ M
    acc = np.einsum("nji,nj->ni", R, acc_world + np.array([0.0, G_MPS2, 0.0]))
    gyr = np.gradient(h, 1.0 / fs)[:, None] * M.T[:, 1][None, :]  # Mᵀ (0, ḣ, 0)
    n = h.shape[0]
    acc = acc + rng.uniform(-0.4, 0.4, 3) + 0.018 * rng.standard_normal((n, 3))
    gyr = gyr + rng.uniform(-0.05, 0.05, 3) + 0.001 * rng.standard_normal((n, 3))
    return SensorInput(acc, gyr)


@pytest.mark.parametrize("sensors", [4, 3])
def test_a_pelvis_sensor_on_a_walk_without_pelvis_rotation_changes_the_steps_by_under_1_mm(
    sensors: int,
) -> None:
    rec = simulate(GaitScenario(name="normal", kind="normal"), seed=5)
    legs = {loc: SensorInput(s.acc_mps2, s.gyr_radps, s.clipped) for loc, s in rec.sensors.items()}
    lengths = segment_lengths_from_height(1.75)
    config = AnalysisConfig(sensors=sensors)  # type: ignore[arg-type]
    without = analyze_session(rec.time_s, rec.sample_rate_hz, legs, lengths, config)
    with_pelvis = analyze_session(
        rec.time_s, rec.sample_rate_hz, {**legs, "sacrum": _simulator_pelvis(rec)}, lengths, config
    )
    assert without.pelvis_yaw_source is None
    assert without.pelvis_yaw_rad is None
    assert with_pelvis.pelvis_yaw_source == "sacrum"
    a, b = with_pelvis.steps, without.steps
    assert len(a) == len(b)
    diff = np.array(
        [
            x.length_m - y.length_m
            for x, y in zip(a, b, strict=True)
            if not set(x.flags) & GEOMETRY_EXCLUDED_FLAGS and math.isfinite(x.length_m)
        ]
    )
    assert diff.size >= 10
    assert np.max(np.abs(diff)) < 0.001


def _yaw_in_phase_with_the_strikes(
    time_s: FloatArray, heel_strikes_s: dict[str, FloatArray], amplitude_rad: float
) -> FloatArray:
    """χ(t): +amplitude at each right heel strike, −amplitude at each left one (the leading leg's hip forward),
    a half-cosine between successive strikes, held before the first and after the last."""
    t_k = np.concatenate([heel_strikes_s["right"], heel_strikes_s["left"]])
    v_k = np.concatenate(
        [
            np.full(heel_strikes_s["right"].size, amplitude_rad),
            np.full(heel_strikes_s["left"].size, -amplitude_rad),
        ]
    )
    order = np.argsort(t_k)
    t_k, v_k = t_k[order], v_k[order]
    j = np.clip(np.searchsorted(t_k, time_s) - 1, 0, t_k.size - 2)
    u = np.clip((time_s - t_k[j]) / (t_k[j + 1] - t_k[j]), 0.0, 1.0)
    return v_k[j] + (v_k[j + 1] - v_k[j]) * 0.5 * (1.0 - np.cos(np.pi * u))


@pytest.mark.parametrize("sensors", [4, 3])
def test_a_pelvis_yaw_in_phase_with_the_strikes_moves_each_step_by_the_leading_hips_lead(
    sensors: int,
) -> None:
    """Data-free, end to end: our simulator's sacrum sensor turned ±5° about the vertical, +5° (right hip ahead)
    at each right heel strike and −5° at each left one. Every counted step, of either side, moves by
    ``+w sin 5°`` (the leading hip's lead, ``w`` the hip width of the lengths given) with 4 sensors, and by
    ``(1 − three_sensor_integration_weight) w sin 5°`` with 3 (the geometry's share of the fused step; the
    shanks' integration has no hips). A sign error anywhere from the sensor's axes to the step would shorten
    the steps instead."""
    rec = simulate(GaitScenario(name="normal", kind="normal"), seed=5)
    legs = {loc: SensorInput(s.acc_mps2, s.gyr_radps, s.clipped) for loc, s in rec.sensors.items()}
    lengths = segment_lengths_from_height(1.75)
    config = AnalysisConfig(sensors=sensors)  # type: ignore[arg-type]
    amplitude = math.radians(5.0)
    psi = _yaw_in_phase_with_the_strikes(rec.time_s, rec.heel_strikes_s, amplitude)  # type: ignore[arg-type]
    without = analyze_session(rec.time_s, rec.sample_rate_hz, legs, lengths, config)
    with_pelvis = analyze_session(
        rec.time_s,
        rec.sample_rate_hz,
        {**legs, "sacrum": _simulator_pelvis(rec, extra_yaw_rad=psi)},
        lengths,
        config,
    )
    assert with_pelvis.pelvis_yaw_source == "sacrum"
    assert not [w for w in with_pelvis.warnings if "pelvis sensor" in w]
    expected = lengths.hip_width_m * math.sin(amplitude)
    moved: dict[str, list[float]] = {"left": [], "right": []}
    for x, y in zip(with_pelvis.steps, without.steps, strict=True):
        assert (x.side, x.heel_strike_idx) == (y.side, y.heel_strike_idx)
        if set(x.flags) & GEOMETRY_EXCLUDED_FLAGS or not math.isfinite(x.length_m):
            continue
        moved[x.side].append(x.length_m - y.length_m)
    for side in ("left", "right"):
        d = np.array(moved[side])
        assert d.size >= 5, side
        share = 1.0 if sensors == 4 else 1.0 - config.three_sensor_integration_weight
        np.testing.assert_allclose(d, share * expected, atol=0.002, err_msg=side)


def test_the_pelvis_sensor_is_chosen_by_location_and_kept_out_without_a_common_clock() -> None:
    rec = simulate(GaitScenario(name="normal", kind="normal"), seed=5)
    legs = {loc: SensorInput(s.acc_mps2, s.gyr_radps, s.clipped) for loc, s in rec.sensors.items()}
    pelvis = _simulator_pelvis(rec)
    lengths = segment_lengths_from_height(1.75)
    assert PELVIS_LOCATIONS == ("pelvis", "sacrum", "lumbar")
    run = analyze_session(rec.time_s, rec.sample_rate_hz, {**legs, "lumbar": pelvis}, lengths)
    assert run.pelvis_yaw_source == "lumbar"
    assert run.pelvis_yaw_rad is not None
    assert run.pelvis_yaw_rad.shape == rec.time_s.shape
    # the thighs' χ stays the opt-in; a pelvis sensor comes first
    thighs = analyze_session(
        rec.time_s, rec.sample_rate_hz, legs, lengths, AnalysisConfig(pelvis_rotation=True)
    )
    assert thighs.pelvis_yaw_source == "thighs"
    both = analyze_session(
        rec.time_s,
        rec.sample_rate_hz,
        {**legs, "lumbar": pelvis},
        lengths,
        AnalysisConfig(pelvis_rotation=True),
    )
    assert both.pelvis_yaw_source == "lumbar"
    off = analyze_session(
        rec.time_s,
        rec.sample_rate_hz,
        {**legs, "lumbar": pelvis},
        lengths,
        AnalysisConfig(pelvis_sensor=False),
    )
    assert off.pelvis_yaw_source is None
    separate = analyze_session(
        rec.time_s,
        rec.sample_rate_hz,
        {**legs, "lumbar": pelvis},
        lengths,
        AnalysisConfig(shank_clocks="separate"),
    )
    assert separate.pelvis_yaw_source is None
    assert any("lumbar: the pelvis sensor is not used" in w for w in separate.warnings)
    two = analyze_session(
        rec.time_s, rec.sample_rate_hz, {**legs, "lumbar": pelvis}, lengths, AnalysisConfig(sensors=2)
    )
    assert two.pelvis_yaw_source is None  # the shanks' integration has no hips


# ------------------------------------------------- simulate-then-estimate: the Vicon-driven sacrum sensor


@pytest.mark.shared_data
@pytest.mark.parametrize(("seed", "rate_hz"), [(1, 100.0), (4, 50.0)])
def test_the_sacrum_sensor_gives_the_markers_hip_lead(shared_data: Path, seed: int, rate_hz: float) -> None:
    """The synthesised sacrum sensor (any mounting, biases, noise) through the analysis: the leading hip's lead
    ``± w sin χ̂`` at the counted strikes against the markers' hip joint centres' line (χ by the same walking
    direction) and, on average, against the truth's lead (HJC difference along its walking direction), ``w`` the
    markers' hip joint centres' distance. The leg sensors are the same with it or without it."""
    import scipy.io

    from gaitcore.simulate.mocap import MocapImuConfig, synthesize_imus

    path = shared_data / "neura-vicon" / "S03-Trial-Walk-1.mat"
    if not path.is_file():
        pytest.skip(f"{path} not available")
    mat = scipy.io.loadmat(str(path))
    markers = {k: np.asarray(v, dtype=np.float64) for k, v in mat.items() if not k.startswith("__")}
    cfg = MocapImuConfig(seed=seed, sample_rate_hz=rate_hz, pelvis_sensor=True)
    imus = synthesize_imus(markers, 100.0, "mm", cfg)
    plain = synthesize_imus(markers, 100.0, "mm", replace(cfg, pelvis_sensor=False))
    assert set(imus.sensors) - set(plain.sensors) == {"sacrum"}
    for loc, s in plain.sensors.items():
        np.testing.assert_array_equal(imus.sensors[loc].acc_mps2, s.acc_mps2)
        np.testing.assert_array_equal(imus.sensors[loc].gyr_radps, s.gyr_radps)

    inputs = {loc: SensorInput(s.acc_mps2, s.gyr_radps, s.clipped) for loc, s in imus.sensors.items()}
    seg = imus.segment_lengths_m
    height = 0.5 * (
        0.5 * (seg["left_thigh"] + seg["right_thigh"]) / 0.245
        + 0.5 * (seg["left_shank"] + seg["right_shank"]) / 0.246
    )
    an = analyze_session(imus.time_s, imus.sample_rate_hz, inputs, segment_lengths_from_height(height))
    assert an.pelvis_yaw_source == "sacrum"
    assert an.pelvis_yaw_rad is not None
    # the markers' χ by the analysis' own definition of the walking direction: the hip joint centres' line (rigid
    # in the pelvis) turning, through pelvis_yaw_rad — isolates the sensor chain (mounting, biases, noise, the
    # projection on the estimated vertical) from the walking direction's definition
    t_mk = np.arange(markers["LHJC"].shape[0]) / 100.0
    d = (markers["RHJC"] - markers["LHJC"]) / 1000.0
    w = float(np.median(np.linalg.norm(d, axis=1)))
    heading = np.interp(imus.time_s, t_mk, np.unwrap(np.arctan2(d[:, 1], d[:, 0])))
    stride_s = typical_stride_s(
        {s: ev.heel_strike_idx for s, ev in an.shank_events.items()}, an.sample_rate_hz
    )
    psi_markers = pelvis_yaw_rad([np.gradient(heading, 1.0 / an.sample_rate_hz)], an.sample_rate_hz, stride_s)
    est, markers_lead, truth_lead = [], [], []
    for st in an.steps:
        if set(st.flags) & GEOMETRY_EXCLUDED_FLAGS:
            continue
        t_ref = imus.truth.heel_strikes_s[st.side]
        j = int(np.argmin(np.abs(t_ref - st.heel_strike_s)))
        if abs(t_ref[j] - st.heel_strike_s) > 0.1:
            continue
        sign = 1.0 if st.side == "right" else -1.0
        est.append(sign * w * math.sin(float(an.pelvis_yaw_rad[st.heel_strike_idx])))
        markers_lead.append(sign * w * math.sin(float(psi_markers[st.heel_strike_idx])))
        truth_lead.append(float(imus.truth.hip_leads_m[st.side][j]))
    e, m, r = np.array(est), np.array(markers_lead), np.array(truth_lead)
    assert e.size >= 6
    assert np.sqrt(np.mean((e - m) ** 2)) < 0.003
    assert np.corrcoef(e, m)[0, 1] > 0.95
    # the truth's lead (HJCs along its low-passed ASIS/PSIS heading): 1–2 cm on average, as the estimate's
    assert 0.01 < r.mean() < 0.025
    assert abs(e.mean() - r.mean()) < 0.005


def test_the_synthesiser_refuses_a_pelvis_offset_out_of_range() -> None:
    from gaitcore.simulate.mocap import MocapImuConfig

    with pytest.raises(ConfigurationError, match="pelvis_offset_m"):
        MocapImuConfig(pelvis_sensor=True, pelvis_offset_m=(0.05, 0.02)).validate()
    with pytest.raises(ConfigurationError, match="pelvis_frame"):
        MocapImuConfig(pelvis_sensor=True, pelvis_frame="asis").validate()  # type: ignore[arg-type]


# ------------------------------------------- the run-time check: sign, lag, clock (data-free, analytic rates)


def _turning_walk(fs: float = FS, stride_s: float = STRIDE_S) -> tuple[FloatArray, FloatArray]:
    """(pelvis yaw rate, legs' mean yaw rate), rad/s: a walk with two 180° turns (1 rad/s for π s each) and the
    pelvis' ±5° rotation with every stride; the legs turn with it and add their own rotations (0.2 rad/s at
    twice the stride frequency) and noise."""
    rng = np.random.default_rng(7)
    t = np.arange(0.0, 60.0, 1.0 / fs)
    turn = np.where(((t > 20) & (t < 20 + np.pi)) | ((t > 40) & (t < 40 + np.pi)), 1.0, 0.0)
    w = 2 * np.pi / stride_s
    pelvis = turn + math.radians(5.0) * w * np.cos(w * t)
    legs = pelvis + 0.2 * np.sin(2 * w * t + 0.3) + 0.05 * rng.standard_normal(t.shape[0])
    return pelvis + 0.01 * rng.standard_normal(t.shape[0]), legs


def test_the_check_passes_a_pelvis_sensor_that_turns_with_the_legs() -> None:
    pelvis, legs = _turning_walk()
    check = check_pelvis_sensor(pelvis, legs, FS, STRIDE_S)
    assert check.passed, check.reason
    assert check.heading_correlation > 0.9
    assert abs(check.heading_lag_s) < 0.05
    assert check.stride_correlation > 0.5


def test_the_check_drops_a_flipped_sign_or_a_clock_half_a_stride_out_of_step() -> None:
    pelvis, legs = _turning_walk()
    flipped = check_pelvis_sensor(-pelvis, legs, FS, STRIDE_S)
    assert not flipped.passed
    assert flipped.heading_correlation < -0.9
    assert "does not follow" in flipped.reason
    half = round(0.5 * STRIDE_S * FS)
    late = check_pelvis_sensor(np.concatenate([pelvis[:half], pelvis[:-half]]), legs, FS, STRIDE_S)
    assert not late.passed
    assert late.heading_lag_s == pytest.approx(0.5 * STRIDE_S, abs=0.1)
    assert late.stride_correlation < 0
    assert "out of step" in late.reason


def test_the_check_compares_a_straight_walk_over_its_strides_alone_and_a_quiet_pelvis_not_at_all() -> None:
    pelvis, legs = _turning_walk()
    straight = slice(0, round(19 * FS))  # before the first turn
    ok = check_pelvis_sensor(pelvis[straight], legs[straight], FS, STRIDE_S)
    assert ok.passed
    assert math.isnan(ok.heading_correlation)
    flipped = check_pelvis_sensor(-pelvis[straight], legs[straight], FS, STRIDE_S)
    assert not flipped.passed
    assert "against the legs'" in flipped.reason
    quiet = check_pelvis_sensor(np.zeros(legs[straight].shape), legs[straight], FS, STRIDE_S)
    assert quiet.passed
    assert math.isnan(quiet.heading_correlation)
    assert math.isnan(quiet.stride_correlation)
    with pytest.raises(SignalError):
        check_pelvis_sensor(pelvis, legs[:-1], FS, STRIDE_S)


# --------------------------------------------------- the pipeline: an unusable pelvis sensor falls back


def _simulated_legs() -> tuple[object, dict[str, SensorInput]]:
    rec = simulate(GaitScenario(name="normal", kind="normal"), seed=5)
    return rec, {loc: SensorInput(s.acc_mps2, s.gyr_radps, s.clipped) for loc, s in rec.sensors.items()}


@pytest.mark.parametrize("fault", ["shape", "nan", "no gravity", "mask shape"])
def test_an_unusable_pelvis_sensor_is_left_out_with_a_warning_not_an_error(fault: str) -> None:
    rec, legs = _simulated_legs()
    good = _simulator_pelvis(rec)
    acc, gyr = good.acc_mps2.copy(), good.gyr_radps.copy()
    clipped = None
    if fault == "shape":
        acc, gyr = acc[:-5], gyr[:-5]
    elif fault == "nan":
        gyr[100] = np.nan
    elif fault == "no gravity":
        acc = np.zeros_like(acc)
    else:
        clipped = np.zeros(acc.shape[0] - 1, dtype=bool)
    lengths = segment_lengths_from_height(1.75)
    run = analyze_session(
        rec.time_s,
        rec.sample_rate_hz,
        {**legs, "sacrum": SensorInput(acc, gyr, clipped)},
        lengths,  # type: ignore[attr-defined]
    )
    plain = analyze_session(rec.time_s, rec.sample_rate_hz, legs, lengths)  # type: ignore[attr-defined]
    assert run.pelvis_yaw_source is None
    assert any(w.startswith("sacrum: the pelvis sensor is not used") for w in run.warnings)
    assert [st.length_m for st in run.steps] == [st.length_m for st in plain.steps]


def test_a_pelvis_sensor_with_its_sign_flipped_is_dropped_by_the_pipeline() -> None:
    """Our simulator's legs do not yaw while walking straight, so the check compares the turns: a walk with a
    turn, the sacrum's gyro negated (a left-handed frame)."""
    rec = simulate(GaitScenario(name="turns", kind="turns"), seed=5)
    legs = {loc: SensorInput(s.acc_mps2, s.gyr_radps, s.clipped) for loc, s in rec.sensors.items()}
    good = _simulator_pelvis(rec)
    lengths = segment_lengths_from_height(1.75)
    ok = analyze_session(rec.time_s, rec.sample_rate_hz, {**legs, "sacrum": good}, lengths)
    assert ok.pelvis_yaw_source == "sacrum"
    bad = analyze_session(
        rec.time_s,
        rec.sample_rate_hz,
        {**legs, "sacrum": SensorInput(good.acc_mps2, -good.gyr_radps)},
        lengths,
    )
    assert bad.pelvis_yaw_source is None
    assert any("sacrum: the pelvis sensor is not used" in w and "does not follow" in w for w in bad.warnings)


def test_the_pelvis_sensors_clipping_flags_the_steps_when_it_supplies_psi() -> None:
    rec, legs = _simulated_legs()
    good = _simulator_pelvis(rec)
    n = rec.time_s.shape[0]  # type: ignore[attr-defined]
    clipped = np.zeros(n, dtype=bool)
    clipped[n // 2 : n // 2 + 20] = True
    lengths = segment_lengths_from_height(1.75)
    run = analyze_session(
        rec.time_s,
        rec.sample_rate_hz,
        {**legs, "sacrum": SensorInput(good.acc_mps2, good.gyr_radps, clipped)},
        lengths,  # type: ignore[attr-defined]
    )
    assert run.pelvis_yaw_source == "sacrum"
    assert any("clipped" in st.flags for st in run.steps)
    off = analyze_session(
        rec.time_s,  # type: ignore[attr-defined]
        rec.sample_rate_hz,  # type: ignore[attr-defined]
        {**legs, "sacrum": SensorInput(good.acc_mps2, good.gyr_radps, clipped)},
        lengths,
        AnalysisConfig(pelvis_sensor=False),
    )
    assert not any("clipped" in st.flags for st in off.steps)


def test_a_pelvis_sensor_is_left_out_when_the_shank_clock_check_says_no_common_clock(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import gaitcore.pipeline as pipeline

    real = pipeline.check_shank_clocks

    def disagreeing(*args: object, **kwargs: object) -> object:
        return replace(real(*args, **kwargs), disagree=True)  # type: ignore[arg-type, type-var]

    monkeypatch.setattr(pipeline, "check_shank_clocks", disagreeing)
    rec, legs = _simulated_legs()
    run = analyze_session(
        rec.time_s,
        rec.sample_rate_hz,
        {**legs, "sacrum": _simulator_pelvis(rec)},
        segment_lengths_from_height(1.75),  # type: ignore[attr-defined]
    )
    assert run.pelvis_yaw_source is None
    assert any("sacrum: the pelvis sensor is not used" in w and "clock" in w for w in run.warnings)
