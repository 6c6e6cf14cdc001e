"""Sensor-to-segment calibration on simulated 3-D mountings and on the real shared recordings."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from gaitcore.calibration import calibrate_sensor, detect_standing, to_segment_signals
from gaitcore.conventions import G_MPS2
from gaitcore.errors import CalibrationError

FS_HZ = 100.0


def _theta_rate(t_s: np.ndarray, segment: str, stride_s: float = 1.1) -> np.ndarray:
    """θ̇ of a leg segment: slow backward rotation in stance (60 %), fast forward swing (40 %)."""
    u = (t_s % stride_s) / stride_s
    peak_radps = 5.0 if segment == "shank" else 3.0
    swing = u >= 0.6
    rate = np.where(
        swing,
        peak_radps * np.sin(np.pi * (u - 0.6) / 0.4),
        -peak_radps * (0.4 / 0.6) * np.sin(np.pi * u / 0.6),
    )
    return rate


def simulate_sensor(
    seed: int,
    segment: str = "shank",
    standing_s: float = 3.0,
    walking_s: float = 40.0,
    psi_rad: float = 0.1,
    acc_bias_sag_mps2: tuple[float, float, float] = (0.0, 0.0, 0.0),
    yaw_coupling: float = 0.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Acc (m/s²) and gyro (rad/s) in a randomly rotated sensor frame, and the true sensor→sagittal rotation
    (an accelerometer bias given in the true sagittal frame is added before the rotation)."""
    rng = np.random.default_rng(seed)
    n_st, n_w = int(standing_s * FS_HZ), int(walking_s * FS_HZ)
    t = np.arange(n_w) / FS_HZ
    rate = np.concatenate([np.zeros(n_st), _theta_rate(t, segment)])
    theta = np.cumsum(rate) / FS_HZ
    theta[n_st:] -= np.mean(theta[n_st:]) - 0.05
    theta[:n_st] = 0.0
    rate_dot = np.gradient(rate, 1 / FS_HZ)
    r_m = 0.25  # sensor distance below the proximal joint
    # inertial specific force of the sensor point (pivot not accelerating) in the (X, Y) plane
    a_x = r_m * (rate_dot * np.cos(theta) - rate**2 * np.sin(theta))
    a_y = r_m * (rate_dot * np.sin(theta) + rate**2 * np.cos(theta))
    f_x, f_y = a_x, a_y + G_MPS2
    phi = theta + psi_rad
    acc_sag = np.column_stack(
        [
            f_x * np.cos(phi) + f_y * np.sin(phi),
            -f_x * np.sin(phi) + f_y * np.cos(phi),
            0.3 * rng.standard_normal(rate.size),
        ]
    )
    walk = np.arange(rate.size) >= n_st
    wobble = 0.4 * np.sin(2 * np.pi * np.arange(rate.size) / FS_HZ * 1.8) * walk
    gyr_sag = np.column_stack([wobble, 0.5 * wobble + yaw_coupling * rate, rate])
    acc_sag += 0.05 * rng.standard_normal(acc_sag.shape) + np.asarray(acc_bias_sag_mps2)
    gyr_sag += 0.02 * rng.standard_normal(gyr_sag.shape) + 0.01
    Q = Rotation.random(random_state=seed).as_matrix()  # true sensor → sagittal
    return acc_sag @ Q, gyr_sag @ Q, Q


def _axis_error_deg(R: np.ndarray, Q: np.ndarray) -> float:
    return float(np.degrees(np.arccos(np.clip(R[2] @ Q[2], -1.0, 1.0))))


@pytest.mark.parametrize("segment", ["shank", "thigh"])
@pytest.mark.parametrize("standing_s", [3.0, 0.0])
def test_random_mountings_recover_axis_and_sign(segment: str, standing_s: float) -> None:
    errors = []
    for seed in range(25):
        acc, gyr, Q = simulate_sensor(seed, segment, standing_s)
        cal = calibrate_sensor(acc, gyr, FS_HZ, segment)  # type: ignore[arg-type]
        err = _axis_error_deg(cal.sensor_to_sagittal, Q)
        errors.append(err)
        assert err < 2.0, f"seed {seed}: axis error {err:.2f}° (a sign error would be ≈ 180°)"
        assert cal.sign_confidence > 0.9
        R = cal.sensor_to_sagittal
        assert np.allclose(R @ R.T, np.eye(3), atol=1e-9)
        assert np.linalg.det(R) == pytest.approx(1.0)
        assert np.allclose(np.cross(R[0], R[1]), R[2], atol=1e-9)  # x × y = z, right-handed
        assert cal.has_standing == (standing_s > 0)
        assert np.isnan(cal.mounting_angle_rad) == (standing_s == 0)
    print(f"{segment} standing={standing_s}: max axis error {max(errors):.3f}°, mean {np.mean(errors):.3f}°")


