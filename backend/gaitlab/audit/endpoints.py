"""``/api/v1/audit``: admins view, export (CSV, FHIR AuditEvent) and verify their clinic's audit trail."""

from __future__ import annotations

import uuid
from datetime import UTC, datetime
from typing import Annotated, Any

from fastapi import APIRouter, Query
from fastapi.responses import JSONResponse, Response
from pydantic import BaseModel, ConfigDict, Field
from sqlalchemy.orm import Session

from gaitlab.audit import repository, service
from gaitlab.auth.dependencies import AdminDep
from gaitlab.csv_export import Cell, csv_text
from gaitlab.errors import ErrorOut
from gaitlab.fhir import FHIR_JSON
from gaitlab.models import AuditEvent
from gaitlab.web import Responses, SessionDep

router = APIRouter(prefix="/audit", tags=["audit"])
_403: Responses = {403: {"model": ErrorOut, "description": "Not an admin"}}


class AuditEventOut(BaseModel):
    model_config = ConfigDict(from_attributes=True)
    id: int
    occurred_at: datetime = Field(description="When (UTC)")
    actor_type: str = Field(description="user, api_client or anonymous")
    actor_id: str | None
    actor_label: str | None = Field(description="E-mail or client id")
    action: str = Field(
        description="read, create, update, delete, login; throttled: a count of denied anonymous requests that "
        "were not itemised (docs/operations.md)"
    )
    resource: str = Field(description="Method and route")
    resource_id: str | None
    patient_id: uuid.UUID | None
    outcome: str = Field(
        description="success; denied (401, 403, or another clinic's data); failure (any other error)"
    )
    status_code: int
    source_ip: str | None
    hash: str


class AuditPage(BaseModel):
    items: list[AuditEventOut]
    total: int
    limit: int
    offset: int


class AuditVerification(BaseModel):
    ok: bool = Field(description="The chain is intact up to the clinic's last entry")
    checked: int = Field(description="The clinic's entries checked")
    first_bad_id: int | None = Field(description="The clinic's first entry that cannot be trusted")
    reason: str | None


PatientFilter = Annotated[uuid.UUID | None, Query(description="Only entries about this patient")]


def _rows(
    session: Session, clinic_id: uuid.UUID, patient_id: uuid.UUID | None, limit: int | None, offset: int
) -> tuple[list[AuditEvent], int]:
    return repository.clinic_page(session, clinic_id, patient_id, limit, offset)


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
    rows, total = _rows(session, admin.clinic_id, patient_id, limit, offset)
    return AuditPage(
        items=[AuditEventOut.model_validate(r) for r in rows], total=total, limit=limit, offset=offset
    )


_CSV_FIELDS = [*AuditEventOut.model_fields, "prev_hash"]


def _csv_value(value: object) -> Cell:
    """A stored value as a CSV cell (text that could start a formula is defused by ``csv_text``)."""
    if isinstance(value, datetime):
        return value.astimezone(UTC).isoformat()
    if value is None or isinstance(value, int | float | str):
        return value
    return str(value)


@router.get(
    "/export.csv",
    summary="Export the audit trail as CSV (admin)",
    description="Text cells that a spreadsheet would run as a formula (starting with `=`, `+`, `-`, `@`, tab "
    "or CR) get a leading `'`; numbers stay numbers (docs/operations.md).",
    response_class=Response,
    responses={200: {"content": {"text/csv": {}}, "description": "One row per entry"}, **_403},
)
def export_csv(session: SessionDep, admin: AdminDep, patient_id: PatientFilter = None) -> Response:
    rows, _ = _rows(session, admin.clinic_id, patient_id, None, 0)
    text = csv_text(
        _CSV_FIELDS,
        ([_csv_value(getattr(r, f)) for f in _CSV_FIELDS] for r in reversed(rows)),
    )
    return Response(
        text,
        media_type="text/csv; charset=utf-8",
        headers={"Content-Disposition": 'attachment; filename="audit.csv"'},
    )


_ACTION_CODES = {"create": "C", "read": "R", "update": "U", "delete": "D", "login": "E"}


def audit_event_resource(event: AuditEvent) -> dict[str, Any]:
    """One FHIR R4 AuditEvent for an entry."""
    who: dict[str, Any] = {"display": event.actor_label or event.actor_type}
    if event.actor_id:
        who["identifier"] = {"system": f"urn:gaitlab:{event.actor_type}", "value": event.actor_id}
    agent: dict[str, Any] = {"who": who, "requestor": True}
    if event.source_ip:
        agent["network"] = {"address": event.source_ip, "type": "2"}
    resource: dict[str, Any] = {
        "resourceType": "AuditEvent",
        "id": f"gaitlab-audit-{event.id}",
        "type": {
            "system": "http://terminology.hl7.org/CodeSystem/audit-event-type",
            "code": "110110" if event.action == "login" else "rest",
            "display": "Patient Record" if event.action != "login" else "Login",
        },
        "action": _ACTION_CODES.get(event.action, "E"),
        "recorded": event.occurred_at.astimezone(UTC).isoformat(),
        "outcome": "0" if event.outcome == "success" else "4",
        "outcomeDesc": f"HTTP {event.status_code}",
        "agent": [agent],
        "source": {"observer": {"display": "GaitLab"}},
        "entity": [
            {
                "what": {"identifier": {"system": "urn:gaitlab:audit-resource", "value": event.resource}},
                "description": event.resource,
            }
        ],
    }
    if event.action == "login":
        resource["type"]["system"] = "http://dicom.nema.org/resources/ontology/DCM"
        resource["subtype"] = [
            {"system": "http://dicom.nema.org/resources/ontology/DCM", "code": "110122", "display": "Login"}
        ]
    if event.patient_id is not None:
        resource["entity"].append(
            {
                "what": {"reference": f"Patient/{event.patient_id}"},
                "type": {
                    "system": "http://terminology.hl7.org/CodeSystem/audit-entity-type",
                    "code": "1",
                    "display": "Person",
                },
            }
        )
    return resource


@router.get(
    "/export.fhir",
    summary="Export the audit trail as FHIR R4 AuditEvents (admin)",
    response_class=JSONResponse,
    responses={200: {"content": {FHIR_JSON: {}}, "description": "A collection Bundle of AuditEvent"}, **_403},
)
def export_fhir(session: SessionDep, admin: AdminDep, patient_id: PatientFilter = None) -> JSONResponse:
    rows, _ = _rows(session, admin.clinic_id, patient_id, None, 0)
    bundle = {
        "resourceType": "Bundle",
        "type": "collection",
        "entry": [
            {"fullUrl": f"urn:gaitlab:audit:{r.id}", "resource": audit_event_resource(r)}
            for r in reversed(rows)
        ],
    }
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
