"""The pelvis' rotation about the vertical in the leg geometry (:mod:`gaitcore.steplength.pelvis`): an analytic
oracle of a turned pelvis, χ recovered from yaw rates of known form, the hip width, and simulate-then-estimate on
our simulator (which has no pelvis rotation: the correction must vanish there)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from gaitcore.anthropometry import SegmentLengths, segment_lengths_from_height
from gaitcore.conventions import SIDES
from gaitcore.errors import ConfigurationError, SignalError
from gaitcore.pipeline import AnalysisConfig, SensorInput, analyze_session
from gaitcore.simulate import GaitScenario, simulate
from gaitcore.steplength import (
    ankle_to_ankle_m,
    geometry_step_lengths,
    hip_lead_m,
    pelvis_yaw_rad,
    three_sensor_step_lengths,
    typical_stride_s,
)

FS = 100.0
L = SegmentLengths(0.43, 0.41, 0.45, 0.47, 0.055, 0.075, 0.14, hip_joint_distance_m=0.18)


def _walk(n_strides: int = 8, stride_s: float = 1.1) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Time base and alternating heel strikes (left at 0.3 s + k·stride, right half a stride later)."""
    t = np.arange(round((n_strides + 1) * stride_s * FS)) / FS
    hs = {
        "left": np.round((0.3 + stride_s * np.arange(n_strides)) * FS).astype(np.int64),
        "right": np.round((0.3 + stride_s * (np.arange(n_strides) + 0.5)) * FS).astype(np.int64),
    }
    return t, hs


# ------------------------------------------------------------------------------------- analytic oracle


def test_a_turned_pelvis_puts_the_leading_hip_ahead_by_w_sin_psi() -> None:
    """Hips at ±w/2 across a pelvis turned by χ(t); each ankle = its hip + the leg's forward reach. The step
    (lead ankle − trail ankle along the walking direction) is the geometry's plus the hips' difference."""
    t, hs = _walk()
    stride_s = 1.1
    # clockwise (left hip forward) at the left strike, counter-clockwise at the right one
    psi = -math.radians(6.0) * np.cos(2 * math.pi * (t - 0.3) / stride_s)
    rng = np.random.default_rng(1)
    tilt = {
        loc: rng.uniform(-0.5, 0.5, t.shape[0])
        for loc in ("left_shank", "right_shank", "left_thigh", "right_thigh")
    }
    w = L.hip_width_m
    # the right hip at (w/2 sin χ, −w/2 cos χ), the left at (−w/2 sin χ, +w/2 cos χ) (x forward, y left)
    hip_x = {"right": 0.5 * w * np.sin(psi), "left": -0.5 * w * np.sin(psi)}
    reach = {
        s: L.thigh_m(s) * np.sin(tilt[f"{s}_thigh"]) + L.shank_m(s) * np.sin(tilt[f"{s}_shank"])
        for s in SIDES
    }
    ankle_x = {s: hip_x[s] + reach[s] for s in SIDES}
    steps = geometry_step_lengths(tilt, hs, FS, L, foot=None, pelvis_yaw_rad=psi)
    flat = geometry_step_lengths(tilt, hs, FS, L, foot=None)
    assert len(steps) == 16
    for st, st0 in zip(steps, flat, strict=True):
        k, lead = st.heel_strike_idx, st.side
        trail = "right" if lead == "left" else "left"
        want = ankle_x[lead][k] - ankle_x[trail][k]
        assert st.ankle_length_m == pytest.approx(want, abs=1e-12)
        # the heel correction is the same with or without the turn: the lead adds to both lengths
        assert st.length_m - st0.length_m == pytest.approx(st.ankle_length_m - st0.ankle_length_m, abs=1e-12)
        assert st0.ankle_length_m == pytest.approx(
            float(
                ankle_to_ankle_m(
                    tilt[f"{lead}_shank"][k],
                    tilt[f"{lead}_thigh"][k],
                    tilt[f"{trail}_shank"][k],
                    tilt[f"{trail}_thigh"][k],
                    L,
                    lead,
                )
            ),
            abs=1e-12,
        )
    # χ peaks at each leading side's strike: every step gains w sin 6° ≈ 1.9 cm
    gain = np.array([s.ankle_length_m - s0.ankle_length_m for s, s0 in zip(steps, flat, strict=True)])
    assert np.allclose(gain, 0.18 * math.sin(math.radians(6.0)), atol=2e-4)


def test_hip_lead_signs_and_a_misshapen_yaw_is_refused() -> None:
    assert float(hip_lead_m(0.1, 0.2, "right")) == pytest.approx(0.2 * math.sin(0.1))
    assert float(hip_lead_m(0.1, 0.2, "left")) == pytest.approx(-0.2 * math.sin(0.1))
    t, hs = _walk()
    tilt = {loc: np.zeros(t.shape[0]) for loc in ("left_shank", "right_shank", "left_thigh", "right_thigh")}
    with pytest.raises(SignalError, match="pelvis_yaw_rad"):
        geometry_step_lengths(tilt, hs, FS, L, pelvis_yaw_rad=np.zeros(3))
    with pytest.raises(SignalError, match="pelvis_yaw_rad"):
        geometry_step_lengths(tilt, hs, FS, L, pelvis_yaw_rad=np.full(t.shape[0], np.nan))


