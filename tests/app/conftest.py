"""API test client bound to the rolled-back test session, signed-in users of two clinics, test uploads."""

from __future__ import annotations

import uuid
from collections.abc import Callable, Iterator
from contextlib import contextmanager

import pyotp
import pytest
from apihelpers import Member, add_member, add_user, signed_in
from fastapi import FastAPI
from fastapi.testclient import TestClient
from sqlalchemy import Engine, select
from sqlalchemy.orm import Session

from gaitcore.simulate import simulate, small_suite
from gaitlab.analyses.tasks import run_analysis
from gaitlab.app import create_app
from gaitlab.config import Settings
from gaitlab.db import UnitOfWork, get_db_engine, get_session, get_units
from gaitlab.importers.canonical import simulated_canonical_csv
from gaitlab.models import Analysis
from gaitlab.recordings.storage import RawStore


@pytest.fixture
def app(
    engine: Engine, db_session: Session, units: UnitOfWork, tmp_path_factory: pytest.TempPathFactory
) -> FastAPI:
    settings = Settings(
        database_url=str(engine.url), var_dir=tmp_path_factory.mktemp("var"), max_upload_bytes=2_000_000
    )
    application = create_app(settings)

    def _session() -> Iterator[Session]:
        with units() as session:
            yield session

    application.dependency_overrides[get_db_engine] = lambda: engine
    application.dependency_overrides[get_session] = _session
    application.dependency_overrides[get_units] = lambda: units
    return application


@pytest.fixture
def client(app: FastAPI) -> Iterator[TestClient]:
    with TestClient(app) as test_client:
        yield test_client


@pytest.fixture
def member(db_session: Session) -> Member:
    return add_member(db_session, f"a{uuid.uuid4().hex[:8]}")


@pytest.fixture
def api(app: FastAPI, member: Member) -> Iterator[TestClient]:
    """Signed in as a clinician of clinic A."""
    with signed_in(app, member) as test_client:
        yield test_client


@pytest.fixture
def other_api(app: FastAPI, db_session: Session) -> Iterator[TestClient]:
    """Signed in as a clinician of another clinic, B."""
    with signed_in(app, add_member(db_session, f"b{uuid.uuid4().hex[:8]}")) as test_client:
        yield test_client


@pytest.fixture
def admin_api(app: FastAPI, db_session: Session, member: Member) -> Iterator[TestClient]:
    """Signed in (with TOTP) as an admin of clinic A."""
    secret = pyotp.random_base32()
    admin = add_user(db_session, member.clinic_id, "admin", totp_secret=secret)
    with signed_in(app, admin, totp=pyotp.TOTP(secret).now()) as test_client:
        yield test_client


@pytest.fixture
def other_admin_api(app: FastAPI, db_session: Session) -> Iterator[TestClient]:
    """Signed in (with TOTP) as an admin of another clinic, B."""
    other = add_member(db_session, f"b{uuid.uuid4().hex[:8]}")
    secret = pyotp.random_base32()
    admin = add_user(db_session, other.clinic_id, "admin", totp_secret=secret)
    with signed_in(app, admin, totp=pyotp.TOTP(secret).now()) as test_client:
        yield test_client


@pytest.fixture(scope="session")
def walk_csv() -> bytes:
    """A simulated 4-sensor walk (canonical CSV, ≈ 290 kB)."""
    rec = simulate(small_suite()[0], seed=11)
    return simulated_canonical_csv(rec)


@pytest.fixture(scope="session")
def other_walk_csv() -> bytes:
    rec = simulate(small_suite()[0], seed=12)
    return simulated_canonical_csv(rec)


@pytest.fixture
def units(db_session: Session) -> UnitOfWork:
    """The app's and the worker's short transactions, as savepoints of the test's transaction."""

    @contextmanager
    def unit() -> Iterator[Session]:
        try:
            yield db_session
            db_session.commit()
        except BaseException:
            db_session.rollback()
            raise

    return unit


@pytest.fixture
def raw_store() -> RawStore:
    return RawStore()


@pytest.fixture
def run_jobs(db_session: Session, units: UnitOfWork, raw_store: RawStore) -> Callable[[], int]:
    """Run every queued analysis in-process, in the test's transaction (what a worker would do)."""

    def run() -> int:
        queued = db_session.scalars(select(Analysis.id).where(Analysis.status == "queued")).all()
        for analysis_id in queued:
            run_analysis(analysis_id, units, raw_store)
        return len(queued)

    return run
