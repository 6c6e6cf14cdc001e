"""Queries of the demo seed (:mod:`gaitlab.platform.seed`); the patients' own are in
:mod:`gaitlab.patients.repository`."""

from __future__ import annotations

from sqlalchemy import select
from sqlalchemy.orm import Session

from gaitlab.models import Clinic, User


def clinic_by_slug(session: Session, slug: str) -> Clinic | None:
    return session.scalars(select(Clinic).where(Clinic.slug == slug)).first()


def user_by_email(session: Session, email: str) -> User | None:
    """The user of an e-mail, deactivated or not."""
    return session.scalars(select(User).where(User.email == email)).first()
