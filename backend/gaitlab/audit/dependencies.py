"""``audited``: the dependency of every route that touches patient data, and of the admin routes (users, API
clients, settings, the audit trail); it writes the audit entries.

It runs around the endpoint — and around the caller's authentication, which comes after it. On success it
appends, in the request's transaction (committed with the data), one entry per patient the request
concerned: the patient of the route's ``patient_id`` / ``visit_id`` / ``recording_id`` / ``analysis_id``, or
those an endpoint reports with :meth:`AuditContext.add_patients` (one per patient in a list).

On any error the request's work is rolled back and the entry is written in a transaction of its own, so it
survives the rollback (:func:`gaitlab.db.record_after_rollback`), with the route, the id in the URL, the
client's address and the status:

* ``denied`` — 401 (no session, an expired or unknown one, a bad bearer token: actor ``anonymous``, labelled
  with the user of an expired session when the cookie names one), 403 (role, scope, CSRF, TOTP: the caller),
  or a 404 for data that exists in *another* clinic. The entry goes to the clinic of the data the URL names
  (with its patient); a signed-in caller's own clinic gets an entry too (without the other clinic's patient).
  Anonymous entries — these and failed sign-ins (:func:`record_anonymous`) — are bounded per address and
  overall (:mod:`gaitlab.audit.throttle`).
* ``failure`` — any other error (a 404 for what does not exist, 409, 422, …), in the caller's clinic.

The status recorded is the one the handlers send (:func:`gaitlab.errors.status_of`: a value the database
refused is 422, not 500).
"""

from __future__ import annotations

import uuid
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from datetime import UTC, datetime, timedelta
from typing import Annotated, Any

from fastapi import Depends, Request
from sqlalchemy.orm import Session

from gaitlab.audit import repository, service, throttle
from gaitlab.auth.service import CurrentUser, UnauthenticatedAs
from gaitlab.config import Settings
from gaitlab.db import UnitOfWork, get_units, record_after_rollback
from gaitlab.errors import status_of
from gaitlab.web import SessionDep, SettingsDep

_ID_PARAMS = ("patient_id", "visit_id", "recording_id", "analysis_id")
_ADMIN_ID_PARAMS = ("user_id", "api_client_id", "template_id", "device_id")
"""Ids of the admin routes: recorded as the entry's ``resource_id`` (they name no patient)."""


@dataclass
class AuditContext:
    patients: list[uuid.UUID] = field(default_factory=list)
    reported: bool = False
    action: str | None = None  # overrides the action of the method (a search is a POST that reads)
    also: list[uuid.UUID] = field(default_factory=list)

    def add_patients(self, ids: Iterable[uuid.UUID]) -> None:
        """The patients this request returned or changed (a list: one entry each; none: one entry)."""
        self.reported = True
        self.patients.extend(ids)

    def also_names(self, ids: Iterable[uuid.UUID]) -> None:
        """Patients the answer names besides the one the URL names (e.g. another patient's recording)."""
        self.also.extend(ids)


def _patient_of(session: Session, param: str, value: Any) -> uuid.UUID | None:
    try:
        key = uuid.UUID(str(value))
    except ValueError:
        return None
    return repository.patient_of(session, param, key)


@dataclass(frozen=True)
class Target:
    """The owner of the data a URL names: its clinic and patient."""

    clinic_id: uuid.UUID
    patient_id: uuid.UUID


def _target(session: Session, request: Request) -> Target | None:
    """Whose data the route's id names, in any clinic (None: no id, not an id, or nothing of that id)."""
    for param in _ID_PARAMS:
        if param not in request.path_params:
            continue
        try:
            key = uuid.UUID(str(request.path_params[param]))
        except ValueError:
            return None
        row = repository.owner_of(session, param, key)
        return None if row is None else Target(row[0], row[1])
    return None


def _limits(settings: Settings) -> throttle.Limits:
    return throttle.Limits(
        per_ip=settings.audit_denied_per_ip,
        overall=settings.audit_denied_overall,
        window=timedelta(minutes=settings.audit_denied_window_minutes),
    )


def _client_ip(request: Request) -> str:
    return request.client.host if request.client else "unknown"


