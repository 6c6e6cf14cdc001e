"""Backward walking in the 4- and 3-sensor geometry: the mirrored foot model against an analytic oracle, and
simulate-then-estimate against the simulator's heel prints."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from gaitcore.anthropometry import SegmentLengths
from gaitcore.conventions import SIDES
from gaitcore.pipeline import AnalysisConfig, SensorInput, analyze_session
from gaitcore.simulate import GaitScenario, SimulatedRecording, simulate
from gaitcore.steplength import (
    FootModel,
    ankle_height_above_floor_m,
    backward_heel_correction_m,
    geometry_step_lengths,
)
from gaitcore.types import FloatArray

L = SegmentLengths(0.43, 0.41, 0.45, 0.47, 0.055, 0.075, 0.14)
D, H, A = 0.055, 0.075, 0.14


def _rot(beta: float, x: float, y: float) -> tuple[float, float]:
    c, s = math.cos(beta), math.sin(beta)
    return c * x - s * y, s * x + c * y


def _posture(beta_strike: float, beta_ahead: float) -> tuple[float, float, float]:
    """A backward contact built point by point, each ankle at the origin of its own foot.

    The striking foot stands on its ball (MTP at ``R(β)(a, −h)`` from the ankle, on the floor); flattening
    about the ball puts its heel ``a + d`` behind the MTP joint: that is its print. The foot ahead stands on
    its heel (``R(β)(−d, −h)``, on the floor). Returns (striking print − ankle, ahead print − ankle,
    striking ankle height − ahead ankle height), m.
    """
    mtp_x, mtp_y = _rot(beta_strike, A, -H)
    heel_x, heel_y = _rot(beta_ahead, -D, -H)
    return mtp_x - (A + D), heel_x, -mtp_y - (-heel_y)


@pytest.mark.parametrize(
    ("strike_deg", "ahead_deg"), [(-8.0, 0.0), (-20.0, 0.0), (-35.0, 6.0), (-50.0, 12.0)]
)
def test_backward_heel_correction_matches_the_point_by_point_posture(
    strike_deg: float, ahead_deg: float
) -> None:
    b_s, b_a = math.radians(strike_deg), math.radians(ahead_deg)
    print_s, print_a, dy = _posture(b_s, b_a)
    th_s, th_a = math.radians(-33.0), math.radians(4.0)  # the shanks: strike behind, the other ahead
    # the ahead foot's nominal pitch is its true one, the striking foot's is solved from the height alone
    foot = FootModel(ahead_ankle_angle_rad=b_a - th_a, trail_height_std_m=0.0)
    got = float(backward_heel_correction_m(th_s, th_a, L, foot, ankle_height_difference_m=dy))
    assert got == pytest.approx(print_s - print_a, abs=1e-9)
    # the default weighs its nominal striking pitch (θ_s − 15°) in, loosely: a few mm
    default = FootModel(ahead_ankle_angle_rad=b_a - th_a)
    got = float(backward_heel_correction_m(th_s, th_a, L, default, ankle_height_difference_m=dy))
    assert got == pytest.approx(print_s - print_a, abs=0.004)


def test_backward_heel_correction_of_flat_feet_and_of_the_nominal_model() -> None:
    # both feet flat: the prints are d behind each ankle, the correction is 0
    flat = FootModel(toe_contact_ankle_angle_rad=0.0, ahead_ankle_angle_rad=0.0, trail_pitch="nominal")
    assert float(backward_heel_correction_m(0.0, 0.0, L, flat)) == pytest.approx(0.0, abs=1e-12)
    # nominal pitches: the striking foot at θ_s − 15° on its ball, the foot ahead never below flat
    th_s, th_a = math.radians(-20.0), math.radians(3.0)
    nominal = FootModel(trail_pitch="nominal")
    b_s = th_s + nominal.toe_contact_ankle_angle_rad
    print_s, print_a, _ = _posture(b_s, 0.0)  # θ_a − 5.7° < 0: flat
    got = float(backward_heel_correction_m(th_s, th_a, L, nominal))
    assert got == pytest.approx(print_s - print_a, abs=1e-9)
    # a foot on its ball leaves its print further behind its ankle than a flat foot: the step is longer
    # than the ankles' distance (the correction, striking minus ahead in the facing direction, is < 0)
    assert got < 0.0


def test_backward_striking_height_is_the_ahead_height_plus_the_difference() -> None:
    b_a = math.radians(5.0)
    b_s = math.radians(-25.0)
    _, _, dy = _posture(b_s, b_a)
    want = float(ankle_height_above_floor_m(b_s, L))
    assert float(ankle_height_above_floor_m(b_a, L)) + dy == pytest.approx(want, abs=1e-12)


# ------------------------------------------------------------------------------- simulate, then estimate


def _lengths(rec: SimulatedRecording, mtp_short_m: float = 0.0) -> SegmentLengths:
    sl = rec.segment_lengths_m
    return SegmentLengths(
        left_shank_m=sl["left_shank"],
        right_shank_m=sl["right_shank"],
        left_thigh_m=sl["left_thigh"],
        right_thigh_m=sl["right_thigh"],
        heel_behind_ankle_m=-rec.heel_offset_m[0],
        ankle_height_m=-rec.heel_offset_m[1],
        ankle_to_mtp_m=rec.toe_offset_m[0] - mtp_short_m,
    )


def _prints(rec: SimulatedRecording) -> FloatArray:
    """Walkway step length: striking heel print minus the other foot's latest heel print, m."""
    st = rec.steps
    last = {"left": 0.0, "right": 0.0}
    out = []
    for k in range(len(st)):
        side = str(st.side[k])
        out.append(float(st.heel_x_m[k]) - last["right" if side == "left" else "left"])
        last[side] = float(st.heel_x_m[k])
    return np.asarray(out)


