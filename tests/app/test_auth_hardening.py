"""Authentication hardening (issue 22 items 2, 3, 9, 12, 13, 15; issue 23 item 14): TOTP re-enrolment, non-ASCII
digits, the OAuth token back-off, forwarded headers, sign-in answers without a password oracle, Origin checks."""

from __future__ import annotations

import re
import uuid
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import pyotp
import pytest
import yaml
from apihelpers import PASSWORD, Member, add_user, make_visit, signed_in
from fastapi import FastAPI
from fastapi.testclient import TestClient
from pydantic import ValidationError
from sqlalchemy import select, update
from sqlalchemy.orm import Session

from gaitlab.app import create_app
from gaitlab.auth.dependencies import admin as admin_dependency
from gaitlab.auth.service import CurrentUser
from gaitlab.config import Settings
from gaitlab.errors import ApiError
from gaitlab.models import AuditEvent, LoginThrottle, Patient, User
from gaitlab.platform.runner import server_config

REPO = Path(__file__).resolve().parents[2]
LOGIN = "/api/v1/auth/login"
NON_ASCII_DIGITS = {
    "fullwidth": "１２３４５６",
    "arabic-indic": "١٢٣٤٥٦",
    "superscript": "¹²³⁴⁵⁶",
}


def _code(secret: str, steps_ahead: int = 0) -> str:
    totp = pyotp.TOTP(secret)
    return totp.generate_otp(totp.timecode(datetime.now(UTC)) + steps_ahead)


def _wrong_code(secret: str) -> str:
    right = {_code(secret, k) for k in (-1, 0, 1)}
    return next(c for c in ("000000", "111111", "222222", "333333") if c not in right)


def _next_step(db_session: Session, member: Member) -> None:
    """As if the next 30-s step had come: the replay guard forgets the codes used so far."""
    db_session.execute(update(User).where(User.id == member.user_id).values(totp_last_counter=None))


def _clone(app: FastAPI, **overrides: Any) -> FastAPI:
    """The test app with other settings (same database overrides)."""
    settings = app.state.settings.model_copy(update=overrides)
    other = create_app(settings)
    other.dependency_overrides = app.dependency_overrides
    return other


@pytest.fixture
def totp_admin(db_session: Session, member: Member) -> tuple[Member, str]:
    secret = pyotp.random_base32()
    return add_user(db_session, member.clinic_id, "admin", totp_secret=secret), secret


# -- item 2: TOTP re-enrolment ----------------------------------------------------------------------------


def test_reenrolment_needs_the_password_and_a_current_code(
    app: FastAPI, db_session: Session, totp_admin: tuple[Member, str]
) -> None:
    admin, secret = totp_admin
    with signed_in(app, admin, totp=_code(secret)) as session:
        assert session.post("/api/v1/auth/totp").status_code == 422  # no body: no password, no code
        for body in (
            {"password": PASSWORD},
            {"password": "wrong password", "code": _code(secret, 1)},
            {"password": PASSWORD, "code": _wrong_code(secret)},
        ):
            refused = session.post("/api/v1/auth/totp", json=body)
            assert refused.status_code == 403, (body, refused.text)
            assert refused.json()["error"] == "reauthentication_failed"
        stored = db_session.get(User, admin.user_id)
        assert stored is not None
        db_session.refresh(stored)
        assert (stored.totp_secret, stored.totp_pending_secret) == (secret, None)
        assert stored.totp_confirmed_at is not None
        started = session.post("/api/v1/auth/totp", json={"password": PASSWORD, "code": _code(secret, 1)})
        assert started.status_code == 200, started.text
    new_secret = started.json()["secret"]
    assert new_secret != secret

    # Until the new secret is confirmed the old authenticator signs in, the new one does not, and the
    # password alone never does.
    _next_step(db_session, admin)
    with TestClient(app, client=("198.51.100.61", 5000)) as other:  # not the address of the refusals above
        assert other.post(LOGIN, json={"email": admin.email, "password": PASSWORD}).status_code == 401
        pending = other.post(
            LOGIN, json={"email": admin.email, "password": PASSWORD, "totp": _code(new_secret)}
        )
        assert pending.status_code == 401
        old = other.post(LOGIN, json={"email": admin.email, "password": PASSWORD, "totp": _code(secret)})
        assert old.status_code == 200, old.text
        assert old.json()["mfa"] is True
        other.headers["X-CSRF-Token"] = other.cookies["gaitlab_csrf"]
        confirmed = other.post("/api/v1/auth/totp/confirm", json={"code": _code(new_secret)})
        assert confirmed.status_code == 204, confirmed.text
    audited = db_session.execute(
        select(AuditEvent.action, AuditEvent.outcome, AuditEvent.status_code).where(
            AuditEvent.actor_id == str(admin.user_id), AuditEvent.action.in_(("totp_enrol", "totp_confirm"))
        )
    ).all()
    assert sorted(audited) == sorted(
        [("totp_enrol", "failure", 403)] * 3
        + [("totp_enrol", "success", 200), ("totp_confirm", "success", 204)]
    )
    _next_step(db_session, admin)
    with TestClient(app, client=("198.51.100.62", 5000)) as later:
        assert (
            later.post(
                LOGIN, json={"email": admin.email, "password": PASSWORD, "totp": _code(secret)}
            ).status_code
            == 401
        )
        assert (
            later.post(
                LOGIN, json={"email": admin.email, "password": PASSWORD, "totp": _code(new_secret, 1)}
            ).status_code
            == 200
        )


