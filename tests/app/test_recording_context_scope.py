"""The recording's context (its visit and patient) is read within one clinic: a row of clinic B that points
at clinic A's recording, visit or patient (what a bug or a hand-edited row would leave) gives not-found
through every caller of ``recordings/repository.py: recording_context``, and the worker refuses to analyse
it. Before the clinic scope these answered 2xx, naming clinic A's patient (the upload, the CSV's file name)."""

from __future__ import annotations

import uuid
from dataclasses import dataclass
from datetime import UTC, datetime

import httpx
import pytest
from apihelpers import Member, add_member, make_visit, signed_in, upload
from fastapi import FastAPI
from fastapi.testclient import TestClient
from sqlalchemy import select
from sqlalchemy.orm import Session

from gaitlab.analyses.tasks import run_analysis
from gaitlab.db import UnitOfWork
from gaitlab.models import Analysis, Recording, Step, Visit
from gaitlab.recordings import repository
from gaitlab.recordings.storage import RawStore

SECRET_MRN = "SECRET-MRN-42"


@dataclass
class Cross:
    """Clinic A's upload, and clinic B with its own visit and a client signed in there."""

    clinic_a: uuid.UUID
    recording_a: Recording
    clinic_b: Member
    patient_b: uuid.UUID
    visit_b: uuid.UUID
    b: TestClient


@pytest.fixture
def cross(app: FastAPI, api: TestClient, db_session: Session, walk_csv: bytes) -> Cross:
    visit = make_visit(api, mrn=SECRET_MRN)
    response = upload(api, visit.visit_id, walk_csv)
    assert response.status_code == 201, response.text
    recording_a = db_session.get(Recording, uuid.UUID(response.json()["recording"]["id"]))
    assert recording_a is not None
    member_b = add_member(db_session, f"b{uuid.uuid4().hex[:8]}")
    b = signed_in(app, member_b)
    visit_b = make_visit(b, mrn="B-1")
    return Cross(
        recording_a.clinic_id,
        recording_a,
        member_b,
        uuid.UUID(visit_b.patient_id),
        uuid.UUID(visit_b.visit_id),
        b,
    )


def _recording_of_b(db_session: Session, cross: Cross, visit_id: uuid.UUID) -> Recording:
    """A recording row of clinic B with clinic A's bytes, filed with ``visit_id``."""
    a = cross.recording_a
    row = Recording(
        clinic_id=cross.clinic_b.clinic_id,
        visit_id=visit_id,
        sha256=a.sha256,
        size_bytes=a.size_bytes,
        filename=a.filename,
        format=a.format,
        sample_rate_hz=a.sample_rate_hz,
        duration_s=a.duration_s,
        sensors=a.sensors,
        device_ids=a.device_ids,
        warnings=a.warnings,
    )
    db_session.add(row)
    db_session.flush()
    return row


def _analysis_of_b(db_session: Session, cross: Cross, recording_id: uuid.UUID, status: str) -> Analysis:
    """An analysis row of clinic B of ``recording_id`` (4 sensors, the simulated walk's own mapping)."""
    mapping = {str(s["name"]): str(s["proposed_location"]) for s in cross.recording_a.sensors}
    row = Analysis(
        clinic_id=cross.clinic_b.clinic_id,
        recording_id=recording_id,
        sensors=4,
        thigh=None,
        method="best",
        algorithm_version="test",
        parameters={"mapping": mapping, "body": {}, "trace_rate_hz": 20.0},
        status=status,
        progress=1.0 if status == "done" else 0.0,
        attempts=0,
        finished_at=datetime.now(UTC) if status == "done" else None,
    )
    db_session.add(row)
    db_session.flush()
    return row


def _not_found(response: httpx.Response) -> None:
    assert response.status_code == 404, f"{response.status_code} {response.text[:300]}"
    assert SECRET_MRN not in response.text
    assert "Ada Example" not in response.text


def test_the_context_is_read_within_the_clinic(db_session: Session, cross: Cross) -> None:
    a = cross.recording_a
    context = repository.recording_context(db_session, cross.clinic_a, a.id)
    assert context is not None
    recording, visit, patient = context
    assert (recording.id, visit.id, patient.mrn) == (a.id, a.visit_id, SECRET_MRN)
    assert repository.recording_context(db_session, cross.clinic_b.clinic_id, a.id) is None
    # B's own recording row filed with A's visit: its visit and patient are not B's
    foreign = _recording_of_b(db_session, cross, a.visit_id)
    assert repository.recording_context(db_session, cross.clinic_b.clinic_id, foreign.id) is None
    assert repository.recording_context(db_session, cross.clinic_a, foreign.id) is None


def test_start_analysis_of_a_recording_filed_with_another_clinics_visit(
    db_session: Session, cross: Cross
) -> None:
    foreign = _recording_of_b(db_session, cross, cross.recording_a.visit_id)
    _not_found(cross.b.post(f"/api/v1/recordings/{foreign.id}/analyses", json={"sensors": 2}))
    assert db_session.scalars(select(Analysis).where(Analysis.recording_id == foreign.id)).first() is None


def test_upload_of_bytes_filed_with_another_clinics_visit(
    db_session: Session, cross: Cross, walk_csv: bytes
) -> None:
    # The same bytes again are a duplicate of B's row, whose filing (visit, patient) is clinic A's.
    _recording_of_b(db_session, cross, cross.recording_a.visit_id)
    _not_found(upload(cross.b, str(cross.visit_b), walk_csv))


def test_steps_csv_and_reanalysis_of_an_analysis_of_another_clinics_recording(
    db_session: Session, cross: Cross
) -> None:
    analysis = _analysis_of_b(db_session, cross, cross.recording_a.id, "done")
    _not_found(cross.b.get(f"/api/v1/analyses/{analysis.id}/steps.csv"))
    _not_found(cross.b.post(f"/api/v1/analyses/{analysis.id}/reanalyze", json={"sensors": 2}))
    assert db_session.scalars(
        select(Analysis).where(Analysis.recording_id == cross.recording_a.id)
    ).all() == [analysis]


def test_patient_reanalysis_through_a_visit_of_another_clinic(db_session: Session, cross: Cross) -> None:
    # B's patient, a visit row of clinic A for that patient, B's recording and finished analysis filed there.
    visit = Visit(clinic_id=cross.clinic_a, patient_id=cross.patient_b, visit_at=datetime.now(UTC))
    db_session.add(visit)
    db_session.flush()
    recording = _recording_of_b(db_session, cross, visit.id)
    _analysis_of_b(db_session, cross, recording.id, "done")
    _not_found(cross.b.post(f"/api/v1/patients/{cross.patient_b}/reanalyze"))


def test_the_worker_does_not_analyse_another_clinics_recording(
    db_session: Session, cross: Cross, units: UnitOfWork, raw_store: RawStore
) -> None:
    analysis = _analysis_of_b(db_session, cross, cross.recording_a.id, "queued")
    run_analysis(analysis.id, units, raw_store)
    db_session.refresh(analysis)
    assert analysis.status == "failed"
    assert analysis.error is not None
    assert "not in the analysis' clinic" in analysis.error
    assert analysis.metrics is None
    assert db_session.scalars(select(Step).where(Step.analysis_id == analysis.id)).first() is None
