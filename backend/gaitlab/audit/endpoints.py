"""``/api/v1/audit``: admins view, export (CSV, FHIR AuditEvent) and verify their clinic's audit trail."""

from __future__ import annotations

import uuid
from typing import Annotated

from fastapi import APIRouter, Query
from fastapi.responses import JSONResponse, Response

from gaitlab.audit import service
from gaitlab.audit.schemas import AuditEventOut, AuditPage, AuditVerification
from gaitlab.auth.dependencies import AdminDep
from gaitlab.errors import ErrorOut
from gaitlab.fhir import FHIR_JSON
from gaitlab.web import Responses, SessionDep

router = APIRouter(prefix="/audit", tags=["audit"])
_403: Responses = {403: {"model": ErrorOut, "description": "Not an admin"}}


PatientFilter = Annotated[uuid.UUID | None, Query(description="Only entries about this patient")]


@router.get(
    "", response_model=AuditPage, summary="The clinic's audit trail, newest first (admin)", responses=_403
)
def list_audit(
    session: SessionDep,
    admin: AdminDep,
    patient_id: PatientFilter = None,
    limit: Annotated[int, Query(ge=1, le=1000)] = 100,
    offset: Annotated[int, Query(ge=0)] = 0,
) -> AuditPage:
    rows, total = service.clinic_page(session, admin, patient_id, limit, offset)
    return AuditPage(
        items=[AuditEventOut.model_validate(r) for r in rows], total=total, limit=limit, offset=offset
    )


@router.get(
    "/export.csv",
    summary="Export the audit trail as CSV (admin)",
    description="Text cells that a spreadsheet would run as a formula (starting with `=`, `+`, `-`, `@`, tab "
    "or CR) get a leading `'`; numbers stay numbers (docs/operations.md).",
    response_class=Response,
    responses={200: {"content": {"text/csv": {}}, "description": "One row per entry"}, **_403},
)
def export_csv(session: SessionDep, admin: AdminDep, patient_id: PatientFilter = None) -> Response:
    text = service.csv_export(session, admin, patient_id)
    return Response(
        text,
        media_type="text/csv; charset=utf-8",
        headers={"Content-Disposition": 'attachment; filename="audit.csv"'},
    )


@router.get(
    "/export.fhir",
    summary="Export the audit trail as FHIR R4 AuditEvents (admin)",
    response_class=JSONResponse,
    responses={200: {"content": {FHIR_JSON: {}}, "description": "A collection Bundle of AuditEvent"}, **_403},
)
def export_fhir(session: SessionDep, admin: AdminDep, patient_id: PatientFilter = None) -> JSONResponse:
    bundle = service.fhir_export(session, admin, patient_id)
    return JSONResponse(bundle, media_type=FHIR_JSON)


@router.get(
    "/verify",
    response_model=AuditVerification,
    summary="Check the hash chain of your clinic's audit trail (admin)",
    description="Recomputes the whole chain (it runs through every clinic's entries), but counts and names only "
    "your clinic's entries: `checked` is how many of them were verified, `first_bad_id` the first of them that "
    "cannot be trusted (its own contents, or a break in the chain before it at another clinic's entry).",
    responses=_403,
)
def verify(session: SessionDep, admin: AdminDep) -> AuditVerification:
    result = service.verify(session, clinic_id=admin.clinic_id)
    return AuditVerification(
        ok=result.ok, checked=result.checked, first_bad_id=result.first_bad_id, reason=result.reason
    )
