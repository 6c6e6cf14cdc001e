"""Analysis logic: queue analyses (job in the same transaction), run them for the worker, serve results.

Nothing here commits: the request's session commits in :func:`gaitlab.db.get_session`; the worker's
transactions are opened by :mod:`gaitlab.analyses.tasks`. The job is enqueued through
:mod:`gaitlab.analyses.queue` (which imports nothing of this package), so the task module imports this one
and not the other way round.
"""

from __future__ import annotations

import math
import uuid
from collections.abc import Mapping
from dataclasses import dataclass, replace
from datetime import UTC, datetime
from typing import Any

import numpy as np
from sqlalchemy.orm import Session

from gaitcore import ALGORITHM_VERSION
from gaitcore.conventions import LEG_LOCATIONS, PELVIS_LOCATIONS
from gaitcore.errors import ConfigurationError
from gaitcore.estimators.base import available_methods
from gaitcore.metrics import means_coverage
from gaitcore.pipeline import AnalysisConfig, SessionAnalysis, missing_thigh, resolve_configuration
from gaitlab.analyses import repository
from gaitlab.analyses.document import analysis_document
from gaitlab.analyses.queue import defer_analysis
from gaitlab.analyses.result_schemas import SessionMetricsOut, SidedSummaryOut, read_metrics
from gaitlab.analyses.runner import BodySize, analyze_recording, body_size_of
from gaitlab.analyses.schemas import (
    AnalysisIn,
    AnalysisOut,
    AnalysisResult,
    Comparison,
    ComparisonRow,
    MeansCoverageOut,
    ReanalysisIn,
    SegmentTraces,
    StepOut,
    Traces,
)
from gaitlab.auth.service import CurrentUser
from gaitlab.csv_export import Fixed, csv_text
from gaitlab.downloads import config_part, download_name
from gaitlab.errors import ApiError
from gaitlab.importers import ColumnMapping, ImportedRecording, ImportLimits, load_bytes
from gaitlab.models import Analysis, AnalysisTrace, Patient, Recording, Visit
from gaitlab.settings.service import trend_settings
from gaitlab.visits.service import get_visit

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


# ---------------------------------------------------------------- queueing (request side)


def get_analysis(session: Session, user: CurrentUser, analysis_id: uuid.UUID) -> Analysis:
    analysis = repository.get(session, user.clinic_id, analysis_id)
    if analysis is None:
        raise ApiError(404, "not_found", f"analysis {analysis_id} does not exist")
    return analysis


def _resolve_mapping(
    recording: Recording, overrides: Mapping[str, str | None] | None, base: Mapping[str, str] | None = None
) -> dict[str, str]:
    """Sensor name → leg or pelvis location: ``base`` (default: the upload's proposals) with ``overrides`` applied.

    422 naming the sensors when a location is given twice or more than one sensor is on the pelvis (pelvis,
    sacrum and lumbar are the same place for the analysis, which takes one).
    """
    names = [str(s["name"]) for s in recording.sensors]
    proposed = {str(s["name"]): s["proposed_location"] for s in recording.sensors if s["proposed_location"]}
    merged: dict[str, str | None] = dict(base if base is not None else proposed)
    unknown = sorted(set(overrides or {}) - set(names))
    if unknown:
        raise ApiError(
            422,
            "validation_error",
            f"body.mapping: sensor(s) {unknown} are not in recording {recording.filename} (it has {names})",
        )
    merged.update(overrides or {})
    out = {name: str(loc) for name, loc in merged.items() if loc is not None}
    pelvis = sorted(name for name, loc in out.items() if loc in PELVIS_LOCATIONS)
    if len(pelvis) > 1:
        raise ApiError(
            422,
            "validation_error",
            f"body.mapping: sensors {pelvis} are all mapped to the pelvis "
            f"({', '.join(out[n] for n in pelvis)}); the analysis uses one pelvis sensor: keep one and map the "
            "others to null (ignore)",
        )
    by_location: dict[str, list[str]] = {}
    for name, loc in out.items():
        by_location.setdefault(loc, []).append(name)
    twice = {loc: names for loc, names in sorted(by_location.items()) if len(names) > 1}
    if twice:
        which = "; ".join(f"{loc}: sensors {names}" for loc, names in twice.items())
        raise ApiError(
            422, "validation_error", f"body.mapping: a location is given to more than one sensor ({which})"
        )
    return out