@pytest.fixture(scope="module")
def backward_walk() -> SimulatedRecording:
    return simulate(GaitScenario(name="backward", kind="backward", walk_distance_m=5.0), seed=11)


def _scored(rec: SimulatedRecording) -> np.ndarray:
    return ~rec.steps.transition & (_prints(rec) < -0.10)


def test_backward_geometry_with_true_angles_matches_the_heel_prints(
    backward_walk: SimulatedRecording,
) -> None:
    rec = backward_walk
    fs = rec.sample_rate_hz
    hs = {s: np.round(rec.heel_strikes_s[s] * fs).astype(np.int64) for s in SIDES}
    backward = {s: np.ones(len(hs[s]), dtype=np.bool_) for s in SIDES}
    steps = geometry_step_lengths(rec.tilt_rad, hs, fs, _lengths(rec), backward=backward)
    m = _scored(rec)
    assert m.sum() >= 8
    assert all("backward" in s.flags for s in steps)
    true = -_prints(rec)[m]  # reported positive along the direction of progression
    err = np.array([s.length_m for s in steps])[m] - true
    ankle = np.array([s.ankle_length_m for s in steps])[m]
    # the heel prints are 1-2 cm further apart than the ankles (the striking foot on its ball) ...
    assert np.mean(true - ankle) > 0.008
    # ... and the mirrored foot model finds that: mean error within 3 mm, each step within 1 cm
    assert abs(float(np.mean(err))) < 0.003
    assert float(np.max(np.abs(err))) < 0.01


@pytest.mark.parametrize("sensors", [4, 3])
def test_backward_walk_from_raw_signals(backward_walk: SimulatedRecording, sensors: int) -> None:
    rec = backward_walk
    inputs = {loc: SensorInput(s.acc_mps2, s.gyr_radps, s.clipped) for loc, s in rec.sensors.items()}
    analysis = analyze_session(
        rec.time_s,
        rec.sample_rate_hz,
        inputs,
        _lengths(rec, mtp_short_m=0.02),  # a foot length entered 2 cm short, as the bench does
        AnalysisConfig(sensors=sensors, thigh="left" if sensors == 3 else None),  # type: ignore[arg-type]
    )
    truth_t = rec.steps.heel_strike_s
    prints = _prints(rec)
    errs, rel = [], []
    for i in np.flatnonzero(_scored(rec)):
        j = int(np.argmin([abs(s.heel_strike_s - truth_t[i]) for s in analysis.steps]))
        st = analysis.steps[j]
        assert abs(st.heel_strike_s - truth_t[i]) <= 0.04
        assert st.side == rec.steps.side[i]
        assert "backward" in st.flags
        errs.append(st.length_m - abs(prints[i]))
        rel.append(abs(errs[-1]) / abs(prints[i]))
    assert len(errs) >= 8
    # the targets: MAE ≤ 2 % (4 sensors) / 3.5 % (3 sensors); the forward foot model's bias (the
    # striking foot taken on its heel) was +1.7 / +1.0 cm here
    assert 100.0 * float(np.mean(rel)) <= (2.0 if sensors == 4 else 3.5)
    assert abs(float(np.mean(errs))) < 0.006
    # the measured segments' tilt walking backward (straight walking, not standing)
    walking = ~rec.standing & ~rec.turning
    for loc, seg in analysis.segments.items():
        if seg.predicted:
            continue
        err = np.degrees(seg.tilt_rad - rec.tilt_rad[loc])[walking]
        assert float(np.sqrt(np.mean(err**2))) < 1.5, loc
        assert float(np.max(np.abs(err))) < 4.0, loc


