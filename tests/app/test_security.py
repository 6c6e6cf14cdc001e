"""Roles, CSRF, timeouts, login throttling, TOTP, OAuth client credentials, security headers, delete."""

from __future__ import annotations

import time
import uuid
from collections.abc import Callable, Iterator
from datetime import UTC, datetime, timedelta
from pathlib import Path
from typing import Any

import jwt
import pyotp
import pytest
from apihelpers import PASSWORD, Member, add_user, make_visit, signed_in, upload
from fastapi import FastAPI
from fastapi.testclient import TestClient
from fhir.resources.R4B.bundle import Bundle
from sqlalchemy import select, update
from sqlalchemy.orm import Session

from gaitlab.auth import tokens
from gaitlab.models import Patient, Recording, UserSession
from gaitlab.recordings.storage import RawStore
from gaitlab.security import PAGE_CSP


@pytest.fixture
def admin_secret() -> str:
    return pyotp.random_base32()


@pytest.fixture
def admin_api(app: FastAPI, db_session: Session, member: Member, admin_secret: str) -> Iterator[TestClient]:
    admin = add_user(db_session, member.clinic_id, "admin", totp_secret=admin_secret)
    with signed_in(app, admin, totp=pyotp.TOTP(admin_secret).now()) as client:
        yield client


@pytest.fixture
def viewer_api(app: FastAPI, db_session: Session, member: Member) -> Iterator[TestClient]:
    with signed_in(app, add_user(db_session, member.clinic_id, "viewer")) as client:
        yield client


# -- CSRF ------------------------------------------------------------------------------------------------


def test_state_changing_requests_need_the_csrf_header(api: TestClient) -> None:
    token = api.headers.pop("X-CSRF-Token")
    response = api.post("/api/v1/patients", json={"mrn": "C-1", "name": "Ada Example"})
    assert response.status_code == 403
    assert response.json()["error"] == "csrf_failed"
    api.headers["X-CSRF-Token"] = "0" * 64
    assert api.post("/api/v1/patients", json={"mrn": "C-1", "name": "Ada Example"}).status_code == 403
    api.headers["X-CSRF-Token"] = token
    assert api.post("/api/v1/patients", json={"mrn": "C-1", "name": "Ada Example"}).status_code == 201
    assert api.get("/api/v1/patients").status_code == 200  # reads need no token
    del api.headers["X-CSRF-Token"]
    assert api.post("/api/v1/auth/logout").status_code == 403


def test_csrf_cookie_is_readable_and_strict(client: TestClient, member: Member) -> None:
    response = client.post("/api/v1/auth/login", json={"email": member.email, "password": PASSWORD})
    cookies = response.headers.get_list("set-cookie")
    csrf = next(c for c in cookies if c.startswith("gaitlab_csrf="))
    assert "HttpOnly" not in csrf
    assert "samesite=strict" in csrf.lower()


def test_cookie_secure_setting(app: FastAPI, member: Member) -> None:
    app.state.settings = app.state.settings.model_copy(update={"cookie_secure": True})
    with TestClient(app) as client:
        response = client.post("/api/v1/auth/login", json={"email": member.email, "password": PASSWORD})
    assert all("Secure" in c for c in response.headers.get_list("set-cookie"))


# -- roles -------------------------------------------------------------------------------------------------


def test_viewer_reads_but_cannot_write(api: TestClient, viewer_api: TestClient) -> None:
    visit = make_visit(api)
    assert viewer_api.get(f"/api/v1/patients/{visit.patient_id}").status_code == 200
    assert viewer_api.get(f"/api/v1/visits/{visit.visit_id}").status_code == 200
    for method, path, body in (
        ("POST", "/api/v1/patients", {"mrn": "V-1", "name": "No Body"}),
        ("PATCH", f"/api/v1/patients/{visit.patient_id}", {"name": "Changed"}),
        ("DELETE", f"/api/v1/patients/{visit.patient_id}", None),
        ("POST", f"/api/v1/patients/{visit.patient_id}/visits", {"visit_at": "2026-01-01T00:00:00Z"}),
        ("PATCH", f"/api/v1/visits/{visit.visit_id}", {"notes": "x"}),
    ):
        response = viewer_api.request(method, path, json=body)
        assert response.status_code == 403, (method, path, response.text)
    assert upload(viewer_api, visit.visit_id, b"t,x\n1,2\n").status_code == 403