def _body_size(patient: Patient) -> dict[str, float | None]:
    def mean(a: float | None, b: float | None) -> float | None:
        vals = [v for v in (a, b) if v is not None]
        return sum(vals) / len(vals) if vals else None

    shank = mean(patient.shank_left_m, patient.shank_right_m)
    thigh = mean(patient.thigh_left_m, patient.thigh_right_m)
    if shank is None or thigh is None:
        shank = thigh = None
    return {"height_m": patient.height_m, "shank_m": shank, "thigh_m": thigh}


def _check_same_patient(
    session: Session,
    user: CurrentUser,
    recording: Recording,
    visit: Visit,
    patient: Patient,
    body: AnalysisIn,
) -> None:
    """409 when the analysis is started from another patient's visit without an explicit confirmation.

    The same bytes uploaded again are filed with the first upload's visit: started from the wizard of another
    patient's visit, the analysis would land on a patient the clinician did not mean (a patient-safety mix-up).
    """
    if body.visit_id is None or body.visit_id == visit.id or body.confirm_other_patient:
        return
    here = get_visit(session, user, body.visit_id)
    if here.patient_id == patient.id:
        return
    raise ApiError(
        409,
        "other_patient",
        f"recording {recording.filename} is filed for patient {patient.name} (MRN {patient.mrn}), visit of "
        f"{visit.visit_at.astimezone(UTC):%Y-%m-%d %H:%M} UTC, not for the patient of visit {here.id}; "
        "choose another file, or send confirm_other_patient: true to analyse it for that patient",
    )


def create_analysis(
    session: Session,
    user: CurrentUser,
    recording: Recording,
    body: AnalysisIn,
    trace_rate_hz: float = 20.0,
    base_mapping: Mapping[str, str] | None = None,
) -> Analysis:
    """Validate the mapping and configuration against the recording, insert the analysis, enqueue its job."""
    mapping = _resolve_mapping(recording, body.mapping, base_mapping)
    if body.method not in available_methods():
        raise ApiError(
            422,
            "validation_error",
            f"body.method: unknown method {body.method!r}; expected one of {list(available_methods())}",
        )
    try:
        n_sensors, thigh = resolve_configuration(set(mapping.values()), body.sensors, body.thigh)
    except ConfigurationError as exc:
        raise ApiError(422, "configuration_error", f"recording {recording.filename}: {exc}") from None
    _, visit, patient = repository.recording_context(session, recording.id)
    _check_same_patient(session, user, recording, visit, patient, body)
    analysis = repository.add(
        session,
        Analysis(
            clinic_id=user.clinic_id,
            recording_id=recording.id,
            sensors=n_sensors,
            thigh=thigh,
            method=body.method,
            algorithm_version=ALGORITHM_VERSION,
            parameters={"mapping": mapping, "body": _body_size(patient), "trace_rate_hz": trace_rate_hz},
            status="queued",
            progress=0.0,
            attempts=0,
            created_by=user.id,
        ),
    )
    analysis.job_id = defer_analysis(session, analysis.id)
    session.flush()
    return analysis


def reanalyze(
    session: Session, user: CurrentUser, analysis_id: uuid.UUID, body: ReanalysisIn, trace_rate_hz: float
) -> Analysis:
    """A new analysis of the same recording (the old one and its results stay as they are)."""
    old = get_analysis(session, user, analysis_id)
    recording = repository.recording_context(session, old.recording_id)[0]
    mapping = body.mapping if body.mapping is not None else old.parameters.get("mapping")
    request = AnalysisIn(
        sensors=body.sensors, thigh=body.thigh, method=body.method or old.method, mapping=mapping
    )
    return create_analysis(session, user, recording, request, trace_rate_hz)