@pytest.mark.parametrize("segment", ["shank", "thigh"])
def test_accelerometer_bias_across_the_limb_does_not_tilt_the_axis(segment: str) -> None:
    """A bias b_z across the limb tilts the measured "up" by atan(b_z / G) (0.4 m/s²: 2.3°); the axis is the one
    the limb swings about all the same, and standing then shows the bias along it."""
    for seed in range(10):
        acc, gyr, Q = simulate_sensor(seed, segment, 3.0, acc_bias_sag_mps2=(0.0, 0.0, 0.4))
        cal = calibrate_sensor(acc, gyr, FS_HZ, segment)  # type: ignore[arg-type]
        acc0, gyr0, _ = simulate_sensor(seed, segment, 3.0)
        unbiased = calibrate_sensor(acc0, gyr0, FS_HZ, segment)  # type: ignore[arg-type]
        # the model's off-axis wobble alone tilts the principal axis by 0.3–0.7°; the bias adds nothing
        # (the axis perpendicular to the measured "up" was 2.3–2.6° off)
        err = _axis_error_deg(cal.sensor_to_sagittal, Q)
        assert err < 1.0, seed
        assert abs(err - _axis_error_deg(unbiased.sensor_to_sagittal, Q)) < 0.1, seed
        standing_z = (acc[: int(2.5 * FS_HZ)] @ cal.sensor_to_sagittal.T)[:, 2].mean()
        # (the old frame read 0 by construction), up to G · sin(axis error) < 0.12 m/s²
        assert standing_z == pytest.approx(0.4, abs=0.15)


def test_a_swing_with_yaw_coupled_into_it_keeps_the_horizontal_axis() -> None:
    """A rotation about the limb's long axis in step with the swing (0.2 × θ̇: the full rates' axis 11° from
    horizontal, as on most real recordings) is not what an accelerometer bias does: the axis stays the
    horizontal one (AXIS_REFINE_MAX_DEG; 1.5° off here, against the full rates' 11°)."""
    for seed in range(5):
        acc, gyr, Q = simulate_sensor(seed, "shank", 3.0, yaw_coupling=0.2)
        cal = calibrate_sensor(acc, gyr, FS_HZ, "shank")
        assert _axis_error_deg(cal.sensor_to_sagittal, Q) < 2.0, seed


def test_segment_signals_follow_conventions() -> None:
    acc, gyr, _ = simulate_sensor(3, "shank", 3.0)
    cal = calibrate_sensor(acc, gyr, FS_HZ, "shank")
    t = np.arange(acc.shape[0]) / FS_HZ
    sig = to_segment_signals(acc, gyr, t, FS_HZ, "shank", cal)
    st = sig.standing
    assert st is not None
    assert st[: int(2.5 * FS_HZ)].mean() > 0.8
    # standing: y up the limb reads +G, x ≈ 0 (ψ absorbed by the frame)
    assert np.mean(sig.acc_y_mps2[st]) == pytest.approx(G_MPS2, abs=0.1)
    assert abs(np.mean(sig.acc_x_mps2[st])) < 0.1
    assert abs(cal.mounting_angle_rad) < 1e-6
    # forward swing is positive: the largest rates are positive
    assert np.percentile(sig.gyr_z_radps, 99.5) > -np.percentile(sig.gyr_z_radps, 0.5)


def test_mirror_sensor_gets_right_sign() -> None:
    """A sensor on the other leg, mounted as the mirror image (lateral axis flipped), still gets z to the right."""
    acc, gyr, Q = simulate_sensor(5, "shank", 3.0)
    M = np.diag([1.0, 1.0, -1.0])  # mirror through the sagittal plane, re-made right-handed by flipping x
    F = np.diag([-1.0, 1.0, 1.0])
    Q2 = F @ M @ Q
    acc2 = (acc @ Q.T) @ Q2
    gyr2 = (gyr @ Q.T) @ Q2
    cal = calibrate_sensor(acc2, gyr2, FS_HZ, "shank")
    assert cal.sensor_to_sagittal[2] @ Q2[2] > 0.999


def test_non_leg_sensor_rejected() -> None:
    rng = np.random.default_rng(0)
    n = int(60 * FS_HZ)
    t = np.arange(n) / FS_HZ
    # head-like: small nods and sways on all axes, a few yaw turns
    gyr = np.column_stack(
        [
            0.2 * np.sin(2 * np.pi * 1.8 * t),
            0.2 * np.sin(2 * np.pi * 0.9 * t + 1),
            0.2 * rng.standard_normal(n),
        ]
    )
    gyr[:, 2] += np.where((t % 15) < 2, 1.5, 0.0)
    acc = np.column_stack(
        [0.2 * rng.standard_normal(n), 0.2 * rng.standard_normal(n), G_MPS2 + 0.3 * rng.standard_normal(n)]
    )
    with pytest.raises(CalibrationError, match="not walking-like"):
        calibrate_sensor(acc, gyr, FS_HZ, "shank")


