"""The mocap-driven IMU synthesiser: rigid-body oracles, a round trip through markers made from the project's
own simulator (whose truth is exact), and the real Vicon walk (skips without ../shared)."""

from __future__ import annotations

import dataclasses
import itertools
import math
from pathlib import Path

import numpy as np
import pytest

from gaitcore.conventions import G_MPS2, LEG_LOCATIONS, SIDES
from gaitcore.errors import ConfigurationError, SignalError
from gaitcore.simulate import GaitScenario, SensorErrorConfig, SimulatedRecording, simulate
from gaitcore.simulate.mocap import MocapImuConfig, MocapImus, rigid_body_imu, synthesize_imus
from gaitcore.types import FloatArray

IDEAL = MocapImuConfig(
    acc_bias_max_mps2=0.0,
    gyr_bias_max_radps=0.0,
    acc_noise_density_mps2_rthz=0.0,
    gyr_noise_density_radps_rthz=0.0,
    impacts=False,
)


def _rot_z(angle: FloatArray) -> FloatArray:
    c, s = np.cos(angle), np.sin(angle)
    R = np.zeros((angle.shape[0], 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 1, 0], R[:, 1, 1], R[:, 2, 2] = c, -s, s, c, 1.0
    return R


def _tilted(R: FloatArray) -> FloatArray:
    """``R`` preceded by a fixed tilt of the body axes (so the rotation axis is no body axis)."""
    a = math.radians(30.0)
    T = np.array([[1.0, 0.0, 0.0], [0.0, math.cos(a), -math.sin(a)], [0.0, math.sin(a), math.cos(a)]])
    out: FloatArray = np.einsum("nij,jk->nik", R, T)
    return out


T_S = np.linspace(0.0, 2.0, 201)


def test_a_sensor_at_rest_reads_plus_g_up() -> None:
    R = _tilted(_rot_z(np.full(T_S.shape, 0.4)))
    acc, gyr = rigid_body_imu(
        lambda t: (np.zeros((t.shape[0], 3)), R[: t.shape[0]]), np.array([0.1, 0.2, 0.0]), T_S
    )
    up_in_body = R[0].T @ np.array([0.0, 0.0, 1.0])
    np.testing.assert_allclose(acc, np.broadcast_to(G_MPS2 * up_in_body, acc.shape), atol=1e-6)
    np.testing.assert_allclose(gyr, 0.0, atol=1e-9)


def test_a_constant_rotation_about_a_fixed_axis_gives_that_rate_on_the_gyro() -> None:
    rate = 2.5  # rad/s about the lab's z
    acc, gyr = rigid_body_imu(
        lambda t: (np.zeros((t.shape[0], 3)), _tilted(_rot_z(rate * t))), np.zeros(3), T_S
    )
    axis_in_body = _tilted(_rot_z(np.zeros(1)))[0].T @ np.array([0.0, 0.0, rate])
    np.testing.assert_allclose(gyr, np.broadcast_to(axis_in_body, gyr.shape), atol=1e-6)
    # on the axis: gravity only
    np.testing.assert_allclose(np.linalg.norm(acc, axis=1), G_MPS2, atol=1e-5)


def test_an_offset_sensor_reads_the_centripetal_and_tangential_terms() -> None:
    w0, alpha = 1.5, 3.0  # rad/s, rad/s² about the lab's z
    r = np.array([0.05, -0.2, 0.03])  # body frame, m
    origin = np.array([0.3, -0.1, 0.9])

    def pose(t: FloatArray) -> tuple[FloatArray, FloatArray]:
        return np.broadcast_to(origin, (t.shape[0], 3)).copy(), _tilted(_rot_z(w0 * t + 0.5 * alpha * t**2))

    acc, gyr = rigid_body_imu(pose, r, T_S)
    _, R = pose(T_S)
    w_body = np.einsum("nji,j->ni", R, np.array([0.0, 0.0, 1.0])) * (w0 + alpha * T_S)[:, None]
    a_body = np.einsum("nji,j->ni", R, np.array([0.0, 0.0, 1.0])) * alpha
    expected = (
        np.cross(w_body, np.cross(w_body, r))
        + np.cross(a_body, r)
        + np.einsum("nji,j->ni", R, np.array([0.0, 0.0, G_MPS2]))
    )
    np.testing.assert_allclose(gyr, w_body, atol=1e-6)
    np.testing.assert_allclose(acc, expected, atol=1e-4)  # m/s²; the terms themselves are 0.1–2 m/s²
    assert np.max(np.linalg.norm(expected - np.einsum("nji,j->ni", R, [0.0, 0.0, G_MPS2]), axis=1)) > 0.5


# --- round trip: markers made from the project's simulator, whose truth is exact -------------------------


def _markers_from(rec: SimulatedRecording) -> dict[str, FloatArray]:
    """Plug-in-Gait-like markers (lab frame z up, mm) from the simulator's joint positions and heading."""

    def lab(
        p: FloatArray,
    ) -> FloatArray:  # simulator world (X fwd, Y up, Z right) → lab (x fwd, y left, z up)
        return np.stack([p[:, 0], -p[:, 2], p[:, 1]], axis=1)

    h = rec.heading_rad
    fwd = np.stack([np.cos(h), np.sin(h), np.zeros_like(h)], axis=1)
    right = np.stack([np.sin(h), -np.cos(h), np.zeros_like(h)], axis=1)
    up = np.array([0.0, 0.0, 1.0])
    out: dict[str, FloatArray] = {}
    for side in SIDES:
        p = side[0].upper()
        j = {k: lab(rec.joints_world_m[f"{side}_{k}"]) for k in ("hip", "knee", "ankle", "heel", "toe")}
        outward = right if side == "right" else -right
        out[p + "HJC"], out[p + "KJC"], out[p + "AJC"] = j["hip"], j["knee"], j["ankle"]
        out[p + "HEE"], out[p + "TOE"] = j["heel"], j["toe"]
        out[p + "THI"] = j["hip"] + 0.6 * (j["knee"] - j["hip"]) + 0.07 * outward
        out[p + "TIB"] = j["knee"] + 0.6 * (j["ankle"] - j["knee"]) + 0.06 * outward
        out[p + "ASI"] = j["hip"] + 0.06 * fwd + 0.08 * up + 0.04 * outward
        out[p + "PSI"] = j["hip"] - 0.10 * fwd + 0.10 * up - 0.04 * outward
    return {k: v * 1e3 for k, v in out.items()}


@pytest.fixture(scope="module")
def round_trip() -> tuple[SimulatedRecording, MocapImus]:
    scenario = GaitScenario(
        name="mocap-round-trip", walk_distance_m=8.0, errors=SensorErrorConfig.ideal(), standing_start_s=2.0
    )
    rec = simulate(scenario, seed=3)
    imus = synthesize_imus(
        _markers_from(rec), rec.sample_rate_hz, "mm", dataclasses.replace(IDEAL, smoothing_cutoff_hz=20.0)
    )
    return rec, imus


def _walkway_steps(rec: SimulatedRecording) -> FloatArray:
    """Print-to-print step lengths of the simulator's steps (as bench/accuracy.py scores them), m."""
    st = rec.steps
    last: dict[str, float] = {}
    out = np.full(len(st), np.nan)
    for i in range(len(st)):
        side = str(st.side[i])
        other = "right" if side == "left" else "left"
        if other in last:
            out[i] = float(st.heel_x_m[i]) - last[other]
        last[side] = float(st.heel_x_m[i])
    return out


def test_round_trip_events_steps_and_tilts_match_the_simulators_truth(
    round_trip: tuple[SimulatedRecording, MocapImus],
) -> None:
    rec, imus = round_trip
    truth = imus.truth
    walkway = _walkway_steps(rec)
    for side in SIDES:
        exact = rec.heel_strikes_s[side]
        found = truth.heel_strikes_s[side]
        assert found.shape == exact.shape, side  # the closing step's strike included
        # The simulator's heel lands with zero speed, so Bonci's threshold (0.5 × walking speed, validated
        # on real heels against insoles) falls 20–60 ms before its exact contact, by the same amount each step.
        lead = exact - found
        assert np.all((lead > 0.020) & (lead < 0.060)), (side, lead)
        assert np.ptp(lead) < 0.015, (side, lead)
        lift = truth.toe_offs_s[side] - rec.toe_offs_s[side]
        assert np.all((lift > 0.0) & (lift < 0.060)), (side, lift)
        mine = rec.steps.side == side
        known = np.isfinite(walkway[mine])
        # heel prints: step lengths within 5 mm of the simulator's footholds
        np.testing.assert_allclose(truth.step_lengths_m[side][known], walkway[mine][known], atol=0.005)
    for loc in LEG_LOCATIONS:
        err_deg = np.degrees(truth.tilt_rad[loc] - rec.tilt_rad[loc])
        assert np.max(np.abs(err_deg)) < 0.3, loc


def test_round_trip_gyro_gives_the_tilt_rate_and_the_accelerometer_gravity(
    round_trip: tuple[SimulatedRecording, MocapImus],
) -> None:
    rec, imus = round_trip
    for loc in LEG_LOCATIONS:
        s = imus.sensors[loc]
        seg_gyr = s.gyr_radps @ s.sensor_to_sagittal.T  # back into the segment frame (ψ = 0)
        seg_acc = s.acc_mps2 @ s.sensor_to_sagittal.T
        rate = np.gradient(rec.tilt_rad[loc], rec.time_s)
        inner = slice(5, -5)
        assert np.sqrt(np.mean((seg_gyr[inner, 2] - rate[inner]) ** 2)) < math.radians(2.0), loc  # °/s
        standing = rec.standing & (rec.time_s > 0.1) & (rec.time_s < rec.time_s[-1] - 0.1)
        phi = rec.tilt_rad[loc][standing]
        np.testing.assert_allclose(seg_acc[standing, 0], G_MPS2 * np.sin(phi), atol=0.02)
        np.testing.assert_allclose(seg_acc[standing, 1], G_MPS2 * np.cos(phi), atol=0.02)


def test_the_sensor_sits_off_the_segment_line_as_configured(
    round_trip: tuple[SimulatedRecording, MocapImus],
) -> None:
    _, imus = round_trip
    for loc in LEG_LOCATIONS:
        lateral, anterior = imus.offsets_m[loc]
        assert 0.02 <= math.hypot(lateral, anterior) <= 0.04
        assert lateral >= 0.0
        assert anterior >= 0.0


def test_impacts_sit_at_the_truths_heel_strikes_and_change_nothing_else(
    round_trip: tuple[SimulatedRecording, MocapImus],
) -> None:
    rec, imus = round_trip
    with_impacts = synthesize_imus(
        _markers_from(rec), rec.sample_rate_hz, "mm", dataclasses.replace(imus.config, impacts=True)
    )
    strikes = np.concatenate([imus.truth.heel_strikes_s[s] for s in SIDES])
    near = np.any((imus.time_s[:, None] >= strikes) & (imus.time_s[:, None] <= strikes + 0.09), axis=1)
    for loc in LEG_LOCATIONS:
        diff = with_impacts.sensors[loc].acc_mps2 - imus.sensors[loc].acc_mps2
        np.testing.assert_array_equal(diff[~near], 0.0)
        np.testing.assert_allclose(diff, with_impacts.sensors[loc].impact_acc_mps2, atol=1e-12)
        np.testing.assert_array_equal(with_impacts.sensors[loc].gyr_radps, imus.sensors[loc].gyr_radps)
    side_strikes = with_impacts.truth.heel_strikes_s["left"]
    peaks = [
        np.max(
            np.linalg.norm(
                with_impacts.sensors["left_shank"].impact_acc_mps2[
                    (imus.time_s >= t) & (imus.time_s <= t + 0.09)
                ],
                axis=1,
            )
        )
        for t in side_strikes
    ]
    assert min(peaks) > 5.0  # m/s²: the striking shank's transient, sampled at 100 Hz, is not lost


def test_bad_markers_and_config_are_refused_with_the_name() -> None:
    good = {k: np.zeros((300, 3)) for k in ("LHJC",)}
    with pytest.raises(SignalError, match="missing"):
        synthesize_imus(good, 100.0, "mm", IDEAL)
    with pytest.raises(ConfigurationError, match="sample_rate_hz"):
        synthesize_imus(good, 100.0, "mm", dataclasses.replace(IDEAL, sample_rate_hz=10.0))
    with pytest.raises(ConfigurationError, match="offset_m"):
        synthesize_imus(good, 100.0, "mm", dataclasses.replace(IDEAL, offset_m=(0.05, 0.02)))
    with pytest.raises(ConfigurationError, match="units"):
        synthesize_imus(good, 100.0, "cm", IDEAL)  # type: ignore[arg-type]


# --- the real walk --------------------------------------------------------------------------------------


def _vicon(shared_data: Path) -> dict[str, FloatArray]:
    scipy_io = pytest.importorskip("scipy.io")
    path = shared_data / "neura-vicon" / "S03-Trial-Walk-1.mat"
    if not path.is_file():
        pytest.skip(f"{path} is not there")
    mat = scipy_io.loadmat(str(path))
    return {k: np.asarray(v, dtype=np.float64) for k, v in mat.items() if not k.startswith("__")}


def test_the_real_walk_gives_alternating_events_plausible_steps_and_one_turn(shared_data: Path) -> None:
    markers = _vicon(shared_data)
    imus = {
        fs: synthesize_imus(markers, 100.0, "mm", dataclasses.replace(IDEAL, sample_rate_hz=fs))
        for fs in (100.0, 50.0)
    }
    truth = imus[100.0].truth
    events = sorted(
        [(t, "left") for t in truth.heel_strikes_s["left"]]
        + [(t, "right") for t in truth.heel_strikes_s["right"]]
    )
    assert len(events) >= 12
    assert all(a[1] != b[1] for a, b in itertools.pairwise(events))  # left, right, left, …
    assert len(truth.turns_s) == 1
    t0, t1 = truth.turns_s[0]
    heading = np.degrees(truth.walking_heading_rad)
    before, after = heading[imus[100.0].time_s < t0 - 1.0], heading[imus[100.0].time_s > t1 + 1.0]
    assert abs(abs(np.median(after) - np.median(before)) - 180.0) < 15.0  # the walk's 180° turn
    for side in SIDES:
        hs, steps = truth.heel_strikes_s[side], truth.step_lengths_m[side]
        straight = ~((hs > t0) & (hs < t1)) & (hs < events[-1][0])  # not in the turn, not the closing step
        assert np.all((steps[straight] > 0.3) & (steps[straight] < 0.8)), steps
        # the truth does not depend on the output rate
        np.testing.assert_allclose(imus[50.0].truth.heel_strikes_s[side], hs, atol=1e-9)
    for loc in LEG_LOCATIONS:
        s100, s50 = imus[100.0].sensors[loc], imus[50.0].sensors[loc]
        assert s50.time_s.shape[0] == (s100.time_s.shape[0] + 1) // 2
        seg = s100.gyr_radps @ s100.sensor_to_sagittal.T
        rate = np.gradient(truth.tilt_rad[loc], s100.time_s)
        walking = (~truth.turning) & (s100.time_s > 11.0) & (s100.time_s < 19.5)
        # outside the turn the sagittal gyro is the tilt rate (the segment's own ab/adduction aside)
        corr = np.corrcoef(seg[walking, 2], rate[walking])[0, 1]
        assert corr > 0.97, (loc, corr)
        standing = s100.time_s < 10.0
        np.testing.assert_allclose(np.linalg.norm(s100.acc_mps2[standing], axis=1), G_MPS2, atol=0.05)


def test_the_wand_frames_spin_about_the_left_shank_and_the_pelvis_frames_do_not(shared_data: Path) -> None:
    # The reason lateral_axis defaults to "pelvis": the left tibia wand of this walk wobbles in swing.
    markers = _vicon(shared_data)
    axial_dps = {}
    for axis in ("wand", "pelvis"):
        imus = synthesize_imus(
            markers, 100.0, "mm", dataclasses.replace(IDEAL, lateral_axis=axis, locations=("left_shank",))
        )
        s = imus.sensors["left_shank"]
        walking = (~imus.truth.turning) & (s.time_s > 11.0) & (s.time_s < 19.5)
        axial = (s.gyr_radps @ s.sensor_to_sagittal.T)[walking, 1]  # about the segment line
        axial_dps[axis] = float(np.degrees(np.max(np.abs(axial))))
    assert axial_dps["wand"] > 400.0
    assert axial_dps["pelvis"] < 200.0
