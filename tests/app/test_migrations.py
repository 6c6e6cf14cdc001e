"""Migrations: every one is reversible, and the models agree with the schema they build."""

from __future__ import annotations

import hashlib
import os
import re
import uuid
from collections.abc import Iterator
from pathlib import Path

import psycopg
import pytest
from alembic import command
from alembic.autogenerate import compare_metadata
from alembic.migration import MigrationContext
from alembic.script import ScriptDirectory
from sqlalchemy import create_engine, func, insert, inspect, text
from sqlalchemy.engine import make_url
from sqlalchemy.orm import Session

from gaitlab.models import Base, Clinic, Patient, Recording, User, Visit
from gaitlab.platform.embedded_pg import EmbeddedPostgres
from gaitlab.platform.migrations import alembic_config, head_revision, include_object
from gaitlab.recordings.storage import RawStore


@pytest.fixture
def scratch_url(pg_cluster: EmbeddedPostgres) -> Iterator[str]:
    """An empty database of its own (migrations run DDL that a rolled-back test transaction can't hold)."""
    url = make_url(pg_cluster.url)
    admin = dict(host=url.host, port=url.port, user=url.username, password=url.password, dbname="postgres")
    with psycopg.connect(**admin, autocommit=True) as conn:
        conn.execute("DROP DATABASE IF EXISTS migration_roundtrip")
        conn.execute("CREATE DATABASE migration_roundtrip")
    yield url.set(database="migration_roundtrip").render_as_string(hide_password=False)
    with psycopg.connect(**admin, autocommit=True) as conn:
        conn.execute("DROP DATABASE IF EXISTS migration_roundtrip WITH (FORCE)")


def test_every_migration_goes_down_and_up_again(scratch_url: str) -> None:
    cfg = alembic_config(scratch_url)
    engine = create_engine(scratch_url)
    revisions = list(ScriptDirectory.from_config(cfg).walk_revisions("base", "heads"))
    assert revisions, "no migrations found"
    command.upgrade(cfg, "head")
    tables_at_head = set(inspect(engine).get_table_names())
    assert {"clinic", "user_account"} <= tables_at_head
    # Step down one revision at a time to base, then back up: each downgrade must run cleanly.
    for _ in revisions:
        command.downgrade(cfg, "-1")
    assert set(inspect(engine).get_table_names()) <= {"alembic_version"}
    command.upgrade(cfg, "head")
    assert set(inspect(engine).get_table_names()) == tables_at_head
    engine.dispose()


def test_models_match_the_migrated_schema(scratch_url: str) -> None:
    command.upgrade(alembic_config(scratch_url), "head")
    engine = create_engine(scratch_url)
    with engine.connect() as conn:
        # procrastinate's queue tables come from a migration but have no model: leave them out.
        context = MigrationContext.configure(
            conn, opts={"compare_type": True, "include_object": include_object}
        )
        diff = compare_metadata(context, Base.metadata)
    engine.dispose()
    assert diff == [], f"models and migrations disagree: {diff}"


def test_migration_files_are_named_by_date_and_slug() -> None:
    script = ScriptDirectory.from_config(alembic_config())
    for rev in script.walk_revisions():
        name = rev.path.rsplit("/", 1)[-1]
        assert re.fullmatch(r"\d{4}_\d{2}_\d{2}_\d{4}-[0-9a-f]+_[a-z0-9_]+\.py", name), (
            f"{name}: expected YYYY_MM_DD_HHMM-rev_slug.py"
        )
        assert f"-{rev.revision}_" in name
    assert head_revision() is not None


RAW_BLOB_REVISION = "d4b1e7a90c15"


def _without_var_dir(monkeypatch: pytest.MonkeyPatch) -> None:
    """No ``VAR_DIR`` in the environment, in any case."""
    for name in list(os.environ):
        if name.upper() == "VAR_DIR":
            monkeypatch.delenv(name)


