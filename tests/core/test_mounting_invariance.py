"""The same walk, the sensors strapped on differently: the gait events and step lengths must not change.

A clinic straps a sensor upside down, on the other face of the leg or turned on its strap. The analysis
finds each sensor's sagittal plane and sign from the signals (``gaitcore.calibration``), so the events of a
rotated sensor must be the events of the original one. The oracle is the un-rotated analysis of the same
simulated walk, itself checked against the simulator's truth here (heel strikes within ±40 ms), so an
analysis that is invariant but wrong fails too.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from gaitcore.pipeline import AnalysisConfig, SensorInput, SessionAnalysis, analyze_session
from gaitcore.simulate import SimulatedRecording, simulate, small_suite

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
from accuracy import lengths_of

SCENARIOS = {sc.kind: sc for sc in small_suite()}

# Rotations applied to a sensor's own axes: turned on its strap, upside down, moved to the other face of
# the leg (180° about the limb's long axis: the sensor's frame is arbitrary, so every half turn about one of
# its axes is one of these for some mounting), and one arbitrary turn.
MOUNTINGS = {
    "half turn about x": Rotation.from_euler("x", 180, degrees=True),
    "half turn about y": Rotation.from_euler("y", 180, degrees=True),
    "half turn about z": Rotation.from_euler("z", 180, degrees=True),
    "arbitrary": Rotation.from_euler("zyx", [37, -121, 64], degrees=True),
}
HS_TOLERANCE_S = 0.040
SAME_EVENT_S = 0.021  # one sample at 50 Hz, plus rounding
SAME_LENGTH_M = 0.01


def _analyse(rec: SimulatedRecording, turn: Rotation | None, sensors: int) -> SessionAnalysis:
    inputs = {}
    for loc, s in rec.sensors.items():
        acc, gyr = s.acc_mps2, s.gyr_radps
        if turn is not None:
            # The sensor's frame is turned by ``turn`` on the limb: a vector v in the old axes reads turn⁻¹ v.
            acc, gyr = turn.inv().apply(acc), turn.inv().apply(gyr)
        inputs[loc] = SensorInput(np.ascontiguousarray(acc), np.ascontiguousarray(gyr), s.clipped)
    return analyze_session(
        rec.time_s,
        rec.sample_rate_hz,
        inputs,
        lengths_of(rec),
        AnalysisConfig(method="best", sensors=sensors),
    )


def _nearest_s(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """For each time of ``a``, the distance to the nearest time of ``b``, s."""
    if b.size == 0:
        return np.full(a.shape, np.inf)
    return np.min(np.abs(a[:, None] - b[None, :]), axis=1)


@pytest.fixture(scope="module", params=["normal", "backward"])
def walk(request: pytest.FixtureRequest) -> tuple[SimulatedRecording, SessionAnalysis]:
    """A forward walk at 100 Hz and a backward walk at 50 Hz, analysed as strapped by the simulator."""
    rec = simulate(SCENARIOS[request.param], seed=11)
    reference = _analyse(rec, None, 4)
    for side in ("left", "right"):
        found = _nearest_s(np.asarray(rec.heel_strikes_s[side]), reference.heel_strikes_s[side])
        assert np.mean(found <= HS_TOLERANCE_S) >= 0.9, f"{side}: the un-rotated analysis misses the truth"
    return rec, reference


@pytest.mark.parametrize("mounting", list(MOUNTINGS))
def test_a_rotated_sensor_gives_the_same_events_and_steps(
    walk: tuple[SimulatedRecording, SessionAnalysis], mounting: str
) -> None:
    rec, reference = walk
    turned = _analyse(rec, MOUNTINGS[mounting], 4)
    for side in ("left", "right"):
        ref_hs, new_hs = reference.heel_strikes_s[side], turned.heel_strikes_s[side]
        assert new_hs.size == ref_hs.size, f"{side}: {new_hs.size} heel strikes, {ref_hs.size} before"
        assert np.max(_nearest_s(ref_hs, new_hs)) <= SAME_EVENT_S, f"{side} heel strikes moved"
        ref_to = reference.time_s[reference.shank_events[side].toe_off_idx]
        new_to = turned.time_s[turned.shank_events[side].toe_off_idx]
        assert np.max(_nearest_s(ref_to, new_to)) <= SAME_EVENT_S, f"{side} toe-offs moved"
    assert len(turned.steps) == len(reference.steps)
    for a, b in zip(reference.steps, turned.steps, strict=True):
        assert a.side == b.side
        assert abs(a.length_m - b.length_m) <= SAME_LENGTH_M, f"step at {a.heel_strike_s:.2f} s changed"
        assert set(a.flags) == set(b.flags)


def test_only_the_turned_shank_and_its_mirror_image_differ_in_sign() -> None:
    """Turning one shank upside down must not swap the sides or the walking direction."""
    rec = simulate(SCENARIOS["normal"], seed=12)
    reference = _analyse(rec, None, 2)
    inputs = {}
    for loc, s in rec.sensors.items():
        acc, gyr = s.acc_mps2, s.gyr_radps
        if loc == "left_shank":
            flip = MOUNTINGS["half turn about y"].inv()
            acc, gyr = flip.apply(acc), flip.apply(gyr)
        inputs[loc] = SensorInput(np.ascontiguousarray(acc), np.ascontiguousarray(gyr), s.clipped)
    turned = analyze_session(
        rec.time_s, rec.sample_rate_hz, inputs, lengths_of(rec), AnalysisConfig(method="best", sensors=2)
    )
    assert [s.side for s in turned.steps] == [s.side for s in reference.steps]
    assert not any("backward" in s.flags for s in turned.steps)
    lengths = np.array([s.length_m for s in turned.steps])
    assert np.all(np.abs(lengths - np.array([s.length_m for s in reference.steps])) <= SAME_LENGTH_M)