def test_the_takeover_of_the_issue_fails(
    app: FastAPI, db_session: Session, totp_admin: tuple[Member, str]
) -> None:
    """The probe: the admin's session starts a re-enrolment without a code; a password-only sign-in of the
    admin then got a session that could enrol its own authenticator."""
    admin, secret = totp_admin
    with signed_in(app, admin, totp=_code(secret)) as session:
        assert session.post("/api/v1/auth/totp", json={"password": PASSWORD}).status_code == 403
    with TestClient(app) as attacker:
        stolen = attacker.post(LOGIN, json={"email": admin.email, "password": PASSWORD})
        assert stolen.status_code == 401
        assert "gaitlab_session" not in attacker.cookies


def test_a_password_only_session_never_has_admin_rights(
    app: FastAPI, db_session: Session, member: Member
) -> None:
    not_enrolled = add_user(db_session, member.clinic_id, "admin")
    with signed_in(app, not_enrolled) as session:
        assert session.get("/api/v1/auth/me").json()["mfa"] is False
        assert session.get("/api/v1/users").status_code == 403
        assert session.post("/api/v1/users", json={}).status_code == 403
    # The admin dependency itself refuses such a session, whatever route it guards.
    password_only = CurrentUser(uuid.uuid4(), member.clinic_id, "a@b.test", "A", "admin", mfa=False)
    with pytest.raises(ApiError) as refused:
        admin_dependency(password_only)
    assert refused.value.status_code == 403


# -- item 3: ASCII digits only -----------------------------------------------------------------------------


def _failures(db_session: Session, email: str) -> int:
    row = db_session.scalars(
        select(LoginThrottle).where(LoginThrottle.key == f"email:{email.lower()}")
    ).first()
    return 0 if row is None else row.failures


@pytest.mark.parametrize("kind", sorted(NON_ASCII_DIGITS))
def test_non_ascii_digits_at_login_are_a_wrong_code_throttled_and_audited(
    client: TestClient, db_session: Session, totp_admin: tuple[Member, str], kind: str
) -> None:
    admin, _ = totp_admin
    digits = NON_ASCII_DIGITS[kind]
    assert digits.isdigit()  # what str.isdigit let through
    assert not digits.isascii()
    for attempt in range(1, 6):
        response = client.post(LOGIN, json={"email": admin.email, "password": PASSWORD, "totp": digits})
        assert response.status_code == 401, response.text
        assert response.json()["error"] == "invalid_totp"
        assert _failures(db_session, admin.email) == attempt
    assert (
        client.post(LOGIN, json={"email": admin.email, "password": PASSWORD, "totp": digits}).status_code
        == 429
    )
    audited = db_session.scalars(
        select(AuditEvent).where(
            AuditEvent.action == "login", AuditEvent.actor_label == admin.email, AuditEvent.status_code == 401
        )
    ).all()
    assert len(audited) == 5


@pytest.mark.parametrize("kind", sorted(NON_ASCII_DIGITS))
def test_non_ascii_digits_at_confirm_are_refused_throttled_and_audited(
    app: FastAPI, db_session: Session, member: Member, kind: str
) -> None:
    enrolling = add_user(db_session, member.clinic_id, "admin")
    with signed_in(app, enrolling) as session:
        assert session.post("/api/v1/auth/totp", json={"password": PASSWORD}).status_code == 200
        for attempt in range(1, 6):
            response = session.post("/api/v1/auth/totp/confirm", json={"code": NON_ASCII_DIGITS[kind]})
            assert response.status_code == 422, response.text
            assert response.json()["error"] == "invalid_totp"
            assert _failures(db_session, enrolling.email) == attempt
        assert session.post("/api/v1/auth/totp/confirm", json={"code": "123456"}).status_code == 429
    audited = db_session.scalars(
        select(AuditEvent).where(
            AuditEvent.action == "totp_confirm",
            AuditEvent.actor_id == str(enrolling.user_id),
            AuditEvent.status_code == 422,
        )
    ).all()
    assert len(audited) == 5
    stored = db_session.get(User, enrolling.user_id)
    assert stored is not None
    assert stored.totp_confirmed_at is None


