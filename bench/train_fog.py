"""Train the freezing-of-gait model that ships with GaitLab (``backend/gaitlab/analyses/fog_model.json``).

    .venv/bin/pip install -e '.[dev]'       # scikit-learn (a dev extra): training only; the analysis evaluates in numpy
    .venv/bin/python bench/train_fog.py     # all three pd-fog-apdm patients → the shipped model file
    .venv/bin/python bench/train_fog.py --out /tmp/model.json

The model: scikit-learn's ``LogisticRegression`` (L2, C = 0.01, classes balanced, lbfgs — deterministic, and
the fixed ``random_state`` pins anything that is not) on the standardised window features of
:func:`gaitcore.fog.fog_features`, the label of each window its centre sample's ``freeze_label``. Why logistic
regression: three patients are few, and a linear model on seventeen log-power features generalised to the
held-out patient better than scikit-learn's gradient-boosted trees did when both were tried leave-one-patient-out
(window AUC 0.86 against 0.82–0.85; the trees fit the two training patients' own idiosyncrasies), its weights
ship as a small JSON file, and its evaluation is a dot product — no scikit-learn at analysis time. The probability threshold of an episode is the one that
maximises the window F1 on the training windows. Its performance is judged only leave-one-patient-out
(``bench/fog.py``), never on the patients it was trained on.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from fog_data import Trial, fog_trials, window_labels
from gaitcore.fog import FEATURE_NAMES, FogConfig, FogModel, fog_features

SEED = 20261224
C = 0.01
MODEL_PATH = Path(__file__).resolve().parents[1] / "backend" / "gaitlab" / "analyses" / "fog_model.json"
MODEL_NAME = "fog-lr"


def training_windows(trials: Sequence[Trial], config: FogConfig) -> tuple[np.ndarray, np.ndarray]:
    """All windows' features and 0/1 labels of these trials, stacked."""
    x = np.vstack([fog_features(t.shanks, t.sample_rate_hz, config) for t in trials])
    y = np.concatenate([window_labels(t, config) for t in trials])
    return x, y


def best_f1_threshold(y: np.ndarray, p: np.ndarray) -> float:
    """The probability threshold with the highest window F1 (ties: the lowest), within (0.05, 0.95)."""
    best, best_f1 = 0.5, -1.0
    for thr in np.round(np.arange(0.05, 0.951, 0.01), 2):
        pred = p >= thr
        tp = float(np.sum(pred & (y > 0.5)))
        f1 = 2 * tp / max(float(np.sum(pred)) + float(np.sum(y > 0.5)), 1.0)
        if f1 > best_f1 + 1e-12:
            best, best_f1 = float(thr), f1
    return best


def train(trials: Sequence[Trial], config: FogConfig, version: str) -> FogModel:
    """Fit the logistic model on these trials' windows (seeded) and pick its threshold."""
    from sklearn.linear_model import LogisticRegression
    from sklearn.preprocessing import StandardScaler

    x, y = training_windows(trials, config)
    scaler = StandardScaler().fit(x)
    clf = LogisticRegression(C=C, class_weight="balanced", max_iter=5000, random_state=SEED)
    clf.fit(scaler.transform(x), y)
    model = FogModel(
        version=version,
        feature_names=FEATURE_NAMES,
        mean=np.asarray(scaler.mean_, dtype=np.float64),
        scale=np.asarray(scaler.scale_, dtype=np.float64),
        coef=np.asarray(clf.coef_[0], dtype=np.float64),
        intercept=float(clf.intercept_[0]),
    )
    thr = best_f1_threshold(y, model.probability(x))
    return FogModel(
        model.version, model.feature_names, model.mean, model.scale, model.coef, model.intercept, thr
    )


def model_document(model: FogModel, config: FogConfig, trials: Sequence[Trial]) -> dict[str, object]:
    """The shipped file's content (what :func:`gaitlab.analyses.fog_model.load_fog_model` reads)."""
    return {
        "version": model.version,
        "kind": "logistic_regression",
        "trained_on": sorted({t.patient for t in trials}),
        "trained_by": "bench/train_fog.py",
        "seed": SEED,
        "C": C,
        "window_s": config.window_s,
        "hop_s": config.hop_s,
        "context_s": config.context_s,
        "feature_names": list(model.feature_names),
        "mean": [round(float(v), 10) for v in model.mean],
        "scale": [round(float(v), 10) for v in model.scale],
        "coef": [round(float(v), 10) for v in model.coef],
        "intercept": round(model.intercept, 10),
        "threshold": model.threshold,
    }


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=MODEL_PATH)
    args = parser.parse_args(argv)
    config = FogConfig()
    trials = fog_trials()
    draft = train(trials, config, "draft")
    # the version is named by the weights themselves: retraining to the same numbers keeps it
    body = json.dumps(model_document(draft, config, trials)["coef"]).encode()
    version = f"{MODEL_NAME}1-{hashlib.sha256(body).hexdigest()[:8]}"
    model = train(trials, config, version)
    args.out.write_text(json.dumps(model_document(model, config, trials), indent=1) + "\n")
    print(f"wrote {args.out} ({version}, threshold {model.threshold:.2f}, {len(trials)} trials)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
