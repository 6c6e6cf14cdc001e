"""``/api/v1/patients/{id}/visits`` and ``/api/v1/visits/{id}``."""

from __future__ import annotations

import uuid

from fastapi import APIRouter, status

from gaitlab.auth.dependencies import ReaderDep, WriterDep
from gaitlab.errors import ErrorOut
from gaitlab.visits import service
from gaitlab.visits.schemas import VisitIn, VisitList, VisitOut, VisitPatch
from gaitlab.web import Responses, SessionDep

router = APIRouter(tags=["visits"])
_404: Responses = {404: {"model": ErrorOut, "description": "No such patient or visit in your clinic"}}


@router.post(
    "/patients/{patient_id}/visits",
    response_model=VisitOut,
    status_code=status.HTTP_201_CREATED,
    summary="Record a visit of a patient",
    responses=_404,
)
def create_visit(patient_id: uuid.UUID, body: VisitIn, session: SessionDep, user: WriterDep) -> VisitOut:
    return VisitOut.model_validate(service.create_visit(session, user, patient_id, body))


@router.get(
    "/patients/{patient_id}/visits", response_model=VisitList, summary="A patient's visits", responses=_404
)
def list_visits(patient_id: uuid.UUID, session: SessionDep, user: ReaderDep) -> VisitList:
    return VisitList(
        items=[VisitOut.model_validate(v) for v in service.list_visits(session, user, patient_id)]
    )


@router.get("/visits/{visit_id}", response_model=VisitOut, summary="Read a visit", responses=_404)
def get_visit(visit_id: uuid.UUID, session: SessionDep, user: ReaderDep) -> VisitOut:
    return VisitOut.model_validate(service.get_visit(session, user, visit_id))


@router.patch("/visits/{visit_id}", response_model=VisitOut, summary="Update a visit", responses=_404)
def update_visit(visit_id: uuid.UUID, body: VisitPatch, session: SessionDep, user: WriterDep) -> VisitOut:
    return VisitOut.model_validate(service.update_visit(session, user, visit_id, body))
