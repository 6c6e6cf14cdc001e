"""Audit trail (one entry per patient, append-only, hash chain, exports) and the FHIR endpoints and push."""

from __future__ import annotations

import csv
import importlib.util
import io
import sys
import uuid
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import psycopg
import pyotp
import pytest
from apihelpers import Member, add_user, make_visit, signed_in, upload
from fastapi import FastAPI
from fastapi.testclient import TestClient
from fhir.resources.R4B import get_fhir_model_class
from fhir.resources.R4B.bundle import Bundle
from sqlalchemy import create_engine, select, text
from sqlalchemy.exc import DBAPIError
from sqlalchemy.orm import Session

from gaitlab.audit.service import record, verify
from gaitlab.auth.service import CurrentUser
from gaitlab.models import AuditEvent
from gaitlab.platform.embedded_pg import EmbeddedPostgres, RoleUrls


@pytest.fixture
def admin_api(app: FastAPI, db_session: Session, member: Member) -> Iterator[TestClient]:
    secret = pyotp.random_base32()
    admin = add_user(db_session, member.clinic_id, "admin", totp_secret=secret)
    with signed_in(app, admin, totp=pyotp.TOTP(secret).now()) as client:
        yield client


def _events(db_session: Session, member: Member) -> list[AuditEvent]:
    return list(
        db_session.scalars(
            select(AuditEvent).where(AuditEvent.clinic_id == member.clinic_id).order_by(AuditEvent.id)
        )
    )


def test_reads_writes_and_lists_are_audited_per_patient(
    api: TestClient, other_api: TestClient, db_session: Session, member: Member
) -> None:
    a = make_visit(api, mrn="A-1")
    b = make_visit(api, mrn="A-2")
    before = len(_events(db_session, member))
    assert api.post("/api/v1/patients/search", json={"q": "A-"}).json()["total"] == 2
    listed = _events(db_session, member)[before:]
    assert len(listed) == 2  # one entry per patient returned
    assert {str(e.patient_id) for e in listed} == {a.patient_id, b.patient_id}
    assert all(e.action == "read" and e.outcome == "success" for e in listed)
    assert {e.resource for e in listed} == {"POST /api/v1/patients/search"}
    assert "A-" not in repr([e.resource for e in listed])  # no search text in the trail
    before = len(_events(db_session, member))
    assert api.get("/api/v1/patients").json()["total"] == 2
    listed = _events(db_session, member)[before:]
    assert {str(e.patient_id) for e in listed} == {a.patient_id, b.patient_id}
    assert {(e.action, e.resource) for e in listed} == {("read", "GET /api/v1/patients")}
    before = len(_events(db_session, member))
    assert api.post("/api/v1/patients/search", json={"q": "nobody"}).json()["total"] == 0
    empty = _events(db_session, member)[before:]
    assert [(e.patient_id, e.action) for e in empty] == [(None, "read")]  # an empty search: one entry
    api.get(f"/api/v1/visits/{a.visit_id}")
    last = _events(db_session, member)[-1]
    assert str(last.patient_id) == a.patient_id
    assert last.actor_label == member.email
    assert last.source_ip == "testclient"
    assert last.occurred_at.utcoffset() is not None
    api.patch(f"/api/v1/patients/{a.patient_id}", json={"notes": "x"})
    assert _events(db_session, member)[-1].action == "update"
    # another clinic's attempt is denied: an entry under the caller's clinic (not naming this clinic's patient)
    # and one under this clinic, naming the patient (tests/app/test_audit_denied.py has the details)
    assert other_api.get(f"/api/v1/patients/{a.patient_id}").status_code == 404
    theirs, ours = db_session.scalars(select(AuditEvent).order_by(AuditEvent.id.desc()).limit(2)).all()[::-1]
    assert (theirs.outcome, theirs.status_code, theirs.patient_id) == ("denied", 404, None)
    assert theirs.clinic_id != member.clinic_id
    assert (ours.outcome, ours.clinic_id, str(ours.patient_id)) == ("denied", member.clinic_id, a.patient_id)
    assert api.delete(f"/api/v1/patients/{b.patient_id}").status_code == 204
    deleted = _events(db_session, member)[-1]
    assert deleted.action == "delete"
    assert str(deleted.patient_id) == b.patient_id
    assert verify(db_session).ok


