"""Patient logic: one MRN per clinic, other clinics' patients do not exist (404)."""

from __future__ import annotations

import uuid
from datetime import UTC, date, datetime, timedelta

from sqlalchemy.orm import Session

from gaitlab.auth.service import CurrentUser
from gaitlab.errors import ApiError
from gaitlab.models import Patient
from gaitlab.patients import repository
from gaitlab.patients.schemas import PatientIn, PatientListItem, PatientPatch, StepLengthTrend
from gaitlab.recordings.storage import RawStore
from gaitlab.settings import service as settings_service


def get_patient(session: Session, user: CurrentUser, patient_id: uuid.UUID) -> Patient:
    patient = repository.get(session, user.clinic_id, patient_id)
    if patient is None:
        raise ApiError(404, "not_found", f"patient {patient_id} does not exist")
    return patient


def _check_mrn_free(session: Session, user: CurrentUser, mrn: str, own_id: uuid.UUID | None) -> None:
    other = repository.by_mrn(session, user.clinic_id, mrn)
    if other is not None and other.id != own_id:
        raise ApiError(
            409, "conflict", f"medical record number {mrn!r} is already used by patient {other.id}"
        )


def _check_birth_date(birth_date: date | None) -> None:
    """422 for a date of birth after today (a typo in the year; it would be exported to the EHR as is).

    "Today" is that of the earliest time zone (UTC+14), so no birth today anywhere is refused.
    """
    latest = (datetime.now(UTC) + timedelta(hours=14)).date()
    if birth_date is not None and birth_date > latest:
        raise ApiError(
            422,
            "validation_error",
            f"body.birth_date: {birth_date.isoformat()} is in the future; expected the date of birth",
        )


def create_patient(session: Session, user: CurrentUser, body: PatientIn) -> Patient:
    _check_birth_date(body.birth_date)
    mrn = body.mrn.strip()
    _check_mrn_free(session, user, mrn, None)
    fields = body.model_dump()
    fields["mrn"] = mrn
    return repository.add(session, Patient(clinic_id=user.clinic_id, **fields))


def update_patient(session: Session, user: CurrentUser, patient_id: uuid.UUID, body: PatientPatch) -> Patient:
    patient = get_patient(session, user, patient_id)
    changes = body.model_dump(exclude_unset=True)
    for required in ("mrn", "name", "sex"):
        if required in changes and changes[required] is None:
            raise ApiError(422, "validation_error", f"body.{required}: may be changed but not cleared")
    if "birth_date" in changes:
        _check_birth_date(changes["birth_date"])
    if "mrn" in changes:
        changes["mrn"] = changes["mrn"].strip()
        _check_mrn_free(session, user, changes["mrn"], patient.id)
    for name, value in changes.items():
        setattr(patient, name, value)
    return repository.save(session, patient)


STEP_LENGTH_MCID_M = 0.036
"""Published MCID of step length in PD (the trends' figure): smaller changes are "stable"."""


def step_length_trend(last: float, previous: float | None) -> StepLengthTrend | None:
    """Direction of the latest step-length change against the MCID; ``None`` without two values."""
    if previous is None:
        return None
    change = last - previous
    if abs(change) < STEP_LENGTH_MCID_M - 1e-12:
        return "stable"
    return "up" if change > 0 else "down"


def list_patients(
    session: Session, user: CurrentUser, q: str | None, limit: int, offset: int
) -> tuple[list[PatientListItem], int]:
    """A page of patients with their last visit and step-length trend: two queries for the page (plus the
    count), never one per row."""
    rows, total = repository.search(session, user.clinic_id, q.strip() if q else None, limit, offset)
    chosen = settings_service.trend_settings(session, user.clinic_id)
    values = repository.last_two_values(
        session,
        user.clinic_id,
        [p.id for p, _ in rows],
        "step_length_m",
        chosen.trend_method,
        chosen.trend_sensors,
    )
    items = []
    for patient, last_visit_at in rows:
        pair = values.get(patient.id)
        item = PatientListItem.model_validate(patient)
        item.last_visit_at = last_visit_at
        item.step_length_trend = step_length_trend(*pair) if pair else None
        items.append(item)
    return items, total


def delete_patient(session: Session, user: CurrentUser, patient_id: uuid.UUID) -> list[str]:
    """Delete the patient (visits, recordings, analyses, steps cascade) and the raw files no other recording
    uses, in ``session``'s transaction; returns the hashes of the raw files deleted."""
    patient = get_patient(session, user, patient_id)
    hashes = repository.raw_hashes(session, patient.id)
    repository.delete(session, user.clinic_id, patient.id)
    session.expunge(patient)
    return RawStore().delete_unreferenced(session, hashes)