def test_only_admins_manage_users(api: TestClient, admin_api: TestClient, app: FastAPI) -> None:
    assert api.get("/api/v1/users").status_code == 403
    assert api.post("/api/v1/users", json={}).status_code in (403, 422)
    new = {
        "email": "New.Viewer@Clinic.test",
        "display_name": "New",
        "password": "a long enough pw",
        "role": "viewer",
    }
    created = admin_api.post("/api/v1/users", json=new)
    assert created.status_code == 201, created.text
    assert created.json()["role"] == "viewer"
    assert "password" not in created.text
    assert admin_api.post("/api/v1/users", json=new).status_code == 409
    emails = [u["email"] for u in admin_api.get("/api/v1/users").json()["items"]]
    assert "new.viewer@clinic.test" in emails
    with TestClient(app) as fresh:
        login = fresh.post(
            "/api/v1/auth/login", json={"email": "new.viewer@clinic.test", "password": "a long enough pw"}
        )
        assert login.json()["role"] == "viewer"


# -- TOTP --------------------------------------------------------------------------------------------------


def _next_code(secret: str) -> str:
    totp = pyotp.TOTP(secret)
    return totp.generate_otp(totp.timecode(datetime.now(UTC)) + 1)


def test_admin_needs_totp_enrolment_then_a_code(app: FastAPI, db_session: Session, member: Member) -> None:
    admin = add_user(db_session, member.clinic_id, "admin")
    with signed_in(app, admin) as enrolling:
        blocked = enrolling.get("/api/v1/patients")
        assert blocked.status_code == 403
        assert blocked.json()["error"] == "totp_required"
        enrolment = enrolling.post("/api/v1/auth/totp", json={"password": PASSWORD}).json()
        assert enrolment["provisioning_uri"].startswith("otpauth://totp/")
        secret = enrolment["secret"]
        confirm = enrolling.post("/api/v1/auth/totp/confirm", json={"code": pyotp.TOTP(secret).now()})
        assert confirm.status_code == 204
    with TestClient(app) as client:
        need = client.post("/api/v1/auth/login", json={"email": admin.email, "password": PASSWORD})
        assert need.status_code == 401
        assert need.json()["error"] == "invalid_credentials"  # as for a wrong password (no oracle)
        wrong = client.post(
            "/api/v1/auth/login", json={"email": admin.email, "password": PASSWORD, "totp": "12"}
        )
        assert wrong.status_code == 401
        code = _next_code(secret)  # the confirmation used up the current step
        ok = client.post(
            "/api/v1/auth/login", json={"email": admin.email, "password": PASSWORD, "totp": code}
        )
        assert ok.status_code == 200, ok.text
        assert ok.json()["mfa"] is True
        assert client.get("/api/v1/users").status_code == 200
        replay = client.post(
            "/api/v1/auth/login", json={"email": admin.email, "password": PASSWORD, "totp": code}
        )
        assert replay.status_code == 401  # a code is accepted once


# -- timeouts ------------------------------------------------------------------------------------------------


def test_idle_session_expires(api: TestClient, db_session: Session, member: Member) -> None:
    long_ago = datetime.now(UTC) - timedelta(minutes=31)
    db_session.execute(
        update(UserSession)
        .where(UserSession.user_id == member.user_id)
        .values(created_at=long_ago - timedelta(minutes=1), last_seen_at=long_ago)
    )
    assert api.get("/api/v1/auth/me").status_code == 401


def test_active_session_is_kept_alive(api: TestClient, db_session: Session, member: Member) -> None:
    recent = datetime.now(UTC) - timedelta(minutes=20)
    db_session.execute(
        update(UserSession)
        .where(UserSession.user_id == member.user_id)
        .values(created_at=recent - timedelta(hours=1), last_seen_at=recent)
    )
    assert api.get("/api/v1/auth/me").status_code == 200
    stored = db_session.scalars(select(UserSession).where(UserSession.user_id == member.user_id)).one()
    db_session.refresh(stored)
    assert stored.last_seen_at > recent + timedelta(minutes=19)