def test_audit_is_append_only(api: TestClient, db_session: Session) -> None:
    """The application's role may not change the trail (no privilege, not the owner)."""
    make_visit(api)
    for statement in (
        "UPDATE audit_event SET outcome = 'x'",
        "DELETE FROM audit_event",
        "TRUNCATE audit_event",
        "ALTER TABLE audit_event DISABLE TRIGGER audit_event_no_update_delete",
    ):
        with pytest.raises(DBAPIError) as refused, db_session.begin_nested():
            db_session.execute(text(statement))
        assert isinstance(refused.value.orig, psycopg.errors.InsufficientPrivilege), statement
    grants = db_session.execute(
        text(
            "SELECT privilege_type FROM information_schema.role_table_grants "
            "WHERE table_name = 'audit_event' AND grantee = 'PUBLIC'"
        )
    ).all()
    assert not {"UPDATE", "DELETE", "TRUNCATE"} & {g[0] for g in grants}


def test_even_the_owner_meets_the_append_only_trigger(db_roles: RoleUrls, database_url: str) -> None:
    engine = create_engine(db_roles.owner)
    try:
        for statement in (
            "UPDATE audit_event SET outcome = 'x'",
            "DELETE FROM audit_event",
            "TRUNCATE audit_event",
        ):
            with Session(engine) as session:
                actor = CurrentUser(uuid.uuid4(), uuid.uuid4(), "x@test", "X", "clinician")
                record(
                    session, actor=actor, action="read", resource="GET x", outcome="success", status_code=200
                )
                with pytest.raises(DBAPIError, match="append-only") as refused:
                    session.execute(text(statement))
                assert isinstance(refused.value.orig, psycopg.errors.InsufficientPrivilege)
                session.rollback()
    finally:
        engine.dispose()


def test_tampering_breaks_the_hash_chain(pg_cluster: EmbeddedPostgres, database_url: str) -> None:
    """A superuser can switch the trigger off; the chain still shows the change."""
    engine = create_engine(pg_cluster.url)
    try:
        with Session(engine) as session:
            actor = CurrentUser(uuid.uuid4(), uuid.uuid4(), "x@test", "X", "clinician")
            for _ in range(3):
                record(
                    session, actor=actor, action="read", resource="GET x", outcome="success", status_code=200
                )
            assert verify(session).ok
            target = session.scalars(
                select(AuditEvent.id).order_by(AuditEvent.id.desc()).offset(1).limit(1)
            ).one()
            session.execute(text("ALTER TABLE audit_event DISABLE TRIGGER audit_event_no_update_delete"))
            session.execute(
                text("UPDATE audit_event SET actor_label = 'someone else' WHERE id = :id"), {"id": target}
            )
            session.execute(text("ALTER TABLE audit_event ENABLE TRIGGER audit_event_no_update_delete"))
            session.expire_all()
            result = verify(session)
            assert not result.ok
            assert result.first_bad_id == target
            session.rollback()
    finally:
        engine.dispose()


def test_admin_views_and_exports_the_trail(
    api: TestClient, admin_api: TestClient, db_session: Session, member: Member
) -> None:
    visit = make_visit(api)
    assert api.get("/api/v1/audit").status_code == 403
    page = admin_api.get("/api/v1/audit", params={"patient_id": visit.patient_id}).json()
    assert page["total"] >= 2
    assert {e["patient_id"] for e in page["items"]} == {visit.patient_id}
    exported = admin_api.get("/api/v1/audit/export.csv")
    assert exported.headers["content-type"].startswith("text/csv")
    rows = list(csv.DictReader(io.StringIO(exported.text)))
    assert rows
    assert {"occurred_at", "actor_label", "patient_id", "outcome", "hash", "prev_hash"} <= set(rows[0])
    fhir = admin_api.get("/api/v1/audit/export.fhir", params={"patient_id": visit.patient_id})
    assert fhir.headers["content-type"].startswith("application/fhir+json")
    bundle = fhir.json()
    Bundle.model_validate(bundle)
    for entry in bundle["entry"]:
        get_fhir_model_class("AuditEvent").model_validate(entry["resource"])
    assert any(
        e["what"].get("reference") == f"Patient/{visit.patient_id}"
        for e in bundle["entry"][0]["resource"]["entity"]
    )
    assert admin_api.get("/api/v1/audit/verify").json()["ok"] is True


