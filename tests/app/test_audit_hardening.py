"""Issue 22, items 4, 7 and 10: CSV exports defuse formulas; failed sign-ins reach the clinic's admin within the
anonymous-entry limit; the admin routes are audited (403s included) with the status that was sent; the chain
check counts only the caller's clinic."""

from __future__ import annotations

import csv
import io
import uuid
from collections.abc import Callable

import pytest
from apihelpers import PASSWORD, Member, make_visit, upload
from fastapi import FastAPI
from fastapi.testclient import TestClient
from sqlalchemy import create_engine, select, text, update
from sqlalchemy.orm import Session

from gaitlab.audit.service import Verification, record, verify
from gaitlab.csv_export import Fixed, csv_text, safe_cell
from gaitlab.models import Analysis, AuditEvent, Step
from gaitlab.platform.embedded_pg import EmbeddedPostgres

_FORMULA_PATH = '/api/v1/patients/=HYPERLINK("https:"&CHAR(47)&CHAR(47)&"evil.example","open")'


def _since(db_session: Session, start: int) -> list[AuditEvent]:
    db_session.expire_all()
    return list(db_session.scalars(select(AuditEvent).where(AuditEvent.id > start).order_by(AuditEvent.id)))


def _last_id(db_session: Session) -> int:
    return int(db_session.scalar(text("SELECT coalesce(max(id), 0) FROM audit_event")) or 0)


# ---------------------------------------------------------------- item 4: formula injection


@pytest.mark.parametrize("prefix", ["=", "+", "-", "@", "\t", "\r"])
def test_text_that_could_start_a_formula_is_defused(prefix: str) -> None:
    assert safe_cell(f"{prefix}cmd|' /C calc'!A0") == f"'{prefix}cmd|' /C calc'!A0"
    assert safe_cell("ana@clinic.example") == "ana@clinic.example"  # not at the start: text as it is


def test_numbers_the_app_writes_stay_numbers() -> None:
    """The documented choice: negative numbers are numbers, not formulas (a spreadsheet adds them up)."""
    assert safe_cell(-0.25) == "-0.25"
    assert safe_cell(-3) == "-3"
    assert safe_cell(Fixed(-0.12, 4)) == "-0.1200"
    assert safe_cell("-0.25") == "'-0.25"  # the same characters as text (from a request) are defused
    assert safe_cell(None) == ""
    rows = list(csv.reader(io.StringIO(csv_text(["a", "b"], [[Fixed(-1.5, 3), "=1+1"]]))))
    assert rows == [["a", "b"], ["-1.500", "'=1+1"]]


def test_the_audit_export_defuses_a_formula_in_a_requested_path(
    api: TestClient, admin_api: TestClient, client: TestClient
) -> None:
    assert api.get(_FORMULA_PATH).status_code in (404, 422)
    # An e-mail is text from a request too: an account named like a formula, and a failed sign-in to it.
    body = {"email": "=1+2@x.example", "display_name": "@SUM(A1)", "password": PASSWORD}
    assert admin_api.post("/api/v1/users", json=body).status_code == 201
    assert client.post("/api/v1/auth/login", json={**body, "password": "wrong"}).status_code == 401
    exported = admin_api.get("/api/v1/audit/export.csv")
    assert exported.status_code == 200
    rows = list(csv.DictReader(io.StringIO(exported.text)))
    assert rows
    for row in rows:
        for name, cell in row.items():
            assert not cell.startswith(("=", "+", "@", "\t", "\r")), (name, cell)
            assert not cell.startswith("-") or name in ("id", "status_code"), (name, cell)
    probe = [r for r in rows if "HYPERLINK" in r["resource_id"]]
    assert probe, "the probe's request (the id in its URL) is in the export"
    assert all(r["resource_id"].startswith("'=HYPERLINK(") for r in probe)
    assert any(r["actor_label"] == "'=1+2@x.example" for r in rows)