def test_standing_detection() -> None:
    acc, gyr, _ = simulate_sensor(1, "thigh", 3.0)
    st = detect_standing(acc, gyr, FS_HZ)
    assert st[: int(2.5 * FS_HZ)].all()
    assert st[int(4 * FS_HZ) :].mean() < 0.05


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_standing_detected_with_the_largest_accelerometer_offsets(sign: float) -> None:
    """A still sensor with a BMI160's worst offsets (40 mg on each axis, all along the reading) reads
    ‖a‖ − G ≈ ±0.68 m/s²: still standing. (At a 0.5 m/s² level tolerance such a shank lost its standing.)"""
    acc, gyr, _ = simulate_sensor(2, "shank", 3.0)
    still = slice(0, int(3.0 * FS_HZ))
    unit = acc[still].mean(axis=0) / np.linalg.norm(acc[still].mean(axis=0))
    offset = sign * 0.040 * G_MPS2 * np.sqrt(3.0) * unit  # 69 mg along gravity
    st = detect_standing(acc + offset, gyr, FS_HZ)
    assert st[: int(2.5 * FS_HZ)].all()
    assert st[int(4 * FS_HZ) :].mean() < 0.05
    # a sustained acceleration along gravity beyond any offset (≈ 0.15 g: a lift) is not standing, and the
    # variance test keeps its own 0.5 m/s² (a jittering sensor of std ≈ 0.6 m/s² is not standing either)
    assert not detect_standing(acc + 1.5 * unit, gyr, FS_HZ)[: int(2.5 * FS_HZ)].any()
    jitter = np.random.default_rng(5).normal(0.0, 0.6 / np.sqrt(3.0), acc.shape)
    assert not detect_standing(acc + jitter, gyr, FS_HZ)[: int(2.5 * FS_HZ)].any()


# --- real recordings ---------------------------------------------------------------------------


@pytest.fixture
def shared_data() -> Path:
    d = (Path(__file__).resolve().parents[2] / ".." / "shared" / "data").resolve()
    if not d.is_dir():
        pytest.skip(f"shared real data not available at {d}")
    return d


@pytest.mark.shared_data
def test_real_leg_sensors_calibrate(shared_data: Path) -> None:
    from gaitlab.importers import load_recording

    files = sorted((shared_data / "pd-fog-apdm").glob("*.csv.gz")) + sorted(
        (shared_data / "hugadb").glob("*.txt")
    )
    for f in files:
        rec = load_recording([f])
        legs = ("left_shank", "right_shank", "left_thigh", "right_thigh")
        # every file has both shanks; the 6-sensor pd-fog trials have no thighs
        for loc in [loc for loc in legs if "shank" in loc or loc in rec.sensors]:
            s = rec.sensors[loc]
            seg = "thigh" if "thigh" in loc else "shank"
            cal = calibrate_sensor(s.acc_mps2, s.gyr_radps, s.sample_rate_hz, seg)  # type: ignore[arg-type]
            assert 0.5 < cal.walking_fraction <= 1.0, (f.name, loc)
            assert cal.axis_dominance > 0.75, (f.name, loc)


@pytest.mark.shared_data
def test_real_head_and_trunk_sensors_rejected(shared_data: Path) -> None:
    from gaitlab.importers import load_recording

    recs = [
        load_recording([shared_data / "metabase" / "fw1.4.5_sample"]),
        load_recording([shared_data / "metabase" / "fw1.5.0_sample"]),
        load_recording(sorted((shared_data / "metabase").glob("1_*.csv"))),
        load_recording(sorted((shared_data / "metabase").glob("5_*.csv"))),
    ]
    for rec in recs:
        for s in rec.sensors.values():
            for seg in ("shank", "thigh"):
                with pytest.raises(CalibrationError, match="not walking-like"):
                    calibrate_sensor(s.acc_mps2, s.gyr_radps, s.sample_rate_hz, seg)  # type: ignore[arg-type]
    for f in sorted((shared_data / "pd-fog-apdm").glob("*.csv.gz")):
        rec = load_recording([f])
        for loc in [loc for loc in ("head", "chest", "lumbar") if loc != "head" or loc in rec.sensors]:
            s = rec.sensors[loc]
            with pytest.raises(CalibrationError, match="not walking-like"):
                calibrate_sensor(s.acc_mps2, s.gyr_radps, s.sample_rate_hz, "shank")