# -- login throttling ----------------------------------------------------------------------------------------


def test_failed_logins_lock_the_attacker_not_the_user(app: FastAPI, member: Member) -> None:
    attacker = TestClient(app, client=("203.0.113.9", 5000))
    for _ in range(5):
        assert (
            attacker.post("/api/v1/auth/login", json={"email": member.email, "password": "guess"}).status_code
            == 401
        )
    refused = attacker.post("/api/v1/auth/login", json={"email": member.email, "password": PASSWORD})
    assert refused.status_code == 429
    assert int(refused.headers["retry-after"]) >= 1
    user = TestClient(app, client=("198.51.100.7", 6000))
    started = time.monotonic()
    assert (
        user.post("/api/v1/auth/login", json={"email": member.email, "password": PASSWORD}).status_code == 200
    )
    assert time.monotonic() - started < 3


# -- OAuth 2 client credentials ------------------------------------------------------------------------------


@pytest.fixture
def ehr_client(admin_api: TestClient) -> dict[str, Any]:
    created = admin_api.post("/api/v1/api-clients", json={"name": "Test EHR", "scopes": ["patient/*.read"]})
    assert created.status_code == 201, created.text
    return dict(created.json())


def _token(client: TestClient, ehr: dict[str, Any], **extra: str) -> Any:
    form = {
        "grant_type": "client_credentials",
        "client_id": ehr["client_id"],
        "client_secret": ehr["client_secret"],
    }
    form.update(extra)
    return client.post("/api/v1/oauth/token", data=form)


def test_client_credentials_token_reads_patients_only(
    app: FastAPI, client: TestClient, api: TestClient, ehr_client: dict[str, Any]
) -> None:
    visit = make_visit(api)
    response = _token(client, ehr_client)
    assert response.status_code == 200, response.text
    body = response.json()
    assert body["token_type"] == "Bearer"
    assert body["scope"] == "patient/*.read"
    assert 0 < body["expires_in"] <= 3600
    claims = jwt.decode(body["access_token"], options={"verify_signature": False})
    assert claims["aud"] == "gaitlab-api"
    assert claims["iss"] == "gaitlab"
    assert claims["exp"] > time.time()
    bearer = {"Authorization": f"Bearer {body['access_token']}"}
    with TestClient(app) as ehr:
        assert ehr.get(f"/api/v1/patients/{visit.patient_id}", headers=bearer).status_code == 200
        assert ehr.get("/api/v1/patients", headers=bearer).json()["total"] == 1
        # the search is a POST but a read: a bearer token with patient/*.read may search (no CSRF header)
        found = ehr.post("/api/v1/patients/search", headers=bearer, json={"q": "MRN-1"})
        assert found.status_code == 200, found.text
        assert [p["id"] for p in found.json()["items"]] == [visit.patient_id]
        assert ehr.get(f"/api/v1/visits/{visit.visit_id}", headers=bearer).status_code == 200
        assert ehr.post("/api/v1/patients", headers=bearer, json={"mrn": "E", "name": "E"}).status_code == 403
        assert ehr.get("/api/v1/users", headers=bearer).status_code == 403
    assert _token(client, ehr_client, client_secret="wrong").status_code == 401
    assert _token(client, ehr_client, grant_type="password").status_code == 400
    assert _token(client, ehr_client, scope="system/*.write").status_code == 400


