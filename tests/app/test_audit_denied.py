"""Refused attempts on patient data are audited: 401 (no, expired or forged credentials), 403 (role, CSRF) and
another clinic's ids — with the route, the id, the address and the patient — in the hash chain, in a
transaction of their own, and, for anonymous callers, bounded per address and overall."""

from __future__ import annotations

import uuid

import pytest
from apihelpers import Member, add_user, make_visit, signed_in
from fastapi import FastAPI
from fastapi.testclient import TestClient
from sqlalchemy import Engine, create_engine, select, text
from sqlalchemy.orm import Session

from gaitlab.app import create_app
from gaitlab.audit.service import verify
from gaitlab.audit.throttle import ip_key
from gaitlab.config import Settings
from gaitlab.db import get_db_engine
from gaitlab.models import AuditEvent


def _newest(db_session: Session, n: int = 1) -> list[AuditEvent]:
    db_session.expire_all()
    rows = db_session.scalars(select(AuditEvent).order_by(AuditEvent.id.desc()).limit(n)).all()
    return list(reversed(rows))


def test_an_anonymous_read_of_a_patient_is_denied_and_recorded_for_that_clinic(
    api: TestClient, client: TestClient, db_session: Session, member: Member
) -> None:
    visit = make_visit(api)
    assert client.get(f"/api/v1/patients/{visit.patient_id}").status_code == 401
    (entry,) = _newest(db_session)
    assert (entry.outcome, entry.status_code, entry.action) == ("denied", 401, "read")
    assert (entry.actor_type, entry.actor_id, entry.actor_label) == ("anonymous", None, None)
    assert entry.resource == "GET /api/v1/patients/{patient_id}"
    assert entry.resource_id == visit.patient_id
    assert str(entry.patient_id) == visit.patient_id
    assert entry.clinic_id == member.clinic_id  # the clinic's admin sees it
    assert entry.source_ip == "testclient"
    # any id the URL names leads to its patient: a visit's
    assert client.patch(f"/api/v1/visits/{visit.visit_id}", json={"notes": "x"}).status_code == 401
    (entry,) = _newest(db_session)
    assert (entry.action, entry.resource_id, str(entry.patient_id)) == (
        "update",
        visit.visit_id,
        visit.patient_id,
    )
    assert verify(db_session).ok


def test_anonymous_attempts_naming_no_patient_are_recorded_without_one(
    client: TestClient, db_session: Session
) -> None:
    assert client.get("/api/v1/patients").status_code == 401
    (entry,) = _newest(db_session)
    assert (entry.outcome, entry.resource, entry.clinic_id, entry.patient_id) == (
        "denied",
        "GET /api/v1/patients",
        None,
        None,
    )
    unknown = str(uuid.uuid4())
    assert client.get(f"/api/v1/patients/{unknown}/trends").status_code == 401
    (entry,) = _newest(db_session)
    assert (entry.resource_id, entry.patient_id, entry.clinic_id) == (unknown, None, None)
    assert client.get("/api/v1/patients/not-a-uuid").status_code == 401
    assert _newest(db_session)[0].resource_id == "not-a-uuid"


def test_an_expired_session_and_a_forged_token_are_denied_and_recorded(
    app: FastAPI, api: TestClient, db_session: Session, member: Member
) -> None:
    visit = make_visit(api)
    db_session.execute(
        text("UPDATE user_session SET last_seen_at = now() - interval '1 day' WHERE user_id = :u"),
        {"u": member.user_id},
    )
    assert api.get(f"/api/v1/patients/{visit.patient_id}").status_code == 401
    (entry,) = _newest(db_session)
    assert (entry.outcome, entry.actor_type, entry.actor_label) == (
        "denied",
        "anonymous",
        f"expired session of {member.email}",
    )
    assert (entry.clinic_id, str(entry.patient_id)) == (member.clinic_id, visit.patient_id)

    with TestClient(app) as forger:
        bearer = {"Authorization": "Bearer not.a.jwt"}
        assert forger.get(f"/api/v1/visits/{visit.visit_id}", headers=bearer).status_code == 401
        (entry,) = _newest(db_session)
        assert (entry.outcome, entry.status_code, entry.actor_type) == ("denied", 401, "anonymous")
        assert str(entry.patient_id) == visit.patient_id
        # a cookie no session ever had
        forger.cookies.set("gaitlab_session", "forged")
        assert forger.get(f"/api/v1/patients/{visit.patient_id}").status_code == 401
        assert _newest(db_session)[0].actor_label is None
    assert verify(db_session).ok


