"""``/api/v1/patients``: create, read, update, list with search and pagination."""

from __future__ import annotations

import uuid
from typing import Annotated

from fastapi import APIRouter, Query, status

from gaitlab.auth.dependencies import UserDep
from gaitlab.errors import ErrorOut
from gaitlab.patients import service
from gaitlab.patients.schemas import PatientIn, PatientOut, PatientPage, PatientPatch
from gaitlab.web import Responses, SessionDep

router = APIRouter(prefix="/patients", tags=["patients"])
_404: Responses = {404: {"model": ErrorOut, "description": "No such patient in your clinic"}}
_409: Responses = {409: {"model": ErrorOut, "description": "The medical record number is already used"}}


@router.post(
    "",
    response_model=PatientOut,
    status_code=status.HTTP_201_CREATED,
    summary="Create a patient",
    responses=_409,
)
def create_patient(body: PatientIn, session: SessionDep, user: UserDep) -> PatientOut:
    return PatientOut.model_validate(service.create_patient(session, user, body))


@router.get("", response_model=PatientPage, summary="List and search patients")
def list_patients(
    session: SessionDep,
    user: UserDep,
    q: Annotated[
        str | None, Query(max_length=200, description="Part of the name or MRN (case-insensitive)")
    ] = None,
    limit: Annotated[int, Query(ge=1, le=200, description="Page size")] = 50,
    offset: Annotated[int, Query(ge=0, description="Index of the first item")] = 0,
) -> PatientPage:
    rows, total = service.list_patients(session, user, q, limit, offset)
    return PatientPage(
        items=[PatientOut.model_validate(p) for p in rows], total=total, limit=limit, offset=offset
    )


@router.get("/{patient_id}", response_model=PatientOut, summary="Read a patient", responses=_404)
def get_patient(patient_id: uuid.UUID, session: SessionDep, user: UserDep) -> PatientOut:
    return PatientOut.model_validate(service.get_patient(session, user, patient_id))


@router.patch(
    "/{patient_id}", response_model=PatientOut, summary="Update a patient", responses={**_404, **_409}
)
def update_patient(
    patient_id: uuid.UUID, body: PatientPatch, session: SessionDep, user: UserDep
) -> PatientOut:
    return PatientOut.model_validate(service.update_patient(session, user, patient_id, body))
