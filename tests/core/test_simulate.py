"""The walking simulator: analytic oracles and consistency checks of its signals and ground truth."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from gaitcore.conventions import G_MPS2, LEG_LOCATIONS
from gaitcore.errors import ConfigurationError, GaitCoreError
from gaitcore.simulate import (
    GaitScenario,
    SensorErrorConfig,
    SimulatedRecording,
    simulate,
    small_suite,
    standard_suite,
)
from gaitcore.types import SegmentSignals

IDEAL = SensorErrorConfig.ideal()


def _ideal(scenario: GaitScenario) -> GaitScenario:
    return dataclasses.replace(scenario, errors=IDEAL)


def _small(name: str) -> GaitScenario:
    return next(s for s in small_suite() if s.name.startswith(name))


@pytest.fixture(scope="module")
def ideal_recordings() -> dict[str, SimulatedRecording]:
    return {s.name: simulate(_ideal(s), seed=7) for s in small_suite()}


@pytest.fixture(scope="module")
def noisy_recordings() -> dict[str, SimulatedRecording]:
    return {s.name: simulate(s, seed=11) for s in small_suite()}


def _reach(rec: SimulatedRecording, side: str) -> np.ndarray:
    """Forward hip→ankle distance from the tilts: L_t sin θ_t + L_s sin θ_s."""
    thigh, shank = f"{side}_thigh", f"{side}_shank"
    L, th = rec.segment_lengths_m, rec.tilt_rad
    return L[thigh] * np.sin(th[thigh]) + L[shank] * np.sin(th[shank])


def _segment_frame(rec: SimulatedRecording, loc: str) -> tuple[np.ndarray, np.ndarray]:
    """Sagittal acc rotated back by ψ into the segment frame (anterior, proximal), and the gyro z."""
    sensor = rec.sensors[loc]
    sag = sensor.sagittal()
    psi = sensor.mounting_angle_rad
    c, s = math.cos(psi), math.sin(psi)
    ax, ay = sag.acc_x_mps2, sag.acc_y_mps2
    seg = np.stack([c * ax - s * ay, s * ax + c * ay], axis=1)
    return seg, sag.gyr_z_radps


# ---------------------------------------------------------------- configuration ----------------------------


@pytest.mark.parametrize("rate_hz", [49.9, 200.5, 20.0, float("nan")])
def test_sample_rate_outside_50_to_200_hz_raises(rate_hz: float) -> None:
    scenario = dataclasses.replace(_small("small-normal"), sample_rate_hz=rate_hz)
    with pytest.raises(ConfigurationError):
        simulate(scenario, seed=0)


@pytest.mark.parametrize("rate_hz", [50.0, 128.0, 200.0, 75.3])
def test_rates_inside_bounds_give_uniform_time_from_zero(rate_hz: float) -> None:
    rec = simulate(dataclasses.replace(_small("small-normal"), sample_rate_hz=rate_hz), seed=0)
    assert rec.time_s[0] == 0.0
    np.testing.assert_allclose(np.diff(rec.time_s), 1.0 / rate_hz, rtol=1e-9)
    for sensor in rec.sensors.values():
        assert sensor.acc_mps2.shape == (rec.n_samples, 3)
        assert sensor.gyr_radps.shape == (rec.n_samples, 3)


def test_configuration_errors_subclass_the_core_errors() -> None:
    assert issubclass(ConfigurationError, GaitCoreError)
    with pytest.raises(ConfigurationError):
        simulate(dataclasses.replace(_small("small-normal"), step_length_m=1.19, cadence_spm=100.0), seed=0)
    with pytest.raises(ConfigurationError):
        simulate(GaitScenario("short", walk_distance_m=2.0, stumbles=3), seed=0)
    with pytest.raises(ConfigurationError):
        simulate(GaitScenario("bad", kind="backward", turns_deg=(180.0,)), seed=0)


# ---------------------------------------------------------------- determinism ------------------------------


def test_same_seed_same_recording_and_different_seed_differs() -> None:
    scenario = _small("small-pd")
    a, b, c = simulate(scenario, 3), simulate(scenario, 3), simulate(scenario, 4)
    for loc in LEG_LOCATIONS:
        np.testing.assert_array_equal(a.sensors[loc].acc_mps2, b.sensors[loc].acc_mps2)
        np.testing.assert_array_equal(a.sensors[loc].gyr_radps, b.sensors[loc].gyr_radps)
        np.testing.assert_array_equal(a.tilt_rad[loc], b.tilt_rad[loc])
    np.testing.assert_array_equal(a.steps.length_m, b.steps.length_m)
    assert not np.array_equal(a.steps.length_m, c.steps.length_m)
    assert not np.allclose(
        a.sensors["left_shank"].sensor_to_sagittal, c.sensors["left_shank"].sensor_to_sagittal
    )


# ---------------------------------------------------------------- sensor physics ---------------------------


def test_standing_sensor_reads_exactly_gravity_in_the_sagittal_frame(
    ideal_recordings: dict[str, SimulatedRecording],
) -> None:
    for rec in ideal_recordings.values():
        assert rec.standing[0]
        assert rec.standing[-1]
        for loc, sensor in rec.sensors.items():
            phi = rec.tilt_rad[loc][rec.standing] + sensor.mounting_angle_rad
            sag = sensor.sagittal()
            expected = np.stack([G_MPS2 * np.sin(phi), G_MPS2 * np.cos(phi), 0 * phi], axis=1)
            np.testing.assert_allclose(sag.acc_mps2[rec.standing], expected, atol=1e-6)
            np.testing.assert_allclose(sensor.gyr_radps[rec.standing], 0.0, atol=1e-9)
            np.testing.assert_allclose(
                np.linalg.norm(sensor.acc_mps2[rec.standing], axis=1), G_MPS2, atol=1e-6
            )
        lean_deg = np.degrees(rec.tilt_rad["left_shank"][rec.standing])
        assert np.all(np.abs(lean_deg) < rec.scenario.standing_lean_max_deg + 5.0)


def test_standing_sensor_with_errors_reads_gravity_plus_bias_plus_noise(
    noisy_recordings: dict[str, SimulatedRecording],
) -> None:
    err = SensorErrorConfig()
    fs = 100.0
    for rec in noisy_recordings.values():
        fs = rec.sample_rate_hz
        sigma = err.acc_noise_density_mps2_rthz * math.sqrt(fs / 2)
        for loc, sensor in rec.sensors.items():
            st = rec.standing
            phi = rec.tilt_rad[loc][st] + sensor.mounting_angle_rad
            g_sag = np.stack([G_MPS2 * np.sin(phi), G_MPS2 * np.cos(phi), 0 * phi], axis=1)
            g_sensor = g_sag @ sensor.sensor_to_sagittal  # v_sensor = Rᵀ v_sagittal
            noise = sensor.acc_mps2[st] - sensor.acc_bias_mps2[st] - g_sensor
            assert abs(float(noise.std()) / sigma - 1.0) < 0.2
            assert float(np.abs(noise.mean())) < 5 * sigma / math.sqrt(noise.size)
            bound = math.sqrt(3) * (err.acc_bias_max_mps2 + err.acc_drift_mps2) + 6 * sigma
            assert np.all(np.abs(np.linalg.norm(sensor.acc_mps2[st], axis=1) - G_MPS2) < bound)
            assert np.all(np.abs(sensor.acc_bias_mps2) <= err.acc_bias_max_mps2 + err.acc_drift_mps2)
            assert np.all(np.abs(sensor.gyr_bias_radps) <= err.gyr_bias_max_radps + err.gyr_drift_radps)
            gyro_noise = sensor.gyr_radps[st] - sensor.gyr_bias_radps[st]
            sigma_g = err.gyr_noise_density_radps_rthz * math.sqrt(fs / 2)
            assert abs(float(gyro_noise.std()) / sigma_g - 1.0) < 0.2


def test_integrating_the_true_sagittal_gyro_reproduces_the_tilt(
    ideal_recordings: dict[str, SimulatedRecording],
) -> None:
    for name in ("small-normal", "small-stumble", "small-turn"):
        rec = next(r for n, r in ideal_recordings.items() if n.startswith(name))
        dt = 1.0 / rec.sample_rate_hz
        for loc, sensor in rec.sensors.items():
            rate = sensor.sagittal().gyr_z_radps
            theta = rec.tilt_rad[loc]
            integrated = theta[0] + np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * dt)])
            err_deg = np.degrees(np.abs(integrated - theta))
            assert err_deg.max() < 1.0, (name, loc, err_deg.max())
            # per-sample: the trapezoid of the rate matches the tilt increment
            inc = np.degrees(np.diff(theta) - 0.5 * (rate[1:] + rate[:-1]) * dt)
            assert np.abs(inc).max() < 0.15


def test_sagittal_gyro_sees_the_yaw_rate_on_the_in_plane_axes(
    ideal_recordings: dict[str, SimulatedRecording],
) -> None:
    rec = next(r for n, r in ideal_recordings.items() if n.startswith("small-turn"))
    assert rec.turning.any()
    yaw_rate = np.gradient(rec.heading_rad, 1.0 / rec.sample_rate_hz)
    for loc, sensor in rec.sensors.items():
        sag = sensor.sagittal()
        phi = rec.tilt_rad[loc] + sensor.mounting_angle_rad
        np.testing.assert_allclose(sag.gyr_radps[:, 0], yaw_rate * np.sin(phi), atol=0.02)
        np.testing.assert_allclose(sag.gyr_radps[:, 1], yaw_rate * np.cos(phi), atol=0.02)
        # in the raw sensor frame the yaw rate is spread over all three axes
        turning_gyro = np.abs(sensor.gyr_radps[rec.turning])
        assert np.all(turning_gyro.max(axis=0) > 0.1)


def test_shank_acceleration_matches_rigid_rotation_about_the_flat_foot(
    ideal_recordings: dict[str, SimulatedRecording],
) -> None:
    """While the foot is flat the ankle is fixed and the shank sensor moves on a circle around it:
    in the segment frame a = (−d θ̈, −d θ̇²) with d the sensor's distance to the ankle."""
    for name in ("small-normal", "small-asym"):
        rec = next(r for n, r in ideal_recordings.items() if n.startswith(name))
        fs = rec.sample_rate_hz
        for side in ("left", "right"):
            loc = f"{side}_shank"
            sensor = rec.sensors[loc]
            d = rec.segment_lengths_m[loc] - sensor.distance_from_joint_m
            seg, rate = _segment_frame(rec, loc)
            theta = rec.tilt_rad[loc]
            accel = np.gradient(rate, 1.0 / fs)
            heel_y = rec.joints_world_m[f"{side}_heel"][:, 1]
            toe_y = rec.joints_world_m[f"{side}_toe"][:, 1]
            flat = (np.abs(heel_y) < 1e-9) & (np.abs(toe_y) < 1e-9) & ~rec.standing
            flat &= np.roll(flat, 1) & np.roll(flat, -1)
            assert flat.sum() > 50
            expected_a = -d * accel + G_MPS2 * np.sin(theta)
            expected_p = -d * rate**2 + G_MPS2 * np.cos(theta)
            tol = 0.05 if fs >= 100 else 0.3
            assert np.abs(seg[flat, 0] - expected_a[flat]).max() < tol * 10
            assert np.abs(seg[flat, 1] - expected_p[flat]).max() < 1e-3


