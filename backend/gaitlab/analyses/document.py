"""The analysis document: the JSON the CLI writes and the service stores and serves.

``{"version", "config", "steps": [...], "segments": {loc: {"time_s", "tilt_deg", "bias": {...}}}, "metrics",
"heel_strikes_s", "warnings"}``. Traces can be downsampled for charts (``trace_rate_hz``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from gaitcore.pipeline import SessionAnalysis
from gaitcore.types import FloatArray


def _floats(values: FloatArray, digits: int) -> list[float | None]:
    """``values`` rounded to ``digits`` as a JSON-ready list (non-finite values → None), vectorised."""
    arr = np.round(np.asarray(values, dtype=np.float64), digits)
    finite = np.isfinite(arr)
    if finite.all():
        out: list[float | None] = arr.tolist()
        return out
    obj = arr.astype(object)
    obj[~finite] = None
    listed: list[float | None] = obj.tolist()
    return listed


def _num(value: float) -> float | None:
    return None if not math.isfinite(value) else round(float(value), 4)


def analysis_document(analysis: SessionAnalysis, *, trace_rate_hz: float | None = None) -> dict[str, Any]:
    """Build the JSON-ready document of ``analysis`` (traces at ``trace_rate_hz``; None = every sample)."""
    step = 1
    if trace_rate_hz is not None and trace_rate_hz < analysis.sample_rate_hz:
        step = max(1, round(analysis.sample_rate_hz / trace_rate_hz))
    time_list = _floats(analysis.time_s[::step], 3)  # rounded once; each segment gets its own list
    segments: dict[str, Any] = {}
    for loc, seg in analysis.segments.items():
        entry: dict[str, Any] = {
            "time_s": list(time_list),
            "tilt_deg": _floats(np.degrees(seg.tilt_rad[::step]), 2),
            "predicted": seg.predicted,
        }
        if seg.estimate is not None:
            est = seg.estimate
            entry["bias"] = {
                "acc_x_mps2": _floats(est.bias_acc_mps2[::step, 0], 4),
                "acc_y_mps2": _floats(est.bias_acc_mps2[::step, 1], 4),
                "gyr_z_dps": _floats(np.degrees(est.bias_gyr_z_radps[::step]), 3),
            }
            entry["mounting_angle_deg"] = _num(math.degrees(est.mounting_angle_rad))
            entry["region"] = np.asarray(est.region[::step]).astype(int).tolist()
        segments[loc] = entry
    steps = [
        {
            "side": s.side,
            "heel_strike_s": round(s.heel_strike_s, 3),
            "length_m": _num(s.length_m),
            "duration_s": _num(s.duration_s),
            "flags": sorted(s.flags),
        }
        for s in analysis.steps
    ]
    return {
        "version": analysis.algorithm_version,
        "config": {"sensors": analysis.sensors, "thigh": analysis.thigh, "method": analysis.method},
        "sample_rate_hz": analysis.sample_rate_hz,
        "steps": steps,
        "heel_strikes_s": {side: _floats(t, 3) for side, t in analysis.heel_strikes_s.items()},
        "segments": segments,
        "metrics": analysis.metrics.as_dict(),
        "warnings": list(analysis.warnings),
    }
