"""Patient logic: one MRN per clinic, other clinics' patients do not exist (404)."""

from __future__ import annotations

import uuid

from sqlalchemy import delete, select
from sqlalchemy.orm import Session

from gaitlab.auth.service import CurrentUser
from gaitlab.db import UnitOfWork
from gaitlab.errors import ApiError
from gaitlab.models import Patient, Recording, Visit
from gaitlab.patients import repository
from gaitlab.patients.schemas import PatientIn, PatientPatch
from gaitlab.recordings.storage import RawStore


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


def delete_patient(session: Session, user: CurrentUser, patient_id: uuid.UUID) -> list[str]:
    """Delete the patient (visits, recordings, analyses, steps cascade); returns their raw files' hashes."""
    patient = get_patient(session, user, patient_id)
    hashes = list(
        session.scalars(
            select(Recording.sha256)
            .join(Visit, Visit.id == Recording.visit_id)
            .where(Visit.patient_id == patient.id)
            .distinct()
        )
    )
    session.execute(delete(Patient).where(Patient.id == patient.id, Patient.clinic_id == user.clinic_id))
    session.expunge(patient)
    return hashes


def remove_unreferenced_files(units: UnitOfWork, store: RawStore, hashes: list[str]) -> None:
    """Remove the raw files of ``hashes`` that no recording (of any clinic) references any more."""
    if not hashes:
        return
    with units() as session:
        still_used = set(session.scalars(select(Recording.sha256).where(Recording.sha256.in_(hashes))))
    for sha in hashes:
        if sha not in still_used:
            store.path_for(sha).unlink(missing_ok=True)
