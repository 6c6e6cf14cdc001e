"""docs/operations.md's backup and restore, done for real: pg_dump a migrated database with data, restore it
into a new database with pg_restore, and find the data — the raw files' bytes among them — (and an intact audit
chain) there."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import psycopg
import pytest
from sqlalchemy import create_engine, func, select
from sqlalchemy.engine import make_url
from sqlalchemy.orm import Session

from gaitlab.audit.service import record, verify
from gaitlab.auth.service import CurrentUser
from gaitlab.models import Clinic, Patient, Recording, User, Visit
from gaitlab.platform.embedded_pg import EmbeddedPostgres, find_pg_bindir
from gaitlab.platform.migrations import upgrade_head
from gaitlab.recordings.service import UploadRequest, upload_recording
from gaitlab.recordings.storage import RawStore


def _tool(name: str) -> str:
    bindir = find_pg_bindir()
    path = (bindir / name) if bindir else None
    found = str(path) if path and path.exists() else shutil.which(name)
    if not found:
        pytest.skip(f"{name} not found")
    return found


def test_pg_dump_and_restore(pg_cluster: EmbeddedPostgres, tmp_path: Path, walk_csv: bytes) -> None:
    raw = walk_csv
    store = RawStore()
    url = make_url(pg_cluster.url)
    admin = dict(host=url.host, port=url.port, user=url.username, password=url.password, dbname="postgres")
    with psycopg.connect(**admin, autocommit=True) as conn:
        for name in ("backup_source", "backup_restored"):
            conn.execute(f"DROP DATABASE IF EXISTS {name} WITH (FORCE)")
        conn.execute("CREATE DATABASE backup_source")
        conn.execute("CREATE DATABASE backup_restored")
    source = url.set(database="backup_source").render_as_string(hide_password=False)
    restored = url.set(database="backup_restored").render_as_string(hide_password=False)
    env = {**os.environ, "PGPASSWORD": url.password or ""}
    common = ["-h", str(url.host), "-p", str(url.port), "-U", str(url.username)]
    try:
        upgrade_head(source)
        engine = create_engine(source)
        with Session(engine) as session, session.begin():
            clinic = Clinic(name="Backup", slug="backup", mrn_system="urn:test:backup")
            session.add(clinic)
            session.flush()
            patient = Patient(clinic_id=clinic.id, mrn="B-1", name="Backed Up")
            user = User(clinic_id=clinic.id, email="ops@test", display_name="Ops", password_hash="x")
            session.add_all([patient, user])
            session.flush()
            actor = CurrentUser(user.id, clinic.id, "ops@test", "Ops", "clinician")
            visit = Visit(
                clinic_id=clinic.id, patient_id=patient.id, visit_at=func.now(), test="straight_walk"
            )
            session.add(visit)
            session.flush()
            staged = store.stage_bytes(raw)
            try:
                out = upload_recording(
                    session,
                    actor,
                    store,
                    UploadRequest(visit.id, "walk.csv", staged, None, None, "", len(raw) + 1),
                )
            finally:
                staged.discard()
            record(
                session,
                actor=actor,
                action="read",
                resource="GET x",
                outcome="success",
                status_code=200,
                patient_ids=[patient.id],
            )
        engine.dispose()
        dump = tmp_path / "gaitlab.dump"
        subprocess.run(
            [_tool("pg_dump"), *common, "-Fc", "-d", "backup_source", "-f", str(dump)], check=True, env=env
        )
        subprocess.run(
            [_tool("pg_restore"), *common, "--no-owner", "-d", "backup_restored", str(dump)],
            check=True,
            env=env,
        )
        engine = create_engine(restored)
        with Session(engine) as session:
            names = session.scalars(select(Patient.name)).all()
            assert names == ["Backed Up"]
            assert verify(session).ok
            assert verify(session).checked == 1
            assert session.scalars(select(Recording.sha256)).all() == [out.recording.sha256]
            assert store.read(session, out.recording.sha256) == raw  # the raw bytes, byte for byte
        engine.dispose()
    finally:
        with psycopg.connect(**admin, autocommit=True) as conn:
            for name in ("backup_source", "backup_restored"):
                conn.execute(f"DROP DATABASE IF EXISTS {name} WITH (FORCE)")
