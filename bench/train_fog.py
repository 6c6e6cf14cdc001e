"""Train the freezing-of-gait model that ships with GaitLab (``backend/gaitlab/analyses/fog_model.json``).

    .venv/bin/pip install -e '.[dev]'       # scikit-learn (a dev extra): training only; the analysis evaluates in numpy
    .venv/bin/python bench/train_fog.py     # all three pd-fog-apdm patients → the shipped model file
    .venv/bin/python bench/train_fog.py --out /tmp/model.json

The model: scikit-learn's ``LogisticRegression`` (L2, C = 0.01, classes balanced) on the first 17 features of
:func:`gaitcore.fog.fog_features` (the previous, logistic-only model's) and ``HistGradientBoostingClassifier``
(150 trees of depth ≤ 3, learning rate 0.05, ≥ 40 windows a leaf, L2 1.0, classes balanced by sample weights,
no early stopping) on all of them, their log-odds averaged with equal weights; fixed ``random_state``. The
label of each window is its centre sample's ``freeze_label``. The trees are exported into the model file and
evaluated with numpy (:class:`gaitcore.fog.FogTrees`; the export is checked against scikit-learn's own
probabilities here), so the analysis imports no machine-learning library. Why both: the trees read the
spectral-shape and multi-scale features the linear model could not use (held out, trees on all features
0.919 AUC against the logistic model's 0.846 on the same features), and the logistic half extrapolates where
trees cannot — a steady trembling lies outside every labelled window's feature range, and trees alone called
its middle walking. Robust to float rounding: the features come rounded to 1e-6 of their units
(``gaitcore.fog.FEATURE_DECIMALS``), and each exported split is moved halfway between the training values either
side of it (:func:`between_training_values`; scikit-learn's weighted bins put it on a training window's own
value), so no training window lies within 1e-7 of a split and a 1e-12 change of the inputs changes nothing.
The file records that rounding (``feature_decimals``) and its format (``format``, the generation in the id:
:data:`gaitlab.analyses.fog_model.MODEL_FORMAT`); both enter the id's hash, and the loader refuses a file whose
values differ from the code's.
Six simulated walks without freezing (``fog_data.simulated_walks``) join every training
set as windows labelled 0: the patients alone taught the model that the first steps after standing look like
freezing in the simulator's clean walking.

The probability threshold is fixed, 0.5, not fitted: with the classes balanced by weight it is where a window
is as likely frozen as not. (Choosing it by leave-one-patient-out inside the training patients was tried: with
two training patients each inner model sees one patient, and the chosen thresholds scattered from 0.075 to 0.6
between folds; see ``bench/README.md``.) Performance is judged only leave-one-patient-out (``bench/fog.py``),
never on the patients a model was trained on.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from collections.abc import Sequence
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from fog_data import Trial, fog_trials, simulated_walks, window_labels
from gaitcore.fog import FEATURE_DECIMALS, FEATURE_NAMES, FogConfig, FogModel, FogTrees, fog_features
from gaitlab.analyses.fog_model import MODEL_FORMAT

SEED = 20261224
HGB_PARAMS: dict[str, Any] = {
    "max_depth": 3,
    "learning_rate": 0.05,
    "max_iter": 150,
    "min_samples_leaf": 40,
    "l2_regularization": 1.0,
    "early_stopping": False,
}
MODEL_PATH = Path(__file__).resolve().parents[1] / "backend" / "gaitlab" / "analyses" / "fog_model.json"
MODEL_NAME = "fog-hgb"
C = 0.01  # the logistic part's inverse L2 strength (the previous, logistic-only model's)
N_LINEAR = 17  # the logistic part reads the previous model's features, FEATURE_NAMES[:17]
LINEAR_WEIGHT = 0.5  # equal weights of the two log-odds
THRESHOLD = 0.5  # the classes are balanced by weight: 0.5 is where frozen and not frozen are equally likely


def training_windows(trials: Sequence[Trial], config: FogConfig) -> tuple[np.ndarray, np.ndarray]:
    """All windows' features and 0/1 labels of these trials, stacked."""
    x = np.vstack([fog_features(t.shanks, t.sample_rate_hz, config) for t in trials])
    y = np.concatenate([window_labels(t, config) for t in trials])
    return x, y