def test_mounting_rotations_make_the_sagittal_plane_not_a_sensor_plane(
    ideal_recordings: dict[str, SimulatedRecording],
) -> None:
    limit = math.cos(math.radians(10.0))
    psis = []
    for rec in ideal_recordings.values():
        for sensor in rec.sensors.values():
            R = sensor.sensor_to_sagittal
            np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
            assert np.linalg.det(R) == pytest.approx(1.0)
            lateral_in_sensor = R.T @ np.array([0.0, 0.0, 1.0])
            assert np.max(np.abs(lateral_in_sensor)) < limit
            psis.append(sensor.mounting_angle_rad)
            # the raw gyro is not confined to one axis while walking
            walking = ~rec.standing
            energy = np.sum(sensor.gyr_radps[walking] ** 2, axis=0)
            assert energy.max() / energy.sum() < 0.99
    assert np.all(np.abs(np.degrees(psis)) <= 20.0)
    assert np.std(psis) > 0.01


def test_segment_lengths_and_sensor_placement_are_respected(
    ideal_recordings: dict[str, SimulatedRecording],
) -> None:
    for rec in ideal_recordings.values():
        for side in ("left", "right"):
            j = rec.joints_world_m
            thigh = np.linalg.norm(j[f"{side}_knee"] - j[f"{side}_hip"], axis=1)
            shank = np.linalg.norm(j[f"{side}_ankle"] - j[f"{side}_knee"], axis=1)
            np.testing.assert_allclose(thigh, rec.segment_lengths_m[f"{side}_thigh"], atol=1e-9)
            np.testing.assert_allclose(shank, rec.segment_lengths_m[f"{side}_shank"], atol=1e-9)
            # θ from the joint positions (in the facing frame) equals the truth tilt
            fwd = np.stack([np.cos(rec.heading_rad), -np.sin(rec.heading_rad)], axis=1)
            v = j[f"{side}_ankle"] - j[f"{side}_knee"]
            along = v[:, 0] * fwd[:, 0] + v[:, 2] * fwd[:, 1]
            np.testing.assert_allclose(np.arctan2(along, -v[:, 1]), rec.tilt_rad[f"{side}_shank"], atol=1e-9)
            # the knee flexes forward (thigh tilts ahead of the shank)
            assert np.all(rec.tilt_rad[f"{side}_thigh"] - rec.tilt_rad[f"{side}_shank"] > 0)
        for loc, sensor in rec.sensors.items():
            frac = sensor.distance_from_joint_m / rec.segment_lengths_m[loc]
            assert 0.4 <= frac <= 0.6