def test_three_sensor_geometry_takes_the_lead_too() -> None:
    t, hs = _walk()
    to = {s: np.maximum(hs[s] - round(0.4 * FS), 0) for s in SIDES}
    psi = -math.radians(5.0) * np.cos(2 * math.pi * (t - 0.3) / 1.1)
    tilt = {
        "left_shank": 0.4 * np.sin(2 * math.pi * (t - 0.3) / 1.1),
        "right_shank": -0.4 * np.sin(2 * math.pi * (t - 0.3) / 1.1),
        "left_thigh": 0.3 * np.sin(2 * math.pi * (t - 0.3) / 1.1),
    }
    with_psi, _, _ = three_sensor_step_lengths(tilt, hs, to, FS, L, foot=None, pelvis_yaw_rad=psi)
    without, _, _ = three_sensor_step_lengths(tilt, hs, to, FS, L, foot=None)
    gain = np.array([a.ankle_length_m - b.ankle_length_m for a, b in zip(with_psi, without, strict=True)])
    assert np.allclose(gain, 0.18 * math.sin(math.radians(5.0)), atol=2e-4)


# ------------------------------------------------------------------------------------- χ from yaw rates


def test_psi_is_recovered_from_yaw_rates_with_a_bias_a_steady_turn_and_opposite_hip_rotations() -> None:
    """Thigh yaw = pelvis yaw + its own hip rotation (opposite on the two sides here) + a gyro bias; the body
    also turns steadily. The mean of the two thighs, integrated, minus its one-stride average gives χ."""
    stride_s = 1.1
    t = np.arange(round(12 * stride_s * FS)) / FS
    omega = 2 * math.pi / stride_s
    psi = math.radians(5.0) * np.cos(omega * t + 0.4)
    hip = math.radians(4.0) * np.sin(omega * t)
    turn = math.radians(8.0)  # rad/s: a slow curve
    rates = [
        -math.radians(5.0) * omega * np.sin(omega * t + 0.4)
        + sign * math.radians(4.0) * omega * np.cos(omega * t)
        + turn
        + bias
        for sign, bias in ((1.0, math.radians(2.0)), (-1.0, math.radians(-1.0)))
    ]
    got = pelvis_yaw_rad(rates, FS, stride_s)
    inner = slice(round(stride_s * FS), -round(stride_s * FS))  # the ends hold the first/last heading
    assert np.max(np.abs(got[inner] - psi[inner])) < math.radians(0.2)
    # one thigh alone carries its hip's rotation into χ
    one = pelvis_yaw_rad(rates[:1], FS, stride_s)
    assert np.max(np.abs(one[inner] - (psi + hip)[inner])) < math.radians(0.2)


def test_psi_without_a_stride_is_zero_and_bad_input_is_refused() -> None:
    assert np.all(pelvis_yaw_rad([np.ones(50)], FS, math.nan) == 0.0)
    assert np.all(pelvis_yaw_rad([np.ones(50)], FS, 0.01) == 0.0)
    with pytest.raises(SignalError):
        pelvis_yaw_rad([], FS, 1.0)
    with pytest.raises(SignalError):
        pelvis_yaw_rad([np.ones(50), np.ones(40)], FS, 1.0)


def test_typical_stride_ignores_pauses() -> None:
    hs = {"left": np.array([0, 110, 220, 900]), "right": np.array([55, 165, 275])}
    assert typical_stride_s(hs, FS) == pytest.approx(1.1)
    assert math.isnan(typical_stride_s({"left": np.array([5])}, FS))


# ------------------------------------------------------------------------------------------- hip width


def test_hip_width_from_height_and_measured() -> None:
    """0.72 × inter-ASIS (Bell et al. 1990), the inter-ASIS distance 0.14 H when not measured."""
    assert segment_lengths_from_height(1.75).hip_width_m == pytest.approx(0.72 * 0.14 * 1.75)
    # measured legs: the height their Winter ratios imply
    legs = SegmentLengths(0.43, 0.43, 0.43, 0.43, 0.055, 0.075, 0.14)
    assert legs.hip_width_m == pytest.approx(0.72 * 0.14 * 0.86 / (0.245 + 0.246))
    assert replace(legs, hip_joint_distance_m=0.2).hip_width_m == 0.2
    with pytest.raises(ConfigurationError, match="hip_joint_distance_m"):
        replace(legs, hip_joint_distance_m=0.5)


# ------------------------------------------------------------------------------- simulate-then-estimate


@pytest.mark.parametrize("sensors", [4, 3])
def test_our_simulator_has_no_pelvis_rotation_and_the_correction_vanishes(sensors: int) -> None:
    """The simulator's pelvis faces the walking direction throughout: the thighs' χ̂ must stay near 0 and the
    steps within a few mm of the uncorrected geometry's (both scored against the truth elsewhere)."""
    rec = simulate(GaitScenario(name="normal", kind="normal"), seed=5)
    inputs = {loc: SensorInput(s.acc_mps2, s.gyr_radps, s.clipped) for loc, s in rec.sensors.items()}
    lengths = segment_lengths_from_height(1.75)
    runs = {
        on: analyze_session(
            rec.time_s,
            rec.sample_rate_hz,
            inputs,
            lengths,
            AnalysisConfig(sensors=sensors, pelvis_rotation=on),  # type: ignore[arg-type]
        )
        for on in (True, False)
    }
    a, b = runs[True].steps, runs[False].steps
    assert len(a) == len(b)
    diff = np.array(
        [
            x.length_m - y.length_m
            for x, y in zip(a, b, strict=True)
            if not x.flags and math.isfinite(x.length_m)
        ]
    )
    assert diff.size >= 10
    assert np.max(np.abs(diff)) < 0.002  # measured 0.14 mm (4 sensors)
