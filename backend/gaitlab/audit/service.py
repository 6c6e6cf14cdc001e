"""Write, check and export the hash-chained audit trail.

Each row stores ``hash = sha256(prev_hash + canonical(row))`` where ``canonical`` is the compact, key-sorted
JSON of the row's fields (``occurred_at`` in UTC ISO 8601) and ``prev_hash`` is the hash of the row before
it (:data:`GENESIS` for the first). Writers serialise on a transaction-scoped advisory lock, so the chain is a
single line in ``id`` order. Changing, inserting or removing any row breaks the chain from there on
(:func:`verify`). Admins read their clinic's entries as a page, CSV or FHIR AuditEvents. Never commits.
"""

from __future__ import annotations

import hashlib
import json
import uuid
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from typing import Any

from sqlalchemy.orm import Session

from gaitlab.audit import repository
from gaitlab.audit.schemas import AuditEventOut
from gaitlab.auth.service import CurrentUser
from gaitlab.csv_export import Cell, csv_text
from gaitlab.models import AuditEvent

GENESIS = "0" * 64
_FIELDS = (
    "id",
    "occurred_at",
    "clinic_id",
    "actor_type",
    "actor_id",
    "actor_label",
    "action",
    "resource",
    "resource_id",
    "patient_id",
    "outcome",
    "status_code",
    "source_ip",
)
ACTIONS = {
    "GET": "read",
    "HEAD": "read",
    "POST": "create",
    "PUT": "update",
    "PATCH": "update",
    "DELETE": "delete",
}
OUTCOMES = ("success", "failure", "denied")
"""``denied``: refused for who the caller is — no or expired session, bad token (401), a role or scope that may
not (403), another clinic's data (answered 404); ``failure``: any other error (404 of what does not exist,
409, 422 …)."""


def canonical(event: AuditEvent) -> bytes:
    """The bytes a row's hash covers (every field but ``hash`` itself; ``prev_hash`` is prefixed)."""
    values: dict[str, Any] = {}
    for name in _FIELDS:
        value = getattr(event, name)
        if isinstance(value, datetime):
            value = value.astimezone(UTC).isoformat()
        elif isinstance(value, uuid.UUID):
            value = str(value)
        values[name] = value
    return json.dumps(values, sort_keys=True, separators=(",", ":"), ensure_ascii=False).encode()


def chain_hash(prev_hash: str, event: AuditEvent) -> str:
    return hashlib.sha256(prev_hash.encode() + canonical(event)).hexdigest()


def record(
    session: Session,
    *,
    actor: CurrentUser | None,
    action: str,
    resource: str,
    outcome: str,
    status_code: int,
    patient_ids: Sequence[uuid.UUID | None] = (None,),
    resource_id: str | None = None,
    source_ip: str | None = None,
    actor_label: str | None = None,
    clinic_id: uuid.UUID | None = None,
    actor_type: str | None = None,
    actor_id: str | None = None,
) -> list[AuditEvent]:
    """Append one entry per patient in ``patient_ids`` (``[None]``: one entry about no particular patient).

    The entry belongs to ``clinic_id`` if given, else to the actor's clinic. Without an ``actor`` the entry is
    about ``actor_type`` (default ``anonymous``) / ``actor_id`` / ``actor_label`` as given."""
    repository.lock_chain(session)
    prev = repository.last_hash(session) or GENESIS
    now = datetime.now(UTC)
    rows = []
    for patient_id in patient_ids or (None,):
        event = AuditEvent(
            occurred_at=now,
            clinic_id=clinic_id
            if clinic_id is not None
            else (actor.clinic_id if actor is not None else None),
            actor_type=actor.kind if actor is not None else (actor_type or "anonymous"),
            actor_id=str(actor.id) if actor is not None else actor_id,
            actor_label=actor.email if actor is not None else actor_label,
            action=action,
            resource=resource[:300],
            resource_id=resource_id[:100] if resource_id else None,
            patient_id=patient_id,
            outcome=outcome,
            status_code=status_code,
            source_ip=(source_ip or (actor.ip if actor is not None else None)),
            prev_hash=prev,
            hash="",
        )
        # The id is part of the hashed row: take it from the sequence first.
        event.id = repository.next_event_id(session)
        event.hash = chain_hash(prev, event)
        session.add(event)
        prev = event.hash
        rows.append(event)
    session.flush()
    return rows