def test_forbidden_roles_and_missing_csrf_are_denied_with_the_caller_named(
    app: FastAPI, api: TestClient, db_session: Session, member: Member
) -> None:
    visit = make_visit(api)
    viewer = add_user(db_session, member.clinic_id, "viewer")
    with signed_in(app, viewer) as viewer_api:
        assert (
            viewer_api.patch(f"/api/v1/patients/{visit.patient_id}", json={"notes": "x"}).status_code == 403
        )
    (entry,) = _newest(db_session)
    assert (entry.outcome, entry.status_code, entry.action) == ("denied", 403, "update")
    assert (entry.actor_type, entry.actor_id, entry.actor_label) == (
        "user",
        str(viewer.user_id),
        viewer.email,
    )
    assert (entry.clinic_id, str(entry.patient_id)) == (member.clinic_id, visit.patient_id)

    response = api.delete(f"/api/v1/patients/{visit.patient_id}", headers={"X-CSRF-Token": ""})
    assert response.status_code == 403
    (entry,) = _newest(db_session)
    assert (entry.outcome, entry.action, entry.actor_label) == ("denied", "delete", member.email)
    assert api.get(f"/api/v1/patients/{visit.patient_id}").status_code == 200  # nothing was deleted


def test_another_clinic_is_denied_and_both_clinics_see_it(
    api: TestClient, other_api: TestClient, db_session: Session, member: Member
) -> None:
    visit = make_visit(api)
    assert other_api.get(f"/api/v1/visits/{visit.visit_id}").status_code == 404
    theirs, ours = _newest(db_session, 2)
    assert theirs.clinic_id != member.clinic_id
    assert (theirs.outcome, theirs.status_code, theirs.patient_id) == ("denied", 404, None)
    assert theirs.resource_id == visit.visit_id
    assert str(theirs.actor_label).startswith("clinician@b")
    assert (ours.outcome, ours.clinic_id, str(ours.patient_id)) == (
        "denied",
        member.clinic_id,
        visit.patient_id,
    )
    assert (ours.actor_type, ours.actor_id, ours.actor_label) == (
        "user",
        theirs.actor_id,
        "user of another clinic",
    )
    # an id that exists nowhere is a plain failure of the caller's (one entry)
    assert other_api.get(f"/api/v1/visits/{uuid.uuid4()}").status_code == 404
    (entry,) = _newest(db_session)
    assert (entry.outcome, entry.clinic_id) == ("failure", theirs.clinic_id)
    assert verify(db_session).ok


def test_a_validation_error_is_a_failure_with_its_status(api: TestClient, db_session: Session) -> None:
    visit = make_visit(api)
    response = api.patch(f"/api/v1/patients/{visit.patient_id}", json={"height_m": "tall"})
    assert response.status_code == 422
    (entry,) = _newest(db_session)
    assert (entry.outcome, entry.status_code, str(entry.patient_id)) == ("failure", 422, visit.patient_id)


# ---------------------------------------------------------------- bounded


@pytest.fixture
def limited_app(app: FastAPI, db_session: Session) -> FastAPI:
    settings = app.state.settings
    app.state.settings = settings.model_copy(
        update={"audit_denied_per_ip": 3, "audit_denied_overall": 5, "audit_denied_window_minutes": 10.0}
    )
    db_session.execute(text("DELETE FROM audit_throttle"))  # counts other runs committed (rolled back after)
    db_session.commit()  # a savepoint of the test's transaction
    return app


def _anonymous(app: FastAPI, ip: str) -> TestClient:
    return TestClient(app, client=(ip, 40000))


def _count(db_session: Session, **where: object) -> int:
    db_session.expire_all()
    query = select(AuditEvent)
    for name, value in where.items():
        query = query.where(getattr(AuditEvent, name) == value)
    return len(db_session.scalars(query.where(AuditEvent.id > _START)).all())


_START = 0


