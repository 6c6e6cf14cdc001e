"""``/api/v1/patients``: create, read, update, delete, list with pagination, search (POST, no patient data in URLs)."""

from __future__ import annotations

import uuid
from typing import Annotated

from fastapi import APIRouter, Depends, Query, Request, Response, status

from gaitlab.analyses import service as analyses_service
from gaitlab.analyses.schemas import AnalysisList, AnalysisOut
from gaitlab.audit.dependencies import AuditDep
from gaitlab.auth.dependencies import ReaderDep, WriterDep
from gaitlab.errors import ApiError, ErrorOut
from gaitlab.patients import service
from gaitlab.patients.schemas import PatientIn, PatientOut, PatientPage, PatientPatch, PatientSearch
from gaitlab.web import Responses, SessionDep, SettingsDep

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


def _no_search_in_the_url(request: Request) -> None:
    """Search text (names, MRNs) must not travel in a URL: it would land in access logs and history."""
    if "q" in request.query_params:
        raise ApiError(
            422,
            "validation_error",
            "`q` is not accepted in the query string: search with POST /api/v1/patients/search",
        )


@router.get(
    "",
    response_model=PatientPage,
    summary="List patients",
    description="One page of the clinic's patients, by name. Each patient carries the time of their last "
    "visit and the direction of their step-length trend (the list needs no request per row). To search by "
    "name or MRN use `POST /api/v1/patients/search` (a `q` in the query string is refused with 422: patient "
    "data stays out of URLs). Every patient returned is recorded in the audit trail.",
    dependencies=[Depends(_no_search_in_the_url)],
)
def list_patients(
    session: SessionDep,
    user: ReaderDep,
    audit: AuditDep,
    limit: Annotated[int, Query(ge=1, le=200, description="Page size")] = 50,
    offset: Annotated[int, Query(ge=0, description="Index of the first item")] = 0,
) -> PatientPage:
    rows, total = service.list_patients(session, user, None, limit, offset)
    audit.add_patients(p.id for p in rows)
    return PatientPage(items=rows, total=total, limit=limit, offset=offset)


@router.post(
    "/search",
    response_model=PatientPage,
    summary="Search patients",
    description="`q` matches part of the name or MRN (case-insensitive; null or empty: every patient). The "
    "search text travels in the body, never in the URL, so it stays out of access logs and browser history. "
    "A read: EHR clients with the `patient/*.read` scope may call it; signed-in users send the CSRF header "
    "as for any POST. Every patient returned is recorded in the audit trail (action `read`).",
)
def search_patients(
    body: PatientSearch, session: SessionDep, user: ReaderDep, audit: AuditDep
) -> PatientPage:
    audit.action = "read"
    limit, offset = body.page_size, (body.page - 1) * body.page_size
    rows, total = service.list_patients(session, user, body.q, limit, offset)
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


@router.post(
    "/{patient_id}/reanalyze",
    response_model=AnalysisList,
    status_code=status.HTTP_202_ACCEPTED,
    summary="Analyse the patient's recordings again (after a change of body size)",
    description="Queues a new analysis of each of the patient's recordings in every configuration and method "
    "it has a finished analysis in, with the same sensor mapping and the patient's current height and "
    "segment lengths. The earlier analyses and their results stay unchanged. Returns the queued analyses.",
    responses=_404,
)
def reanalyze_patient(
    patient_id: uuid.UUID, session: SessionDep, user: WriterDep, settings: SettingsDep
) -> AnalysisList:
    patient = service.get_patient(session, user, patient_id)
    queued = analyses_service.reanalyze_patient(session, user, patient, settings.trace_rate_hz)
    return AnalysisList(items=[AnalysisOut.model_validate(a) for a in queued])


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