# -- item 9: the OAuth token endpoint backs off ---------------------------------------------------------------


def test_wrong_client_secrets_back_off(app: FastAPI, admin_api: TestClient) -> None:
    created = admin_api.post("/api/v1/api-clients", json={"name": "EHR", "scopes": ["patient/*.read"]}).json()
    form = {"grant_type": "client_credentials", "client_id": created["client_id"]}
    attacker = TestClient(app, client=("203.0.113.40", 5000))
    for _ in range(5):
        wrong = attacker.post("/api/v1/oauth/token", data={**form, "client_secret": "guess"})
        assert wrong.status_code == 401
    refused = attacker.post("/api/v1/oauth/token", data={**form, "client_secret": created["client_secret"]})
    assert refused.status_code == 429
    assert int(refused.headers["retry-after"]) >= 1
    # The EHR itself, from its own address, still gets its token.
    ehr = TestClient(app, client=("198.51.100.40", 5000))
    assert (
        ehr.post("/api/v1/oauth/token", data={**form, "client_secret": created["client_secret"]}).status_code
        == 200
    )


# -- item 12: X-Forwarded-For only from named proxies --------------------------------------------------------


def test_rotating_x_forwarded_for_does_not_defeat_the_login_throttle(app: FastAPI, member: Member) -> None:
    """Served the way `gaitlab run` serves it (uvicorn's configuration), from 127.0.0.1 — uvicorn's default
    trusted proxy — with a new X-Forwarded-For on every attempt."""
    config = server_config(app.state.settings, app)
    config.load()
    with TestClient(config.loaded_app, client=("127.0.0.1", 5000)) as local:
        for i in range(5):
            wrong = local.post(
                LOGIN,
                json={"email": member.email, "password": "guess"},
                headers={"X-Forwarded-For": f"203.0.113.{i + 1}"},
            )
            assert wrong.status_code == 401
        right = local.post(
            LOGIN,
            json={"email": member.email, "password": PASSWORD},
            headers={"X-Forwarded-For": "203.0.113.99"},
        )
        assert right.status_code == 429


def test_a_named_proxy_forwards_the_client_address(app: FastAPI, db_session: Session, member: Member) -> None:
    proxied = _clone(app, trusted_proxies="10.0.0.5")
    body = {"email": member.email, "password": "guess"}
    with TestClient(proxied, client=("10.0.0.5", 5000)) as via_proxy:
        via_proxy.post(LOGIN, json=body, headers={"X-Forwarded-For": "198.51.100.23"})
    with TestClient(proxied, client=("203.0.113.50", 5000)) as direct:
        direct.post(LOGIN, json=body, headers={"X-Forwarded-For": "198.51.100.24"})
    keys = set(db_session.scalars(select(LoginThrottle.key).where(LoginThrottle.key.like("ip:%"))))
    assert {"ip:198.51.100.23", "ip:203.0.113.50"} <= keys
    assert not keys & {"ip:10.0.0.5", "ip:198.51.100.24"}


def test_every_launcher_leaves_forwarded_headers_to_the_app() -> None:
    # gaitlab run and gaitlab serve (the Dockerfile's and compose's command) both use server_config
    assert server_config(Settings(), FastAPI()).proxy_headers is False
    dockerfile = (REPO / "Dockerfile").read_text()
    assert re.search(r'^CMD \["gaitlab", "serve"', dockerfile, flags=re.M)
    compose = yaml.safe_load((REPO / "docker-compose.yml").read_text())
    assert compose["services"]["api"]["command"][:2] == ["gaitlab", "serve"]


# -- item 13 and issue 23 item 14: sign-in answers ----------------------------------------------------------


def test_right_password_without_a_code_answers_like_a_wrong_password(
    client: TestClient, totp_admin: tuple[Member, str]
) -> None:
    admin, _ = totp_admin
    answers = [
        client.post(LOGIN, json={"email": admin.email, "password": PASSWORD}),
        client.post(LOGIN, json={"email": admin.email, "password": "wrong password"}),
        client.post(LOGIN, json={"email": "nobody@nowhere.test", "password": PASSWORD}),
    ]
    assert {(r.status_code, r.text) for r in answers} == {(answers[0].status_code, answers[0].text)}
    assert answers[0].status_code == 401
    assert answers[0].json()["error"] == "invalid_credentials"


