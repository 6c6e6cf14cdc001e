"""Saturated samples: an accelerometer impact clipped at ±2 g does not cost a geometry step its place in the
means; a saturated gyroscope does, for its step and the stride after it; the 2-sensor integration excludes
both."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from gaitcore.metrics import DEFAULT_EXCLUDED_FLAGS, GEOMETRY_EXCLUDED_FLAGS
from gaitcore.pipeline import AnalysisConfig, SensorInput, SessionAnalysis, analyze_session
from gaitcore.simulate import GaitScenario, SimulatedRecording, simulate

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
from accuracy import lengths_of

LEGS = ("left_shank", "right_shank", "left_thigh", "right_thigh")


@pytest.fixture(scope="module")
def walk() -> SimulatedRecording:
    return simulate(
        GaitScenario(name="clip", sample_rate_hz=100.0, walk_distance_m=25.0, turns_deg=()), seed=7
    )


def _impact_mask(rec: SimulatedRecording) -> np.ndarray:
    """Three samples from every heel strike: where a ±2 g accelerometer saturates."""
    mask = np.zeros(rec.time_s.shape[0], dtype=np.bool_)
    for t in np.concatenate(list(rec.heel_strikes_s.values())):
        i = round(t * rec.sample_rate_hz)
        mask[i : i + 3] = True
    return mask


def _analyse(
    rec: SimulatedRecording,
    sensors: int,
    clipped: dict[str, np.ndarray] | None = None,
    gyro_clipped: dict[str, np.ndarray] | None = None,
) -> SessionAnalysis:
    inputs = {
        loc: SensorInput(
            s.acc_mps2,
            s.gyr_radps,
            (clipped or {}).get(loc),
            gyro_clipped=(gyro_clipped or {}).get(loc),
        )
        for loc, s in rec.sensors.items()
        if loc in LEGS
    }
    return analyze_session(
        rec.time_s, rec.sample_rate_hz, inputs, lengths_of(rec), AnalysisConfig(sensors=sensors)
    )  # type: ignore[arg-type]


def test_the_exclusion_sets() -> None:
    assert "clipped" in DEFAULT_EXCLUDED_FLAGS
    assert "gyro_clipped" in DEFAULT_EXCLUDED_FLAGS
    assert "clipped" not in GEOMETRY_EXCLUDED_FLAGS
    assert "gyro_clipped" in GEOMETRY_EXCLUDED_FLAGS


def test_clipped_impacts_keep_geometry_steps_in_the_means(walk: SimulatedRecording) -> None:
    clean = _analyse(walk, 4)
    mask = _impact_mask(walk)
    clipped = _analyse(walk, 4, clipped={loc: mask for loc in LEGS})
    flagged = [s for s in clipped.steps if "clipped" in s.flags]
    assert len(flagged) >= len(clipped.steps) - 2  # every step window holds a clipped impact
    assert clipped.metrics.n_steps_included == clean.metrics.n_steps_included > 20
    assert "clipped" not in clipped.metrics.excluded_flags


def test_clipped_impacts_exclude_two_sensor_steps(walk: SimulatedRecording) -> None:
    mask = _impact_mask(walk)
    two = _analyse(walk, 2, clipped={"left_shank": mask, "right_shank": mask})
    assert "clipped" in two.metrics.excluded_flags
    included = [s for s in two.steps if not set(s.flags) & set(two.metrics.excluded_flags)]
    assert two.metrics.n_steps_included == len(included)
    assert all("clipped" not in s.flags for s in included)
    assert two.metrics.n_steps_included <= 2


def test_a_saturated_gyro_excludes_its_step_and_the_next_stride(walk: SimulatedRecording) -> None:
    n = walk.time_s.shape[0]
    t0 = 12.0
    sat = np.zeros(n, dtype=np.bool_)
    i0 = int(t0 * walk.sample_rate_hz)
    sat[i0 : i0 + 5] = True
    analysis = _analyse(walk, 4, clipped={"right_shank": sat}, gyro_clipped={"right_shank": sat})
    hit = [s for s in analysis.steps if "gyro_clipped" in s.flags]
    assert hit, "the step holding the saturation is flagged"
    assert all("clipped" in s.flags for s in hit)
    times = np.array([s.heel_strike_s for s in hit])
    assert times.min() >= t0 - 1e-9
    # the recovery window: heel strikes up to ~1.5 s after the saturation are flagged too, later ones are not
    assert times.max() >= t0 + 1.0
    assert times.max() <= t0 + 1.5 + 1.2
    later = [s for s in analysis.steps if s.heel_strike_s > t0 + 3.0]
    assert later
    assert not any("gyro_clipped" in s.flags for s in later)
    assert "gyro_clipped" in analysis.metrics.excluded_flags
    assert analysis.metrics.n_steps_included == sum(
        1 for s in analysis.steps if not set(s.flags) & set(analysis.metrics.excluded_flags)
    )
