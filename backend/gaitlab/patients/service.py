"""Patient logic: one MRN per clinic, other clinics' patients do not exist (404)."""

from __future__ import annotations

import uuid

from sqlalchemy.orm import Session

from gaitlab.auth.service import CurrentUser
from gaitlab.errors import ApiError
from gaitlab.models import Patient
from gaitlab.patients import repository
from gaitlab.patients.schemas import PatientIn, PatientPatch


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


def create_patient(session: Session, user: CurrentUser, body: PatientIn) -> Patient:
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
    if "mrn" in changes:
        changes["mrn"] = changes["mrn"].strip()
        _check_mrn_free(session, user, changes["mrn"], patient.id)
    for name, value in changes.items():
        setattr(patient, name, value)
    return repository.save(session, patient)


def list_patients(
    session: Session, user: CurrentUser, q: str | None, limit: int, offset: int
) -> tuple[list[Patient], int]:
    return repository.search(session, user.clinic_id, q.strip() if q else None, limit, offset)