# ---------------------------------------------------------------- kinematic truth --------------------------


def test_feet_do_not_move_during_stance(ideal_recordings: dict[str, SimulatedRecording]) -> None:
    for rec in ideal_recordings.values():
        for side in ("left", "right"):
            heel = rec.joints_world_m[f"{side}_heel"]
            toe = rec.joints_world_m[f"{side}_toe"]
            contact = rec.foot_contact[side]
            # a foot on the ground touches it with its heel or its ball; nothing goes through the floor
            low = np.minimum(heel[:, 1], toe[:, 1])
            np.testing.assert_allclose(low[contact], 0.0, atol=1e-9)
            assert low.min() > -1e-4
            for point in (heel, toe):
                grounded = contact & (np.abs(point[:, 1]) < 1e-9) & ~rec.turning
                edges = np.flatnonzero(np.diff(grounded.astype(int)) != 0) + 1
                for run in np.split(np.arange(rec.n_samples), edges):
                    if run.size > 1 and grounded[run[0]]:
                        assert np.ptp(point[run, 0]) < 1e-9
                        assert np.ptp(point[run, 2]) < 1e-9
            # stance covers the time between every heel strike and the following toe-off
            for t_hs in rec.heel_strikes_s[side]:
                later = rec.toe_offs_s[side][rec.toe_offs_s[side] > t_hs]
                t_to = later[0] if later.size else rec.duration_s
                inside = (rec.time_s > t_hs + 1e-6) & (rec.time_s < t_to - 1e-6)
                assert contact[inside].all()