@dataclass(frozen=True)
class Verification:
    ok: bool
    checked: int
    first_bad_id: int | None
    reason: str | None


def verify(session: Session, batch: int = 5000, clinic_id: uuid.UUID | None = None) -> Verification:
    """Walk the whole chain in ``id`` order and recompute every hash.

    With ``clinic_id`` the answer is about that clinic's entries only: the walk still covers every entry (the
    chain runs through all clinics, and only it shows a removed or inserted row), but ``checked`` counts the
    clinic's entries, and a break at another clinic's entry is reported without its id — as the loss of trust
    in the clinic's entries after it (none after it: the clinic's entries are intact)."""
    prev = GENESIS
    checked = 0
    last_id = -1
    foreign_break: str | None = None
    while True:
        rows: Iterable[AuditEvent] = repository.events_after(session, last_id, batch)
        got = 0
        for event in rows:
            got += 1
            mine = clinic_id is None or event.clinic_id == clinic_id
            if mine and foreign_break is not None:
                return Verification(False, checked, event.id, foreign_break)
            reason = None
            if event.prev_hash != prev:
                reason = "prev_hash does not match the previous entry"
            elif chain_hash(prev, event) != event.hash:
                reason = "the entry's contents do not match its hash"
            if reason is not None:
                if mine:
                    return Verification(False, checked, event.id, reason)
                foreign_break = (
                    "the chain is broken at an entry of another clinic before this one, so this entry and "
                    "the later ones cannot be verified"
                )
                # Keep walking from the stored hash: only the clinic's own later entries are reported.
            prev = event.hash
            last_id = event.id
            checked += 1 if mine else 0
        if got < batch:
            return Verification(True, checked, None, None)


def clinic_page(
    session: Session, admin: CurrentUser, patient_id: uuid.UUID | None, limit: int | None, offset: int
) -> tuple[list[AuditEvent], int]:
    """The admin's clinic's entries (about ``patient_id`` if given), newest first, and how many in all."""
    return repository.clinic_page(session, admin.clinic_id, patient_id, limit, offset)


_CSV_FIELDS = [*AuditEventOut.model_fields, "prev_hash"]


def _csv_value(value: object) -> Cell:
    """A stored value as a CSV cell (text that could start a formula is defused by ``csv_text``)."""
    if isinstance(value, datetime):
        return value.astimezone(UTC).isoformat()
    if value is None or isinstance(value, int | float | str):
        return value
    return str(value)


def csv_export(session: Session, admin: CurrentUser, patient_id: uuid.UUID | None) -> str:
    """The admin's clinic's entries (about ``patient_id`` if given) as CSV, oldest first, with ``prev_hash``."""
    rows, _ = clinic_page(session, admin, patient_id, None, 0)
    return csv_text(
        _CSV_FIELDS,
        ([_csv_value(getattr(r, f)) for f in _CSV_FIELDS] for r in reversed(rows)),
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


def fhir_export(session: Session, admin: CurrentUser, patient_id: uuid.UUID | None) -> dict[str, Any]:
    """The admin's clinic's entries (about ``patient_id`` if given) as a FHIR R4 collection Bundle of
    AuditEvent, oldest first."""
    rows, _ = clinic_page(session, admin, patient_id, None, 0)
    return {
        "resourceType": "Bundle",
        "type": "collection",
        "entry": [
            {"fullUrl": f"urn:gaitlab:audit:{r.id}", "resource": audit_event_resource(r)}
            for r in reversed(rows)
        ],
    }
