"""Sign-in: argon2 check, server-side session cookie, 401 on every /api/v1 route without it."""

from __future__ import annotations

import re
import uuid
from datetime import UTC, datetime, timedelta

from apihelpers import PASSWORD, Member
from fastapi import FastAPI
from fastapi.testclient import TestClient
from sqlalchemy import select, update
from sqlalchemy.orm import Session

from gaitlab.auth.service import hash_token
from gaitlab.models import UserSession
from gaitlab.platform.seed import DEMO_EMAIL, DEMO_PASSWORD, seed_demo


def test_login_sets_an_httponly_lax_cookie_and_stores_only_the_token_hash(
    client: TestClient, member: Member, db_session: Session
) -> None:
    response = client.post("/api/v1/auth/login", json={"email": member.email, "password": PASSWORD})
    assert response.status_code == 200
    assert response.json()["email"] == member.email
    cookie = response.headers["set-cookie"]
    assert "gaitlab_session=" in cookie
    assert "HttpOnly" in cookie
    assert "samesite=lax" in cookie.lower()
    assert "Secure" not in cookie  # plain http in the test client
    token = client.cookies["gaitlab_session"]
    stored = db_session.scalars(select(UserSession).where(UserSession.user_id == member.user_id)).one()
    assert stored.token_sha256 == hash_token(token) != token
    me = client.get("/api/v1/auth/me")
    assert me.status_code == 200
    assert me.json()["clinic_id"] == str(member.clinic_id)


def test_secure_cookie_over_https(app: FastAPI, member: Member) -> None:
    with TestClient(app, base_url="https://testserver") as https_client:
        response = https_client.post("/api/v1/auth/login", json={"email": member.email, "password": PASSWORD})
    assert response.status_code == 200
    assert "Secure" in response.headers["set-cookie"]


def test_wrong_password_and_unknown_email_get_the_same_401(client: TestClient, member: Member) -> None:
    for body in ({"email": member.email, "password": "nope"}, {"email": "who@nowhere.test", "password": "x"}):
        response = client.post("/api/v1/auth/login", json=body)
        assert response.status_code == 401
        assert response.json() == {
            "error": "invalid_credentials",
            "detail": "invalid e-mail or password (an account with two-step verification also needs its "
            "authenticator code)",
        }


def test_login_validation_is_422(client: TestClient) -> None:
    response = client.post("/api/v1/auth/login", json={"email": "x"})
    assert response.status_code == 422
    assert "password" in response.json()["detail"]


def test_demo_user_from_the_seed_can_sign_in(client: TestClient, db_session: Session, tmp_path) -> None:  # type: ignore[no-untyped-def]
    seed_demo(db_session, with_patients=False)
    response = client.post("/api/v1/auth/login", json={"email": DEMO_EMAIL, "password": DEMO_PASSWORD})
    assert response.status_code == 200


def test_logout_ends_the_session(api: TestClient) -> None:
    assert api.get("/api/v1/auth/me").status_code == 200
    token = api.cookies["gaitlab_session"]
    assert api.post("/api/v1/auth/logout").status_code == 204
    api.cookies.set("gaitlab_session", token)  # replaying the old cookie does not help
    response = api.get("/api/v1/auth/me")
    assert response.status_code == 401
    assert response.json()["error"] == "unauthorized"


def test_expired_session_is_401(api: TestClient, db_session: Session, member: Member) -> None:
    past = datetime.now(UTC) - timedelta(minutes=1)
    db_session.execute(
        update(UserSession)
        .where(UserSession.user_id == member.user_id)
        .values(created_at=past - timedelta(hours=1), expires_at=past)
    )
    response = api.get("/api/v1/auth/me")
    assert response.status_code == 401
    assert "expired" in response.json()["detail"]


def test_every_v1_route_needs_a_session(client: TestClient, app: FastAPI) -> None:
    open_routes = {"/api/v1/auth/login", "/api/v1/auth/logout", "/api/v1/oauth/token"}
    checked = 0
    for route, operations in app.openapi()["paths"].items():
        if not route.startswith("/api/v1") or route in open_routes:
            continue
        path = re.sub(r"\{[^}]+\}", str(uuid.uuid4()), route)
        for method in operations:
            response = client.request(method.upper(), path, params={"filename": "x.csv"}, json={})
            assert response.status_code == 401, f"{method} {route}: {response.status_code} {response.text}"
            assert set(response.json()) == {"error", "detail"}
            checked += 1
    assert checked >= 20


def test_an_exhausted_connection_pool_is_503_not_500(app: FastAPI, api: TestClient) -> None:
    from sqlalchemy.exc import TimeoutError as PoolTimeoutError

    from gaitlab.db import get_units

    def busy() -> None:
        raise PoolTimeoutError("QueuePool limit reached")

    app.dependency_overrides[get_units] = busy
    response = api.get("/api/v1/auth/me")
    assert response.status_code == 503
    assert response.json()["error"] == "service_unavailable"
    assert response.headers["retry-after"] == "2"
