"""Helpers of the API tests: members of clinics, signing in, patients with a visit, uploads."""

from __future__ import annotations

import uuid
from collections.abc import Sequence
from dataclasses import dataclass

import httpx
from fastapi import FastAPI
from fastapi.testclient import TestClient
from pwdlib import PasswordHash
from sqlalchemy.orm import Session

from gaitlab.models import Clinic, User

PASSWORD = "correct horse battery staple"
_HASH = PasswordHash.recommended().hash(PASSWORD)


@dataclass
class Member:
    clinic_id: uuid.UUID
    user_id: uuid.UUID
    email: str


def add_member(db_session: Session, slug: str, role: str = "clinician") -> Member:
    clinic = Clinic(name=f"Clinic {slug}", slug=slug, mrn_system=f"urn:test:{slug}")
    db_session.add(clinic)
    db_session.flush()
    user = User(
        clinic_id=clinic.id,
        email=f"{role}@{slug}.test",
        display_name=f"{role.title()} {slug}",
        password_hash=_HASH,
        role=role,
    )
    db_session.add(user)
    db_session.flush()
    return Member(clinic.id, user.id, user.email)


def add_user(db_session: Session, clinic_id: uuid.UUID, role: str, totp_secret: str | None = None) -> Member:
    """Another user of an existing clinic (``totp_secret``: with confirmed TOTP)."""
    from datetime import UTC, datetime

    user = User(
        clinic_id=clinic_id,
        email=f"{role}-{uuid.uuid4().hex[:6]}@test.test",
        display_name=f"{role.title()}",
        password_hash=_HASH,
        role=role,
        totp_secret=totp_secret,
        totp_confirmed_at=datetime.now(UTC) if totp_secret else None,
    )
    db_session.add(user)
    db_session.flush()
    return Member(clinic_id, user.id, user.email)


def signed_in(app: FastAPI, member: Member, totp: str | None = None) -> TestClient:
    """A client signed in as ``member`` that sends the CSRF header, as the page does."""
    test_client = TestClient(app)
    body = {"email": member.email, "password": PASSWORD}
    if totp:
        body["totp"] = totp
    response = test_client.post("/api/v1/auth/login", json=body)
    assert response.status_code == 200, response.text
    test_client.headers["X-CSRF-Token"] = test_client.cookies["gaitlab_csrf"]
    return test_client


@dataclass
class Visit:
    patient_id: str
    visit_id: str


def make_visit(api: TestClient, mrn: str = "MRN-1", when: str = "2026-03-01T10:00:00+00:00") -> Visit:
    patient = api.post("/api/v1/patients", json={"mrn": mrn, "name": "Ada Example", "height_m": 1.7})
    if patient.status_code == 409:
        patient_id = api.post("/api/v1/patients/search", json={"q": mrn}).json()["items"][0]["id"]
    else:
        assert patient.status_code == 201, patient.text
        patient_id = patient.json()["id"]
    visit = api.post(
        f"/api/v1/patients/{patient_id}/visits", json={"visit_at": when, "condition": "medication ON"}
    )
    assert visit.status_code == 201, visit.text
    return Visit(patient_id, visit.json()["id"])


def upload(
    api: TestClient, visit_id: str, data: bytes, name: str = "walk.csv", **params: object
) -> httpx.Response:
    headers = {"Content-Type": "application/octet-stream"}
    key = params.pop("idempotency_key", None)
    if key:
        headers["Idempotency-Key"] = str(key)
    return api.post(
        f"/api/v1/visits/{visit_id}/recordings",
        params={"filename": name, **params},
        content=data,
        headers=headers,
    )


def upload_visits(
    api: TestClient, walks: Sequence[tuple[str, bytes]], mrn: str = "MRN-1"
) -> tuple[str, list[str]]:
    """One visit of the patient ``mrn`` per ``(visit_at, recording)``, each recording uploaded with an analysis
    queued (run them with ``run_jobs``). Returns the patient's id and the analyses' ids, in the order given."""
    patient_id, ids = "", []
    for when, data in walks:
        visit = make_visit(api, mrn=mrn, when=when)
        response = upload(api, visit.visit_id, data, name=f"walk-{when[:10]}.csv", analyze="true")
        assert response.status_code == 201, response.text
        patient_id = visit.patient_id
        ids.append(response.json()["analysis"]["id"])
    return patient_id, ids


def accept_short_walks_in_trends(admin_api: TestClient) -> None:
    """The simulated walks are short (8 of 10 steps in the means): the clinic's minimum is lowered from 10 to 5."""
    lenient = {"trend_sensors": None, "trend_method": "best", "min_steps_for_mean": 5}
    response = admin_api.put("/api/v1/settings/trends", json=lenient)
    assert response.status_code == 200, response.text