def reanalyze_patient(
    session: Session, user: CurrentUser, patient: Patient, trace_rate_hz: float
) -> list[Analysis]:
    """Analyse each of the patient's recordings again in every configuration it was analysed in.

    After a change of height or segment lengths or a software upgrade: a new analysis reads the patient's
    body size and the running version when it is created, so these use the current ones; the earlier analyses
    and their results stay as they are. Idempotent: a configuration already queued or running with the current
    version and body size is returned instead of being queued twice (a second press, a reload).
    """
    body = body_size_of(_body_size(patient))
    pending = {
        (a.recording_id, a.sensors, a.thigh, a.method): a
        for a in repository.pending_of_patient(session, user.clinic_id, patient.id)
        if a.algorithm_version == ALGORITHM_VERSION and body_size_of(a.parameters.get("body")) == body
    }
    out = []
    for old in repository.latest_done_of_patient(session, user.clinic_id, patient.id):
        waiting = pending.get((old.recording_id, old.sensors, old.thigh, old.method))
        if waiting is not None:
            out.append(waiting)
            continue
        recording = repository.recording_context(session, old.recording_id)[0]
        request = AnalysisIn(
            sensors=old.sensors,
            thigh=old.thigh,
            method=old.method,
            mapping=old.parameters.get("mapping"),
        )
        out.append(create_analysis(session, user, recording, request, trace_rate_hz))
    return out


def list_analyses(session: Session, user: CurrentUser, recording: Recording) -> list[Analysis]:
    return repository.for_recording(session, user.clinic_id, recording.id)


# ---------------------------------------------------------------- results (request side)


def _require_done(analysis: Analysis) -> None:
    if analysis.status != "done":
        why = f": {analysis.error}" if analysis.error else ""
        raise ApiError(409, "not_done", f"analysis {analysis.id} is {analysis.status}{why}; no results yet")


def _decode(trace: AnalysisTrace) -> list[float | None]:
    values = np.round(np.frombuffer(trace.data, dtype="<f4").astype(np.float64), 4)
    gaps = np.isnan(values)
    out: list[float | None] = values.tolist()
    if gaps.any():
        for i in np.flatnonzero(gaps).tolist():
            out[i] = None
    return out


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
        warnings=analysis.warnings or [],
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
    _, visit, patient = repository.recording_context(session, analysis.recording_id)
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


# ---------------------------------------------------------------- running (worker side)


@dataclass(frozen=True)
class JobInput:
    """What the worker needs to run an analysis, read while the row was locked."""

    analysis_id: uuid.UUID
    sha256: str
    filename: str
    mapping: dict[str, str]
    body: BodySize
    config: AnalysisConfig
    trace_rate_hz: float
    column_mapping: dict[str, Any] | None = None


def start(session: Session, analysis_id: uuid.UUID) -> JobInput | None:
    """Mark the analysis running (attempt + 1); None when it is already done or gone (idempotent retries)."""
    analysis = repository.get_for_update(session, analysis_id)
    if analysis is None or analysis.status == "done":
        return None
    recording, _, _ = repository.recording_context(session, analysis.recording_id)
    analysis.status = "running"
    analysis.error = None
    analysis.progress = 0.05
    analysis.attempts += 1
    analysis.started_at = datetime.now(UTC)
    params = analysis.parameters
    return JobInput(
        analysis_id=analysis.id,
        sha256=recording.sha256,
        filename=recording.filename,
        mapping=dict(params.get("mapping") or {}),
        body=body_size_of(params.get("body")),
        config=AnalysisConfig(
            sensors=analysis.sensors,  # type: ignore[arg-type]
            thigh=analysis.thigh,  # type: ignore[arg-type]
            method=analysis.method,
        ),
        trace_rate_hz=float(params.get("trace_rate_hz") or 20.0),
        column_mapping=recording.column_mapping,
    )


def set_progress(session: Session, analysis_id: uuid.UUID, progress: float) -> None:
    analysis = repository.get_for_update(session, analysis_id)
    if analysis is not None and analysis.status == "running":
        analysis.progress = max(analysis.progress, min(1.0, progress))