def test_the_steps_csv_defuses_text_and_keeps_negative_numbers(
    api: TestClient, walk_csv: bytes, run_jobs: Callable[[], int], db_session: Session
) -> None:
    visit = make_visit(api)
    created = upload(api, visit.visit_id, walk_csv, analyze="true")
    assert created.status_code == 201, created.text
    analysis_id = uuid.UUID(created.json()["analysis"]["id"])
    assert run_jobs() >= 1
    assert db_session.get(Analysis, analysis_id) is not None
    # A backward step's negative length, and a flag that reads like a formula (flags are text).
    db_session.execute(
        update(Step)
        .where(Step.analysis_id == analysis_id, Step.index == 0)
        .values(length_m=-0.25, flags=["=HYPERLINK(1)"])
    )
    db_session.commit()
    response = api.get(f"/api/v1/analyses/{analysis_id}/steps.csv")
    assert response.status_code == 200
    rows = list(csv.DictReader(io.StringIO(response.text)))
    first = rows[0]
    assert first["length_m"] == "-0.2500"
    assert float(first["length_m"]) == pytest.approx(-0.25, abs=1e-4)
    assert first["flags"] == "'=HYPERLINK(1)"
    assert all(not r["heel_strike_s"].startswith("'") for r in rows)


# ---------------------------------------------------------------- item 7: audit gaps


def test_a_failed_login_is_seen_by_the_admin_of_that_accounts_clinic(
    client: TestClient, admin_api: TestClient, other_admin_api: TestClient, member: Member
) -> None:
    assert (
        client.post("/api/v1/auth/login", json={"email": member.email, "password": "guess"}).status_code
        == 401
    )
    ours = admin_api.get("/api/v1/audit", params={"limit": 1000}).json()["items"]
    failed = [e for e in ours if e["action"] == "login" and e["outcome"] == "failure"]
    assert [(e["actor_label"], e["status_code"]) for e in failed] == [(member.email, 401)]
    theirs = other_admin_api.get("/api/v1/audit", params={"limit": 1000}).json()["items"]
    assert not [e for e in theirs if e["actor_label"] == member.email]


def test_failed_logins_count_against_the_one_anonymous_limit(
    app: FastAPI, db_session: Session, member: Member
) -> None:
    app.state.settings = app.state.settings.model_copy(
        update={
            "audit_denied_per_ip": 3,
            "audit_denied_overall": 100,
            "audit_denied_window_minutes": 10.0,
            "login_max_failures_ip": 100,
        }
    )
    db_session.execute(text("DELETE FROM audit_throttle"))
    db_session.execute(text("DELETE FROM login_throttle"))
    db_session.commit()
    start = _last_id(db_session)
    with TestClient(app, client=("203.0.113.50", 1)) as outsider:
        for n in range(5):
            body = {"email": f"nobody{n}@nowhere.example", "password": "guess"}
            assert outsider.post("/api/v1/auth/login", json=body).status_code == 401
        assert outsider.get("/api/v1/patients").status_code == 401  # the same limit for every kind
    entries = [e for e in _since(db_session, start) if e.source_ip == "203.0.113.50"]
    assert len(entries) == 3
    suppressed = db_session.scalar(
        text("SELECT suppressed FROM audit_throttle WHERE key = 'ip:203.0.113.50'")
    )
    assert suppressed == 3
    # beyond the limit, guesses at a clinic's real account are still itemised in that clinic
    with TestClient(app, client=("203.0.113.50", 1)) as outsider:
        for _ in range(2):
            body = {"email": member.email, "password": "guess"}
            assert outsider.post("/api/v1/auth/login", json=body).status_code == 401
    theirs = [e for e in _since(db_session, start) if e.actor_label == member.email]
    assert len(theirs) == 2
    assert all(e.clinic_id is not None and e.status_code == 401 for e in theirs)


def test_admin_routes_are_audited_with_their_403s(
    api: TestClient, admin_api: TestClient, db_session: Session, member: Member
) -> None:
    start = _last_id(db_session)
    body = {"email": f"new-{uuid.uuid4().hex[:6]}@a.test", "display_name": "New", "password": PASSWORD}
    created = admin_api.post("/api/v1/users", json=body)
    assert created.status_code == 201
    assert admin_api.post("/api/v1/api-clients", json={"name": "EHR"}).status_code == 201
    assert admin_api.get("/api/v1/audit/verify").status_code == 200
    assert api.post("/api/v1/users", json=body).status_code == 403
    assert api.get("/api/v1/audit").status_code == 403
    assert (
        api.put("/api/v1/settings/sensors/EB:94:2C:ED:94:72", json={"location": "left_shank"}).status_code
        == 403
    )
    got = [(e.resource, e.outcome, e.status_code, e.clinic_id) for e in _since(db_session, start)]
    assert got == [
        ("POST /api/v1/users", "success", 201, member.clinic_id),
        ("POST /api/v1/api-clients", "success", 201, member.clinic_id),
        ("GET /api/v1/audit/verify", "success", 200, member.clinic_id),
        ("POST /api/v1/users", "denied", 403, member.clinic_id),
        ("GET /api/v1/audit", "denied", 403, member.clinic_id),
        ("PUT /api/v1/settings/sensors/{device_id}", "denied", 403, member.clinic_id),
    ]
    assert _since(db_session, start)[-1].resource_id == "EB:94:2C:ED:94:72"
    assert verify(db_session).ok


