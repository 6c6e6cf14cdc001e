"""Seed the demo clinic used by `make run` (idempotent): a clinician login, an admin login (with TOTP), two
patients, a queued analysis each."""

from __future__ import annotations

from dataclasses import dataclass
from datetime import UTC, datetime, timedelta

import pyotp
from pwdlib import PasswordHash
from sqlalchemy.orm import Session

from gaitlab.models import Clinic, Patient, User, Visit
from gaitlab.patients import repository as patients_repository
from gaitlab.platform import repository

DEMO_CLINIC_SLUG = "demo"
DEMO_EMAIL = "demo@gaitlab.local"
DEMO_PASSWORD = "gaitlab-demo"  # printed on the console by `gaitlab run`; for the local demo clinic only
DEMO_ADMIN_EMAIL = "admin@gaitlab.local"
DEMO_ADMIN_PASSWORD = "gaitlab-demo-admin"  # printed too, with its TOTP secret (admins must use TOTP)

DEMO_PATIENTS = (
    # mrn, name, sex, height, simulated scenario index (gaitcore.simulate.small_suite), seed
    ("DEMO-0001", "Demo Patient One", "female", 1.64, 0, 101),
    ("DEMO-0002", "Demo Patient Two", "male", 1.78, 1, 202),
)


@dataclass(frozen=True)
class DemoLogin:
    email: str
    password: str
    created: bool
    admin_email: str = DEMO_ADMIN_EMAIL
    admin_password: str = DEMO_ADMIN_PASSWORD
    admin_totp_secret: str = ""
    """Base32 TOTP secret of the demo admin (RFC 6238, 30 s, 6 digits): add it to an authenticator app."""


def seed_demo(session: Session, *, with_patients: bool = True) -> DemoLogin:
    """Create the demo clinic, its clinician login and (``with_patients``) two demo patients; the caller commits.

    Each demo patient gets a visit with a simulated 4-sensor recording whose analysis is queued — the job is
    enqueued in the caller's transaction. Patients are found by MRN, so a restart adds nothing.
    """
    clinic = repository.clinic_by_slug(session, DEMO_CLINIC_SLUG)
    created = False
    if clinic is None:
        clinic = Clinic(
            name="Demo Movement Disorders Clinic", slug=DEMO_CLINIC_SLUG, mrn_system="urn:gaitlab:demo:mrn"
        )
        session.add(clinic)
        session.flush()
        created = True
    user, new_user = _demo_user(session, clinic, DEMO_EMAIL, "Demo Clinician", DEMO_PASSWORD, "clinician")
    created = created or new_user
    if not new_user and user.role == "admin" and user.totp_confirmed_at is None:
        # Admins need TOTP; the printed demo login has none, so the demo account is a clinician.
        user.role = "clinician"
    session.flush()
    admin = _seed_admin(session, clinic)
    if with_patients:
        _seed_patients(session, clinic, user)
    return DemoLogin(
        email=DEMO_EMAIL,
        password=DEMO_PASSWORD,
        created=created,
        admin_totp_secret=admin.totp_secret or "",
    )


def _demo_user(
    session: Session, clinic: Clinic, email: str, name: str, password: str, role: str
) -> tuple[User, bool]:
    """The demo user with this e-mail, created (with ``password`` and ``role``) when missing; (user, created)."""
    user = repository.user_by_email(session, email)
    if user is not None:
        return user, False
    user = User(
        clinic_id=clinic.id,
        email=email,
        display_name=name,
        password_hash=PasswordHash.recommended().hash(password),
        role=role,
    )
    session.add(user)
    return user, True


def _seed_admin(session: Session, clinic: Clinic) -> User:
    """The demo clinic's admin (settings, users, audit trail): a random TOTP secret, confirmed, kept across
    restarts (the console prints it each time)."""
    from datetime import UTC, datetime

    admin, _ = _demo_user(session, clinic, DEMO_ADMIN_EMAIL, "Demo Admin", DEMO_ADMIN_PASSWORD, "admin")
    if not admin.totp_secret or admin.totp_confirmed_at is None:
        admin.totp_secret = pyotp.random_base32()
        admin.totp_confirmed_at = datetime.now(UTC)
        admin.totp_last_counter = None
    session.flush()
    return admin


def _seed_patients(session: Session, clinic: Clinic, user: User) -> None:
    from gaitcore.simulate import simulate, small_suite
    from gaitlab.analyses.schemas import AnalysisIn
    from gaitlab.auth.service import CurrentUser
    from gaitlab.importers.canonical import simulated_canonical_csv
    from gaitlab.recordings.service import UploadRequest, upload_recording
    from gaitlab.recordings.storage import RawStore

    actor = CurrentUser(user.id, clinic.id, user.email, user.display_name, user.role)
    store = RawStore()
    scenarios = small_suite()
    for mrn, name, sex, height, scenario, seed in DEMO_PATIENTS:
        exists = patients_repository.by_mrn(session, clinic.id, mrn)
        if exists is not None:
            continue
        patient = Patient(clinic_id=clinic.id, mrn=mrn, name=name, sex=sex, height_m=height, diagnosis="demo")
        session.add(patient)
        session.flush()
        visit = Visit(
            clinic_id=clinic.id,
            patient_id=patient.id,
            visit_at=datetime.now(UTC).replace(microsecond=0) - timedelta(days=7),
            condition="medication ON",
            test="straight_walk",
            notes="simulated demo recording",
        )
        session.add(visit)
        session.flush()
        rec = simulate(scenarios[scenario], seed=seed)
        data = simulated_canonical_csv(rec)
        staged = store.stage_bytes(data)
        try:
            upload_recording(
                session,
                actor,
                store,
                UploadRequest(
                    visit_id=visit.id,
                    filename=f"{mrn.lower()}-walk.csv",
                    staged=staged,
                    analyze=AnalysisIn(),
                    idempotency_key=None,
                    fingerprint="",
                    max_bytes=len(data) + 1,
                ),
            )
        finally:
            staged.discard()