def record_anonymous(
    own: Session,
    settings: Settings,
    *,
    source_ip: str,
    clinic_id: uuid.UUID | None,
    actor_label: str | None,
    action: str,
    resource: str,
    status_code: int,
    outcome: str,
    resource_id: str | None = None,
    patient_id: uuid.UUID | None = None,
) -> None:
    """The entry of a refused request with no identity (a denied request, a failed sign-in), in ``own``.

    Every such entry passes the one anonymous limit (:mod:`gaitlab.audit.throttle`): beyond it the request is
    only counted, and the counts are written as ``throttled`` entries when their window is over. An entry of a
    clinic (a failed sign-in to one of its accounts) is not anonymous to it and is always itemised, so its
    admin sees every guess; the sign-in back-off bounds how many there can be."""
    decision = throttle.admit(own, source_ip, datetime.now(UTC), _limits(settings))
    for summary in decision.summaries:
        where = f"from {summary.address}" if summary.address else "from all addresses together"
        service.record(
            own,
            actor=None,
            action="throttled",
            resource=f"{summary.count} further denied anonymous requests {where}, counted, not itemised, "
            f"{summary.since.isoformat(timespec='seconds')} to {summary.until.isoformat(timespec='seconds')}",
            resource_id=summary.key[:100],
            outcome="denied",
            status_code=429,
            source_ip=summary.address,
        )
    if not decision.itemise and clinic_id is None:
        return
    service.record(
        own,
        actor=None,
        actor_label=actor_label,
        clinic_id=clinic_id,
        patient_ids=[patient_id],
        action=action,
        resource=resource,
        resource_id=resource_id,
        outcome=outcome,
        status_code=status_code,
        source_ip=source_ip,
    )


def record_refusal(request: Request, own: Session, settings: Settings, action: str, status: int) -> None:
    """The entries of a request that failed with ``status`` (in ``own``, a transaction of its own)."""
    actor: CurrentUser | None = getattr(request.state, "actor", None)
    target = _target(own, request)
    common: dict[str, Any] = {
        "action": action,
        "resource": _resource(request),
        "resource_id": _resource_id(request),
        "status_code": status,
        "source_ip": _client_ip(request),
    }
    if actor is None:
        claimed: UnauthenticatedAs | None = getattr(request.state, "unauthenticated_as", None)
        record_anonymous(
            own,
            settings,
            clinic_id=target.clinic_id if target else (claimed.clinic_id if claimed else None),
            actor_label=f"expired session of {claimed.email}" if claimed else None,
            patient_id=target.patient_id if target else None,
            outcome="denied",
            **common,
        )
        return
    foreign = target is not None and target.clinic_id != actor.clinic_id
    denied = status in (401, 403) or (status == 404 and foreign)
    service.record(
        own,
        actor=actor,
        patient_ids=[target.patient_id if target is not None and not foreign else None],
        outcome="denied" if denied else "failure",
        **common,
    )
    if target is not None and foreign:
        # The clinic whose patient was asked for learns of it (who: an id, not another clinic's e-mail).
        service.record(
            own,
            actor=None,
            actor_type=actor.kind,
            actor_id=str(actor.id),
            actor_label=f"{actor.kind} of another clinic",
            clinic_id=target.clinic_id,
            patient_ids=[target.patient_id],
            outcome="denied",
            **common,
        )


def audited(
    request: Request,
    session: SessionDep,
    units: Annotated[UnitOfWork, Depends(get_units)],
    settings: SettingsDep,
) -> Iterator[AuditContext]:
    ctx = AuditContext()
    try:
        yield ctx
    except Exception as exc:
        action = ctx.action or service.ACTIONS.get(request.method, request.method.lower())
        with record_after_rollback(session, units) as own:
            record_refusal(request, own, settings, action, status_of(exc))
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
    patients = list(dict.fromkeys([*patients, *ctx.also]))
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
    for param in (*_ID_PARAMS, *_ADMIN_ID_PARAMS):
        if param in request.path_params:
            return str(request.path_params[param])
    return None


AuditDep = Annotated[AuditContext, Depends(audited, scope="function")]
AUDITED = Depends(audited, scope="function")
