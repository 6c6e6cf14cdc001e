"""The shipped freezing-of-gait model (``fog_model.json``, written by ``bench/train_fog.py``), read once.

The numerical core does no file I/O: this reads the file and hands the core a :class:`gaitcore.fog.FogModel`
(plain arrays) and the :class:`gaitcore.fog.FogConfig` windows it was trained with.
"""

from __future__ import annotations

import json
from dataclasses import replace
from functools import cache
from importlib import resources
from typing import Any

import numpy as np

from gaitcore.errors import ConfigurationError
from gaitcore.fog import FEATURE_DECIMALS, FogConfig, FogModel, FogTrees
from gaitcore.pipeline import AnalysisConfig

MODEL_FILE = "fog_model.json"
MODEL_FORMAT = 2
"""The model file's format, the generation in its id (``fog-hgb2-…``): 1 (``fog-hgb1``) took the features
unrounded and had no ``format`` key; 2 takes them rounded to ``feature_decimals`` decimals, which the file
records and the id's hash covers. A file of another format, or rounded otherwise than
:data:`gaitcore.fog.FEATURE_DECIMALS`, is refused: its splits were placed for other inputs."""


TREE_KEYS = ("feature", "threshold", "left", "right", "value")
LOGISTIC_KEYS = ("mean", "scale", "coef")


def _node_list(tree: object, i: int, key: str, integral: bool) -> list[float]:
    if not isinstance(tree, dict) or key not in tree:
        raise ConfigurationError(f"{MODEL_FILE}: tree {i}: expected an object with {', '.join(TREE_KEYS)}")
    values = tree[key]
    if not isinstance(values, list) or not values:
        raise ConfigurationError(f"{MODEL_FILE}: tree {i}: {key!r} must be a non-empty list of numbers")
    kinds = set(map(type, values))
    if kinds <= ({int} if integral else {int, float}):  # the usual file, checked without a loop per value
        return [float(v) for v in values]
    for v in values:
        if isinstance(v, bool) or not isinstance(v, int | float) or (integral and float(v) != int(v)):
            kind = "integers" if integral else "numbers"
            raise ConfigurationError(f"{MODEL_FILE}: tree {i}: {key!r} must hold {kind}, found {v!r}")
    return [float(v) for v in values]


def trees_from_list(trees: object) -> FogTrees:
    """The file's trees (one object of node arrays each, of any length) padded with leaves to one width.

    Raises ``ConfigurationError`` naming the tree and key when the list is empty, a tree lacks a key, its
    arrays differ in length, or an index is not an integer (the core then checks the values themselves).
    """
    if not isinstance(trees, list) or not trees:
        raise ConfigurationError(f"{MODEL_FILE}: 'trees' must be a non-empty list")
    parsed = []
    for i, tree in enumerate(trees):
        nodes = {k: _node_list(tree, i, k, k in ("feature", "left", "right")) for k in TREE_KEYS}
        if len({len(v) for v in nodes.values()}) != 1:
            raise ConfigurationError(f"{MODEL_FILE}: tree {i}: {', '.join(TREE_KEYS)} differ in length")
        parsed.append(nodes)
    width = max(len(t["feature"]) for t in parsed)
    out = {k: np.zeros((len(parsed), width)) for k in TREE_KEYS}
    out["feature"][:] = -1
    for i, tree in enumerate(parsed):
        for k, arr in out.items():
            arr[i, : len(tree[k])] = tree[k]
    return FogTrees(
        feature=out["feature"].astype(np.int64),
        threshold=out["threshold"],
        left=out["left"].astype(np.int64),
        right=out["right"].astype(np.int64),
        value=out["value"],
    )


def model_from_dict(doc: dict[str, Any]) -> tuple[FogModel, FogConfig]:
    """The model and its windowing from the file's JSON (the core validates the numbers): a logistic model
    (``mean``, ``scale``, ``coef``) or boosted trees (``trees``).

    Raises ``ConfigurationError`` naming the key when ``format`` is not :data:`MODEL_FORMAT` or
    ``feature_decimals`` is missing or not :data:`gaitcore.fog.FEATURE_DECIMALS` (the model was trained on
    features rounded otherwise).
    """
    for key, expected in (("format", MODEL_FORMAT), ("feature_decimals", FEATURE_DECIMALS)):
        found = repr(doc[key]) if key in doc else "missing"
        if key not in doc or type(doc[key]) is not int or doc[key] != expected:
            raise ConfigurationError(
                f"{MODEL_FILE}: {key!r} is {found}; this version of GaitLab reads {expected}"
            )
    names = tuple(str(n) for n in doc["feature_names"])
    k = len(names)
    trees = trees_from_list(doc["trees"]) if "trees" in doc else None
    given = [key for key in LOGISTIC_KEYS if key in doc]
    if given and len(given) != len(LOGISTIC_KEYS):
        raise ConfigurationError(
            f"{MODEL_FILE}: {', '.join(LOGISTIC_KEYS)} come together; found {', '.join(given)}"
        )
    if not given and trees is None:
        raise ConfigurationError(
            f"{MODEL_FILE}: neither a logistic part ({', '.join(LOGISTIC_KEYS)}) nor trees"
        )
    model = FogModel(
        version=str(doc["version"]),
        feature_names=names,
        mean=np.asarray(doc.get("mean", np.zeros(k)), dtype=np.float64),
        scale=np.asarray(doc.get("scale", np.ones(k)), dtype=np.float64),
        coef=np.asarray(doc.get("coef", np.zeros(k)), dtype=np.float64),
        intercept=float(doc["intercept"]),
        threshold=float(doc["threshold"]),
        trees=trees,
    )
    config = FogConfig(
        window_s=float(doc["window_s"]), hop_s=float(doc["hop_s"]), context_s=float(doc["context_s"])
    )
    return model, config


@cache
def load_fog_model() -> tuple[FogModel, FogConfig]:
    """The shipped model (cached: one read per process)."""
    text = resources.files("gaitlab.analyses").joinpath(MODEL_FILE).read_text(encoding="utf-8")
    return model_from_dict(json.loads(text))


def with_fog_model(config: AnalysisConfig) -> AnalysisConfig:
    """``config`` with the shipped model, unless it already carries one."""
    if config.fog_model is not None:
        return config
    model, fog = load_fog_model()
    return replace(
        config,
        fog_model=model,
        fog=replace(config.fog, window_s=fog.window_s, hop_s=fog.hop_s, context_s=fog.context_s),
    )
