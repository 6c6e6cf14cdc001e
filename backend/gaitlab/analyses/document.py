"""The analysis document: the JSON the CLI writes and the service stores and serves.

``{"version", "config", "steps": [...], "segments": {loc: {"time_s", "tilt_deg", "bias": {...}}}, "metrics",
"heel_strikes_s", "warnings"}``. Traces can be downsampled for charts (``trace_rate_hz``).

``metrics`` is ``SessionMetrics.as_dict()`` plus ``side_consistency`` (:func:`gaitcore.metrics.side_consistency`
on the steps in the means): when the left and right step lengths exchange their values inside the recording,
a warning says so and the summary leaves the left/right values and the asymmetry out; and ``freezing``
(:func:`freezing_metrics`: the freezing-of-gait episodes, % time frozen, their number, mean and longest duration)
when the analysis ran the detector.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from gaitcore.metrics import SideConsistency, side_consistency
from gaitcore.pipeline import SessionAnalysis
from gaitcore.steplength import SPLIT_FLAGS, StepLength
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


def side_check(analysis: SessionAnalysis) -> SideConsistency:
    """The left/right consistency of the steps that enter the per-side means (not those whose share of their
    stride is unknown: ``SPLIT_FLAGS``)."""
    excluded = set(analysis.metrics.excluded_flags) | SPLIT_FLAGS
    used = [s for s in analysis.steps if not excluded & set(s.flags)]
    return side_consistency(
        [s.heel_strike_s for s in used], [s.length_m for s in used], [s.side for s in used]
    )


def swap_warning(check: SideConsistency) -> str:
    """The sentence the summary shows instead of an asymmetry when the sides exchange their lengths."""
    return (
        f"left and right step lengths swap at {check.split_s:.0f} s (left {check.before_left_m:.2f} / right "
        f"{check.before_right_m:.2f} m before, {check.after_left_m:.2f} / {check.after_right_m:.2f} m after): "
        "a sensor or side mix-up, not a symmetric gait — the left/right values and the asymmetry are not reported"
    )


def freezing_metrics(analysis: SessionAnalysis) -> dict[str, Any] | None:
    """The freezing-of-gait part of the metrics (None when the analysis ran without a model)."""
    fr = analysis.freezing
    if fr is None:
        return None
    durations = [e.duration_s for e in fr.episodes]
    return {
        "model_version": fr.model_version,
        "percent_time_frozen": round(fr.percent_time_frozen, 2),
        "n_episodes": len(fr.episodes),
        "mean_duration_s": None if not durations else round(float(np.mean(durations)), 2),
        "longest_duration_s": None if not durations else round(max(durations), 2),
        "total_duration_s": round(float(sum(durations)), 2),
        "n_steps_freezing": sum("freezing" in s.flags for s in analysis.steps),
        "episodes": [
            {"start_s": round(e.start_s, 2), "end_s": round(e.end_s, 2), "duration_s": round(e.duration_s, 2)}
            for e in fr.episodes
        ],
    }


def step_document(step: StepLength) -> dict[str, Any]:
    """One row of the document's step table.

    A step whose share of its stride is not known (``SPLIT_FLAGS``: the shank sensors have no common clock)
    has no length and no step time — both would span the two clocks; its foot's ``stride_m`` is known.
    """
    split = bool(SPLIT_FLAGS & set(step.flags))
    return {
        "side": step.side,
        "heel_strike_s": round(step.heel_strike_s, 3),
        "length_m": None if split else _num(step.length_m),
        "duration_s": None if split else _num(step.duration_s),
        "stride_m": _num(step.stride_m),
        "flags": sorted(step.flags),
    }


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
    steps = [step_document(s) for s in analysis.steps]
    sides = side_check(analysis)
    metrics = {
        **analysis.metrics.as_dict(),
        "side_consistency": sides.as_dict(),
        "clocks": clock_document(analysis),
        "pelvis_rotation": pelvis_rotation_document(analysis),
    }
    freezing = freezing_metrics(analysis)
    if freezing is not None:
        metrics["freezing"] = freezing
    warnings = list(analysis.warnings) + ([swap_warning(sides)] if sides.swapped else [])
    return {
        "version": analysis.algorithm_version,
        "config": {"sensors": analysis.sensors, "thigh": analysis.thigh, "method": analysis.method},
        "sample_rate_hz": analysis.sample_rate_hz,
        "steps": steps,
        "heel_strikes_s": {side: _floats(t, 3) for side, t in analysis.heel_strikes_s.items()},
        "segments": segments,
        "metrics": metrics,
        "warnings": warnings,
    }


def pelvis_rotation_document(analysis: SessionAnalysis) -> dict[str, Any]:
    """Which source gave the pelvis' rotation χ in the 3-/4-sensor geometry, and its size.

    ``source``: a pelvis sensor's location (``"lumbar"``, ``"sacrum"``, ``"pelvis"``), ``"thighs"`` (opt-in) or
    None (not used: both hips at one sagittal position); ``amplitude_deg``: half the 5–95 % range of χ over
    walking outside turns (the samples of the steps, from the other foot's heel strike to the step's own,
    that are not turning — as ``bench/pelvis_sensor.py`` and ``docs/observer.md`` quote it; standing and
    turns would inflate it), None without such samples.
    """
    psi = analysis.pelvis_yaw_rad
    amplitude = math.nan
    if psi is not None and psi.size:
        walking = np.zeros(psi.shape[0], dtype=np.bool_)
        for st in analysis.steps:
            if st.start_idx >= 0:
                walking[st.start_idx : st.heel_strike_idx + 1] = True
        walking &= ~np.asarray(analysis.turning, dtype=np.bool_)
        if walking.any():
            amplitude = 0.5 * math.degrees(float(np.subtract(*np.percentile(psi[walking], [95, 5]))))
    return {"source": analysis.pelvis_yaw_source, "amplitude_deg": _num(amplitude)}


def clock_document(analysis: SessionAnalysis) -> dict[str, Any]:
    """Whether the shank sensors share a clock (``gaitcore.sync``), as the document reports it.

    ``verdict``: ``"separate"`` (the recording says the sensors have no common clock: the steps are flagged),
    ``"disagree"`` / ``"suspicious"`` (the signals say they very probably / possibly do not, or the gait is
    strongly asymmetric: a warning), ``"shared"`` (consistent), ``"unknown"`` (too few cycles) or
    ``"not_checked"``.
    """
    check = analysis.clock_check
    if check is None:
        return {"verdict": "not_checked"}
    separate = any("unsynchronised" in s.flags for s in analysis.steps)
    verdict = (
        "separate"
        if separate
        else "disagree"
        if check.disagree
        else "unknown"
        if check.disagree is None
        else "suspicious"
        if check.suspicious
        else "shared"
    )
    return {
        "verdict": verdict,
        "gait_cycles": check.cycles,
        "right_lag_s": _num(check.right_lag_s),
        "double_support_after_left_s": _num(check.double_support_after_left_s),
        "double_support_after_right_s": _num(check.double_support_after_right_s),
    }