def test_step_lengths_equal_heel_distances_along_the_walking_direction() -> None:
    for name in ("small-normal", "small-turn", "small-backward", "small-asym"):
        scenario = dataclasses.replace(_ideal(_small(name)), sample_rate_hz=200.0)
        rec = simulate(scenario, seed=5)
        steps = rec.steps
        for k in range(len(steps)):
            i = int(np.argmin(np.abs(rec.time_s - steps.heel_strike_s[k])))
            side = str(steps.side[k])
            other = "right" if side == "left" else "left"
            h = rec.heading_rad[i]
            progression = np.array([math.cos(h), 0.0, -math.sin(h)]) * (-1.0 if steps.backward[k] else 1.0)
            d_heel = rec.joints_world_m[f"{side}_heel"][i] - rec.joints_world_m[f"{other}_heel"][i]
            d_ankle = rec.joints_world_m[f"{side}_ankle"][i] - rec.joints_world_m[f"{other}_ankle"][i]
            assert float(d_heel @ progression) == pytest.approx(steps.length_m[k], abs=0.01)
            assert float(d_ankle @ progression) == pytest.approx(steps.ankle_length_m[k], abs=0.01)
        straight = ~steps.transition
        assert np.all(steps.length_m[straight] > 0.1)
        assert np.all(np.abs(steps.length_m[steps.transition][1:]) < 0.05)  # closing step: feet together


