"""The demo seed: a login, two patients each with a visit and a simulated recording queued for analysis."""

from __future__ import annotations

from pathlib import Path

import pyotp
from fastapi import FastAPI
from fastapi.testclient import TestClient
from sqlalchemy import func, select, text
from sqlalchemy.orm import Session

from gaitlab.models import Analysis, Clinic, Patient, RawBlob, Recording, User
from gaitlab.platform.seed import DEMO_ADMIN_EMAIL, DEMO_CLINIC_SLUG, seed_demo


def test_seed_is_idempotent_and_queues_the_demo_analyses(db_session: Session, tmp_path: Path) -> None:
    jobs_before = db_session.scalar(text("SELECT count(*) FROM procrastinate_jobs"))
    first = seed_demo(db_session)
    again = seed_demo(db_session)
    assert first.created is True
    assert again.created is False
    clinic = db_session.scalars(select(Clinic).where(Clinic.slug == DEMO_CLINIC_SLUG)).one()
    patients = db_session.scalars(select(Patient).where(Patient.clinic_id == clinic.id)).all()
    assert len(patients) == 2
    assert (
        db_session.scalar(select(func.count()).select_from(Recording).where(Recording.clinic_id == clinic.id))
        == 2
    )
    analyses = db_session.scalars(select(Analysis).where(Analysis.clinic_id == clinic.id)).all()
    assert [a.status for a in analyses] == ["queued", "queued"]
    assert db_session.scalar(text("SELECT count(*) FROM procrastinate_jobs")) == jobs_before + 2
    hashes = db_session.scalars(select(Recording.sha256).where(Recording.clinic_id == clinic.id)).all()
    assert db_session.scalar(select(func.count()).select_from(RawBlob).where(RawBlob.sha256.in_(hashes))) == 2


def test_seed_makes_a_demo_admin_with_totp_who_signs_in_with_a_code(
    db_session: Session, app: FastAPI
) -> None:
    first = seed_demo(db_session, with_patients=False)
    again = seed_demo(db_session, with_patients=False)
    assert first.admin_totp_secret
    assert again.admin_totp_secret == first.admin_totp_secret  # kept across restarts
    admin = db_session.scalars(select(User).where(User.email == DEMO_ADMIN_EMAIL)).one()
    assert (admin.role, admin.totp_confirmed_at is not None) == ("admin", True)
    with TestClient(app) as client:
        body = {"email": first.admin_email, "password": first.admin_password}
        assert (
            client.post("/api/v1/auth/login", json=body).json()["error"] == "invalid_credentials"
        )  # no code
        code = pyotp.TOTP(first.admin_totp_secret).now()
        signed_in = client.post("/api/v1/auth/login", json={**body, "totp": code})
        assert signed_in.status_code == 200, signed_in.text
        assert (signed_in.json()["role"], signed_in.json()["mfa"]) == ("admin", True)
