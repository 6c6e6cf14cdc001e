"""Freezing-of-gait detection, leave-one-patient-out over ``../shared/data/pd-fog-apdm`` (shanks only).

    .venv/bin/python bench/fog.py                       # the table
    .venv/bin/python bench/fog.py --json bench/out/fog.json

For each patient (pt5, pt6, pt7) the model is trained on the two others (``bench/train_fog.py``'s recipe,
threshold included) and scored on the held-out one; the figures pool the three held-out folds. Nothing is ever
scored on a patient its model saw. The baseline, Moore 2008's freeze index (:func:`gaitcore.fog.freeze_index_score`),
gets its threshold the same way (the best window F1 on the training patients) and the same episode rules.

Reported per detector:
- per-window ROC AUC and average precision (scikit-learn), the window's label its centre sample's;
- episode sensitivity (a labelled episode is found when detected episodes cover at least half of it) and
  precision (a detected episode is right when it overlaps a labelled one);
- % time frozen per trial (detected episodes vs labels): the worst absolute error and ICC(2,1) (two-way random,
  absolute agreement, single rater; :func:`icc`);
- false episodes per minute of walking without freezing: the pd-fog trials without any frozen label (held
  out as above) and healthy walking (HuGaDB, TRIPOD treadmill), for which the shipped model — trained on the
  three patients, none of whom is in those recordings — and the baseline's all-patient threshold are used;
- with ``--edges``, where each trial's % time error comes from (:func:`boundary_errors`): frozen samples of
  true detections outside the labels (smear at the edges, or walking bridged between labelled episodes),
  detections touching no label, labelled samples not detected; and each labelled episode's detected start and
  end against its labelled ones.
Targets (issue 21): AUC ≥ 0.90; % time within 5 pp on every trial and ICC ≥ 0.9; episode sensitivity ≥ 90 %
at ≤ 1 false episode per 5 minutes (0.2 per minute) of walking without freezing.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from fog_data import Trial, fog_trials, healthy_walks, window_labels
from gaitcore.fog import (
    Episode,
    FogConfig,
    FogModel,
    episodes_from_mask,
    fog_features,
    freeze_index_score,
    quiet_mask,
    window_to_samples,
)
from train_fog import train

PATIENTS = ("pt5", "pt6", "pt7")


def icc(ratings: np.ndarray) -> dict[str, float]:
    """Shrout & Fleiss (1979) intraclass correlations of an (n targets, k raters) table.

    ``ICC(2,1)``: two-way random effects, absolute agreement, single rater; ``ICC(3,1)``: two-way mixed,
    consistency, single rater.
    """
    x = np.asarray(ratings, dtype=np.float64)
    n, k = x.shape
    grand = x.mean()
    ss_rows = k * float(np.sum((x.mean(axis=1) - grand) ** 2))
    ss_cols = n * float(np.sum((x.mean(axis=0) - grand) ** 2))
    ss_err = float(np.sum((x - grand) ** 2)) - ss_rows - ss_cols
    bms = ss_rows / (n - 1)
    jms = ss_cols / (k - 1)
    ems = ss_err / ((n - 1) * (k - 1))
    return {
        "ICC(2,1)": (bms - ems) / (bms + (k - 1) * ems + k * (jms - ems) / n),
        "ICC(3,1)": (bms - ems) / (bms + (k - 1) * ems),
    }


def label_episodes(label: np.ndarray, rate_hz: float) -> tuple[Episode, ...]:
    """The labelled episodes: every run of frozen samples, as labelled."""
    return episodes_from_mask(label >= 0.5, rate_hz, 0.0, 0.0)


@dataclass
class TrialScore:
    name: str
    patient: str
    duration_s: float
    labelled_pct: float
    detected_pct: float
    labelled_episodes: int
    found_episodes: int
    detected_episodes: int
    true_detections: int
    smear_pp: float
    """% of the trial: frozen samples of detections that overlap a labelled episode, outside the labels."""
    false_episode_pp: float
    """% of the trial: samples of detections that overlap no labelled episode."""
    missed_pp: float
    """% of the trial: labelled samples not detected (detected − labelled % = smear + false − missed)."""
    edges_s: list[tuple[float, float, float | None, float | None, bool]]
    """Per labelled episode: its start and end, the start of the first and the end of the last detection
    overlapping it, s (None: that detection reaches into the previous / next labelled episode, or none overlaps),
    and whether any detection overlaps it."""


def boundary_errors(
    truth: np.ndarray, detected: Sequence[Episode], labelled: Sequence[Episode]
) -> tuple[float, float, float, list[tuple[float, float, float | None, float | None, bool]]]:
    """(smear, false-episode, missed % of the trial, per-episode edges) of a trial's detected episodes
    against its labelled samples ``truth`` (n,) bool and episodes ``labelled`` (fields of :class:`TrialScore`).

    The frozen samples are those of the ``detected`` episodes (after the detector's minimum duration and
    merging, not the raw thresholded windows), so detected − labelled % of the trial = smear + false − missed
    holds exactly.
    """
    n = truth.shape[0]
    frozen = np.zeros(n, dtype=bool)
    touching = np.zeros(n, dtype=bool)
    for e in detected:
        frozen[e.start_idx : e.end_idx + 1] = True
        if truth[e.start_idx : e.end_idx + 1].any():
            touching[e.start_idx : e.end_idx + 1] = True
    edges: list[tuple[float, float, float | None, float | None, bool]] = []
    for k, e in enumerate(labelled):
        over = [d for d in detected if d.start_idx <= e.end_idx and d.end_idx >= e.start_idx]
        # an edge is the episode's own only when its detection does not reach the previous / next labelled one
        start = over[0].start_s if over and (k == 0 or over[0].start_idx > labelled[k - 1].end_idx) else None
        last = k == len(labelled) - 1
        end = over[-1].end_s if over and (last or over[-1].end_idx < labelled[k + 1].start_idx) else None
        edges.append((e.start_s, e.end_s, start, end, bool(over)))
    return (
        100.0 * float(np.mean(touching & ~truth)),
        100.0 * float(np.mean(frozen & ~touching)),
        100.0 * float(np.mean(truth & ~frozen)),
        edges,
    )


@dataclass
class Detector:
    """Window scores of a trial, and the threshold above which a window is frozen."""

    name: str
    scores: Callable[[Trial], np.ndarray]
    threshold: float


def _frozen_mask(det: Detector, trial: Trial, config: FogConfig) -> tuple[np.ndarray, tuple[Episode, ...]]:
    n = trial.left[0].shape[0]
    per_sample = window_to_samples(det.scores(trial), n, trial.sample_rate_hz, config)
    # quiet standing is never freezing, as in gaitcore.fog.detect_freezing (the baseline's score gets the
    # value of a window far below any threshold there)
    per_sample[quiet_mask(trial.shanks, trial.sample_rate_hz, config)] = -np.inf
    episodes = episodes_from_mask(
        per_sample >= det.threshold, trial.sample_rate_hz, config.min_duration_s, config.merge_gap_s
    )
    frozen = np.zeros(n, dtype=bool)
    for e in episodes:
        frozen[e.start_idx : e.end_idx + 1] = True
    return frozen, episodes


def score_trial(det: Detector, trial: Trial, config: FogConfig) -> TrialScore:
    frozen, detected = _frozen_mask(det, trial, config)
    label = trial.label if trial.label is not None else np.zeros(frozen.shape[0])
    truth = label_episodes(label, trial.sample_rate_hz)
    truth_mask = label >= 0.5
    found = sum(frozen[e.start_idx : e.end_idx + 1].mean() >= 0.5 for e in truth)
    true_det = sum(bool(truth_mask[e.start_idx : e.end_idx + 1].any()) for e in detected)
    smear, false, missed, edges = boundary_errors(truth_mask, detected, truth)
    return TrialScore(
        trial.name,
        trial.patient,
        trial.duration_s,
        100.0 * float(truth_mask.mean()),
        100.0 * float(frozen.mean()),
        len(truth),
        int(found),
        len(detected),
        int(true_det),
        smear,
        false,
        missed,
        edges,
    )


def model_detector(model: FogModel, config: FogConfig) -> Detector:
    return Detector(
        "model " + model.version,
        lambda t: model.probability(fog_features(t.shanks, t.sample_rate_hz, config)),
        model.threshold,
    )


def baseline_detector(train_trials: Sequence[Trial], config: FogConfig) -> Detector:
    def scores(t: Trial) -> np.ndarray:
        return freeze_index_score(t.shanks, t.sample_rate_hz, config)

    y = np.concatenate([window_labels(t, config) for t in train_trials])
    s = np.concatenate([scores(t) for t in train_trials])
    # the F1-best threshold over the training windows' range of scores (the score is a log ratio)
    grid = np.quantile(s, np.linspace(0.05, 0.99, 95))
    f1 = []
    for thr in grid:
        pred = s >= thr
        f1.append(2 * float(np.sum(pred & (y > 0.5))) / max(float(pred.sum() + (y > 0.5).sum()), 1.0))
    return Detector("freeze index (Moore 2008)", scores, float(grid[int(np.argmax(f1))]))


def _summary(name: str, windows: list[tuple[np.ndarray, np.ndarray]], trials: list[TrialScore],
             healthy: list[TrialScore]) -> dict[str, object]:  # fmt: skip
    from sklearn.metrics import average_precision_score, roc_auc_score

    y = np.concatenate([w[0] for w in windows])
    s = np.concatenate([w[1] for w in windows])
    per_patient_auc = {}
    for p in PATIENTS:
        yp = np.concatenate([w[0] for w, t in zip(windows, trials, strict=True) if t.patient == p])
        sp = np.concatenate([w[1] for w, t in zip(windows, trials, strict=True) if t.patient == p])
        per_patient_auc[p] = float(roc_auc_score(yp, sp)) if 0 < yp.sum() < yp.size else None
    labelled = sum(t.labelled_episodes for t in trials)
    found = sum(t.found_episodes for t in trials)
    detected = sum(t.detected_episodes for t in trials)
    true_det = sum(t.true_detections for t in trials)
    pct = np.array([[t.labelled_pct, t.detected_pct] for t in trials])
    clean = [t for t in trials if t.labelled_episodes == 0] + healthy
    clean_min = sum(t.duration_s for t in clean) / 60.0
    false_clean = sum(t.detected_episodes for t in clean)
    healthy_min = sum(t.duration_s for t in healthy) / 60.0
    return {
        "detector": name,
        "roc_auc": float(roc_auc_score(y, s)),
        "roc_auc_per_patient": per_patient_auc,
        "average_precision": float(average_precision_score(y, s)),
        "frozen_window_share": float(y.mean()),
        "episode_sensitivity": found / labelled if labelled else None,
        "episode_precision": true_det / detected if detected else None,
        "labelled_episodes": labelled,
        "pct_time_max_abs_error_pp": float(np.max(np.abs(pct[:, 1] - pct[:, 0]))),
        "pct_time_mean_abs_error_pp": float(np.mean(np.abs(pct[:, 1] - pct[:, 0]))),
        "pct_time_icc": icc(pct),
        "false_episodes_per_min_without_freezing": false_clean / clean_min if clean_min else None,
        "minutes_without_freezing": clean_min,
        "false_episodes_per_min_healthy": (sum(t.detected_episodes for t in healthy) / healthy_min)
        if healthy_min
        else None,
        "trials": [asdict(t) for t in trials],
        "healthy": [asdict(t) for t in healthy],
    }


def evaluate(config: FogConfig | None = None) -> dict[str, dict[str, object]]:
    """Leave-one-patient-out figures of the model and of the freeze-index baseline."""
    config = config or FogConfig()
    trials = fog_trials()
    healthy = healthy_walks()
    out: dict[str, dict[str, object]] = {}
    folds: dict[str, tuple[Detector, Detector]] = {}
    for p in PATIENTS:
        train_set = [t for t in trials if t.patient != p]
        folds[p] = (
            model_detector(train(train_set, config, f"lopo-{p}"), config),
            baseline_detector(train_set, config),
        )
    full = (model_detector(train(trials, config, "all"), config), baseline_detector(trials, config))
    for which in (0, 1):
        windows: list[tuple[np.ndarray, np.ndarray]] = []
        scores: list[TrialScore] = []
        for t in trials:
            det = folds[t.patient][which]
            windows.append((window_labels(t, config), det.scores(t)))
            scores.append(score_trial(det, t, config))
        healthy_scores = [score_trial(full[which], t, config) for t in healthy]
        key = "model" if which == 0 else "freeze_index"
        out[key] = _summary(full[which].name if which else "boosted trees", windows, scores, healthy_scores)
    return out


def _fmt(v: object) -> str:
    if v is None:
        return "—"
    if isinstance(v, float):
        return f"{v:.3f}"
    return str(v)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="freezing of gait, leave-one-patient-out")
    parser.add_argument("--json", type=Path)
    parser.add_argument(
        "--edges",
        action="store_true",
        help="per trial: where the %% time error comes from, and the episodes' edges",
    )
    args = parser.parse_args(argv)
    res = evaluate()
    rows = [
        ("ROC AUC (pooled held-out windows)", "roc_auc"),
        ("average precision", "average_precision"),
        ("episode sensitivity", "episode_sensitivity"),
        ("episode precision", "episode_precision"),
        ("% time: worst |error|, pp", "pct_time_max_abs_error_pp"),
        ("% time: mean |error|, pp", "pct_time_mean_abs_error_pp"),
        ("false episodes / min without freezing", "false_episodes_per_min_without_freezing"),
        ("false episodes / min, healthy walking", "false_episodes_per_min_healthy"),
    ]
    print(f"{'leave-one-patient-out (shanks only)':42s} {'model':>10s} {'freeze idx':>10s}")
    for label, key in rows:
        print(f"{label:42s} {_fmt(res['model'][key]):>10s} {_fmt(res['freeze_index'][key]):>10s}")
    for k in ("ICC(2,1)", "ICC(3,1)"):
        m = res["model"]["pct_time_icc"][k]  # type: ignore[index]
        b = res["freeze_index"]["pct_time_icc"][k]  # type: ignore[index]
        print(f"{'% time ' + k:42s} {_fmt(m):>10s} {_fmt(b):>10s}")
    for p in PATIENTS:
        m = res["model"]["roc_auc_per_patient"][p]  # type: ignore[index]
        b = res["freeze_index"]["roc_auc_per_patient"][p]  # type: ignore[index]
        print(f"{'ROC AUC ' + p:42s} {_fmt(m):>10s} {_fmt(b):>10s}")
    print(f"minutes without freezing: {res['model']['minutes_without_freezing']:.1f}")
    print("\nper trial (model): labelled % / detected %, episodes found / labelled, detections")
    for t in res["model"]["trials"]:  # type: ignore[attr-defined]
        print(f"  {t['name']:40s} {t['labelled_pct']:5.1f} / {t['detected_pct']:5.1f}  "
              f"{t['found_episodes']}/{t['labelled_episodes']}  {t['detected_episodes']}")  # fmt: skip
    for t in res["model"]["healthy"]:  # type: ignore[attr-defined]
        print(f"  {t['name']:40s} {t['duration_s'] / 60:4.1f} min, {t['detected_episodes']} false episodes")
    if args.edges:
        print("\nper trial (model): labelled / detected %: + smear + false episodes − missed (pp); per labelled "
              "episode: start–end s, detected start (offset) – end (offset), s, + = later")  # fmt: skip
        for t in res["model"]["trials"]:  # type: ignore[attr-defined]
            if not t["labelled_episodes"] and not t["detected_episodes"]:
                continue
            print(f"  {t['name']:40s} {t['labelled_pct']:5.1f} / {t['detected_pct']:5.1f}: +{t['smear_pp']:.1f} "
                  f"+{t['false_episode_pp']:.1f} −{t['missed_pp']:.1f}")  # fmt: skip
            for a, b, c, d, overlapped in t["edges_s"]:
                start = "joined" if c is None else f"{c:6.1f} ({c - a:+5.1f})"
                end = "joined" if d is None else f"{d:6.1f} ({d - b:+5.1f})"
                print(f"      {a:6.1f}–{b:6.1f}  " + (f"{start} – {end}" if overlapped else "no detection"))
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(res, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
