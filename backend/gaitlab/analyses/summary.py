"""The scalar summary of an analysis, stored with its result; the comparison and trends read it."""

from __future__ import annotations

import math

from gaitlab.analyses.result_schemas import SessionMetricsOut, SidedSummaryOut

SUMMARY_METRICS: dict[str, tuple[str, str | None]] = {
    # name in the summary → (metric in SessionMetrics.as_dict(), which side summary; None = a scalar)
    "step_length_m": ("step_length_m", "both"),
    "step_length_left_m": ("step_length_m", "left"),
    "step_length_right_m": ("step_length_m", "right"),
    "stride_length_m": ("stride_length_m", "both"),
    "step_time_s": ("step_time_s", "both"),
    "double_support_pct": ("double_support_pct", "both"),
    "gait_speed_mps": ("gait_speed_mps", None),
    "cadence_spm": ("cadence_spm", None),
    "step_length_asymmetry_pct": ("step_length_asymmetry_pct", None),
    "gait_asymmetry_pct": ("gait_asymmetry_pct", None),
    "n_steps": ("n_steps", None),
}


def summarize(metrics: SessionMetricsOut) -> dict[str, float | None]:
    """The scalar metrics trends and the comparison read (:data:`SUMMARY_METRICS`), from the typed metrics."""
    out: dict[str, float | None] = {}
    for name, (key, side) in SUMMARY_METRICS.items():
        value = getattr(metrics, key)
        if side is not None and isinstance(value, SidedSummaryOut):
            value = getattr(value, side).mean
        out[name] = float(value) if isinstance(value, int | float) and math.isfinite(value) else None
    # Sides that exchange their lengths inside the recording: no left/right values, no asymmetry (a swap
    # averages into a symmetric-looking number); the document's warning says why.
    if metrics.sides_swapped():
        for name in SWAP_HIDDEN:
            out[name] = None
        out["sides_swapped"] = 1.0
    if metrics.freezing is not None:
        out["percent_time_frozen"] = metrics.freezing.percent_time_frozen
        out["n_freezing_episodes"] = float(metrics.freezing.n_episodes)
    return out


SWAP_HIDDEN = ("step_length_left_m", "step_length_right_m", "step_length_asymmetry_pct")
"""Summary values left out when the left and right step lengths swap inside the recording."""
