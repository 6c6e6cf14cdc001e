"""The demo seed: a login, two patients each with a visit and a simulated recording queued for analysis."""

from __future__ import annotations

from pathlib import Path

from sqlalchemy import func, select, text
from sqlalchemy.orm import Session

from gaitlab.models import Analysis, Clinic, Patient, RawBlob, Recording
from gaitlab.platform.seed import DEMO_CLINIC_SLUG, seed_demo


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
