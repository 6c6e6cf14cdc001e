"""A refused request keeps its trace and nothing else (:func:`gaitlab.db.record_after_rollback`).

The reference is the database itself: the row counts of every table before and after the request, and the
rows the request wrote before it was refused, read back from the database."""

from __future__ import annotations

import uuid
from datetime import UTC, datetime, timedelta
from typing import Any

import pytest
from apihelpers import PASSWORD, Member
from fastapi.testclient import TestClient
from sqlalchemy import func, select
from sqlalchemy.orm import Session

from gaitlab.auth import repository as auth_repository
from gaitlab.auth import service as auth_service
from gaitlab.errors import ApiError
from gaitlab.models import AuditEvent, Base, User, UserSession
from gaitlab.users import repository as users_repository
from gaitlab.users import service as users_service

LOGIN = "/api/v1/auth/login"


def _counts(db_session: Session) -> dict[str, int]:
    return {
        table.name: db_session.scalar(select(func.count()).select_from(table)) or 0
        for table in Base.metadata.sorted_tables
    }


def _changed(before: dict[str, int], after: dict[str, int]) -> dict[str, int]:
    return {name: after[name] - before[name] for name in before if after[name] != before[name]}


def _login_failures(db_session: Session, email: str) -> list[AuditEvent]:
    return list(
        db_session.scalars(
            select(AuditEvent).where(
                AuditEvent.action == "login", AuditEvent.actor_label == email, AuditEvent.outcome == "failure"
            )
        ).all()
    )


def test_a_refused_sign_in_leaves_its_audit_row_and_no_other_change(
    client: TestClient, db_session: Session, member: Member
) -> None:
    user_before = db_session.execute(
        select(User.display_name, User.totp_last_counter, User.deactivated_at).where(
            User.id == member.user_id
        )
    ).one()
    before = _counts(db_session)

    response = client.post(LOGIN, json={"email": member.email, "password": "not the password"})

    assert response.status_code == 401, response.text
    assert response.json()["error"] == "invalid_credentials"
    entries = _login_failures(db_session, member.email)
    assert len(entries) == 1
    assert (entries[0].clinic_id, entries[0].status_code) == (member.clinic_id, 401)
    # The refusal's traces: its audit row, the sign-in throttle's counters (pair, address, e-mail) and the
    # anonymous-entry limit's counters; no session, no other row.
    changed = _changed(before, _counts(db_session))
    assert changed.pop("audit_event") == 1
    assert changed.pop("login_throttle") == 3
    assert set(changed) <= {"audit_throttle"}
    db_session.expire_all()
    assert (
        db_session.execute(
            select(User.display_name, User.totp_last_counter, User.deactivated_at).where(
                User.id == member.user_id
            )
        ).one()
        == user_before
    )


def test_what_a_refused_sign_in_wrote_before_the_refusal_is_not_kept(
    client: TestClient, db_session: Session, member: Member, monkeypatch: pytest.MonkeyPatch
) -> None:
    def writes_then_refuses(session: Session, email: str, *_: Any, **__: Any) -> auth_service.SignIn:
        user = auth_repository.user_by_email(session, email)
        assert user is not None
        now = datetime.now(UTC)
        auth_repository.add_session(session, user.id, "f" * 64, now, now + timedelta(hours=1), False)
        user.display_name = "written by the refused request"
        session.flush()
        raise ApiError(401, "invalid_credentials", "refused after writing")

    monkeypatch.setattr(auth_service, "login", writes_then_refuses)

    response = client.post(LOGIN, json={"email": member.email, "password": PASSWORD})

    assert response.status_code == 401, response.text
    assert len(_login_failures(db_session, member.email)) == 1
    db_session.expire_all()
    assert db_session.scalar(select(func.count()).where(UserSession.user_id == member.user_id)) == 0
    assert db_session.scalar(select(User.display_name).where(User.id == member.user_id)) != (
        "written by the refused request"
    )


def test_an_audited_route_that_fails_after_writing_keeps_only_its_audit_entry(
    admin_api: TestClient, db_session: Session, member: Member, monkeypatch: pytest.MonkeyPatch
) -> None:
    email = f"written-{uuid.uuid4().hex[:6]}@test.test"

    def writes_then_fails(session: Session, admin: Any, body: Any) -> User:
        users_repository.add_user(
            session,
            User(clinic_id=admin.clinic_id, email=email, display_name="x", password_hash="x", role="viewer"),
        )
        raise ApiError(409, "conflict", "failed after writing")

    monkeypatch.setattr(users_service, "create_user", writes_then_fails)
    before = _counts(db_session)
    body = {"email": "new@test.test", "display_name": "New", "password": "a long enough password"}

    response = admin_api.post("/api/v1/users", json=body)

    assert response.status_code == 409, response.text
    entry = db_session.scalars(
        select(AuditEvent).where(AuditEvent.resource == "POST /api/v1/users").order_by(AuditEvent.id.desc())
    ).first()
    assert entry is not None
    assert (entry.outcome, entry.status_code, entry.clinic_id) == ("failure", 409, member.clinic_id)
    assert _changed(before, _counts(db_session)) == {"audit_event": 1}
    assert db_session.scalar(select(func.count()).where(User.email == email)) == 0