def test_anonymous_denied_entries_are_bounded_per_address_and_overall(
    limited_app: FastAPI, db_session: Session
) -> None:
    global _START
    _START = db_session.scalar(text("SELECT coalesce(max(id), 0) FROM audit_event")) or 0
    a, b = "203.0.113.7", "2001:db8:1:2:aaaa::1"
    with _anonymous(limited_app, a) as from_a:
        for _ in range(6):
            assert (
                from_a.get("/api/v1/patients").status_code == 401
            )  # always answered: only the log is bounded
    assert _count(db_session, source_ip=a, outcome="denied") == 3
    with _anonymous(limited_app, b) as from_b:
        for _ in range(4):
            assert from_b.get("/api/v1/patients").status_code == 401
    assert _count(db_session, source_ip=b) == 2  # 5 in all: the overall bound
    counters = dict(db_session.execute(text("SELECT key, suppressed FROM audit_throttle")).all())
    assert counters == {"anonymous:*": 2, "ip:203.0.113.7": 3, "ip:2001:db8:1:2::/64": 0}
    # the window ends: the next denied request states the counts and is itemised again
    db_session.execute(text("UPDATE audit_throttle SET window_start = window_start - interval '11 minutes'"))
    db_session.commit()  # a savepoint: the refused request rolls back its own work, not this
    with _anonymous(limited_app, "2001:db8:1:2:bbbb::9") as same_64:
        assert same_64.get("/api/v1/patients").status_code == 401
    summaries = {
        e.resource_id: e
        for e in db_session.scalars(
            select(AuditEvent).where(AuditEvent.id > _START, AuditEvent.action == "throttled")
        )
    }
    assert set(summaries) == {"anonymous:*", "ip:203.0.113.7"}
    assert summaries["ip:203.0.113.7"].resource.startswith(
        "3 further denied anonymous requests from 203.0.113.7"
    )
    assert summaries["ip:203.0.113.7"].source_ip == "203.0.113.7"
    assert summaries["anonymous:*"].resource.startswith(
        "2 further denied anonymous requests from all addresses"
    )
    assert all((e.outcome, e.status_code) == ("denied", 429) for e in summaries.values())
    assert _count(db_session, source_ip="2001:db8:1:2:bbbb::9", action="read") == 1
    keys = set(db_session.scalars(text("SELECT key FROM audit_throttle")))
    assert keys == {"anonymous:*", "ip:2001:db8:1:2::/64"}  # the expired per-address rows are gone
    assert verify(db_session).ok


def test_a_signed_in_callers_refusals_are_all_itemised(
    limited_app: FastAPI, api: TestClient, db_session: Session, member: Member
) -> None:
    """Accountable callers are not bounded (their successful requests are not either)."""
    visit = make_visit(api)
    with signed_in(limited_app, add_user(db_session, member.clinic_id, "viewer")) as viewer:
        for _ in range(7):
            assert viewer.delete(f"/api/v1/patients/{visit.patient_id}").status_code == 403
    assert [e.outcome for e in _newest(db_session, 7)] == ["denied"] * 7
    assert db_session.scalar(text("SELECT count(*) FROM audit_throttle")) == 0


@pytest.mark.parametrize(
    ("ip", "key"),
    [
        ("203.0.113.7", "ip:203.0.113.7"),
        ("2001:db8::1", "ip:2001:db8::/64"),
        ("2001:db8::ffff:1", "ip:2001:db8::/64"),
        ("::ffff:198.51.100.2", "ip:198.51.100.2"),
        ("testclient", "ip:testclient"),
        (None, "ip:unknown"),
    ],
)
def test_addresses_are_counted_by_host_or_ipv6_64(ip: str | None, key: str) -> None:
    assert ip_key(ip) == key


# ---------------------------------------------------------------- survives the request's rollback


@pytest.fixture
def real_app(engine: Engine, tmp_path_factory: pytest.TempPathFactory) -> FastAPI:
    """The application with its real sessions and units of work (committing), as the app role."""
    application = create_app(
        Settings(database_url="postgresql+psycopg://unused", var_dir=tmp_path_factory.mktemp("v"))
    )
    application.dependency_overrides[get_db_engine] = lambda: engine
    return application


def test_the_denied_entry_is_committed_in_its_own_transaction(real_app: FastAPI, engine: Engine) -> None:
    named = str(uuid.uuid4())
    with TestClient(real_app, client=(f"198.51.100.{uuid.uuid4().int % 200 + 1}", 1)) as anonymous:
        assert anonymous.delete(f"/api/v1/patients/{named}").status_code == 401
    fresh = create_engine(engine.url)
    try:
        with Session(fresh) as session:
            found = session.scalars(select(AuditEvent).where(AuditEvent.resource_id == named)).all()
            assert [(e.outcome, e.action, e.status_code) for e in found] == [("denied", "delete", 401)]
    finally:
        fresh.dispose()
