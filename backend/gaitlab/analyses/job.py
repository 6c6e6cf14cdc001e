"""The analysis job, what the worker runs (:func:`gaitlab.analyses.tasks.run_analysis`): start (lock the row,
read what the job needs), compute (import the raw bytes again and analyse them), then store the result or
mark the analysis failed; the progress in between.

Nothing here commits: the worker's transactions are opened by :mod:`gaitlab.analyses.tasks`.
"""

from __future__ import annotations

import uuid
from collections.abc import Mapping
from dataclasses import dataclass, replace
from datetime import UTC, datetime
from typing import Any

from sqlalchemy.orm import Session

from gaitcore.pipeline import AnalysisConfig, SessionAnalysis
from gaitlab.analyses import repository
from gaitlab.analyses.document import analysis_document
from gaitlab.analyses.result_schemas import read_metrics
from gaitlab.analyses.runner import BodySize, analyze_recording, body_size_of
from gaitlab.analyses.summary import summarize
from gaitlab.analyses.traces import _f32
from gaitlab.importers import ColumnMapping, ImportedRecording, ImportLimits, load_bytes
from gaitlab.recordings import repository as recordings_repository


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
    """Mark the analysis running (attempt + 1); None when it is already done or gone (idempotent retries),
    or when its recording is not of the analysis' clinic (then it is marked failed: nothing to read)."""
    analysis = repository.get_for_update(session, analysis_id)
    if analysis is None or analysis.status == "done":
        return None
    context = recordings_repository.recording_context(session, analysis.clinic_id, analysis.recording_id)
    if context is None:
        analysis.status = "failed"
        analysis.error = f"recording {analysis.recording_id} is not in the analysis' clinic"
        analysis.finished_at = datetime.now(UTC)
        return None
    recording = context[0]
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
