"""The shank clock check (gaitcore.sync): an analytic oracle, simulate-then-estimate with a known clock offset,
and the analysis it changes (no per-side split without a common clock; each foot's strides kept)."""

from __future__ import annotations

import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from gaitcore.errors import ConfigurationError, SignalError
from gaitcore.pipeline import AnalysisConfig, SensorInput, analyze_session
from gaitcore.simulate import GaitScenario, SimulatedRecording, simulate
from gaitcore.sync import ClockCheckConfig, check_shank_clocks

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
from accuracy import lengths_of


def _events(
    cycles: int, cycle_s: float, ds_s: float, right_lag_s: float
) -> tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """Symmetric walking: left heel strike at k·T, right toe-off ds later, right heel strike at T/2, left
    toe-off ds after it; the right sensor's clock ``right_lag_s`` behind."""
    k = np.arange(cycles) * cycle_s + 1.0
    hs_l, to_r = k, k + ds_s + right_lag_s
    hs_r, to_l = k + cycle_s / 2 + right_lag_s, k + cycle_s / 2 + ds_s
    return (hs_l, hs_r), (to_l, to_r)


@pytest.mark.parametrize("lag_s", [-0.17, -0.05, 0.0, 0.03, 0.15])
def test_the_lag_is_half_the_difference_of_the_double_supports(lag_s: float) -> None:
    hs, to = _events(20, 1.1, 0.11, lag_s)
    check = check_shank_clocks(hs, to)
    assert check.cycles >= 19
    assert check.right_lag_s == pytest.approx(lag_s, abs=1e-6)
    assert check.double_support_after_left_s == pytest.approx(0.11 + lag_s, abs=1e-6)
    assert check.double_support_after_right_s == pytest.approx(0.11 - lag_s, abs=1e-6)
    assert check.disagree is (abs(lag_s) > 0.08)
    assert check.suspicious is (not check.disagree and abs(lag_s) > 0.04)
    # a toe-off detector biased early by 60 ms shifts both double supports alike: the same lag and verdict
    biased = check_shank_clocks(hs, (to[0] - 0.06, to[1] - 0.06))
    assert biased.right_lag_s == pytest.approx(lag_s, abs=1e-6)
    assert biased.disagree is check.disagree


def test_few_cycles_give_no_verdict_and_bad_input_is_refused() -> None:
    hs, to = _events(4, 1.1, 0.11, 0.2)
    check = check_shank_clocks(hs, to)
    assert check.disagree is None
    assert check.right_lag_s == pytest.approx(0.2, abs=1e-6)  # still estimated, not judged
    empty = check_shank_clocks((np.zeros(0), np.zeros(0)), (np.zeros(0), np.zeros(0)))
    assert empty.cycles == 0
    assert empty.disagree is None
    assert math.isnan(empty.right_lag_s)
    with pytest.raises(SignalError, match="right toe-offs: times must be sorted"):
        check_shank_clocks(hs, (to[0], to[1][::-1]))
    with pytest.raises(SignalError, match="left heel strikes: expected a 1-D array"):
        check_shank_clocks((np.zeros((2, 2)), hs[1]), to)


def test_a_standing_pause_is_not_a_double_support() -> None:
    hs, to = _events(12, 1.1, 0.11, 0.0)
    # a 3 s pause after the sixth cycle: the intervals across it are not double supports of walking
    shift = np.where(np.arange(12) >= 6, 3.0, 0.0)
    hs2 = (hs[0] + shift, hs[1] + shift)
    to2 = (to[0] + shift, to[1] + shift)
    check = check_shank_clocks(hs2, to2, ClockCheckConfig(max_double_support_s=0.6))
    assert check.right_lag_s == pytest.approx(0.0, abs=1e-6)
    assert check.disagree is False


def _shift_right(rec: SimulatedRecording, lag_s: float) -> dict[str, SensorInput]:
    """The right leg's sensors on a clock ``lag_s`` behind: each sample shows what happened lag_s earlier."""
    k = round(lag_s * rec.sample_rate_hz)
    out = {}
    for loc, s in rec.sensors.items():
        acc, gyr = s.acc_mps2, s.gyr_radps
        if loc.startswith("right"):
            acc = np.concatenate((np.repeat(acc[:1], k, axis=0), acc[:-k]))
            gyr = np.concatenate((np.repeat(gyr[:1], k, axis=0), gyr[:-k]))
        out[loc] = SensorInput(acc, gyr, s.clipped)
    return out


