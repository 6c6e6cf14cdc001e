"""The report's tables, built once from the trends: the page's clinician version and the printable HTML
render these same rows (cells are already rounded and labelled as a clinician reads them)."""

from __future__ import annotations

import uuid
from typing import Any

from gaitlab.trends.labels import condition_label, test_label
from gaitlab.trends.schemas import MetricTrend, TrendAnalysis, TrendPoint, TrendsOut

COLUMNS = (
    "Date",
    "Condition",
    "Test",
    "Steps used",
    "Step length (m)",
    "Left / right (m)",
    "Asymmetry (%)",
    "Cadence (steps/min)",
    "Gait speed (m/s)",
    "Double support (%)",
    "Notes",
)
FREEZING_COLUMNS = (
    "Date",
    "Condition",
    "Test",
    "Time frozen (%)",
    "Episodes",
    "Time in episodes",
    "Recording analysed",
    "Detector",
)
FREEZING_LIMITS = (
    "Freezing of gait is detected from the two shank sensors over the whole recording (standing and turning "
    "included); time frozen is the share of the recording inside an episode. The detector is not yet "
    "validated on patients it was not trained on: tested on three patients with freezing, each held out of "
    "its training in turn, it found 61 % of the episodes, 67 % of what it marked was freezing, the time "
    "frozen was off by 4.6 percentage points on average and by up to 28 on one trial, and it marked about "
    "one episode per 10 minutes of walking without freezing. A freeze without leg movement looks like "
    "standing still and is missed. Steps inside an episode still count in the means. Review against the "
    "video or the clinical test before acting on it."
)
"""The detector's limits as the session page gives them, with its figures from ``docs/metrics.md`` ("Freezing
of gait": leave-one-patient-out over ``pd-fog-apdm``, ``bench/fog.py``)."""
CHANGE_COLUMNS = ("Metric", "Date", "Condition", "Compared with", "Change", "MCID", "Verdict")


def _num(value: float | None, digits: int) -> str:
    return "–" if value is None else f"{value:.{digits}f}"


def _value(point: TrendPoint | None, digits: int) -> str:
    return _num(None if point is None else point.value, digits)


def _pm(point: TrendPoint | None, digits: int) -> str:
    """``0.68 ± 0.02``: the value and its 95 % margin."""
    if point is None or point.value is None:
        return "–"
    m95 = point.margin_95()
    if m95 is None:
        return _num(point.value, digits)
    return f"{point.value:.{digits}f} ± {m95:.{digits}f}"


def steps_used(a: TrendAnalysis, top: int = 2) -> str:
    """``35 of 116 (71 turning, 12 first step of a walk)``."""
    if a.n_steps_used is None or a.n_steps_found is None:
        return "–"
    text = f"{a.n_steps_used} of {a.n_steps_found}"
    if a.exclusions:
        text += " (" + ", ".join(f"{e.count} {e.label}" for e in a.exclusions[:top]) + ")"
    return text


def _points(trends: TrendsOut) -> dict[tuple[str, uuid.UUID], TrendPoint]:
    return {(m.metric, p.analysis_id): p for m in trends.metrics for s in m.series for p in s.points}


def visit_rows(trends: TrendsOut) -> list[dict[str, Any]]:
    """One row per visit (its chosen analysis), oldest first: ``cells`` in :data:`COLUMNS` order, and
    ``unreliable`` when its means rest on fewer steps than the clinic's minimum."""
    points = _points(trends)
    by_visit = trends.visit_index()
    rows = []
    for a in trends.analyses:
        v = by_visit[a.visit_id]

        def p(metric: str, a: TrendAnalysis = a) -> TrendPoint | None:
            return points.get((metric, a.analysis_id))

        left, right = p("step_length_left_m"), p("step_length_right_m")
        asym = p("step_length_asymmetry_pct")
        notes = []
        if not a.reliable:
            notes.append(f"unreliable: fewer than {trends.shown.min_steps_for_mean} steps in the means")
        if a.partial and a.share_used is not None:
            share = round(100 * a.share_used)
            notes.append(f"partial: the means rest on {share} % of the steps (fewer than half)")
        if a.sides_swapped:
            notes.append("left and right swap inside the recording: no left/right values or asymmetry")
        if a.warnings:
            notes.append(f"{len(a.warnings)} data-quality note{'s' if len(a.warnings) > 1 else ''} (below)")
        rows.append(
            {
                "analysis_id": str(a.analysis_id),
                "unreliable": not a.reliable,
                "cells": [
                    f"{v.visit_at:%Y-%m-%d}",
                    condition_label(v.condition),
                    test_label(v.test),
                    steps_used(a),
                    _pm(p("step_length_m"), 2),
                    "swapped"
                    if a.sides_swapped
                    else "not known (no common clock)"
                    if a.split_unknown
                    else f"{_value(left, 2)} / {_value(right, 2)}",
                    "–" if a.sides_swapped or a.split_unknown else _value(asym, 1),
                    _value(p("cadence_spm"), 0),
                    _pm(p("gait_speed_mps"), 2),
                    "not known (no common clock)" if a.split_unknown else _value(p("double_support_pct"), 0),
                    "; ".join(notes),
                ],
            }
        )
    return rows