def test_ankle_distance_is_the_leg_geometry_of_the_tilts(
    ideal_recordings: dict[str, SimulatedRecording],
) -> None:
    """Paper eq. (33) holds exactly in the simulation: ankle-to-ankle = Σ L sin θ (lead) − Σ L sin θ (trail)."""
    for rec in ideal_recordings.values():
        fwd = np.stack([np.cos(rec.heading_rad), -np.sin(rec.heading_rad)], axis=1)
        d = rec.joints_world_m["left_ankle"] - rec.joints_world_m["right_ankle"]
        along = d[:, 0] * fwd[:, 0] + d[:, 2] * fwd[:, 1]
        np.testing.assert_allclose(along, _reach(rec, "left") - _reach(rec, "right"), atol=1e-9)


def test_step_truth_is_consistent(noisy_recordings: dict[str, SimulatedRecording]) -> None:
    for rec in noisy_recordings.values():
        st = rec.steps
        n = len(st)
        assert n >= 6
        for arr in (
            st.side,
            st.length_m,
            st.ankle_length_m,
            st.duration_s,
            st.turning,
            st.stumble,
            st.backward,
        ):
            assert arr.shape == (n,)
        assert np.all(np.diff(st.heel_strike_s) > 0)
        assert set(st.side.tolist()) == {"left", "right"}
        assert np.all(st.side[1:] != st.side[:-1])  # steps alternate
        assert math.isnan(st.duration_s[0])
        np.testing.assert_allclose(st.duration_s[1:], np.diff(st.heel_strike_s))
        for side in ("left", "right"):
            np.testing.assert_array_equal(rec.heel_strikes_s[side], st.heel_strike_s[st.side == side])
        first_motion = rec.time_s[np.argmin(rec.standing)]
        assert first_motion >= rec.scenario.standing_start_s
        assert rec.standing[rec.time_s < rec.scenario.standing_start_s].all()


def test_pd_gait_has_shorter_steps_and_higher_cadence_than_normal() -> None:
    normal = simulate(GaitScenario("n", kind="normal", walk_distance_m=12.0), seed=1)
    pd = simulate(GaitScenario("p", kind="pd", walk_distance_m=8.0, freezing_episodes=0), seed=1)

    def stats(rec: SimulatedRecording) -> tuple[float, float]:
        ok = ~rec.steps.transition & ~rec.steps.turning
        return float(np.mean(rec.steps.length_m[ok])), float(60.0 / np.nanmedian(rec.steps.duration_s[ok]))

    (l_n, c_n), (l_p, c_p) = stats(normal), stats(pd)
    assert 0.55 <= l_n <= 0.8
    assert 100 <= c_n <= 120
    assert 0.25 <= l_p <= 0.45
    assert 120 <= c_p <= 140
    # small swing: the PD shank swings through a smaller range
    assert np.ptp(pd.tilt_rad["left_shank"]) < np.ptp(normal.tilt_rad["left_shank"])
    assert np.ptp(pd.tilt_rad["left_thigh"]) < np.ptp(normal.tilt_rad["left_thigh"])


