"""The freezing-of-gait bench (bench/fog.py): its statistics, and the issue's leave-one-patient-out targets.

The targets are asserted on the held-out patients only (each fold's model never saw the patient it is scored
on). Targets not met are strict xfails carrying the measured figure: they turn into failures the day they pass.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))

import fog as fog_bench


def test_icc_matches_shrout_and_fleiss_1979() -> None:
    # Shrout & Fleiss (1979), Psychol Bull 86:420, Table 2: 6 targets rated by 4 judges;
    # published ICC(2,1) = 0.29 and ICC(3,1) = 0.71
    ratings = np.array([[9, 2, 5, 8], [6, 1, 3, 2], [8, 4, 6, 8], [7, 1, 2, 6], [10, 5, 6, 9], [6, 2, 4, 7]])
    out = fog_bench.icc(ratings)
    assert out["ICC(2,1)"] == pytest.approx(0.29, abs=0.005)
    assert out["ICC(3,1)"] == pytest.approx(0.71, abs=0.005)


def test_icc_of_perfect_agreement_is_one() -> None:
    x = np.array([1.0, 5.0, 2.0, 9.0])
    assert fog_bench.icc(np.column_stack([x, x]))["ICC(2,1)"] == pytest.approx(1.0)


def test_label_episodes_are_the_labelled_runs() -> None:
    label = np.zeros(100)
    label[10:20] = 1
    label[21:25] = 1
    eps = fog_bench.label_episodes(label, 10.0)
    assert [(e.start_idx, e.end_idx) for e in eps] == [(10, 19), (21, 24)]


def test_boundary_errors_split_the_percent_time_error_into_smear_false_episodes_and_misses() -> None:
    # 10 s at 10 Hz: labelled 1.0–2.0 s and 5.0–6.0 s; detected 0.8–2.2 s (0.4 s of smear) and 7.0–7.5 s (false)
    truth = np.zeros(100, dtype=bool)
    truth[10:20] = truth[50:60] = True
    frozen = np.zeros(100, dtype=bool)
    frozen[8:22] = frozen[70:75] = True
    detected = fog_bench.episodes_from_mask(frozen, 10.0, 0.0, 0.0)
    smear, false, missed, edges = fog_bench.boundary_errors(
        truth, detected, fog_bench.label_episodes(truth.astype(float), 10.0)
    )
    assert (smear, false, missed) == pytest.approx((4.0, 5.0, 10.0))
    assert 100 * (frozen.mean() - truth.mean()) == pytest.approx(smear + false - missed)
    assert edges[0][:4] == pytest.approx((1.0, 2.0, 0.8, 2.2))
    assert edges[0][4]
    assert edges[1] == (5.0, 6.0, None, None, False)


def test_boundary_errors_count_the_episodes_after_minimum_duration_and_merging() -> None:
    # 10 s at 10 Hz, labelled 2.0–4.0 s. Thresholded windows: 1.0–2.5 s and 2.8–3.0 s (merged across the
    # 0.3 s gap into 1.0–3.0 s), 6.0–6.2 s (shorter than the 0.5 s minimum: dropped), 8.0–9.0 s (false)
    truth = np.zeros(100, dtype=bool)
    truth[20:40] = True
    raw = np.zeros(100, dtype=bool)
    raw[10:25] = raw[28:30] = raw[60:62] = raw[80:90] = True
    detected = fog_bench.episodes_from_mask(raw, 10.0, 0.5, 0.5)
    assert [(e.start_idx, e.end_idx) for e in detected] == [(10, 29), (80, 89)]
    smear, false, missed, _ = fog_bench.boundary_errors(
        truth, detected, fog_bench.label_episodes(truth.astype(float), 10.0)
    )
    # smear 1.0–2.0 s, false 8.0–9.0 s, missed 3.0–4.0 s (the merged gap 2.5–2.8 s counts as detected)
    assert (smear, false, missed) == pytest.approx((10.0, 10.0, 10.0))
    detected_pct = 100 * (20 + 10) / 100  # the episodes' samples, not the raw mask's (29 %)
    assert detected_pct - 100 * truth.mean() == pytest.approx(smear + false - missed)


def test_boundary_errors_leave_the_edges_a_detection_shares_between_two_labelled_episodes() -> None:
    # labelled 1.0–2.0 s and 3.0–4.0 s, one detection 0.5–4.5 s across both: the outer edges are theirs, the
    # inner ones belong to neither
    truth = np.zeros(60, dtype=bool)
    truth[10:20] = truth[30:40] = True
    frozen = np.zeros(60, dtype=bool)
    frozen[5:45] = True
    detected = fog_bench.episodes_from_mask(frozen, 10.0, 0.0, 0.0)
    smear, false, missed, edges = fog_bench.boundary_errors(
        truth, detected, fog_bench.label_episodes(truth.astype(float), 10.0)
    )
    assert (smear, false, missed) == pytest.approx((100 * 20 / 60, 0.0, 0.0))
    assert edges[0][2:] == (pytest.approx(0.5), None, True)
    assert edges[1][2:] == (None, pytest.approx(4.5), True)


@pytest.fixture(scope="module")
def bench(shared_data: Path) -> dict[str, Any]:
    pytest.importorskip("sklearn", reason="scikit-learn (a dev extra) trains the folds' models")
    return fog_bench.evaluate()


@pytest.fixture(scope="module")
def lopo(bench: dict[str, Any]) -> dict[str, Any]:
    return bench["model"]


def test_model_beats_the_freeze_index_baseline(bench: dict[str, Any]) -> None:
    res = bench
    assert res["model"]["roc_auc"] > res["freeze_index"]["roc_auc"]
    assert res["model"]["episode_sensitivity"] > res["freeze_index"]["episode_sensitivity"]
    assert (
        res["model"]["false_episodes_per_min_without_freezing"]
        < res["freeze_index"]["false_episodes_per_min_without_freezing"]
    )


def test_window_roc_auc_target(lopo: dict[str, Any]) -> None:
    assert lopo["roc_auc"] >= 0.90


@pytest.mark.xfail(strict=True, reason="measured: worst trial 28.3 pp off (pt5 visit 27.1; mean 4.6 pp)")
def test_percent_time_frozen_within_5_pp_on_every_trial(lopo: dict[str, Any]) -> None:
    assert lopo["pct_time_max_abs_error_pp"] <= 5.0


@pytest.mark.xfail(strict=True, reason="measured: ICC(2,1) 0.84 (target 0.9)")
def test_percent_time_frozen_icc_target(lopo: dict[str, Any]) -> None:
    assert lopo["pct_time_icc"]["ICC(2,1)"] >= 0.9


@pytest.mark.xfail(strict=True, reason="measured: episode sensitivity 61 % (target 90 %)")
def test_episode_sensitivity_target(lopo: dict[str, Any]) -> None:
    assert lopo["episode_sensitivity"] >= 0.90


def test_false_episodes_at_most_one_per_5_minutes_without_freezing(lopo: dict[str, Any]) -> None:
    # pd-fog trials without freezing (held out) and healthy walking (HuGaDB, TRIPOD)
    assert lopo["minutes_without_freezing"] > 15.0
    assert lopo["false_episodes_per_min_without_freezing"] <= 0.2


def test_the_detector_holds_at_least_todays_leave_one_patient_out_figures(lopo: dict[str, Any]) -> None:
    """Floors a little under the figures measured on 2026-12-24 with model fog-hgb1 (AUC 0.908, average
    precision 0.37, episode sensitivity 61 % / precision 67 %, % time mean error 4.6 pp and ICC(2,1) 0.84; the
    rounding-robust fog-hgb2 the same but AUC 0.909), so
    a regression fails here while the strict xfails above wait for the targets."""
    assert lopo["roc_auc"] >= 0.89
    assert lopo["average_precision"] >= 0.33
    assert lopo["episode_sensitivity"] >= 0.55
    assert lopo["episode_precision"] >= 0.6
    assert lopo["pct_time_mean_abs_error_pp"] <= 6.0
    assert lopo["pct_time_icc"]["ICC(2,1)"] >= 0.8


def test_every_trial_without_freezing_is_reported_without_it(lopo: dict[str, Any]) -> None:
    """The held-out trials with no labelled freezing: at most 6 % of any of them reported frozen (today one
    2.2 s false episode in pt5 visit 6 trial 3: 4.5 %; the others 0)."""
    clean = [t for t in lopo["trials"] if t["labelled_episodes"] == 0]
    assert len(clean) == 7
    assert max(t["detected_pct"] for t in clean) <= 6.0