def _duration(seconds: float | None) -> str:
    """``1 min 42 s``, ``8.7 s``; ``–`` when not known."""
    if seconds is None:
        return "–"
    if seconds < 60:
        return f"{seconds:.1f} s"
    minutes, rest = divmod(round(seconds), 60)
    return f"{minutes} min {rest} s"


def freezing_rows(trends: TrendsOut) -> list[dict[str, Any]]:
    """One row per visit whose analysis ran the freezing-of-gait detector, oldest first
    (:data:`FREEZING_COLUMNS`)."""
    by_visit = trends.visit_index()
    rows = []
    for a in trends.analyses:
        f = a.freezing
        if f is None:
            continue
        v = by_visit[a.visit_id]
        rows.append(
            {
                "analysis_id": str(a.analysis_id),
                "cells": [
                    f"{v.visit_at:%Y-%m-%d}",
                    condition_label(v.condition),
                    test_label(v.test),
                    f"{f.percent_time_frozen:.1f}",
                    str(f.n_episodes),
                    _duration(f.total_duration_s if f.n_episodes else 0.0),
                    _duration(f.analysed_duration_s),
                    f.model_version or "–",
                ],
            }
        )
    return rows


def quality_rows(trends: TrendsOut) -> list[dict[str, Any]]:
    """The session's data-quality warnings of each visit (grouped across sensors), one row each."""
    by_visit = trends.visit_index()
    return [
        {"analysis_id": str(a.analysis_id), "cells": [f"{by_visit[a.visit_id].visit_at:%Y-%m-%d}", w]}
        for a in trends.analyses
        for w in a.warnings
    ]


def verdict(trend: MetricTrend, point: TrendPoint) -> str:
    """Whether a change is real: it must reach the MCID and exceed its 95 % margin."""
    if point.real_change:
        return "a real change"
    if point.mcid_level is None:
        return "below the clinically important difference"
    return "may be measurement noise: within the margin of the change"


def change_rows(trends: TrendsOut) -> list[dict[str, Any]]:
    """One row per change of a metric with an MCID, between visits of the same series (like with like)."""
    by_visit = trends.visit_index()
    rows = []
    for m in trends.metrics:
        if not m.mcid:
            continue
        unit = m.unit
        digits = 2
        mcid = ", ".join(f"{x.value:g} {unit}" + (f" ({x.label})" if len(m.mcid) > 1 else "") for x in m.mcid)
        for s in m.series:
            for p in s.points:
                if p.change is None or p.compared_with is None:
                    continue
                v = by_visit[p.visit_id]
                margin = "" if p.change_margin is None else f" ± {p.change_margin:.{digits}f}"
                rows.append(
                    {
                        "analysis_id": str(p.analysis_id),
                        "real_change": bool(p.real_change),
                        "cells": [
                            m.label,
                            f"{v.visit_at:%Y-%m-%d}",
                            f"{condition_label(s.condition)} · {test_label(s.test)}",
                            f"{by_visit[p.compared_with].visit_at:%Y-%m-%d}",
                            f"{p.change:+.{digits}f}{margin} {unit}",
                            mcid,
                            verdict(m, p),
                        ],
                    }
                )
    return rows


def report_tables(trends: TrendsOut) -> dict[str, Any]:
    return {
        "visits": {"columns": list(COLUMNS), "rows": visit_rows(trends)},
        "changes": {"columns": list(CHANGE_COLUMNS), "rows": change_rows(trends)},
        "quality": {"columns": ["Date", "Data-quality note"], "rows": quality_rows(trends)},
        "freezing": {"columns": list(FREEZING_COLUMNS), "rows": freezing_rows(trends)},
        "freezing_notes": [FREEZING_LIMITS],
        "shown": trends.shown.label,
        "notes": [
            f"Trends and reports show {trends.shown.label}; other analyses of a recording stay on its session's "
            "comparison panel.",
            "± is the 95 % margin of each visit's value: its standard error over the steps combined with the "
            "configuration's error on real walking (lengths: up to how far a session's mean lengths were off "
            "on recordings with a reference system — too short on every one of them).",
            "A change is compared only between visits of the same condition and test, and called real only when "
            "it reaches the minimal clinically important difference and exceeds its own margin: the two visits' "
            "standard errors and the configuration's error on our simulator. The larger real-walking error is "
            "assumed to repeat between visits of one person measured the same way and to cancel in the change "
            "— not verified on repeated visits with a reference system; a different sensor placement or a "
            "changed gait breaks it. Between visits analysed with another version of the step-length "
            "estimation (a new freezing-of-gait model alone does not count) or another body size it cannot "
            "cancel, and the margin includes the real-walking error of both. A change can "
            "therefore be real and smaller than the two visits' ±.",
        ],
    }