# -- FHIR endpoints ----------------------------------------------------------------------------------------


def _validate(bundle: dict[str, Any]) -> None:
    Bundle.model_validate(bundle)
    for entry in bundle["entry"]:
        resource = entry["resource"]
        get_fhir_model_class(resource["resourceType"]).model_validate(resource)


@pytest.fixture
def analysed(api: TestClient, walk_csv: bytes, run_jobs: Callable[[], int]) -> Any:
    visit = make_visit(api)
    assert upload(api, visit.visit_id, walk_csv, analyze="true").status_code == 201
    run_jobs()
    return visit


def test_patient_and_visit_fhir_bundles(api: TestClient, other_api: TestClient, analysed: Any) -> None:
    for path, filed in (
        (f"/api/v1/patients/{analysed.patient_id}/fhir", "fhir_MRN-1_all-visits.fhir.json"),
        (f"/api/v1/visits/{analysed.visit_id}/fhir", "fhir_MRN-1_2026-03-01.fhir.json"),
    ):
        response = api.get(path)
        assert response.status_code == 200, response.text
        # a file name a clinician can file: MRN and (a visit's) date, not the record's id
        assert f"filename*=UTF-8''{filed}" in response.headers["content-disposition"]
        assert response.headers["content-type"].startswith("application/fhir+json")
        assert response.headers["cache-control"] == "no-store"
        bundle = response.json()
        _validate(bundle)
        types = [e["resource"]["resourceType"] for e in bundle["entry"]]
        assert {"Patient", "Device", "DocumentReference", "Observation", "Provenance"} <= set(types)
        patient = next(e["resource"] for e in bundle["entry"] if e["resource"]["resourceType"] == "Patient")
        assert any(
            i.get("value") == "MRN-1" and i["system"].startswith("urn:test:") for i in patient["identifier"]
        )
        assert other_api.get(path).status_code == 404
    fresh = make_visit(api, mrn="MRN-2")
    assert api.get(f"/api/v1/visits/{fresh.visit_id}/fhir").status_code == 409


def _fake_fhir_server_module() -> Any:
    path = Path(__file__).resolve().parents[1] / "fhir" / "conftest.py"
    spec = importlib.util.spec_from_file_location("gaitlab_tests_fhir_conftest", path)
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def test_push_to_the_ehr_is_idempotent(app: FastAPI, api: TestClient, analysed: Any) -> None:
    url = f"/api/v1/patients/{analysed.patient_id}/fhir/push"
    unconfigured = api.post(url)
    assert unconfigured.status_code == 503
    assert unconfigured.json()["error"] == "ehr_not_configured"  # not the busy database's service_unavailable
    fixture = _fake_fhir_server_module().fhir_server
    server_gen = (
        fixture.__wrapped__() if hasattr(fixture, "__wrapped__") else fixture.__pytest_wrapped__.obj()
    )
    server = next(server_gen)
    try:
        app.state.settings = app.state.settings.model_copy(update={"ehr_fhir_base_url": server.base_url})
        first = api.post(url)
        assert first.status_code == 200, first.text
        assert first.json()["created"] == first.json()["entries"] > 5
        counts = dict(server.count())
        second = api.post(url)
        assert second.status_code == 200
        assert second.json()["created"] == 0
        assert dict(server.count()) == counts
    finally:
        next(server_gen, None)