def test_two_shanks_walking_backward_are_turned_round(backward_walk: SimulatedRecording) -> None:
    """Shanks without thighs: no knee to check the sign, the mean walking tilt does (the shank leans back
    on average in either direction; mirrored, it read +8–9° and θ came out negated, 36° RMSE)."""
    rec = backward_walk
    inputs = {
        loc: SensorInput(s.acc_mps2, s.gyr_radps, s.clipped)
        for loc, s in rec.sensors.items()
        if "shank" in loc
    }
    analysis = analyze_session(
        rec.time_s, rec.sample_rate_hz, inputs, _lengths(rec, mtp_short_m=0.02), AnalysisConfig(sensors=2)
    )
    assert any("mean walking tilt" in w for w in analysis.warnings)
    walking = ~rec.standing & ~rec.turning
    for loc in ("left_shank", "right_shank"):
        err = np.degrees(analysis.segments[loc].tilt_rad - rec.tilt_rad[loc])[walking]
        assert float(np.sqrt(np.mean(err**2))) < 4.0, loc
    prints = _prints(rec)
    rel = []
    for i in np.flatnonzero(_scored(rec)):
        j = int(np.argmin([abs(s.heel_strike_s - rec.steps.heel_strike_s[i]) for s in analysis.steps]))
        st = analysis.steps[j]
        assert "backward" in st.flags
        rel.append(abs(st.length_m - abs(prints[i])) / abs(prints[i]))
    assert len(rel) >= 8
    assert 100.0 * float(np.mean(rel)) <= 4.0  # the 2-sensor target
    # the strides a clinician reads are positive too, about two steps long
    strides = np.array([st.stride_m for st in analysis.steps if np.isfinite(st.stride_m)])
    assert strides.size >= 8
    assert np.all(strides > 0.0)
    stride_mean = analysis.metrics.stride_length_m.both.mean
    assert (
        1.6 * np.mean(np.abs(prints[_scored(rec)]))
        <= stride_mean
        <= 2.4 * np.mean(np.abs(prints[_scored(rec)]))
    )


def test_two_shanks_walking_forward_keep_their_sign() -> None:
    rec = simulate(GaitScenario(name="pd", kind="pd", walk_distance_m=4.0), seed=5)
    inputs = {
        loc: SensorInput(s.acc_mps2, s.gyr_radps, s.clipped)
        for loc, s in rec.sensors.items()
        if "shank" in loc
    }
    analysis = analyze_session(
        rec.time_s, rec.sample_rate_hz, inputs, _lengths(rec), AnalysisConfig(sensors=2)
    )
    assert not any("mean walking tilt" in w for w in analysis.warnings)
    assert not any("backward" in st.flags for st in analysis.steps)
    walking = ~rec.standing & ~rec.turning
    err = np.degrees(analysis.segments["left_shank"].tilt_rad - rec.tilt_rad["left_shank"])[walking]
    assert float(np.sqrt(np.mean(err**2))) < 6.0


@pytest.mark.parametrize("lean_deg", [-20.0, 20.0])
def test_two_shanks_standing_stooped_before_a_forward_walk_are_not_turned_round(lean_deg: float) -> None:
    """The turn-round rule reads the mean walking tilt against the standing posture; a patient who stands
    with the shanks leaning up to 20° (a stooped or crouched stance) and then walks forward must keep the
    forward frame. (A reference leaning ≈ 28° knee-forward, e.g. sitting with the feet tucked back, does turn
    it round: docs/observer.md, "Walking backward", says so.)"""
    rec = simulate(GaitScenario(name="pd", kind="pd", walk_distance_m=4.0), seed=5)
    standing = np.asarray(rec.standing)
    inputs = {}
    for loc, s in rec.sensors.items():
        if "shank" not in loc:
            continue
        # the sagittal axis: the gyro's principal axis while walking; turn the standing samples about it
        _, vectors = np.linalg.eigh(np.cov(s.gyr_radps[~standing].T))
        turn = Rotation.from_rotvec(vectors[:, -1] * math.radians(lean_deg)).as_matrix()
        acc = s.acc_mps2.copy()
        acc[standing] = acc[standing] @ turn.T
        inputs[loc] = SensorInput(acc, s.gyr_radps, s.clipped)
    analysis = analyze_session(
        rec.time_s, rec.sample_rate_hz, inputs, _lengths(rec), AnalysisConfig(sensors=2)
    )
    assert not any("mean walking tilt" in w for w in analysis.warnings)
    assert not any("backward" in st.flags for st in analysis.steps)
    assert analysis.metrics.stride_length_m.both.mean > 0.0
