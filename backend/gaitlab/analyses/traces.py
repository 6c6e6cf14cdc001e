"""The stored chart traces' codec: little-endian float32 bytes, a gap (None) stored as NaN."""

from __future__ import annotations

import math

import numpy as np

from gaitlab.models import AnalysisTrace


def _f32(values: list[float | None] | list[float]) -> bytes:
    arr = np.asarray([math.nan if v is None else v for v in values], dtype="<f4")
    return arr.tobytes()


def _decode(trace: AnalysisTrace) -> list[float | None]:
    values = np.round(np.frombuffer(trace.data, dtype="<f4").astype(np.float64), 4)
    gaps = np.isnan(values)
    out: list[float | None] = values.tolist()
    if gaps.any():
        for i in np.flatnonzero(gaps).tolist():
            out[i] = None
    return out