def test_input_the_database_refused_is_recorded_with_the_422_that_was_sent(
    api: TestClient, db_session: Session
) -> None:
    start = _last_id(db_session)
    response = api.post("/api/v1/patients", json={"mrn": "NUL-1", "name": "Ada\u0000Example"})
    assert response.status_code == 422, response.text
    (entry,) = _since(db_session, start)
    assert (entry.outcome, entry.status_code) == ("failure", 422)


# ---------------------------------------------------------------- item 10: the chain check is per clinic


def test_verify_counts_only_the_callers_clinic(
    api: TestClient, admin_api: TestClient, other_admin_api: TestClient, db_session: Session, member: Member
) -> None:
    make_visit(api)
    mine = admin_api.get("/api/v1/audit/verify").json()
    theirs = other_admin_api.get("/api/v1/audit/verify").json()
    db_session.expire_all()

    def count(clinic_id: uuid.UUID | None) -> int:
        where = AuditEvent.clinic_id == clinic_id
        return len(db_session.scalars(select(AuditEvent.id).where(where)).all())

    other_clinic = db_session.scalar(
        select(AuditEvent.clinic_id)
        .where(AuditEvent.resource == "GET /api/v1/audit/verify")
        .where(AuditEvent.clinic_id != member.clinic_id)
        .order_by(AuditEvent.id.desc())
        .limit(1)
    )
    assert mine["ok"]
    assert theirs["ok"]
    # what each clinic had before its own check (whose entry is written after it)
    assert mine["checked"] == count(member.clinic_id) - 1
    assert theirs["checked"] == count(other_clinic) - 1
    assert theirs["checked"] < mine["checked"]  # clinic A made a patient and a visit; B did nothing


def test_verify_of_one_clinic_names_only_its_own_entries(pg_cluster: EmbeddedPostgres) -> None:
    """A break at another clinic's entry: the caller learns that its later entries cannot be trusted, and the
    first of them — not the other clinic's id or count (a superuser switches the append-only trigger off)."""
    engine = create_engine(pg_cluster.url)
    a, b = uuid.uuid4(), uuid.uuid4()
    try:
        with Session(engine) as session:

            def entry(clinic: uuid.UUID) -> int:
                (row,) = record(
                    session,
                    actor=None,
                    clinic_id=clinic,
                    action="read",
                    resource="GET x",
                    outcome="success",
                    status_code=200,
                )
                return row.id

            a1, b1, b2, a2 = entry(a), entry(b), entry(b), entry(a)
            assert verify(session, clinic_id=a) == Verification(True, 2, None, None)
            assert verify(session, clinic_id=b).checked == 2
            session.execute(text("ALTER TABLE audit_event DISABLE TRIGGER audit_event_no_update_delete"))
            session.execute(text("UPDATE audit_event SET resource = 'tampered' WHERE id = :id"), {"id": b1})
            session.execute(text("ALTER TABLE audit_event ENABLE TRIGGER audit_event_no_update_delete"))
            session.expire_all()
            seen_by_a = verify(session, clinic_id=a)
            assert (seen_by_a.ok, seen_by_a.checked, seen_by_a.first_bad_id) == (False, 1, a2)
            assert "another clinic" in (seen_by_a.reason or "")
            seen_by_b = verify(session, clinic_id=b)
            assert (seen_by_b.ok, seen_by_b.checked, seen_by_b.first_bad_id) == (False, 0, b1)
            assert a1 < b1 < b2 < a2
            session.rollback()
    finally:
        engine.dispose()