@pytest.mark.parametrize("set_in", ["environment", "dotenv"])
def test_raw_blob_migration_moves_the_old_raw_store_into_the_database_and_back(
    scratch_url: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, set_in: str
) -> None:
    """Upgrading a deployment that kept raw files on disk copies them in; downgrading writes them back. The
    old store is found where the settings of that time looked: ``VAR_DIR`` exported, or only in ``.env``
    (``make run`` / ``gaitlab run`` do not export it; the settings read it case-insensitively)."""
    cfg = alembic_config(scratch_url)
    command.upgrade(cfg, "c3a0f0000003")
    data = b"location,time_s\nold raw store\n"
    sha = hashlib.sha256(data).hexdigest()
    old = tmp_path / "var" / "raw" / "sha256" / sha[:2] / sha
    old.parent.mkdir(parents=True)
    old.write_bytes(data)
    _without_var_dir(monkeypatch)
    if set_in == "environment":
        monkeypatch.setenv("VAR_DIR", str(tmp_path / "var"))
    else:
        workdir = tmp_path / "site"
        workdir.mkdir()
        (workdir / ".env").write_text(f"# the site's settings\nvar_dir={tmp_path / 'var'}\n")
        monkeypatch.chdir(workdir)
    engine = create_engine(scratch_url)
    with Session(engine) as session, session.begin():
        # Only the old schema's columns: the model has grown since (a plain insert names just these).
        clinic_id = uuid.uuid4()
        session.execute(
            insert(Clinic).values(id=clinic_id, name="Old", slug="old", mrn_system="urn:test:old")
        )
        patient = Patient(clinic_id=clinic_id, mrn="O-1", name="Old Store")
        session.add(patient)
        session.flush()
        visit = Visit(clinic_id=clinic_id, patient_id=patient.id, visit_at=func.now(), test="straight_walk")
        session.add(visit)
        session.flush()
        session.execute(
            insert(Recording),
            [
                {
                    "clinic_id": clinic_id,
                    "visit_id": visit.id,
                    "sha256": sha,
                    "size_bytes": len(data),
                    "filename": "old.csv",
                    "format": "canonical",
                    "sample_rate_hz": 100.0,
                    "duration_s": 1.0,
                    "sensors": [],
                    "device_ids": {},
                    "warnings": [],
                }
            ],
        )
    command.upgrade(cfg, "head")
    with Session(engine) as session:
        assert RawStore().read(session, sha) == data
    old.unlink()
    command.downgrade(cfg, "c3a0f0000003")
    assert old.read_bytes() == data
    # A recording whose file is gone: the upgrade refuses, naming it (nothing half-done).
    old.unlink()
    with pytest.raises(RuntimeError, match=sha):
        command.upgrade(cfg, "head")
    engine.dispose()


def _raw_blob_old_store() -> Path:
    """The raw-blob migration's own answer to "where was the old raw store"."""
    module = ScriptDirectory.from_config(alembic_config()).get_revision(RAW_BLOB_REVISION).module
    store: Path = module._old_store()
    return store


def test_the_raw_blob_migration_finds_the_old_store_as_the_settings_did(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Neither exported nor in ``.env``: ``var/`` at the repository's root (the settings' default then); the
    environment wins over ``.env``, as in pydantic-settings; an empty value counts as unset."""
    _without_var_dir(monkeypatch)
    monkeypatch.chdir(tmp_path)
    repo_root = Path(alembic_config().get_main_option("script_location") or "").parent
    assert _raw_blob_old_store() == repo_root / "var" / "raw" / "sha256"
    (tmp_path / ".env").write_text("VAR_DIR=\n")
    assert _raw_blob_old_store() == repo_root / "var" / "raw" / "sha256"
    (tmp_path / ".env").write_text(f"Var_Dir={tmp_path / 'from-dotenv'}\n")
    assert _raw_blob_old_store() == tmp_path / "from-dotenv" / "raw" / "sha256"
    monkeypatch.setenv("var_dir", str(tmp_path / "exported"))
    assert _raw_blob_old_store() == tmp_path / "exported" / "raw" / "sha256"


def test_the_downgrade_never_gives_a_removed_access_back(scratch_url: str) -> None:
    """Dropping user_account.deactivated_at would reactivate every deactivated user: refused while one exists."""
    cfg = alembic_config(scratch_url)
    command.upgrade(cfg, "head")
    engine = create_engine(scratch_url)
    with Session(engine) as session, session.begin():
        clinic_id = uuid.uuid4()
        session.execute(insert(Clinic).values(id=clinic_id, name="C", slug="c", mrn_system="urn:test:c"))
        session.add(
            User(
                clinic_id=clinic_id,
                email="gone@example.org",
                display_name="Gone",
                password_hash="x",
                deactivated_at=func.now(),
            )
        )
    with pytest.raises(RuntimeError, match="1 deactivated user"):
        command.downgrade(cfg, "f7a2c4e91b03")
    with engine.begin() as conn:
        conn.execute(text("UPDATE user_account SET deactivated_at = NULL"))
    command.downgrade(cfg, "f7a2c4e91b03")  # nothing to give back: it goes down
    assert "deactivated_at" not in {c["name"] for c in inspect(engine).get_columns("user_account")}
    engine.dispose()
