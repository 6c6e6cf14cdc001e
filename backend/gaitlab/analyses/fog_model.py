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

from gaitcore.fog import FogConfig, FogModel, FogTrees
from gaitcore.pipeline import AnalysisConfig

MODEL_FILE = "fog_model.json"


def trees_from_list(trees: list[dict[str, Any]]) -> FogTrees:
    """The file's trees (one object of node arrays each, of any length) padded with leaves to one width."""
    width = max(len(t["feature"]) for t in trees)
    out = {k: np.zeros((len(trees), width)) for k in ("feature", "threshold", "left", "right", "value")}
    out["feature"][:] = -1
    for i, tree in enumerate(trees):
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
    (``mean``, ``scale``, ``coef``) or boosted trees (``trees``)."""
    names = tuple(str(n) for n in doc["feature_names"])
    k = len(names)
    trees = trees_from_list(doc["trees"]) if "trees" in doc else None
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