@pytest.fixture(scope="module")
def walk() -> SimulatedRecording:
    return simulate(GaitScenario(name="sync", walk_distance_m=25.0), seed=5)


def test_a_simulated_walk_on_one_clock_is_consistent(walk: SimulatedRecording) -> None:
    inputs = {loc: SensorInput(s.acc_mps2, s.gyr_radps, s.clipped) for loc, s in walk.sensors.items()}
    analysis = analyze_session(
        walk.time_s, walk.sample_rate_hz, inputs, lengths_of(walk), AnalysisConfig(sensors=2)
    )
    assert analysis.clock_check is not None
    assert analysis.clock_check.disagree is False
    assert abs(analysis.clock_check.right_lag_s) < 0.02
    assert not any("clock" in w for w in analysis.warnings)
    assert math.isfinite(analysis.metrics.step_length_m.left.mean)


def test_a_right_clock_150_ms_late_is_found_and_warned_about(walk: SimulatedRecording) -> None:
    lag_s = 0.15
    analysis = analyze_session(
        walk.time_s,
        walk.sample_rate_hz,
        _shift_right(walk, lag_s),
        lengths_of(walk),
        AnalysisConfig(sensors=2),
    )
    check = analysis.clock_check
    assert check is not None
    assert check.disagree is True
    assert check.right_lag_s == pytest.approx(lag_s, abs=0.03)
    assert any("very probably do not share a clock" in w for w in analysis.warnings)
    # the signals alone do not flag the steps (a strongly asymmetric gait looks alike): only a warning
    assert not any("unsynchronised" in s.flags for s in analysis.steps)


@pytest.mark.parametrize("sensors", [2, 4])
def test_without_a_common_clock_the_split_is_not_reported(walk: SimulatedRecording, sensors: int) -> None:
    analysis = analyze_session(
        walk.time_s,
        walk.sample_rate_hz,
        _shift_right(walk, 0.15),
        lengths_of(walk),
        AnalysisConfig(sensors=sensors, shank_clocks="separate"),
    )
    assert any("without a common clock" in w for w in analysis.warnings)
    assert all("unsynchronised" in s.flags for s in analysis.steps)
    from gaitlab.analyses.document import analysis_document

    doc = analysis_document(analysis)
    assert doc["metrics"]["clocks"]["verdict"] == "separate"
    # steps whose split is unknown never make a left/right swap either
    assert doc["metrics"]["side_consistency"]["swapped"] is False
    m = analysis.metrics
    # never a per-side step or a left/right comparison that the data cannot give
    assert m.step_length_m.left.n == 0
    assert m.step_length_m.right.n == 0
    assert math.isnan(m.step_length_symmetry_index_pct)
    assert math.isnan(m.double_support_pct.both.mean)
    assert m.step_time_s.left.n == 0
    assert m.step_time_s.right.n == 0
    assert math.isnan(m.step_time_symmetry_index_pct)
    # no step length or step time per step: both would span the two clocks (the chart, the table, the CSV)
    assert all(s["length_m"] is None and s["duration_s"] is None for s in doc["steps"])
    truth_stride_m = 2 * float(np.median(walk.steps.length_m))
    truth_step_s = walk.steps.duration_s[np.isfinite(walk.steps.duration_s)]
    if sensors == 2:
        # each foot's strides are its own sensor's: still right, per foot; the overall step is half of them
        for side in (m.stride_length_m.left, m.stride_length_m.right):
            assert side.n > 10
            assert side.mean == pytest.approx(truth_stride_m, rel=0.05)
        assert m.step_length_m.both.mean == pytest.approx(truth_stride_m / 2, rel=0.05)
        # the overall step time is half of each foot's stride time: the 150 ms lag cancels in the pair (each
        # step alone would alternate ±150 ms around it, an SD above 0.15 s)
        assert m.step_time_s.both.mean == pytest.approx(float(np.mean(truth_step_s)), abs=0.01)
        assert m.step_time_s.both.sd < float(np.std(truth_step_s, ddof=1)) + 0.02
        # each foot's stride is in the step table, within 5 % of the truth
        strides = [s["stride_m"] for s in doc["steps"] if "bout_start" not in s["flags"]]
        assert float(np.median(strides)) == pytest.approx(truth_stride_m, rel=0.05)
    else:
        assert m.n_steps_included == 0  # the geometry reads both legs at one instant: nothing to trust


