"""Load a patient's or a visit's rows and hand them to the pure FHIR builders (:mod:`gaitlab.fhir`)."""

from __future__ import annotations

import uuid
from typing import Any

from sqlalchemy.orm import Session

from gaitlab.auth.service import CurrentUser
from gaitlab.downloads import download_name
from gaitlab.ehr import repository
from gaitlab.errors import ApiError
from gaitlab.fhir import (
    FhirPatient,
    FhirRecording,
    FhirVisitResult,
    exported_metrics,
    patient_bundle,
    session_quality_notes,
    transaction_bundle,
    visit_bundle,
)
from gaitlab.importers.findings import clinician_findings
from gaitlab.models import Analysis, Patient, Recording, Visit
from gaitlab.patients.service import get_patient
from gaitlab.settings.schemas import TrendSettings
from gaitlab.settings.service import trend_settings
from gaitlab.trends.labels import FLAG_LABELS, summarise_warnings
from gaitlab.visits.service import get_visit

_CONTENT_TYPES = {
    "canonical": "text/csv",
    "wide_csv": "text/csv",
    "hugadb": "text/plain",
    "metabase": "application/zip",
    "apdm_h5": "application/x-hdf5",
    "physilog": "application/zip",
}


def _fhir_patient(session: Session, patient: Patient) -> FhirPatient:
    clinic = repository.clinic(session, patient.clinic_id)
    assert clinic is not None
    parts = patient.name.strip().rsplit(" ", 1)
    family, given = (parts[1], parts[0]) if len(parts) == 2 else (parts[0], "")
    return FhirPatient(
        id=str(patient.id),
        mrn=patient.mrn,
        mrn_system=clinic.mrn_system,
        family=family,
        given=given,
        birth_date=patient.birth_date,
        sex=patient.sex,  # type: ignore[arg-type]
    )


def _chosen_analysis(
    session: Session, visit: Visit, settings: TrendSettings
) -> tuple[Analysis, Recording] | None:
    """The visit's finished analysis in the clinic's chosen configuration and method (the one its trends and
    reports show; the newest of the most sensors when the clinic chose none), and its recording."""
    # the newest first, as the trends choose (trends.service.chosen_rows)
    pairs = repository.finished_analyses(session, visit.id, settings.trend_method)
    if settings.trend_sensors is not None:
        pairs = [p for p in pairs if p[0].sensors == settings.trend_sensors]
    if not pairs:
        return None
    most = max(p[0].sensors for p in pairs)
    return next(p for p in pairs if p[0].sensors == most)


def _visit_results(session: Session, visit: Visit) -> tuple[FhirRecording, FhirVisitResult] | None:
    """The visit's analysis in the clinic's chosen configuration and its recording (None: none analysed yet)."""
    settings = trend_settings(session, visit.clinic_id)
    found = _chosen_analysis(session, visit, settings)
    if found is None:
        return None
    analysis, recording = found
    fhir_recording = FhirRecording(
        id=str(recording.id),
        sha256_hex=recording.sha256,
        format=recording.format,
        content_type=_CONTENT_TYPES.get(recording.format, "application/octet-stream"),
        size_bytes=recording.size_bytes,
        uploaded_at=recording.uploaded_at,
        download_url=f"/api/v1/recordings/{recording.id}/raw",
        sensors=sorted(recording.device_ids) or [str(s.get("name")) for s in recording.sensors],
        device_ids=dict(recording.device_ids),
    )
    result = FhirVisitResult(
        visit_id=str(visit.id),
        patient_id=str(visit.patient_id),
        performed_at=visit.visit_at,
        condition=visit.condition,
        test=visit.test,
        analysis_id=str(analysis.id),
        algorithm_version=analysis.algorithm_version,
        method=analysis.method,
        sensors=analysis.sensors,
        metrics=exported_metrics(analysis.metrics or {}),
        analysed_at=analysis.finished_at,
        notes=session_quality_notes(
            analysis.metrics or {},
            summarise_warnings(clinician_findings(analysis.warnings or [], after_import=True)),
            settings.min_steps_for_mean,
            FLAG_LABELS,
        ),
    )
    return fhir_recording, result


def _all_visits(session: Session, patient: Patient) -> list[tuple[FhirRecording, FhirVisitResult]]:
    visits = repository.patient_visits(session, patient)
    out = []
    for visit in visits:
        found = _visit_results(session, visit)
        if found is not None:
            out.append(found)
    return out


def patient_fhir(
    session: Session, user: CurrentUser, patient_id: uuid.UUID, base_url: str
) -> tuple[dict[str, Any], str]:
    """The patient's Bundle and the file name to download it as (``fhir_<MRN>_all-visits.fhir.json``)."""
    patient = get_patient(session, user, patient_id)
    bundle = patient_bundle(_fhir_patient(session, patient), _all_visits(session, patient), base_url=base_url)
    return bundle, download_name("fhir", patient.mrn, None, "all-visits", ext="fhir.json")


def visit_fhir(
    session: Session, user: CurrentUser, visit_id: uuid.UUID, base_url: str
) -> tuple[dict[str, Any], str]:
    """The visit's Bundle and the file name to download it as (``fhir_<MRN>_<visit date>.fhir.json``)."""
    visit = get_visit(session, user, visit_id)
    found = _visit_results(session, visit)
    if found is None:
        raise ApiError(409, "not_analysed", f"visit {visit_id} has no finished analysis yet")
    patient = get_patient(session, user, visit.patient_id)
    bundle = visit_bundle(_fhir_patient(session, patient), found[0], found[1], base_url=base_url)
    return bundle, download_name("fhir", patient.mrn, visit.visit_at, ext="fhir.json")


def patient_transaction(
    session: Session, user: CurrentUser, patient_id: uuid.UUID, base_url: str
) -> dict[str, Any]:
    patient = get_patient(session, user, patient_id)
    visits = _all_visits(session, patient)
    if not visits:
        raise ApiError(409, "not_analysed", f"patient {patient_id} has no finished analysis to push")
    return transaction_bundle(_fhir_patient(session, patient), visits, base_url=base_url)
