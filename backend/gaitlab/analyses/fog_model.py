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

from gaitcore.fog import FogConfig, FogModel
from gaitcore.pipeline import AnalysisConfig

MODEL_FILE = "fog_model.json"


def model_from_dict(doc: dict[str, Any]) -> tuple[FogModel, FogConfig]:
    """The model and its windowing from the file's JSON (the core validates the numbers)."""
    model = FogModel(
        version=str(doc["version"]),
        feature_names=tuple(str(n) for n in doc["feature_names"]),
        mean=np.asarray(doc["mean"], dtype=np.float64),
        scale=np.asarray(doc["scale"], dtype=np.float64),
        coef=np.asarray(doc["coef"], dtype=np.float64),
        intercept=float(doc["intercept"]),
        threshold=float(doc["threshold"]),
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
