"""``/api/v1/patients``: create, read, update, delete, list with search and pagination."""

from __future__ import annotations

import uuid
from typing import Annotated

from fastapi import APIRouter, Query, Response, status

from gaitlab.audit.dependencies import AuditDep
from gaitlab.auth.dependencies import ReaderDep, WriterDep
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
def create_patient(body: PatientIn, session: SessionDep, user: WriterDep, audit: AuditDep) -> PatientOut:
    patient = service.create_patient(session, user, body)
    audit.add_patients([patient.id])
    return PatientOut.model_validate(patient)


@router.get(
    "",
    response_model=PatientPage,
    summary="List and search patients",
    description="`q` matches part of the name or MRN. Each patient carries the time of their last visit and "
    "the direction of their step-length trend (the list needs no request per row). The access log shows query strings: GaitLab's "
    "server never logs them (see docs/operations.md), and every patient returned is recorded in the audit "
    "trail.",
)
def list_patients(
    session: SessionDep,
    user: ReaderDep,
    audit: AuditDep,
    q: Annotated[
        str | None, Query(max_length=200, description="Part of the name or MRN (case-insensitive)")
    ] = None,
    limit: Annotated[int, Query(ge=1, le=200, description="Page size")] = 50,
    offset: Annotated[int, Query(ge=0, description="Index of the first item")] = 0,
) -> PatientPage:
    rows, total = service.list_patients(session, user, q, limit, offset)
    audit.add_patients(p.id for p in rows)
    return PatientPage(items=rows, total=total, limit=limit, offset=offset)


@router.get("/{patient_id}", response_model=PatientOut, summary="Read a patient", responses=_404)
def get_patient(patient_id: uuid.UUID, session: SessionDep, user: ReaderDep) -> PatientOut:
    return PatientOut.model_validate(service.get_patient(session, user, patient_id))


@router.patch(
    "/{patient_id}", response_model=PatientOut, summary="Update a patient", responses={**_404, **_409}
)
def update_patient(
    patient_id: uuid.UUID, body: PatientPatch, session: SessionDep, user: WriterDep
) -> PatientOut:
    return PatientOut.model_validate(service.update_patient(session, user, patient_id, body))


@router.delete(
    "/{patient_id}",
    status_code=status.HTTP_204_NO_CONTENT,
    summary="Delete a patient and all their data",
    description="Removes the patient, their visits, recordings, analyses and steps, and the raw files no "
    "other recording uses. The audit trail keeps an entry of the deletion (and its earlier entries).",
    responses={**_404, 403: {"model": ErrorOut, "description": "Viewers may not delete"}},
)
def delete_patient(patient_id: uuid.UUID, session: SessionDep, user: WriterDep) -> Response:
    # The raw files go in the same transaction: a rolled-back delete keeps them, a committed one frees them.
    service.delete_patient(session, user, patient_id)
    return Response(status_code=status.HTTP_204_NO_CONTENT)
