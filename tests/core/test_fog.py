"""Freezing-of-gait detector (gaitcore.fog): analytic signals with known band powers, the episode rules."""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from gaitcore.errors import ConfigurationError, SignalError
from gaitcore.fog import (
    FEATURE_DECIMALS,
    FEATURE_NAMES,
    FogConfig,
    FogModel,
    FogTrees,
    band_powers,
    detect_freezing,
    episodes_from_mask,
    fog_features,
    freeze_index_score,
    window_centres_s,
)
from gaitcore.pipeline import AnalysisConfig, SensorInput, SessionAnalysis, analyze_session
from gaitcore.simulate import simulate

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
from accuracy import lengths_of

RATE_HZ = 128.0
G = 9.81


def _leg(
    duration_s: float, burst: tuple[float, float] | None, phase: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """A shank walking at 1 stride/s (vertical acceleration at 1 and 2 Hz, sagittal swing at 1 Hz), with a 5 Hz
    trembling burst in place of the walking over ``burst`` (s), sensor long axis along x."""
    t = np.arange(round(duration_s * RATE_HZ)) / RATE_HZ
    walk_acc = 3.0 * np.sin(2 * np.pi * 1.0 * t + phase) + 2.0 * np.sin(2 * np.pi * 2.0 * t + phase)
    walk_gyr = 3.0 * np.sin(2 * np.pi * 1.0 * t + phase)
    tremor_acc = 1.5 * np.sin(2 * np.pi * 5.0 * t)
    tremor_gyr = 0.4 * np.sin(2 * np.pi * 5.0 * t)
    frozen = np.zeros(t.shape, dtype=bool) if burst is None else (t >= burst[0]) & (t < burst[1])
    acc = np.zeros((t.size, 3))
    gyr = np.zeros((t.size, 3))
    acc[:, 0] = G + np.where(frozen, tremor_acc, walk_acc)
    acc[:, 1] = 0.3
    gyr[:, 2] = np.where(frozen, tremor_gyr, walk_gyr)
    gyr[:, 0] = 0.05 * np.sin(2 * np.pi * 0.7 * t)
    return acc, gyr


def test_band_power_of_a_sine_is_half_its_squared_amplitude() -> None:
    t = np.arange(round(20 * RATE_HZ)) / RATE_HZ
    x = 2.0 * np.sin(2 * np.pi * 5.0 * t) + 1.0 * np.sin(2 * np.pi * 1.5 * t) + 7.0
    p = band_powers(x, RATE_HZ, ((0.5, 3.0), (3.0, 8.0)), FogConfig())
    # (m/s²)²: A²/2 for each sine in its band; the offset (DC) is in neither
    assert p[:, 0] == pytest.approx(0.5, rel=0.03)
    assert p[:, 1] == pytest.approx(2.0, rel=0.03)


@pytest.mark.parametrize("n", [1, 2, 7, 40])
@pytest.mark.parametrize("width", [1, 2, 3, 8, 40, 41, 100])
def test_the_moving_mean_is_the_mean_of_the_samples_in_its_window(n: int, width: int) -> None:
    """Against the definition: the centred window [i − width//2, i + width − width//2) cut to the recording."""
    from gaitcore.fog import _moving_mean

    x = np.random.default_rng(n * 100 + width).normal(size=(n, 2))
    expected = np.array(
        [x[max(i - width // 2, 0) : min(i + width - width // 2, n)].mean(axis=0) for i in range(n)]
    )
    np.testing.assert_allclose(_moving_mean(x, width), expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(_moving_mean(x[:, 0], width), expected[:, 0], rtol=0, atol=1e-12)


def test_a_5_hz_trembling_burst_in_walking_gives_a_high_freeze_index_there() -> None:
    burst = (20.0, 30.0)
    shanks = [_leg(50.0, burst), _leg(50.0, burst, phase=math.pi)]
    config = FogConfig()
    fi = freeze_index_score(shanks, RATE_HZ, config)
    centres = window_centres_s(shanks[0][0].shape[0], RATE_HZ, config)
    inside = (centres >= burst[0] + config.window_s / 2) & (centres <= burst[1] - config.window_s / 2)
    outside = (centres <= burst[0] - config.window_s / 2) | (centres >= burst[1] + config.window_s / 2)
    # Moore's index is P(3–8 Hz) / P(0.5–3 Hz): ≫ 1 in the tremor, ≪ 1 in the walking
    assert np.exp(fi[inside]).min() > 10.0
    assert np.exp(fi[outside]).max() < 0.1


def _fi_only_model(threshold: float = 0.5) -> FogModel:
    """A model that is the freeze index alone: p = logistic(2 · log FI) (p = 0.5 at FI = 1)."""
    k = len(FEATURE_NAMES)
    coef = np.zeros(k)
    coef[FEATURE_NAMES.index("log_fi_acc_mean")] = 2.0
    return FogModel("test-fi", FEATURE_NAMES, np.zeros(k), np.ones(k), coef, 0.0, threshold)


def test_detect_freezing_finds_the_burst_as_one_episode() -> None:
    burst = (20.0, 30.0)
    sensors = {"left_shank": _leg(50.0, burst), "right_shank": _leg(50.0, burst, phase=math.pi)}
    result = detect_freezing(sensors, RATE_HZ, _fi_only_model())
    assert len(result.episodes) == 1
    ep = result.episodes[0]
    # the 4 s windows blur the edges by up to half a window
    assert ep.start_s == pytest.approx(burst[0], abs=2.0)
    assert ep.end_s == pytest.approx(burst[1], abs=2.0)
    assert result.percent_time_frozen == pytest.approx(100 * 10 / 50, abs=100 * 4 / 50)
    assert result.probability.shape == (sensors["left_shank"][0].shape[0],)
    assert result.probability[round(25 * RATE_HZ)] > 0.9
    assert result.probability[round(5 * RATE_HZ)] < 0.1


def test_a_recording_shorter_than_one_window_has_nothing_to_judge() -> None:
    # 3 s: less than the 4 s window and its context — no episode, no error (the features need a window)
    sensors = {"left_shank": _leg(3.0, None), "right_shank": _leg(3.0, None, phase=math.pi)}
    result = detect_freezing(sensors, RATE_HZ, _constant_model(+20.0))
    assert result.episodes == ()
    assert not result.frozen.any()
    assert result.probability.shape == (sensors["left_shank"][0].shape[0],)


def test_walking_without_a_burst_has_no_episode() -> None:
    sensors = {"left_shank": _leg(60.0, None), "right_shank": _leg(60.0, None, phase=math.pi)}
    result = detect_freezing(sensors, RATE_HZ, _fi_only_model())
    assert result.episodes == ()
    assert result.percent_time_frozen == 0.0
    assert result.mean_duration_s is None
    assert result.longest_duration_s is None


def _mask(rate_hz: float, n: int, runs_s: list[tuple[float, float]]) -> np.ndarray:
    t = np.arange(n) / rate_hz
    m = np.zeros(n, dtype=bool)
    for a, b in runs_s:
        m |= (t >= a) & (t < b)
    return m


def test_episodes_merge_runs_closer_than_the_gap_and_drop_short_ones() -> None:
    rate = 100.0
    # runs of 1.0 s and 0.5 s separated by 0.5 s, and a lone 0.5 s run far away
    m = _mask(rate, 1000, [(1.0, 2.0), (2.5, 3.0), (6.0, 6.5)])
    merged = episodes_from_mask(m, rate, min_duration_s=1.0, merge_gap_s=1.0)
    assert [(e.start_s, e.end_s) for e in merged] == [(1.0, 3.0)]
    assert merged[0].duration_s == pytest.approx(2.0)
    assert (merged[0].start_idx, merged[0].end_idx) == (100, 299)
    # a gap of 0.5 s is not merged at 0.25 s: the 0.5 s runs are then too short
    apart = episodes_from_mask(m, rate, min_duration_s=1.0, merge_gap_s=0.25)
    assert [(e.start_s, e.end_s) for e in apart] == [(1.0, 2.0)]
    # without a minimum duration every run is an episode
    every = episodes_from_mask(m, rate, min_duration_s=0.0, merge_gap_s=0.25)
    assert [(e.start_s, e.end_s) for e in every] == [(1.0, 2.0), (2.5, 3.0), (6.0, 6.5)]


def test_episodes_at_the_edges_of_the_recording() -> None:
    rate = 10.0
    m = _mask(rate, 100, [(0.0, 1.5), (8.0, 10.0)])
    eps = episodes_from_mask(m, rate, min_duration_s=1.0, merge_gap_s=0.5)
    assert [(e.start_idx, e.end_idx) for e in eps] == [(0, 14), (80, 99)]
    assert episodes_from_mask(np.zeros(50, dtype=bool), rate, 1.0, 0.5) == ()
    assert len(episodes_from_mask(np.ones(50, dtype=bool), rate, 1.0, 0.5)) == 1


def test_bad_inputs_are_refused_with_a_named_reason() -> None:
    with pytest.raises(ConfigurationError, match="merge_gap_s"):
        FogConfig(merge_gap_s=-1.0)
    with pytest.raises(ConfigurationError, match="features"):
        FogModel("x", ("a",), np.zeros(1), np.ones(1), np.zeros(1), 0.0)
    sensors = {"left_shank": _leg(20.0, None)}
    with pytest.raises(ConfigurationError, match="right_shank"):
        detect_freezing(sensors, RATE_HZ, _fi_only_model())
    slow = {"left_shank": _leg(20.0, None), "right_shank": _leg(20.0, None)}
    with pytest.raises(SignalError, match="sample rate"):
        detect_freezing(slow, 12.0, _fi_only_model())


def test_the_gyro_spectrum_features_find_the_stride_and_the_tremor_frequency() -> None:
    """Walking at 1 stride/s (the angular rate a 1 Hz sine), a 5 Hz tremor over 20–30 s: the dominant frequency
    of the rate is 1 Hz in walking and 5 Hz in the tremor; a single spectral line has a low entropy."""
    shanks = [_leg(50.0, (20.0, 30.0)), _leg(50.0, (20.0, 30.0), phase=math.pi)]
    config = FogConfig()
    x = fog_features(shanks, RATE_HZ, config)
    c = window_centres_s(shanks[0][0].shape[0], RATE_HZ, config)
    peak = x[:, FEATURE_NAMES.index("gyr_peak_hz_mean")]
    entropy = x[:, FEATURE_NAMES.index("gyr_entropy_mean")]
    walking = (c > 4.0) & (c < 16.0)
    tremor = (c > 23.0) & (c < 27.0)
    # the 4 s windows at 25.6 Hz resolve 0.25 Hz
    assert np.all(np.abs(peak[walking] - 1.0) <= 0.25)
    assert np.all(np.abs(peak[tremor] - 5.0) <= 0.25)
    assert np.all(entropy[walking] < 0.5)
    # against the recording's own walking, the tremor's freeze index is up at every scale
    for name in ("log_fi_acc_1s_rel_mean", "log_fi_gyr_2s_rel_mean", "log_fi_gyr_4s_rel_mean"):
        rel = x[:, FEATURE_NAMES.index(name)]
        assert np.min(rel[tremor]) > np.max(rel[walking]) + 2.0, name


def _stump_trees() -> FogTrees:
    """Two trees: feature 0 ≤ 1 → −2 else +3; feature 1 ≤ 0 → (feature 2 ≤ 5 → 0.5 else 1.5) else −1."""
    return FogTrees(
        feature=np.array([[0, -1, -1, -1, -1], [1, 2, -1, -1, -1]]),
        threshold=np.array([[1.0, 0, 0, 0, 0], [0.0, 5.0, 0, 0, 0]]),
        left=np.array([[1, 0, 0, 0, 0], [1, 3, 0, 0, 0]]),
        right=np.array([[2, 0, 0, 0, 0], [2, 4, 0, 0, 0]]),
        value=np.array([[0, -2.0, 3.0, 0, 0], [0, 0, -1.0, 0.5, 1.5]]),
    )


def test_trees_follow_their_splits_and_add_to_the_logistic_part() -> None:
    trees = _stump_trees()
    k = len(FEATURE_NAMES)
    x = np.zeros((4, k))
    x[:, 0] = [0.5, 1.0, 1.5, 2.0]  # 1.0 is on the threshold: it goes left
    x[:, 1] = [-1.0, 0.0, 0.5, -1.0]
    x[:, 2] = [5.0, 9.0, 0.0, 6.0]
    expected = np.array([-2.0 + 0.5, -2.0 + 1.5, 3.0 - 1.0, 3.0 + 1.5])
    np.testing.assert_allclose(trees.raw(x), expected, atol=1e-12)
    coef = np.zeros(k)
    coef[3] = 2.0
    x[:, 3] = 0.25
    model = FogModel("t", FEATURE_NAMES, np.zeros(k), np.ones(k), coef, -0.5, 0.5, trees)
    z = expected + 2.0 * 0.25 - 0.5
    np.testing.assert_allclose(model.probability(x), 1.0 / (1.0 + np.exp(-z)), atol=1e-12)


def test_deeper_trees_give_each_window_the_leaf_its_own_path_reaches() -> None:
    """Random trees of depth 4 (padded to one width) against walking each window down its tree one node at a
    time; NaN goes right (``x <= threshold`` is false), a value on the threshold left."""
    rng = np.random.default_rng(5)
    k = len(FEATURE_NAMES)
    n_trees, width = 6, 40
    feature = np.full((n_trees, width), -1)
    left = np.zeros((n_trees, width), dtype=np.int64)
    right = np.zeros((n_trees, width), dtype=np.int64)
    threshold = np.zeros((n_trees, width))
    value = rng.normal(size=(n_trees, width))
    for t in range(n_trees):
        size, frontier = 1, [(0, 0)]  # (node, depth), children numbered after their parent
        while frontier:
            j, depth = frontier.pop(0)
            if depth < 4 and rng.random() < 0.8:
                feature[t, j], threshold[t, j] = rng.integers(k), rng.normal()
                left[t, j], right[t, j] = size, size + 1
                frontier += [(size, depth + 1), (size + 1, depth + 1)]
                size += 2
    trees = FogTrees(feature, threshold, left, right, value)
    x = rng.normal(size=(300, k))
    x[::7, int(feature[0, 0])] = np.nan
    x[1, int(feature[0, 0])] = threshold[0, 0]
    expected = np.zeros(x.shape[0])
    for w in range(x.shape[0]):
        for t in range(n_trees):
            j = 0
            while feature[t, j] >= 0:
                j = left[t, j] if x[w, feature[t, j]] <= threshold[t, j] else right[t, j]
            expected[w] += value[t, j]
    np.testing.assert_allclose(trees.raw(x), expected, rtol=0, atol=1e-12)


def test_malformed_trees_are_refused() -> None:
    good = _stump_trees()
    backwards = good.left.copy()
    backwards[1, 1] = 0  # a child before its parent: a cycle
    with pytest.raises(ConfigurationError, match="child"):
        FogTrees(good.feature, good.threshold, backwards, good.right, good.value)
    with pytest.raises(ConfigurationError, match="shape"):
        FogTrees(good.feature[:, :3], good.threshold, good.left, good.right, good.value)
    k = len(FEATURE_NAMES)
    far = good.feature.copy()
    far[0, 0] = k  # a feature the model does not have
    trees = FogTrees(far, good.threshold, good.left, good.right, good.value)
    with pytest.raises(ConfigurationError, match="feature"):
        FogModel("t", FEATURE_NAMES, np.zeros(k), np.ones(k), np.zeros(k), 0.0, 0.5, trees)


def _model_doc(trees: FogTrees) -> dict[str, Any]:
    """The model file's JSON for ``trees`` (two trees, every node stored)."""
    keys = ("feature", "threshold", "left", "right", "value")
    return {
        "version": "t1",
        "format": 2,
        "feature_decimals": FEATURE_DECIMALS,
        "feature_names": list(FEATURE_NAMES),
        "intercept": 0.25,
        "threshold": 0.5,
        "window_s": 4.0,
        "hop_s": 0.5,
        "context_s": 4.0,
        "trees": [{k: getattr(trees, k)[i].tolist() for k in keys} for i in range(2)],
    }


def test_the_model_file_format_carries_trees() -> None:
    from gaitlab.analyses.fog_model import load_fog_model, model_from_dict

    doc = _model_doc(_stump_trees())
    doc["trees"][0] = {k: v[:3] for k, v in doc["trees"][0].items()}  # ragged: its three nodes only
    model, _ = model_from_dict(doc)
    x = np.zeros((2, len(FEATURE_NAMES)))
    x[:, 0] = [0.0, 2.0]
    x[:, 1] = [1.0, 1.0]
    z = np.array([-2.0 - 1.0, 3.0 - 1.0]) + 0.25
    np.testing.assert_allclose(model.probability(x), 1.0 / (1.0 + np.exp(-z)), atol=1e-12)
    shipped, _ = load_fog_model()
    assert shipped.trees is not None
    assert shipped.version.startswith("fog-hgb2-")


def test_the_model_id_names_the_format_and_changes_with_the_features_rounding() -> None:
    """The shipped id is the hash of the shipped numbers and of the rounding their splits were placed for:
    another ``feature_decimals`` is another model, never the same id."""
    from importlib import resources

    from train_fog import model_id

    doc = json.loads(resources.files("gaitlab.analyses").joinpath("fog_model.json").read_text())
    assert doc["version"] == model_id(doc)
    assert doc["version"].startswith(f"fog-hgb{doc['format']}-")
    assert model_id({**doc, "feature_decimals": doc["feature_decimals"] + 1}) != doc["version"]


# ------------------------------------------------------------------------------------ in the pipeline


def _constant_model(intercept: float) -> FogModel:
    """A model whose probability is the same everywhere: logistic(intercept)."""
    k = len(FEATURE_NAMES)
    return FogModel(f"const{intercept:+.0f}", FEATURE_NAMES, np.zeros(k), np.ones(k), np.zeros(k), intercept)


@pytest.fixture(scope="module")
def walk() -> Any:
    from gaitcore.simulate import small_suite

    scenario = next(sc for sc in small_suite() if sc.kind == "normal")
    return simulate(scenario, seed=7)


def _analyze(rec: Any, model: FogModel | None) -> SessionAnalysis:
    inputs = {loc: SensorInput(s.acc_mps2, s.gyr_radps, s.clipped) for loc, s in rec.sensors.items()}
    return analyze_session(
        rec.time_s, rec.sample_rate_hz, inputs, lengths_of(rec), AnalysisConfig(fog_model=model)
    )


def test_steps_inside_an_episode_are_flagged_and_stay_in_the_means(walk: Any) -> None:
    # frozen everywhere the detector judges: all but the quiet standing at both ends and the half window
    # beside it
    frozen = _analyze(walk, _constant_model(+20.0))
    plain = _analyze(walk, None)
    fr = frozen.freezing
    assert fr is not None
    assert len(fr.episodes) == 1
    assert 5.0 < fr.percent_time_frozen < 95.0
    inside = [bool(fr.frozen[s.heel_strike_idx]) for s in frozen.steps]
    assert 0 < sum(inside) < len(inside)
    assert ["freezing" in s.flags for s in frozen.steps] == inside
    n_freezing = frozen.metrics.n_steps_by_flag["freezing"]
    assert n_freezing == sum(inside)
    # informational until the detector holds on held-out patients: the flagged steps stay in the means
    assert "freezing" not in frozen.metrics.excluded_flags
    assert frozen.metrics.n_steps_included == plain.metrics.n_steps_included
    assert frozen.algorithm_version.endswith("+const+20")


def test_no_episode_leaves_the_steps_as_they_were(walk: Any) -> None:
    plain = _analyze(walk, None)
    never = _analyze(walk, _constant_model(-20.0))
    assert plain.freezing is None
    assert "+" not in plain.algorithm_version
    assert never.freezing is not None
    assert never.freezing.episodes == ()
    assert [s.flags for s in never.steps] == [s.flags for s in plain.steps]
    assert never.metrics.step_length_m == plain.metrics.step_length_m


def test_the_shipped_model_finds_no_freezing_in_simulated_normal_walking(walk: Any) -> None:
    from gaitlab.analyses.fog_model import load_fog_model

    model, config = load_fog_model()
    sensors = {
        loc: (walk.sensors[loc].acc_mps2, walk.sensors[loc].gyr_radps)
        for loc in ("left_shank", "right_shank")
    }
    result = detect_freezing(sensors, walk.sample_rate_hz, model, config)
    assert result.episodes == ()


def test_a_config_with_a_model_stays_comparable_and_hashable() -> None:
    model = _constant_model(0.0)
    config = AnalysisConfig(fog_model=model)
    assert config == AnalysisConfig(fog_model=model)
    assert config != AnalysisConfig()
    assert hash(config) == hash(AnalysisConfig(fog_model=model))


def _trembling_walk() -> tuple[Any, dict[str, SensorInput]]:
    """A 40 m simulated walk whose legs stop and tremble at 5 Hz for 6 s (15–21 s) halfway."""
    from gaitcore.simulate import GaitScenario

    rec = simulate(GaitScenario(name="walk", walk_distance_m=40.0, turns_deg=()), seed=3)
    t = rec.time_s
    burst = (t >= 15.0) & (t < 21.0)
    i0 = int(np.flatnonzero(burst)[0])
    rng = np.random.default_rng(0)
    tremor = np.sin(2 * np.pi * 5.0 * t[burst])[:, None]
    inputs = {}
    for loc, s in rec.sensors.items():
        acc, gyr = s.acc_mps2.copy(), s.gyr_radps.copy()
        # the leg stays where it stopped, trembling along the segment and about the knee axis
        acc[burst] = (
            acc[i0] + 1.5 * tremor * np.array([0.3, 1.0, 0.2]) + rng.normal(0, 0.05, (burst.sum(), 3))
        )
        gyr[burst] = 0.5 * tremor * np.array([0.1, 0.1, 1.0]) + rng.normal(0, 0.01, (burst.sum(), 3))
        inputs[loc] = SensorInput(acc, gyr, s.clipped)
    return rec, inputs


def test_the_shipped_model_finds_trembling_in_place_inside_a_walk_and_flags_its_steps() -> None:
    from gaitlab.analyses.fog_model import with_fog_model

    rec, inputs = _trembling_walk()
    t = rec.time_s
    analysis = analyze_session(
        t, rec.sample_rate_hz, inputs, lengths_of(rec), with_fog_model(AnalysisConfig())
    )
    assert analysis.freezing is not None
    (episode,) = analysis.freezing.episodes
    # the 4 s windows blur the edges by up to about a second and a half
    assert 13.5 <= episode.start_s <= 16.0
    assert 20.0 <= episode.end_s <= 22.5
    for step in analysis.steps:
        if 15.0 <= step.heel_strike_s <= 21.0:
            assert "freezing" in step.flags, step
        if step.heel_strike_s < 13.0 or step.heel_strike_s > 23.0:
            assert "freezing" not in step.flags, step
    assert analysis.metrics.n_steps_by_flag["freezing"] >= 2


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda d: d.update(trees=[]), "non-empty list"),
        (lambda d: d.update(trees=None), "non-empty list"),
        (lambda d: d["trees"][0].pop("value"), "tree 0: expected an object"),
        (lambda d: d["trees"][1]["threshold"].pop(), "tree 1: .* differ in length"),
        (lambda d: d["trees"][0]["feature"].__setitem__(0, 2.7), "tree 0: 'feature' must hold integers"),
        (lambda d: d["trees"][0]["feature"].__setitem__(0, None), "tree 0: 'feature' must hold integers"),
        (lambda d: d.update(coef=[0.0] * len(FEATURE_NAMES)), "come together"),
        # rounded otherwise than the analysis rounds, or not at all (fog-hgb1's file), or another format
        (lambda d: d.pop("feature_decimals"), "'feature_decimals' is missing"),
        (lambda d: d.update(feature_decimals=FEATURE_DECIMALS + 1), "'feature_decimals' is 7"),
        (lambda d: d.update(feature_decimals=float(FEATURE_DECIMALS)), "'feature_decimals' is 6.0"),
        (lambda d: d.update(feature_decimals=None), "'feature_decimals' is None"),
        (lambda d: d.pop("format"), "'format' is missing"),
        (lambda d: d.update(format=1), "'format' is 1"),
        (lambda d: d.update(format="2"), "'format' is '2'"),
    ],
)
def test_a_malformed_model_file_is_refused_naming_what_is_wrong(
    change: Callable[[dict[str, Any]], object], message: str
) -> None:
    """A broken model file must fail loudly with the tree and key, never be read with padded or truncated
    nodes (a shorter threshold list, a fractional feature index) that would silently change every result."""
    from gaitlab.analyses.fog_model import model_from_dict

    doc = _model_doc(_stump_trees())
    model_from_dict(json.loads(json.dumps(doc)))  # the well-formed file reads
    change(doc)
    with pytest.raises(ConfigurationError, match=message):
        model_from_dict(doc)


# ------------------------------------------------------------------------ robustness to float rounding


def _rounding_changes(
    shanks: list[tuple[np.ndarray, np.ndarray]], rate_hz: float, seed: int
) -> tuple[float, float]:
    """(largest |Δ probability|, |Δ % time frozen| in pp) of the shipped detector when every raw sample is
    multiplied by (1 + 1e-12·N(0, 1)): more than another CPU, numpy build or BLAS changes (an einsum in the
    decimation: ≤ 4e-13 relative), far less than any sensor resolves (a 16-bit sensor's step: 1.5e-5 of its
    range)."""
    from gaitlab.analyses.fog_model import load_fog_model

    model, config = load_fog_model()
    rng = np.random.default_rng(seed)
    moved = [
        (
            acc * (1.0 + 1e-12 * rng.standard_normal(acc.shape)),
            gyr * (1.0 + 1e-12 * rng.standard_normal(gyr.shape)),
        )
        for acc, gyr in shanks
    ]
    a, b = (
        detect_freezing({"left_shank": legs[0], "right_shank": legs[1]}, rate_hz, model, config)
        for legs in (shanks, moved)
    )
    return float(np.max(np.abs(a.probability - b.probability))), abs(
        a.percent_time_frozen - b.percent_time_frozen
    )


def test_rounding_noise_in_the_inputs_leaves_the_detector_on_a_simulated_freezing_walk() -> None:
    """The trembling walk above: probabilities within 0.01 and % time frozen within 0.1 pp under a 1e-12
    relative perturbation of the raw samples, for several draws of it."""
    rec, inputs = _trembling_walk()
    shanks = [(inputs[s].acc_mps2, inputs[s].gyr_radps) for s in ("left_shank", "right_shank")]
    for seed in range(4):
        dp, dpct = _rounding_changes(shanks, rec.sample_rate_hz, seed)
        assert dp <= 0.01, (seed, dp)
        assert dpct <= 0.1, (seed, dpct)


def test_rounding_noise_in_the_inputs_leaves_the_detector_on_the_pd_fog_trials(shared_data: Path) -> None:
    """Every pd-fog-apdm trial (the shipped model's training patients: their windows defined its splits, the
    hardest case) and healthy walk: probabilities within 0.01 and % time frozen within 0.1 pp under a 1e-12
    relative perturbation of the raw samples."""
    import fog_data

    worst = []
    for k, trial in enumerate([*fog_data.fog_trials(), *fog_data.healthy_walks()]):
        dp, dpct = _rounding_changes(trial.shanks, trial.sample_rate_hz, 100 + k)
        if dp > 0.01 or dpct > 0.1:
            worst.append((trial.name, round(dp, 3), round(dpct, 2)))
    assert worst == []


def test_the_features_come_rounded_to_their_decimals() -> None:
    """What the model sees (in training and in the analysis, both through ``fog_features``) is on the
    ``FEATURE_DECIMALS`` grid."""
    left, right = _leg(40.0, (15.0, 25.0)), _leg(40.0, (15.0, 25.0), phase=np.pi)
    x = fog_features([left, right], RATE_HZ)
    assert np.all(np.isfinite(x))
    assert np.array_equal(x, np.round(x, FEATURE_DECIMALS))
    assert np.unique(x[:, FEATURE_NAMES.index("log_fi_acc_mean")]).size > 10  # not a constant column


_ON_SPLIT_FEATURES = (
    "log_fi_acc_mean",
    "log_fi_gyr_mean",
    "log_power_acc_mean",
    "log_power_gyr_mean",
    "legs_gyr_corr",
    "log_fi_acc_rel_mean",
    "ctx_log_fi_gyr_mean",
    "gyr_entropy_mean",
)


def test_a_split_on_a_windows_own_feature_value_survives_rounding_noise() -> None:
    """The case that broke ``fog-hgb1``: a tree split exactly on a window's own feature value (scikit-learn
    puts its splits on training values). Stumps ``feature ≤ that value → 0, else 1`` on 8 features at 8
    windows of the trembling walk; under a 1e-12 relative perturbation of the raw samples no window may
    change side (each crossing would move its log-odds by 1). Without the features' rounding every draw
    crosses some of them."""
    rec, inputs = _trembling_walk()
    shanks = [(inputs[s].acc_mps2, inputs[s].gyr_radps) for s in ("left_shank", "right_shank")]
    x = fog_features(shanks, rec.sample_rate_hz)
    windows = np.linspace(2, x.shape[0] - 3, len(_ON_SPLIT_FEATURES)).astype(int)
    features = [FEATURE_NAMES.index(name) for name in _ON_SPLIT_FEATURES]
    n = len(features)
    trees = FogTrees(
        feature=np.array([[f, -1, -1] for f in features]),
        threshold=np.array([[x[w, f], 0.0, 0.0] for w, f in zip(windows, features, strict=True)]),
        left=np.tile([1, 0, 0], (n, 1)),
        right=np.tile([2, 0, 0], (n, 1)),
        value=np.tile([0.0, 0.0, 1.0], (n, 1)),
    )
    before = trees.raw(x)
    for seed in range(4):
        rng = np.random.default_rng(seed)
        moved = [
            (
                a * (1.0 + 1e-12 * rng.standard_normal(a.shape)),
                g * (1.0 + 1e-12 * rng.standard_normal(g.shape)),
            )
            for a, g in shanks
        ]
        after = trees.raw(fog_features(moved, rec.sample_rate_hz))
        assert np.array_equal(after, before), (seed, np.flatnonzero(after != before))


# ------------------------------------------------------------------- splits between the training values


def test_splits_move_halfway_between_the_training_values_keeping_every_windows_side() -> None:
    """``between_training_values`` on a hand-made training set: a split on a training value (as scikit-learn
    places them) and one between two values both move to the midpoint of their neighbours; every training
    window stays on its side, at least ``MIN_MARGIN`` from the split; leaves are untouched."""
    from train_fog import MIN_MARGIN, between_training_values

    x = np.array([[0.1, -3.0], [0.2, -1.0], [0.2, 2.0], [0.5, 2.0], [0.9, 4.5]])
    feature = np.array([[0, 1, -1], [1, -1, -1]])
    threshold = np.array([[0.2, 2.0, 7.0], [0.3, 0.0, 0.0]])  # on values (one a tie of two windows), between
    out = between_training_values(feature, threshold, x)
    np.testing.assert_allclose(out, [[0.35, 3.25, 7.0], [0.5, 0.0, 0.0]], rtol=0, atol=1e-15)
    for t, j in zip(*np.nonzero(feature >= 0), strict=True):
        column = x[:, feature[t, j]]
        assert np.array_equal(column <= out[t, j], column <= threshold[t, j]), (t, j)
        assert np.min(np.abs(column - out[t, j])) >= MIN_MARGIN


@pytest.mark.parametrize(
    ("split", "values", "message"),
    [
        (0.05, [0.1, 0.2], "outside"),  # below every training value: all go right
        (0.2, [0.1, 0.2], "outside"),  # on the largest: all go left
        (0.7, [0.1, 0.2], "outside"),
        (0.1, [0.1, 0.1 + 1e-7], "less than"),  # neighbours closer than twice the margin
        (-0.12549803921568636, [-0.12549803921568636, -0.12549803921568625], "less than"),  # the twins
    ],
)
def test_a_split_that_cannot_be_moved_off_the_training_values_is_refused(
    split: float, values: list[float], message: str
) -> None:
    from train_fog import between_training_values

    x = np.array(values)[:, None]
    with pytest.raises(RuntimeError, match=message):
        between_training_values(np.array([[0, -1, -1]]), np.array([[split, 0.0, 0.0]]), x)
