"""Foot-mounted ZUPT strides (:mod:`gaitcore.footpath`): an analytic foot path, then real PD recordings, where the
foot sensors are an independent reference for the 4-sensor step lengths."""

from __future__ import annotations

import itertools
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from gaitcore.conventions import G_MPS2
from gaitcore.errors import SignalError
from gaitcore.footpath import FootPathConfig, foot_strides
from gaitcore.pipeline import AnalysisConfig

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
from fog_data import foot_signals


def _rot_y(b: np.ndarray) -> np.ndarray:
    c, s = np.cos(b), np.sin(b)
    z, o = np.zeros_like(b), np.ones_like(b)
    return np.stack([np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2)


def _rot_z(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    z, o = np.zeros_like(a), np.ones_like(a)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2)


def foot_walk(
    lengths_m: list[float],
    turn_deg: list[float],
    fs: float = 128.0,
    lift_m: float = 0.08,
    rise_m: float = 0.0,
    gyr_bias_radps: float = 0.02,
    seed: int = 0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A foot IMU (rotated on the foot) doing strides of path length ``lengths_m``, turning during each swing,
    with 0.5 s stances: analytic path and orientation, their exact derivatives → specific force and rate.
    Returns the signals and each stride's true straight-line (chord) length."""
    rng = np.random.default_rng(seed)
    stance_s, swing_s = 0.5, 0.45
    M = _rot_z(np.array(0.7)) @ _rot_y(np.array(-0.4))  # sensor → foot mounting
    acc_rows, gyr_rows = [], []
    heading = 0.0
    chords = []

    def add_still(dur: float) -> None:
        n = round(dur * fs)
        R = _rot_z(np.array(heading)) @ M
        acc_rows.append(np.tile(R.T @ np.array([0.0, 0.0, G_MPS2]), (n, 1)))
        gyr_rows.append(np.zeros((n, 3)))

    add_still(1.0)
    for L, turn in zip(lengths_m, turn_deg, strict=True):
        n = round(swing_s * fs)
        u = (np.arange(n) + 0.5) / n
        T = swing_s
        # progress s(u) = u − sin(2πu)/2π: zero velocity and acceleration at both ends
        s2 = (2 * math.pi) * np.sin(2 * math.pi * u) / T**2  # d²s/dt²
        h2 = lift_m * 2 * (math.pi / T) ** 2 * np.cos(2 * math.pi * u)  # d²/dt² [lift sin²(πu)]
        r2 = rise_m * s2  # a stair: the end height rises along the same profile
        dpsi = math.radians(turn)
        psi = heading + dpsi * (u - np.sin(2 * math.pi * u) / (2 * math.pi))
        psi1 = dpsi * (1 - np.cos(2 * math.pi * u)) / T
        # the foot moves along its current heading: p'' = L s'' d(ψ) + L s' ψ' d⊥(ψ)
        s1 = (1 - np.cos(2 * math.pi * u)) / T
        d = np.stack([np.cos(psi), np.sin(psi), 0 * psi], -1)
        dperp = np.stack([-np.sin(psi), np.cos(psi), 0 * psi], -1)
        acc_w = L * (s2[:, None] * d + (s1 * psi1)[:, None] * dperp)
        acc_w[:, 2] += h2 + r2
        beta = 0.6 * np.sin(2 * math.pi * u)  # pitch during the swing, rad
        beta1 = 0.6 * 2 * math.pi / T * np.cos(2 * math.pi * u)
        R = _rot_z(psi) @ _rot_y(beta) @ M
        f_w = acc_w + np.array([0.0, 0.0, G_MPS2])
        acc_rows.append(np.einsum("nji,nj->ni", R, f_w))
        omega_w = np.stack([0 * u, 0 * u, psi1], -1) + beta1[:, None] * np.einsum(
            "nij,j->ni", _rot_z(psi), np.array([0.0, 1.0, 0.0])
        )
        gyr_rows.append(np.einsum("nji,nj->ni", R, omega_w))
        fine = (np.arange(20000) + 0.5) / 20000  # the chord: ∫ L s'(u) d(ψ(u)) du
        psi_f = heading + dpsi * (fine - np.sin(2 * math.pi * fine) / (2 * math.pi))
        ds = L * (1 - np.cos(2 * math.pi * fine)) / 20000
        chords.append(math.hypot(float(np.sum(ds * np.cos(psi_f))), float(np.sum(ds * np.sin(psi_f)))))
        heading += dpsi
        add_still(stance_s)
    acc = np.concatenate(acc_rows)
    gyr = np.concatenate(gyr_rows) + gyr_bias_radps
    acc += rng.normal(0.0, 0.02, acc.shape)
    gyr += rng.normal(0.0, 0.002, gyr.shape)
    return acc, gyr, np.array(chords)


@pytest.mark.parametrize(("fs", "rtol"), [(128.0, 0.02), (200.0, 0.005)])  # measured 1.5 % / 0.05 %
def test_strides_of_an_analytic_foot_path_are_recovered(fs: float, rtol: float) -> None:
    """Strides of 0.3–1.1 m, turning up to 90° within a swing (the length is the chord), gyro biased by
    0.02 rad/s (taken out by each stance's mean), noisy; the error is the signals' sampling, ∝ 1/fs²."""
    lengths = [0.3, 0.55, 0.8, 0.45, 1.1, 0.6]
    turns = [0.0, 0.0, 45.0, -90.0, 0.0, 30.0]
    acc, gyr, chords = foot_walk(lengths, turns, fs=fs)
    strides = foot_strides(acc, gyr, fs)
    assert strides.length_m.shape == (len(lengths),)
    np.testing.assert_allclose(strides.length_m, chords, rtol=rtol)
    assert np.all(strides.trusted)
    assert float(np.max(np.abs(strides.vertical_m))) < 0.01
    np.testing.assert_allclose(np.degrees(strides.heading_change_rad), turns, atol=1.0)


def test_a_stride_that_ends_higher_is_not_trusted() -> None:
    acc, gyr, _ = foot_walk([0.5, 0.5, 0.5], [0.0, 0.0, 0.0], rise_m=0.17)  # stairs
    strides = foot_strides(acc, gyr, 128.0)
    assert strides.length_m.shape == (3,)
    np.testing.assert_allclose(strides.vertical_m, 0.17, atol=0.01)
    assert not strides.trusted.any()


def test_a_foot_that_never_stands_still_gives_no_stride() -> None:
    t = np.arange(0, 5, 1 / 100)  # shuffling: the rate never drops below 1 rad/s
    gyr = np.stack([2.0 + np.sin(2 * np.pi * t), 0.5 * np.cos(2 * np.pi * t), 0 * t], 1)
    acc = np.tile([0.0, 0.0, G_MPS2], (t.size, 1))
    assert foot_strides(acc, gyr, 100.0).length_m.size == 0


def test_one_stance_or_a_too_short_signal_gives_no_stride() -> None:
    still = np.tile([0.0, 0.0, G_MPS2], (300, 1))
    assert foot_strides(still, np.zeros((300, 3)), 100.0).length_m.shape == (0,)  # one stance, no stride
    assert foot_strides(still[:3], np.zeros((3, 3)), 1000.0).length_m.shape == (0,)  # shorter than the window


def test_bad_input_is_refused_by_name() -> None:
    with pytest.raises(SignalError, match="shape"):
        foot_strides(np.zeros((10, 2)), np.zeros((10, 2)), 100.0)
    with pytest.raises(SignalError, match="shape"):
        foot_strides(np.zeros((0, 3)), np.zeros((0, 3)), 100.0)
    acc = np.zeros((10, 3))
    acc[3, 1] = np.nan
    with pytest.raises(SignalError, match="NaN"):
        foot_strides(acc, np.zeros((10, 3)), 100.0)
    with pytest.raises(ValueError, match=r"FootPathConfig\.max_vertical_m"):
        FootPathConfig(max_vertical_m=0.0)


# ------------------------------------------------------------------- real recordings: the feet as reference

FEET_AGREE = 0.2
"""The two feet travel the same distance: their median straight strides within this of each other, or the foot
sensors are no reference. It bounds the reference's own precision on these recordings (measured: pt5 14.8 %,
pt6 visit 27 7 %; pt7's left foot is 30 % short of its right and pt6 visit 50's left foot never stands still
enough: those two are not used)."""
STRAIGHT_MAX_RAD = math.radians(15.0)
"""Foot strides turning more than this are left out (GaitLab leaves its turn steps out of the medians too)."""
REFERENCE_FILES = (
    "pt5_visit_27.1_tbc_walklr_1_trial_1.csv.gz",  # measured 0.32 m against the feet's 0.29 m (+13 %)
    "pt6_visit_27_tbc_walklr_1_trial_1.csv.gz",  # measured 0.92 m against 0.83 m (+11 %)
)
STRIDE_TOLERANCE = 0.2
"""The 4-sensor stride median within this of the feet's (their own disagreement is up to 15 %); the 2-sensor
integration's pt5 stride (0.38 m, two successive unflagged steps) is 31 % long."""


def _feet_reference_m(path: Path) -> tuple[float, float]:
    feet, fs = foot_signals(path)
    medians = []
    for acc, gyr in feet.values():
        s = foot_strides(acc, gyr, fs)
        straight = np.abs(s.heading_change_rad) < STRAIGHT_MAX_RAD
        medians.append(float(np.median(s.length_m[s.trusted & straight & (s.length_m > 0.05)])))
    return medians[0], medians[1]


@pytest.mark.shared_data
@pytest.mark.parametrize("name", REFERENCE_FILES)
def test_four_sensor_strides_agree_with_the_feet(shared_data: Path, name: str) -> None:
    """The stride (two successive steps, one of each foot) from the shank and thigh sensors against the foot
    sensors' ZUPT strides, which share none of the leg model's, the tilt estimators' or the event detector's
    errors. pt5's steps fail the plausibility test's symmetry (left 0.18 m, right 0.10 m): their sum, the
    stride, is what the feet confirm; how it splits between the feet they cannot tell."""
    from gaitlab.analyses.runner import BodySize, analyze_recording
    from gaitlab.importers import load_recording

    path = shared_data / "pd-fog-apdm" / name
    left, right = _feet_reference_m(path)
    assert abs(left / right - 1.0) <= FEET_AGREE, (left, right)
    reference = 0.5 * (left + right)
    analysis = analyze_recording(load_recording([path]), BodySize(height_m=1.75), AnalysisConfig(sensors=4))
    excluded = set(analysis.metrics.excluded_flags)
    ok = [not set(s.flags) & excluded for s in analysis.steps]
    pairs = [
        a.length_m + b.length_m
        for (a, a_ok), (b, b_ok) in itertools.pairwise(zip(analysis.steps, ok, strict=True))
        if a_ok and b_ok and a.side != b.side
    ]
    ours = float(np.median(pairs))
    assert abs(ours / reference - 1.0) <= STRIDE_TOLERANCE, (ours, reference)