def fit_trees(x: np.ndarray, y: np.ndarray) -> tuple[FogTrees, float, Any]:
    """Fit the boosted trees (seeded) and export them: (trees, baseline log-odds, the fitted classifier)."""
    from sklearn.ensemble import HistGradientBoostingClassifier

    positive = float(np.sum(y > 0.5))
    weight = np.where(y > 0.5, (y.size - positive) / max(positive, 1.0), 1.0)
    clf = HistGradientBoostingClassifier(random_state=SEED, **HGB_PARAMS).fit(x, y, sample_weight=weight)
    # scikit-learn has no public export of these trees; its predictor nodes are read, their splits moved off
    # the training values (between_training_values: the same leaves for every training window), and the
    # export is checked
    nodes = [predictors[0].nodes for predictors in clf._predictors]
    width = max(len(n) for n in nodes)
    arrays = {k: np.zeros((len(nodes), width)) for k in ("feature", "threshold", "left", "right", "value")}
    arrays["feature"][:] = -1
    for t, n in enumerate(nodes):
        m = len(n)
        leaf = n["is_leaf"].astype(bool)
        if np.any(n["is_categorical"][~leaf]):
            raise RuntimeError("categorical splits are not exported")
        arrays["feature"][t, :m] = np.where(leaf, -1, n["feature_idx"])
        arrays["threshold"][t, :m] = np.where(leaf, 0.0, n["num_threshold"])
        arrays["left"][t, :m] = np.where(leaf, 0, n["left"])
        arrays["right"][t, :m] = np.where(leaf, 0, n["right"])
        arrays["value"][t, :m] = np.where(leaf, n["value"], 0.0)
    trees = FogTrees(
        feature=arrays["feature"].astype(np.int64),
        threshold=between_training_values(arrays["feature"].astype(np.int64), arrays["threshold"], x),
        left=arrays["left"].astype(np.int64),
        right=arrays["right"].astype(np.int64),
        value=arrays["value"],
    )
    baseline = float(np.ravel(clf._baseline_prediction)[0])
    z = trees.raw(x) + baseline
    mine = 0.5 * (1.0 + np.tanh(0.5 * z))
    theirs = clf.predict_proba(x)[:, 1]
    if not np.allclose(mine, theirs, atol=1e-9, rtol=0):
        raise RuntimeError(f"tree export disagrees with scikit-learn by {np.max(np.abs(mine - theirs)):.2e}")
    return trees, baseline, clf


MIN_MARGIN = 1e-7  # every training window at least this far from every split (features on a 1e-6 grid)


