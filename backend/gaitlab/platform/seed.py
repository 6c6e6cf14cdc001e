"""Seed the demo clinic used by `make run` (idempotent)."""

from __future__ import annotations

from dataclasses import dataclass

from pwdlib import PasswordHash
from sqlalchemy import select
from sqlalchemy.orm import Session

from gaitlab.models import Clinic, User

DEMO_CLINIC_SLUG = "demo"
DEMO_EMAIL = "demo@gaitlab.local"
DEMO_PASSWORD = "gaitlab-demo"  # printed on the console by `gaitlab run`; for the local demo clinic only


@dataclass(frozen=True)
class DemoLogin:
    email: str
    password: str
    created: bool


def seed_demo(session: Session) -> DemoLogin:
    """Create the demo clinic and its admin login unless they exist; the caller commits."""
    clinic = session.scalars(select(Clinic).where(Clinic.slug == DEMO_CLINIC_SLUG)).first()
    created = False
    if clinic is None:
        clinic = Clinic(
            name="Demo Movement Disorders Clinic", slug=DEMO_CLINIC_SLUG, mrn_system="urn:gaitlab:demo:mrn"
        )
        session.add(clinic)
        session.flush()
        created = True
    user = session.scalars(select(User).where(User.email == DEMO_EMAIL)).first()
    if user is None:
        session.add(
            User(
                clinic_id=clinic.id,
                email=DEMO_EMAIL,
                display_name="Demo Clinician",
                password_hash=PasswordHash.recommended().hash(DEMO_PASSWORD),
                role="admin",
            )
        )
        created = True
    session.flush()
    return DemoLogin(email=DEMO_EMAIL, password=DEMO_PASSWORD, created=created)
