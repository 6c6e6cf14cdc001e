"""``audited``: the dependency of every route that touches patient data; it writes the audit entries.

It runs around the endpoint. On success it appends, in the request's transaction (committed with the data),
one entry per patient the request concerned: the patient of the route's ``patient_id`` / ``visit_id`` /
``recording_id`` / ``analysis_id``, or those an endpoint reports with :meth:`AuditContext.add_patients`
(one per patient in a list). On failure (403, 404, 409, …) the request's work is rolled back and one
``failure`` entry is written in a transaction of its own. Unauthenticated requests (401) are not recorded.
"""

from __future__ import annotations

import uuid
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from typing import Annotated, Any

from fastapi import Depends, Request
from sqlalchemy import select
from sqlalchemy.orm import Session

from gaitlab.audit import service
from gaitlab.auth.service import CurrentUser
from gaitlab.db import UnitOfWork, get_units
from gaitlab.models import Analysis, Recording, Visit
from gaitlab.web import SessionDep

_ID_PARAMS = ("patient_id", "visit_id", "recording_id", "analysis_id")


@dataclass
class AuditContext:
    patients: list[uuid.UUID] = field(default_factory=list)
    reported: bool = False
    action: str | None = None  # overrides the action of the method (a search is a POST that reads)

    def add_patients(self, ids: Iterable[uuid.UUID]) -> None:
        """The patients this request returned or changed (a list: one entry each; none: one entry)."""
        self.reported = True
        self.patients.extend(ids)


def _patient_of(session: Session, param: str, value: Any) -> uuid.UUID | None:
    try:
        key = uuid.UUID(str(value))
    except ValueError:
        return None
    if param == "patient_id":
        return key
    if param == "visit_id":
        return session.scalar(select(Visit.patient_id).where(Visit.id == key))
    if param == "recording_id":
        return session.scalar(
            select(Visit.patient_id)
            .join(Recording, Recording.visit_id == Visit.id)
            .where(Recording.id == key)
        )
    return session.scalar(
        select(Visit.patient_id)
        .join(Recording, Recording.visit_id == Visit.id)
        .join(Analysis, Analysis.recording_id == Recording.id)
        .where(Analysis.id == key)
    )


def audited(
    request: Request, session: SessionDep, units: Annotated[UnitOfWork, Depends(get_units)]
) -> Iterator[AuditContext]:
    ctx = AuditContext()
    try:
        yield ctx
    except Exception as exc:
        actor: CurrentUser | None = getattr(request.state, "actor", None)
        if actor is not None:
            status = int(getattr(exc, "status_code", 500))
            session.rollback()
            with units() as own:
                service.record(
                    own,
                    actor=actor,
                    action=ctx.action or service.ACTIONS.get(request.method, request.method.lower()),
                    resource=_resource(request),
                    resource_id=_resource_id(request),
                    outcome="failure",
                    status_code=status,
                )
        raise
    actor = getattr(request.state, "actor", None)
    if actor is None:  # pragma: no cover - every audited route authenticates
        return
    patients: list[uuid.UUID | None] = list(dict.fromkeys(ctx.patients))
    if not ctx.reported:
        for param in _ID_PARAMS:
            if param in request.path_params:
                patients = [_patient_of(session, param, request.path_params[param])]
                break
    service.record(
        session,
        actor=actor,
        action=ctx.action or service.ACTIONS.get(request.method, request.method.lower()),
        resource=_resource(request),
        resource_id=_resource_id(request),
        outcome="success",
        status_code=getattr(request.scope.get("route"), "status_code", None) or 200,
        patient_ids=patients or [None],
    )


def _resource(request: Request) -> str:
    route = request.scope.get("route")
    path = getattr(route, "path", None) or request.url.path
    if not path.startswith("/api/"):  # the route's own path, relative to the /api/v1 routers
        path = "/api/v1" + path
    return f"{request.method} {path}"


def _resource_id(request: Request) -> str | None:
    for param in _ID_PARAMS:
        if param in request.path_params:
            return str(request.path_params[param])
    return None


AuditDep = Annotated[AuditContext, Depends(audited, scope="function")]
AUDITED = Depends(audited, scope="function")
