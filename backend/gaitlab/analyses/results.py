"""Analyses' results, the request side: the result with its chart traces, the step table as CSV, and the
configurations of one recording side by side. Nothing here writes."""

from __future__ import annotations

import uuid

from sqlalchemy.orm import Session

from gaitcore.conventions import LEG_LOCATIONS
from gaitcore.metrics import means_coverage
from gaitcore.pipeline import missing_thigh
from gaitlab.analyses import repository
from gaitlab.analyses.result_schemas import SessionMetricsOut, read_metrics
from gaitlab.analyses.schemas import (
    AnalysisOut,
    AnalysisResult,
    Comparison,
    ComparisonRow,
    MeansCoverageOut,
    SegmentTraces,
    StepOut,
    Traces,
)
from gaitlab.analyses.service import get_analysis, get_recording_context
from gaitlab.analyses.summary import SUMMARY_METRICS
from gaitlab.analyses.traces import _decode
from gaitlab.auth.service import CurrentUser
from gaitlab.csv_export import Fixed, csv_text
from gaitlab.downloads import config_part, download_name
from gaitlab.errors import ApiError
from gaitlab.importers.findings import clinician_findings
from gaitlab.models import Analysis, Recording
from gaitlab.settings.service import trend_settings


def _require_done(analysis: Analysis) -> None:
    if analysis.status != "done":
        why = f": {analysis.error}" if analysis.error else ""
        raise ApiError(409, "not_done", f"analysis {analysis.id} is {analysis.status}{why}; no results yet")


def step_rows(session: Session, analysis: Analysis) -> list[StepOut]:
    return [
        StepOut(
            index=s.index,
            side=s.side,
            heel_strike_s=s.heel_strike_s,
            length_m=s.length_m,
            duration_s=s.duration_s,
            stride_m=s.stride_m,
            flags=list(s.flags),
        )
        for s in repository.steps(session, analysis.id)
    ]


def result(session: Session, user: CurrentUser, analysis_id: uuid.UUID) -> AnalysisResult:
    """The result of a finished analysis (409 before): the stored metrics read by :func:`read_metrics`, the
    traces decoded from their float32 rows. The endpoint serialises it with ``exclude_unset``, so a metrics
    part an older analysis lacks stays absent, as stored."""
    analysis = get_analysis(session, user, analysis_id)
    _require_done(analysis)
    traces = {t.name: t for t in repository.traces(session, analysis.id)}
    time = traces.get("time_s")
    segments: dict[str, SegmentTraces] = {}
    predicted = missing_thigh(analysis.thigh) if analysis.sensors == 3 else None  # type: ignore[arg-type]
    tilt: dict[str, list[float | None]] = {}
    bias: dict[str, dict[str, list[float | None]]] = {}
    for name, trace in sorted(traces.items()):
        parts = name.split(".")
        if parts[0] not in LEG_LOCATIONS:
            continue
        seg_bias = bias.setdefault(parts[0], {})
        if parts[1] == "tilt_deg":
            tilt[parts[0]] = _decode(trace)
        elif parts[1] == "bias" and len(parts) == 3:
            seg_bias[parts[2]] = _decode(trace)
    for loc, seg_bias in bias.items():
        segments[loc] = SegmentTraces(tilt_deg=tilt.get(loc, []), bias=seg_bias, predicted=loc == predicted)
    heel = {
        side: _decode(traces[f"heel_strikes.{side}"])
        for side in ("left", "right")
        if f"heel_strikes.{side}" in traces
    }
    metrics = read_metrics(analysis.metrics or {})
    return AnalysisResult(
        analysis=AnalysisOut.model_validate(analysis),
        steps=[StepOut.model_validate(s) for s in repository.step_dicts(session, analysis.id)],
        metrics=metrics,
        summary=analysis.summary or {},
        coverage=coverage_of(metrics, trend_settings(session, user.clinic_id).min_steps_for_mean),
        warnings=clinician_findings(analysis.warnings or [], after_import=True),
        freezing=metrics.freezing,
        traces=Traces(
            rate_hz=(time.rate_hz if time is not None and time.rate_hz else 0.0),
            time_s=[] if time is None else _decode(time),
            segments=segments,
            heel_strikes_s=heel,
        ),
    )


def coverage_of(metrics: SessionMetricsOut, min_steps: int) -> MeansCoverageOut:
    """What the session means rest on (:func:`gaitcore.metrics.means_coverage`), from the stored metrics (so
    an analysis stored before the rule gets it too), with the clinic's minimum of steps."""
    coverage = means_coverage(metrics.n_steps_included, metrics.n_steps, min_steps)
    return MeansCoverageOut.model_validate({**coverage.as_dict(), "min_steps": min_steps})


def steps_csv(session: Session, user: CurrentUser, analysis_id: uuid.UUID) -> tuple[str, str]:
    """The step table as CSV text, and the file name to download it as (:func:`gaitlab.downloads.download_name`)."""
    analysis = get_analysis(session, user, analysis_id)
    _require_done(analysis)
    _, visit, patient = get_recording_context(session, user, analysis.recording_id)
    name = download_name(
        "steps",
        patient.mrn,
        visit.visit_at,
        *config_part(analysis.sensors, analysis.thigh, analysis.method),
        ext="csv",
    )
    text = csv_text(
        ["index", "side", "heel_strike_s", "length_m", "duration_s", "stride_m", "flags"],
        (
            [
                s.index,
                s.side,
                Fixed(s.heel_strike_s, 3),
                None if s.length_m is None else Fixed(s.length_m, 4),
                None if s.duration_s is None else Fixed(s.duration_s, 4),
                None if s.stride_m is None else Fixed(s.stride_m, 4),
                ";".join(s.flags),
            ]
            for s in step_rows(session, analysis)
        ),
        lineterminator="\n",
    )
    return text, name


def compare(session: Session, user: CurrentUser, recording: Recording) -> Comparison:
    """Side by side: the newest finished analysis of each configuration (sensors, thigh, method)."""
    chosen: dict[tuple[int, str | None, str], Analysis] = {}
    for a in repository.for_recording(session, user.clinic_id, recording.id):  # newest first
        if a.status == "done":
            chosen.setdefault((a.sensors, a.thigh, a.method), a)
    analyses = sorted(chosen.values(), key=lambda a: (-a.sensors, a.thigh or "", a.method))
    rows = []
    for name in SUMMARY_METRICS:
        values = {str(a.id): (a.summary or {}).get(name) for a in analyses}
        finite = [v for v in values.values() if v is not None]
        rows.append(
            ComparisonRow(
                metric=name, values=values, spread=(max(finite) - min(finite)) if len(finite) > 1 else None
            )
        )
    return Comparison(
        recording_id=recording.id, analyses=[AnalysisOut.model_validate(a) for a in analyses], rows=rows
    )