def test_bad_tokens_are_refused(app: FastAPI, api: TestClient, ehr_client: dict[str, Any]) -> None:
    visit = make_visit(api)
    settings = app.state.settings
    now = int(time.time())
    good = {
        "iss": settings.jwt_issuer,
        "aud": settings.jwt_audience,
        "sub": ehr_client["client_id"],
        "clinic": api.get("/api/v1/auth/me").json()["clinic_id"],
        "scope": "patient/*.read",
        "iat": now,
        "exp": now + 60,
    }
    key = tokens.signing_key(settings)
    cases = {
        "bad signature": jwt.encode(good, "another key that is long enough!!", algorithm="HS256"),
        "alg none": jwt.encode(good, None, algorithm="none"),
        "alg HS512": jwt.encode(good, key, algorithm="HS512"),
        "expired": jwt.encode({**good, "iat": now - 600, "exp": now - 300}, key, algorithm="HS256"),
        "wrong aud": jwt.encode({**good, "aud": "someone-else"}, key, algorithm="HS256"),
        "wrong iss": jwt.encode({**good, "iss": "evil"}, key, algorithm="HS256"),
        "no exp": jwt.encode({k: v for k, v in good.items() if k != "exp"}, key, algorithm="HS256"),
    }
    with TestClient(app) as ehr:
        for name, token in cases.items():
            response = ehr.get(
                f"/api/v1/patients/{visit.patient_id}", headers={"Authorization": f"Bearer {token}"}
            )
            assert response.status_code == 401, name
            assert response.json()["error"] == "invalid_token", name
        no_scope = jwt.encode({**good, "scope": "launch"}, key, algorithm="HS256")
        response = ehr.get(
            f"/api/v1/patients/{visit.patient_id}", headers={"Authorization": f"Bearer {no_scope}"}
        )
        assert response.status_code == 403
        assert response.json()["error"] == "insufficient_scope"
        ok = jwt.encode(good, key, algorithm="HS256")
        assert (
            ehr.get(
                f"/api/v1/patients/{visit.patient_id}", headers={"Authorization": f"Bearer {ok}"}
            ).status_code
            == 200
        )
        other_clinic = jwt.encode({**good, "clinic": str(uuid.uuid4())}, key, algorithm="HS256")
        assert (
            ehr.get(
                f"/api/v1/patients/{visit.patient_id}", headers={"Authorization": f"Bearer {other_clinic}"}
            ).status_code
            == 401
        )


# -- headers ---------------------------------------------------------------------------------------------------


def test_security_headers_and_no_store(api: TestClient, client: TestClient) -> None:
    page = client.get("/")
    assert page.headers["content-security-policy"] == PAGE_CSP
    assert "frame-ancestors 'none'" in PAGE_CSP
    assert "unsafe-eval" not in PAGE_CSP
    assert page.headers["referrer-policy"] == "no-referrer"
    assert page.headers["x-content-type-options"] == "nosniff"
    visit = make_visit(api)
    for path in (f"/api/v1/patients/{visit.patient_id}", "/api/v1/patients", "/api/v1/auth/me"):
        assert api.get(path).headers["cache-control"] == "no-store"
    assert client.get("/api/v1/patients").headers["cache-control"] == "no-store"  # errors too


# -- delete ----------------------------------------------------------------------------------------------------


def test_delete_patient_removes_data_and_unshared_raw_files(
    api: TestClient, raw_store: RawStore, db_session: Session, walk_csv: bytes, other_walk_csv: bytes
) -> None:
    keep = make_visit(api, mrn="KEEP")
    gone = make_visit(api, mrn="GONE")
    shared = upload(api, keep.visit_id, walk_csv).json()["recording"]["sha256"]
    assert upload(api, gone.visit_id, walk_csv).status_code in (200, 201)
    own = upload(api, gone.visit_id, other_walk_csv).json()["recording"]["sha256"]
    assert raw_store.exists(db_session, own)
    assert raw_store.exists(db_session, shared)
    assert api.delete(f"/api/v1/patients/{gone.patient_id}").status_code == 204
    assert api.get(f"/api/v1/patients/{gone.patient_id}").status_code == 404
    assert api.get(f"/api/v1/visits/{gone.visit_id}").status_code == 404
    assert db_session.get(Patient, uuid.UUID(gone.patient_id)) is None
    assert not raw_store.exists(db_session, own)  # deleted in the same transaction as the patient
    assert raw_store.exists(db_session, shared) == bool(
        db_session.scalars(select(Recording).where(Recording.sha256 == shared)).first()
    )
    assert api.delete(f"/api/v1/patients/{gone.patient_id}").status_code == 404


_ = (Bundle, Path, Callable)
