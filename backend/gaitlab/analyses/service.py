"""Analyses, the request side: queue them (the job in the same transaction), list them, analyse again.

Nothing here commits: the request's session commits in :func:`gaitlab.db.get_session`. The job is enqueued
through :mod:`gaitlab.analyses.queue` (which imports nothing of this package), so the task module is never
imported from here. What the worker runs is :mod:`gaitlab.analyses.job`; the results are served by
:mod:`gaitlab.analyses.results`.
"""

from __future__ import annotations

import uuid
from collections.abc import Mapping
from datetime import UTC

from sqlalchemy.orm import Session

from gaitcore import ALGORITHM_VERSION
from gaitcore.conventions import PELVIS_LOCATIONS
from gaitcore.errors import ConfigurationError
from gaitcore.estimators.base import available_methods
from gaitcore.pipeline import resolve_configuration
from gaitlab.analyses import repository
from gaitlab.analyses.queue import defer_analysis
from gaitlab.analyses.runner import body_size_of
from gaitlab.analyses.schemas import AnalysisIn, ReanalysisIn
from gaitlab.auth.service import CurrentUser
from gaitlab.errors import ApiError
from gaitlab.models import Analysis, Patient, Recording, Visit
from gaitlab.recordings import repository as recordings_repository
from gaitlab.visits.service import get_visit


def get_analysis(session: Session, user: CurrentUser, analysis_id: uuid.UUID) -> Analysis:
    analysis = repository.get(session, user.clinic_id, analysis_id)
    if analysis is None:
        raise ApiError(404, "not_found", f"analysis {analysis_id} does not exist")
    return analysis


def get_recording_context(
    session: Session, user: CurrentUser, recording_id: uuid.UUID
) -> tuple[Recording, Visit, Patient]:
    """The recording with its visit and patient, all of the user's clinic (404 otherwise)."""
    context = recordings_repository.recording_context(session, user.clinic_id, recording_id)
    if context is None:
        raise ApiError(404, "not_found", f"recording {recording_id} does not exist")
    return context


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
    _, visit, patient = get_recording_context(session, user, recording.id)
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
    recording = get_recording_context(session, user, old.recording_id)[0]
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
        recording = get_recording_context(session, user, old.recording_id)[0]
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