def test_normal_walking_tilt_ranges_are_realistic() -> None:
    rec = simulate(GaitScenario("n", walk_distance_m=10.0), seed=2)
    for side in ("left", "right"):
        shank = np.degrees(rec.tilt_rad[f"{side}_shank"])
        thigh = np.degrees(rec.tilt_rad[f"{side}_thigh"])
        assert -60 < shank.min() < -35
        assert 0 < shank.max() < 30
        assert -30 < thigh.min() < -10
        assert 15 < thigh.max() < 40
        gyro_peak = np.degrees(np.abs(rec.sensors[f"{side}_shank"].sagittal().gyr_z_radps).max())
        assert 150 < gyro_peak < 500


def test_freezing_trembles_in_place(ideal_recordings: dict[str, SimulatedRecording]) -> None:
    rec = next(r for n, r in ideal_recordings.items() if n.startswith("small-pd"))
    assert rec.freezing.any()
    dur = rec.freezing.sum() / rec.sample_rate_hz
    assert 1.5 <= dur <= 2.1
    hip = rec.joints_world_m["left_hip"][rec.freezing]
    assert np.ptp(hip[:, 0]) < 0.02  # no progression
    for side in ("left", "right"):
        assert rec.foot_contact[side][rec.freezing].all()
        rate = rec.sensors[f"{side}_shank"].sagittal().gyr_z_radps[rec.freezing]
        assert np.degrees(rate.std()) > 3.0  # small fast oscillations
        assert np.degrees(np.ptp(rec.tilt_rad[f"{side}_shank"][rec.freezing])) < 5.0


def test_turns_change_heading_and_are_flagged(ideal_recordings: dict[str, SimulatedRecording]) -> None:
    rec = next(r for n, r in ideal_recordings.items() if n.startswith("small-turn"))
    assert math.degrees(rec.heading_rad[-1] - rec.heading_rad[0]) == pytest.approx(180.0)
    assert rec.steps.turning.sum() == 3
    straight = rec.heading_rad[~rec.turning]
    assert np.all((np.abs(straight) < 1e-9) | (np.abs(straight - math.pi) < 1e-9))
    ok = ~rec.steps.turning & ~rec.steps.transition
    assert np.mean(rec.steps.length_m[rec.steps.turning]) < 0.8 * np.mean(rec.steps.length_m[ok])
    # the walk comes back toward its start
    start, end = rec.joints_world_m["left_heel"][0], rec.joints_world_m["left_heel"][-1]
    assert abs(end[0] - start[0]) < 1.5


def test_backward_walking_progresses_against_the_facing_direction(
    ideal_recordings: dict[str, SimulatedRecording],
) -> None:
    rec = next(r for n, r in ideal_recordings.items() if n.startswith("small-backward"))
    assert rec.steps.backward.all()
    hip_x = rec.joints_world_m["left_hip"][:, 0]
    assert hip_x[-1] - hip_x[0] < -2.0  # facing +X, moving −X
    assert np.all(rec.steps.length_m[~rec.steps.transition] > 0.2)


def test_asymmetry_makes_left_and_right_steps_differ() -> None:
    scenario = GaitScenario("a", kind="asymmetric", asymmetry_pct=20.0, walk_distance_m=15.0)
    rec = simulate(scenario, seed=3)
    ok = ~rec.steps.transition
    left = rec.steps.length_m[ok & (rec.steps.side == "left")].mean()
    right = rec.steps.length_m[ok & (rec.steps.side == "right")].mean()
    assert left / right == pytest.approx(1.1 / 0.9, abs=0.06)  # ±10 % around the mean step