def between_training_values(feature: np.ndarray, threshold: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The splits moved halfway between the training values either side of them, ``threshold`` (n_trees,
    n_nodes) → the same shape.

    With sample weights, scikit-learn bins a feature at weighted percentiles of the training values, and those
    are training values themselves: the window that set a split sits exactly on it (``≤`` goes left), and a
    rounding difference of 1e-16 sends it right (223 of the 241 splits of ``fog-hgb1-2bd8a17f``). Halfway
    between the neighbouring training values (``gaitcore.fog.FEATURE_DECIMALS`` apart at least) every
    training window goes where it went in training, with a margin; raises if any margin is under
    ``MIN_MARGIN``.
    """
    out = threshold.copy()
    columns = [np.unique(x[:, k]) for k in range(x.shape[1])]
    margin = np.inf
    for t, j in zip(*np.nonzero(feature >= 0), strict=True):
        values = columns[feature[t, j]]
        i = int(np.searchsorted(values, threshold[t, j], side="right"))  # values[i - 1] ≤ split < values[i]
        if i == 0 or i == values.shape[0]:
            raise RuntimeError(f"tree {t} node {j}: a split outside its feature's training values")
        lo, hi = float(values[i - 1]), float(values[i])
        out[t, j] = 0.5 * (lo + hi)
        margin = min(margin, out[t, j] - lo, hi - out[t, j])
    if not margin >= MIN_MARGIN:
        raise RuntimeError(f"a split lies {margin:.1e} from a training value (less than {MIN_MARGIN:.0e})")
    return out


def fit_linear(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """The logistic part on the first ``N_LINEAR`` features: (mean, scale, coef, intercept) over all features
    (the others get coefficient 0)."""
    from sklearn.linear_model import LogisticRegression
    from sklearn.preprocessing import StandardScaler

    k = x.shape[1]
    scaler = StandardScaler().fit(x[:, :N_LINEAR])
    clf = LogisticRegression(C=C, class_weight="balanced", max_iter=5000, random_state=SEED)
    clf.fit(scaler.transform(x[:, :N_LINEAR]), y)
    mean, scale, coef = np.zeros(k), np.ones(k), np.zeros(k)
    mean[:N_LINEAR], scale[:N_LINEAR], coef[:N_LINEAR] = scaler.mean_, scaler.scale_, clf.coef_[0]
    return mean, scale, coef, float(clf.intercept_[0])


def _scaled(trees: FogTrees, w: float) -> FogTrees:
    return FogTrees(trees.feature, trees.threshold, trees.left, trees.right, trees.value * w)


@cache
def _simulated() -> tuple[Trial, ...]:
    return tuple(simulated_walks())


def train(trials: Sequence[Trial], config: FogConfig, version: str) -> FogModel:
    """Fit the logistic part and the trees on these trials' windows (seeded) and average their log-odds with
    the weight ``LINEAR_WEIGHT``; the threshold is ``THRESHOLD``."""
    x, y = training_windows([*trials, *_simulated()], config)
    trees, baseline, _ = fit_trees(x, y)
    mean, scale, coef, intercept = fit_linear(x, y)
    w = LINEAR_WEIGHT
    return FogModel(
        version,
        FEATURE_NAMES,
        mean,
        scale,
        w * coef,
        w * intercept + (1.0 - w) * baseline,
        THRESHOLD,
        _scaled(trees, 1.0 - w),
    )


def model_document(model: FogModel, config: FogConfig, trials: Sequence[Trial]) -> dict[str, object]:
    """The shipped file's content (what :func:`gaitlab.analyses.fog_model.load_fog_model` reads)."""
    assert model.trees is not None
    trees = model.trees
    return {
        "version": model.version,
        "kind": "logistic_plus_boosted_trees",
        "format": MODEL_FORMAT,
        # the features' rounding the splits were placed for (the loader refuses another)
        "feature_decimals": FEATURE_DECIMALS,
        "trained_on": sorted({t.patient for t in trials}),
        "trained_by": "bench/train_fog.py",
        "library": "scikit-learn LogisticRegression + HistGradientBoostingClassifier",
        "params": HGB_PARAMS,
        "seed": SEED,
        "window_s": config.window_s,
        "hop_s": config.hop_s,
        "context_s": config.context_s,
        "C": C,
        "linear_weight": LINEAR_WEIGHT,
        "feature_names": list(model.feature_names),
        "mean": [float(v) for v in model.mean],
        "scale": [float(v) for v in model.scale],
        "coef": [float(v) for v in model.coef],
        "intercept": model.intercept,
        "threshold": model.threshold,
        # one object per tree: node arrays (a leaf has feature -1); the loader pads them to one width
        "trees": [
            {
                "feature": [int(v) for v in trees.feature[t][: _n_nodes(trees, t)]],
                "threshold": [float(v) for v in trees.threshold[t][: _n_nodes(trees, t)]],
                "left": [int(v) for v in trees.left[t][: _n_nodes(trees, t)]],
                "right": [int(v) for v in trees.right[t][: _n_nodes(trees, t)]],
                "value": [float(v) for v in trees.value[t][: _n_nodes(trees, t)]],
            }
            for t in range(trees.feature.shape[0])
        ],
    }


def _n_nodes(trees: FogTrees, t: int) -> int:
    """The nodes tree ``t`` uses (the padding after its last referenced node dropped)."""
    inner = trees.feature[t] >= 0
    last = max(int(trees.left[t][inner].max(initial=0)), int(trees.right[t][inner].max(initial=0)))
    return last + 1


HASHED_KEYS = (
    "format",
    "feature_decimals",
    "feature_names",
    "mean",
    "scale",
    "coef",
    "intercept",
    "threshold",
    "trees",
)


def model_id(doc: dict[str, object]) -> str:
    """The model's id, named by the model itself: ``fog-hgb`` + the file format + 8 hex digits of the hash of
    what the analysis reads (:data:`HASHED_KEYS`), so retraining to the same numbers keeps it and another
    rounding of the features changes it."""
    body = json.dumps([doc[k] for k in HASHED_KEYS]).encode()
    return f"{MODEL_NAME}{doc['format']}-{hashlib.sha256(body).hexdigest()[:8]}"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=MODEL_PATH)
    args = parser.parse_args(argv)
    config = FogConfig()
    trials = fog_trials()
    draft = train(trials, config, "draft")
    doc = model_document(draft, config, trials)
    doc["version"] = version = model_id(doc)
    args.out.write_text(json.dumps(doc, separators=(",", ":")) + "\n")
    print(f"wrote {args.out} ({version}, threshold {draft.threshold:.2f}, {len(trials)} trials)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