def test_a_wrong_code_says_so_whatever_the_password(
    client: TestClient, db_session: Session, member: Member, totp_admin: tuple[Member, str]
) -> None:
    admin, secret = totp_admin
    wrong = _wrong_code(secret)
    answers = [
        client.post(LOGIN, json={"email": admin.email, "password": PASSWORD, "totp": wrong}),
        client.post(LOGIN, json={"email": admin.email, "password": "wrong password", "totp": wrong}),
        client.post(LOGIN, json={"email": "nobody@nowhere.test", "password": PASSWORD, "totp": wrong}),
        client.post(LOGIN, json={"email": member.email, "password": PASSWORD, "totp": wrong}),  # no TOTP
    ]
    assert {(r.status_code, r.text) for r in answers} == {(answers[0].status_code, answers[0].text)}
    assert answers[0].status_code == 401
    assert answers[0].json()["error"] == "invalid_totp"
    assert "code" in answers[0].json()["detail"]
    # Only with the right code does the password matter (and a failed sign-in does not use the code up).
    code = _code(secret)
    bad_password = client.post(LOGIN, json={"email": admin.email, "password": "wrong", "totp": code})
    assert bad_password.json()["error"] == "invalid_credentials"
    assert (
        client.post(LOGIN, json={"email": admin.email, "password": PASSWORD, "totp": code}).status_code == 200
    )


# -- item 15: Origin / Sec-Fetch-Site -----------------------------------------------------------------------


@pytest.fixture
def patients_of(db_session: Session, member: Member) -> Any:
    def count() -> int:
        return len(db_session.scalars(select(Patient).where(Patient.clinic_id == member.clinic_id)).all())

    return count


@pytest.mark.parametrize(
    "headers",
    [
        {"Origin": "https://evil.example"},
        {"Origin": "null"},
        {"Origin": "http://testserver.evil.example"},
        {"Origin": "http://[testserver"},  # not an origin at all: refused, not a 500
        {"Origin": "http://testserver:99999"},
        {"Sec-Fetch-Site": "cross-site"},
        {"Sec-Fetch-Site": "same-site"},
    ],
)
def test_cross_site_writes_with_the_cookie_are_refused(
    api: TestClient, patients_of: Any, headers: dict[str, str]
) -> None:
    refused = api.post("/api/v1/patients", json={"mrn": "X-1", "name": "Ada Example"}, headers=headers)
    assert refused.status_code == 403, refused.text
    assert refused.json()["error"] == "cross_site_request"
    assert patients_of() == 0
    assert api.post("/api/v1/auth/logout", headers=headers).status_code == 403
    assert api.get("/api/v1/auth/me", headers=headers).status_code == 200  # reads, and the session, stay


def test_same_origin_and_allowed_origins_may_write(app: FastAPI, api: TestClient, member: Member) -> None:
    for i, headers in enumerate(
        [
            {"Origin": "http://testserver"},
            {"Sec-Fetch-Site": "same-origin"},
            {"Origin": "https://testserver"},
            {},
        ]
    ):
        created = api.post("/api/v1/patients", json={"mrn": f"S-{i}", "name": "Ada Example"}, headers=headers)
        assert created.status_code == 201, (headers, created.text)
    dev = _clone(app, allowed_origins="http://localhost:5173, https://gaitlab.clinic.example")
    with signed_in(dev, member) as session:
        for origin in ("http://localhost:5173", "https://gaitlab.clinic.example"):
            created = session.post(
                "/api/v1/patients",
                json={"mrn": f"D-{origin[-4:]}", "name": "Ada"},
                headers={"Origin": origin},
            )
            assert created.status_code == 201, created.text
        assert (
            session.post(
                "/api/v1/patients",
                json={"mrn": "D-x", "name": "Ada"},
                headers={"Origin": "http://localhost:5174"},
            ).status_code
            == 403
        )


def test_bearer_token_calls_are_not_affected(app: FastAPI, api: TestClient, admin_api: TestClient) -> None:
    visit = make_visit(api)
    created = admin_api.post("/api/v1/api-clients", json={"name": "EHR", "scopes": ["patient/*.read"]}).json()
    with TestClient(app) as ehr:
        token = ehr.post(
            "/api/v1/oauth/token",
            data={
                "grant_type": "client_credentials",
                "client_id": created["client_id"],
                "client_secret": created["client_secret"],
            },
            headers={"Origin": "https://ehr.example"},
        ).json()["access_token"]
        found = ehr.post(
            "/api/v1/patients/search",
            json={"q": "MRN-1"},
            headers={
                "Authorization": f"Bearer {token}",
                "Origin": "https://ehr.example",
                "Sec-Fetch-Site": "cross-site",
            },
        )
        assert found.status_code == 200, found.text
        assert [p["id"] for p in found.json()["items"]] == [visit.patient_id]


@pytest.mark.parametrize("value", ["*", "10.0.0.5, *", "proxy.example"])
def test_trusted_proxies_must_name_addresses_never_everyone(value: str) -> None:
    with pytest.raises(ValidationError, match="TRUSTED_PROXIES"):
        Settings(trusted_proxies=value)
    assert Settings(trusted_proxies="10.0.0.5, 192.168.0.0/16").trusted_proxies == "10.0.0.5, 192.168.0.0/16"