def test_separate_clocks_said_by_the_recording_flag_the_steps_even_when_they_look_consistent(
    walk: SimulatedRecording,
) -> None:
    inputs = {loc: SensorInput(s.acc_mps2, s.gyr_radps, s.clipped) for loc, s in walk.sensors.items()}
    config = AnalysisConfig(sensors=2, shank_clocks="separate")
    analysis = analyze_session(walk.time_s, walk.sample_rate_hz, inputs, lengths_of(walk), config)
    assert any("without a common clock" in w for w in analysis.warnings)
    assert analysis.metrics.step_length_m.left.n == 0
    assert analysis.metrics.stride_length_m.left.n > 10
    shared = AnalysisConfig(sensors=2, shank_clocks="shared")
    trusted = analyze_session(
        walk.time_s, walk.sample_rate_hz, _shift_right(walk, 0.15), lengths_of(walk), shared
    )
    assert trusted.clock_check is None
    assert not any("unsynchronised" in s.flags for s in trusted.steps)
    with pytest.raises(ConfigurationError, match="shank_clocks"):
        AnalysisConfig(shank_clocks="maybe")  # type: ignore[arg-type]


@pytest.mark.shared_data
def test_the_treadmill_shanks_without_a_common_clock_give_strides_and_no_split(shared_data: Path) -> None:
    """TRIPOD's Physilog shanks (their README: no common clock; the walkway puts them ≈ 150 ms apart)."""
    from gaitlab.analyses.runner import BodySize, analyze_recording
    from gaitlab.importers import load_recording

    imu = shared_data / "tripod-treadmill" / "Sub_FZ" / "PWS" / "IMU"
    recording = load_recording([imu / "LS.csv.gz", imu / "RS.csv.gz"])
    # the check on its own, without the recording's word for it: the signals show it (a warning)
    checked = analyze_recording(
        replace(recording, shared_clock=True), BodySize(height_m=1.725), AnalysisConfig(sensors=2)
    )
    check = checked.clock_check
    assert check is not None
    assert check.disagree is True
    assert 0.10 < check.right_lag_s < 0.22  # the walkway's contacts give 0.15 s
    assert any("very probably do not share a clock" in w for w in checked.warnings)
    # as imported (Physilog: one clock per file), the split is not reported, each foot's strides are
    said = analyze_recording(recording, BodySize(height_m=1.725), AnalysisConfig(sensors=2))
    # said once: the analysis' sentence (what is reported and what not) replaces the importer's
    assert sum("clock" in w for w in said.warnings) == 1
    assert any("without a common clock" in w for w in said.warnings)
    m = said.metrics
    assert m.step_length_m.left.n == 0
    assert m.step_length_m.right.n == 0
    # each foot's stride against the walkway's means (125.7 / 125.9 cm): within 6 % today
    for side in (m.stride_length_m.left, m.stride_length_m.right):
        assert side.n > 100
        assert side.mean == pytest.approx(1.258, rel=0.06)


@pytest.mark.shared_data
def test_synchronised_real_recordings_are_not_called_unsynchronised(shared_data: Path) -> None:
    from gaitlab.analyses.runner import BodySize, analyze_recording
    from gaitlab.importers import load_recording

    files = sorted((shared_data / "pd-fog-apdm").glob("*.csv.gz")) + sorted(
        (shared_data / "hugadb").glob("*.txt")
    )
    assert len(files) >= 20
    for f in files:
        analysis = analyze_recording(load_recording([f]), BodySize(height_m=1.7), AnalysisConfig(sensors=2))
        check = analysis.clock_check
        assert check is not None
        assert check.disagree is False, (f.name, check)
        assert abs(check.right_lag_s) < 0.04, (f.name, check)  # measured: at most 27 ms