def test_stumbles_are_flagged_and_jerky(noisy_recordings: dict[str, SimulatedRecording]) -> None:
    rec = next(r for n, r in noisy_recordings.items() if n.startswith("small-stumble"))
    assert rec.trips_s.shape == (1,)
    assert rec.steps.stumble.sum() == 2
    t_trip = rec.trips_s[0]
    near = np.abs(rec.time_s - t_trip) < 0.1
    shank = (
        rec.sensors["left_shank"]
        if rec.steps.side[rec.steps.stumble][0] == "left"
        else rec.sensors["right_shank"]
    )
    peak = np.linalg.norm(shank.acc_mps2[near], axis=1).max()
    assert peak > 3 * G_MPS2


def test_heel_strike_impacts_make_acceleration_peaks(noisy_recordings: dict[str, SimulatedRecording]) -> None:
    rec = next(r for n, r in noisy_recordings.items() if n.startswith("small-normal"))
    for side in ("left", "right"):
        sensor = rec.sensors[f"{side}_shank"]
        impact = np.linalg.norm(sensor.impact_acc_mps2, axis=1)
        for t_hs in rec.heel_strikes_s[side]:
            window = (rec.time_s >= t_hs) & (rec.time_s < t_hs + 0.06)
            assert impact[window].max() > 10.0
        quiet = np.ones(rec.n_samples, dtype=bool)
        for s in ("left", "right"):
            for t in rec.heel_strikes_s[s]:
                quiet &= ~((rec.time_s >= t) & (rec.time_s < t + 0.15))
        np.testing.assert_array_equal(impact[quiet], 0.0)


def test_saturation_clips_and_is_recorded() -> None:
    errors = dataclasses.replace(
        SensorErrorConfig(), acc_range_mps2=2.0 * G_MPS2, gyr_range_radps=math.radians(150)
    )
    rec = simulate(dataclasses.replace(_small("small-normal"), errors=errors), seed=0)
    for sensor in rec.sensors.values():
        assert sensor.clipped.any()
        assert not sensor.clipped.all()
        assert np.abs(sensor.acc_mps2).max() <= 2.0 * G_MPS2
        assert np.abs(sensor.gyr_radps).max() <= math.radians(150)
        assert not sensor.clipped[rec.standing].any()


def test_sagittal_returns_segment_signals() -> None:
    rec = simulate(_small("small-normal"), seed=0)
    sig = rec.sensors["right_thigh"].sagittal(standing=rec.standing)
    assert isinstance(sig, SegmentSignals)
    assert sig.segment == "thigh"
    assert sig.n_samples == rec.n_samples
    assert sig.sample_rate_hz == rec.sample_rate_hz
    assert sig.standing is rec.standing


# ---------------------------------------------------------------- suites and speed -------------------------


def test_small_suite_sessions_are_short() -> None:
    suite = small_suite()
    assert 4 <= len(suite) <= 10
    for scenario in suite:
        assert simulate(scenario, 0).duration_s < 30.0


def test_standard_suite_has_enough_sessions_and_steps() -> None:
    suite = standard_suite()
    assert len(suite) >= 30
    assert len({s.name for s in suite}) == len(suite)
    assert {50.0, 100.0, 128.0, 200.0} <= {s.sample_rate_hz for s in suite}
    assert {"normal", "slow", "fast", "pd", "asymmetric", "stumble", "backward", "turns"} <= {
        s.kind for s in suite
    }
    assert len({s.shank_m for s in suite}) >= 3
    n_steps = sum(len(simulate(s, seed=i).steps) for i, s in enumerate(suite))
    assert n_steps >= 1000


def test_ten_minute_session() -> None:
    scenario = GaitScenario("long", walk_distance_m=320.0, turns_deg=(180.0,))
    rec = simulate(scenario, seed=0)
    assert rec.duration_s > 500
