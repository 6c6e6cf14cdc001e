"""Issue 22, item 8: an admin removes access — deactivates and reactivates a user, resets another user's TOTP,
revokes an EHR client together with its live tokens — admins only, within the clinic, audited."""

from __future__ import annotations

import uuid
from typing import Any

import pyotp
import pytest
from apihelpers import PASSWORD, Member, add_user, make_visit, signed_in
from fastapi import FastAPI
from fastapi.testclient import TestClient
from sqlalchemy import select, text
from sqlalchemy.orm import Session

from gaitlab.models import AuditEvent, User


def _login(client: TestClient, email: str, **extra: str) -> int:
    return client.post("/api/v1/auth/login", json={"email": email, "password": PASSWORD, **extra}).status_code


def _newest(db_session: Session) -> AuditEvent:
    db_session.expire_all()
    return db_session.scalars(select(AuditEvent).order_by(AuditEvent.id.desc()).limit(1)).one()


def test_a_deactivated_user_is_signed_out_at_once_and_cannot_sign_in_until_reactivated(
    app: FastAPI,
    api: TestClient,
    admin_api: TestClient,
    client: TestClient,
    member: Member,
    db_session: Session,
) -> None:
    assert api.get("/api/v1/patients").status_code == 200
    done = admin_api.post(f"/api/v1/users/{member.user_id}/deactivate")
    assert done.status_code == 200, done.text
    assert (done.json()["active"], done.json()["deactivated_at"] is not None) == (False, True)
    entry = _newest(db_session)
    assert (entry.resource, entry.resource_id, entry.outcome, entry.status_code) == (
        "POST /api/v1/users/{user_id}/deactivate",
        str(member.user_id),
        "success",
        200,
    )
    assert api.get("/api/v1/patients").status_code == 401  # the live session ended with it
    refused = client.post("/api/v1/auth/login", json={"email": member.email, "password": PASSWORD})
    assert refused.status_code == 401
    assert refused.json()["error"] == "invalid_credentials"  # as for an unknown e-mail
    listed = {u["id"]: u for u in admin_api.get("/api/v1/users").json()["items"]}
    assert listed[str(member.user_id)]["active"] is False
    again = admin_api.post(f"/api/v1/users/{member.user_id}/reactivate")
    assert again.status_code == 200
    assert again.json()["active"] is True
    assert _login(client, member.email) == 200


def test_an_admin_resets_another_users_totp(
    app: FastAPI, admin_api: TestClient, member: Member, db_session: Session
) -> None:
    secret = pyotp.random_base32()
    other_admin = add_user(db_session, member.clinic_id, "admin", totp_secret=secret)
    with signed_in(app, other_admin, totp=pyotp.TOTP(secret).now()) as theirs:
        assert theirs.get("/api/v1/users").status_code == 200
        reset = admin_api.post(f"/api/v1/users/{other_admin.user_id}/totp-reset")
        assert reset.status_code == 200, reset.text
        assert reset.json()["totp_enabled"] is False
        assert theirs.get("/api/v1/users").status_code == 401  # signed out everywhere
    db_session.expire_all()
    row = db_session.get(User, other_admin.user_id)
    assert row is not None
    assert (row.totp_secret, row.totp_pending_secret, row.totp_confirmed_at) == (None, None, None)
    with TestClient(app) as fresh:
        assert _login(fresh, other_admin.email) == 200  # the password alone signs in now …
        fresh.headers["X-CSRF-Token"] = fresh.cookies["gaitlab_csrf"]
        assert fresh.get("/api/v1/users").status_code == 403  # … with no admin rights until enrolled again
    assert _newest(db_session).resource == "GET /api/v1/users"


@pytest.fixture
def ehr(admin_api: TestClient) -> dict[str, Any]:
    created = admin_api.post("/api/v1/api-clients", json={"name": "EHR", "scopes": ["patient/*.read"]})
    assert created.status_code == 201, created.text
    return dict(created.json())


def _token(client: TestClient, ehr: dict[str, Any]) -> Any:
    form = {
        "grant_type": "client_credentials",
        "client_id": ehr["client_id"],
        "client_secret": ehr["client_secret"],
    }
    return client.post("/api/v1/oauth/token", data=form)


def test_revoking_a_client_refuses_its_live_tokens_at_once(
    app: FastAPI,
    api: TestClient,
    admin_api: TestClient,
    client: TestClient,
    ehr: dict[str, Any],
    db_session: Session,
) -> None:
    visit = make_visit(api)
    issued = _token(client, ehr)
    assert issued.status_code == 200
    bearer = {"Authorization": f"Bearer {issued.json()['access_token']}"}
    with TestClient(app) as system:
        assert system.get(f"/api/v1/patients/{visit.patient_id}", headers=bearer).status_code == 200
        revoked = admin_api.post(f"/api/v1/api-clients/{ehr['id']}/revoke")
        assert revoked.status_code == 200, revoked.text
        assert revoked.json()["active"] is False
        assert _newest(db_session).resource_id == ehr["id"]
        refused = system.get(f"/api/v1/patients/{visit.patient_id}", headers=bearer)
        assert refused.status_code == 401  # the token has not expired, the client is gone
        assert "revoked" in refused.json()["detail"]
    assert _token(client, ehr).status_code == 401
    listed = admin_api.get("/api/v1/api-clients").json()["items"]
    assert [(c["id"], c["active"]) for c in listed] == [(ehr["id"], False)]


def test_only_admins_of_the_clinic_remove_access_and_refusals_are_audited(
    app: FastAPI,
    api: TestClient,
    admin_api: TestClient,
    other_admin_api: TestClient,
    member: Member,
    ehr: dict[str, Any],
    db_session: Session,
) -> None:
    victim = add_user(db_session, member.clinic_id, "viewer")
    for path in (
        f"/api/v1/users/{victim.user_id}/deactivate",
        f"/api/v1/users/{victim.user_id}/reactivate",
        f"/api/v1/users/{victim.user_id}/totp-reset",
        f"/api/v1/api-clients/{ehr['id']}/revoke",
    ):
        assert api.post(path).status_code == 403  # a clinician
        entry = _newest(db_session)
        assert (entry.outcome, entry.status_code, entry.clinic_id) == ("denied", 403, member.clinic_id)
        assert other_admin_api.post(path).status_code == 404  # another clinic's admin: not theirs
    assert admin_api.post(f"/api/v1/users/{uuid.uuid4()}/deactivate").status_code == 404
    db_session.expire_all()
    assert db_session.get(User, victim.user_id).deactivated_at is None  # type: ignore[union-attr]
    assert [c["active"] for c in admin_api.get("/api/v1/api-clients").json()["items"]] == [True]


def test_an_admin_cannot_lock_themselves_out(admin_api: TestClient, db_session: Session) -> None:
    me = admin_api.get("/api/v1/auth/me").json()["id"]
    for action in ("deactivate", "totp-reset"):
        refused = admin_api.post(f"/api/v1/users/{me}/{action}")
        assert refused.status_code == 409
        assert "your own account" in refused.json()["detail"]
        assert (_newest(db_session).outcome, _newest(db_session).status_code) == ("failure", 409)
    assert admin_api.get("/api/v1/users").status_code == 200
    assert db_session.scalar(text("SELECT count(*) FROM user_account WHERE deactivated_at IS NOT NULL")) == 0
