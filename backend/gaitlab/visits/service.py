"""Visit logic (a visit belongs to a patient of the user's clinic)."""

from __future__ import annotations

import uuid

from sqlalchemy.orm import Session

from gaitlab.auth.service import CurrentUser
from gaitlab.errors import ApiError
from gaitlab.models import Visit
from gaitlab.patients.service import get_patient
from gaitlab.visits import repository
from gaitlab.visits.schemas import VisitIn, VisitPatch


def get_visit(session: Session, user: CurrentUser, visit_id: uuid.UUID) -> Visit:
    visit = repository.get(session, user.clinic_id, visit_id)
    if visit is None:
        raise ApiError(404, "not_found", f"visit {visit_id} does not exist")
    return visit


def create_visit(session: Session, user: CurrentUser, patient_id: uuid.UUID, body: VisitIn) -> Visit:
    patient = get_patient(session, user, patient_id)
    return repository.add(
        session, Visit(clinic_id=user.clinic_id, patient_id=patient.id, **body.model_dump())
    )


def update_visit(session: Session, user: CurrentUser, visit_id: uuid.UUID, body: VisitPatch) -> Visit:
    visit = get_visit(session, user, visit_id)
    changes = body.model_dump(exclude_unset=True)
    for required in ("visit_at", "test"):
        if required in changes and changes[required] is None:
            raise ApiError(422, "validation_error", f"body.{required}: may be changed but not cleared")
    for name, value in changes.items():
        setattr(visit, name, value)
    return repository.save(session, visit)


def list_visits(session: Session, user: CurrentUser, patient_id: uuid.UUID) -> list[Visit]:
    patient = get_patient(session, user, patient_id)
    return repository.for_patient(session, user.clinic_id, patient.id)