def apply_mapping(imported: ImportedRecording, mapping: Mapping[str, str]) -> ImportedRecording:
    """The recording with its sensors renamed to their confirmed leg or pelvis locations (others dropped).

    The pelvis sensor is kept like a leg sensor (the runner passes it to the analysis); ``shared_clock`` is
    kept, so a recording without a common clock still has its pelvis sensor left out by the core."""
    sensors = {
        mapping[name]: replace(s, location=mapping[name])
        for name, s in imported.sensors.items()
        if name in mapping
    }
    device_ids = {mapping[n]: d for n, d in imported.device_ids.items() if n in mapping}
    return replace(imported, sensors=sensors, device_ids=device_ids)


def compute(job: JobInput, raw: bytes, limits: ImportLimits | None = None) -> SessionAnalysis:
    """Import the raw bytes again and analyse them (pure CPU work; raises the core's errors).

    ``limits`` are the upload's (the settings' import limits: the same decompression limit as at upload);
    the stored file itself passed the upload limit when it came in, so its size is not checked again.
    """
    mapping = None if job.column_mapping is None else ColumnMapping.from_dict(job.column_mapping)
    limits = limits or ImportLimits()
    limits = replace(limits, max_bytes=max(limits.max_bytes, len(raw)))
    imported = load_bytes(job.filename, raw, limits=limits, column_mapping=mapping)
    return analyze_recording(apply_mapping(imported, job.mapping), job.body, job.config)


def _f32(values: list[float | None] | list[float]) -> bytes:
    arr = np.asarray([math.nan if v is None else v for v in values], dtype="<f4")
    return arr.tobytes()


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


def store_result(session: Session, job: JobInput, analysis_result: SessionAnalysis) -> None:
    """Write steps, traces and metrics and mark the analysis done — one transaction, replacing any partial run."""
    analysis = repository.get_for_update(session, job.analysis_id)
    if analysis is None:
        return
    doc = analysis_document(analysis_result, trace_rate_hz=job.trace_rate_hz)
    steps = [
        {
            "analysis_id": analysis.id,
            "index": i,
            "side": s["side"],
            "heel_strike_s": s["heel_strike_s"],
            "length_m": s["length_m"],
            "duration_s": s["duration_s"],
            "stride_m": s.get("stride_m"),
            "flags": list(s["flags"]),
        }
        for i, s in enumerate(doc["steps"])
    ]
    time_s = [t for t in doc["segments"][next(iter(doc["segments"]))]["time_s"]] if doc["segments"] else []
    rate = (
        (len(time_s) - 1) / (time_s[-1] - time_s[0]) if len(time_s) > 1 and time_s[-1] != time_s[0] else None
    )
    traces: list[dict[str, Any]] = [_trace(analysis.id, "time_s", time_s, rate)]
    for loc, seg in doc["segments"].items():
        traces.append(_trace(analysis.id, f"{loc}.tilt_deg", seg["tilt_deg"], rate))
        for key, values in (seg.get("bias") or {}).items():
            traces.append(_trace(analysis.id, f"{loc}.bias.{key}", values, rate))
    for side, times in doc["heel_strikes_s"].items():
        traces.append(_trace(analysis.id, f"heel_strikes.{side}", times, None))
    repository.replace_results(session, analysis.id, steps, traces)
    analysis.metrics = doc["metrics"]
    analysis.summary = summarize(read_metrics(doc["metrics"]))
    analysis.warnings = list(doc["warnings"])
    analysis.algorithm_version = str(doc["version"])
    analysis.status = "done"
    analysis.error = None
    analysis.progress = 1.0
    analysis.finished_at = datetime.now(UTC)


def _trace(analysis_id: uuid.UUID, name: str, values: list[Any], rate: float | None) -> dict[str, Any]:
    return {
        "analysis_id": analysis_id,
        "name": name,
        "rate_hz": rate,
        "t0_s": 0.0,
        "n": len(values),
        "data": _f32(values),
    }


def mark_failed(session: Session, analysis_id: uuid.UUID, reason: str) -> None:
    analysis = repository.get_for_update(session, analysis_id)
    if analysis is None or analysis.status == "done":
        return
    analysis.status = "failed"
    analysis.error = reason[:4000] or "failed"
    analysis.finished_at = datetime.now(UTC)
