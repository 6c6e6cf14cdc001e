"""The application connects with a restricted role: row access only, no way to change the audit trail.

The whole API suite runs as that role (``tests/conftest.py``: the owner migrates, the app role connects), so
every API test exercises the real grants; these tests check the grants themselves, the embedded cluster's
role setup and ``python -m gaitlab.platform.dbsetup`` (docker compose's ``migrate`` service).
"""

from __future__ import annotations

import logging
import os
import subprocess
import sys
import uuid
from collections.abc import Iterator

import psycopg
import pytest
from apihelpers import Member, make_visit
from fastapi.testclient import TestClient
from sqlalchemy import select, text
from sqlalchemy.engine import make_url
from sqlalchemy.orm import Session

from gaitlab.models import AuditEvent
from gaitlab.platform.db_roles import APP_ROLE, OWNER_ROLE, app_role_problems, libpq_kwargs
from gaitlab.platform.embedded_pg import EmbeddedPostgres, RoleUrls
from gaitlab.platform.migrations import prepare_database

REFUSED_TO_THE_APP = (
    "UPDATE audit_event SET outcome = 'x'",
    "DELETE FROM audit_event",
    "TRUNCATE audit_event",
    "ALTER TABLE audit_event DISABLE TRIGGER audit_event_no_update_delete",
    "ALTER TABLE audit_event DISABLE TRIGGER ALL",
    "DROP TRIGGER audit_event_no_update_delete ON audit_event",
    "DROP TABLE audit_event",
    "ALTER TABLE audit_event OWNER TO gaitlab_app",
    "CREATE TABLE public.intruder (id int)",
    "UPDATE alembic_version SET version_num = 'x'",
    "DELETE FROM alembic_version",
    "SET ROLE gaitlab_owner",
)


def _connect(url: str) -> psycopg.Connection[tuple[object, ...]]:
    return psycopg.connect(**libpq_kwargs(url))  # type: ignore[arg-type]


def test_the_app_role_cannot_change_disable_or_drop_the_audit_trail(database_url: str) -> None:
    with _connect(database_url) as conn:
        assert conn.execute("SELECT current_user").fetchone() == (APP_ROLE,)
        conn.execute(
            "INSERT INTO clinic (id, name, slug, mrn_system) VALUES (gen_random_uuid(), 'P', 'p', 'u')"
        )
        conn.execute("SELECT count(*) FROM audit_event")  # it reads and appends, nothing else
        conn.rollback()
        for statement in REFUSED_TO_THE_APP:
            with pytest.raises(psycopg.errors.InsufficientPrivilege):
                conn.execute(statement)
            conn.rollback()


def test_the_requests_of_the_suite_run_as_the_app_role(
    api: TestClient, db_session: Session, member: Member
) -> None:
    assert db_session.scalar(text("SELECT current_user")) == APP_ROLE
    visit = make_visit(api, mrn="ROLE-1")  # writes a patient and a visit, and their audit entries
    assert api.get(f"/api/v1/patients/{visit.patient_id}").status_code == 200
    entries = db_session.scalars(select(AuditEvent).where(AuditEvent.clinic_id == member.clinic_id)).all()
    assert {e.action for e in entries} >= {"create", "read"}


def test_only_the_app_role_counts_as_restricted(db_roles: RoleUrls, pg_cluster: EmbeddedPostgres) -> None:
    assert app_role_problems(db_roles.app) == []
    assert any("owns audit_event" in p for p in app_role_problems(db_roles.owner))
    assert any("superuser" in p for p in app_role_problems(pg_cluster.url))


def test_a_single_owner_url_migrates_but_is_warned_about(
    db_roles: RoleUrls, database_url: str, caplog: pytest.LogCaptureFixture
) -> None:
    with caplog.at_level(logging.WARNING, logger="gaitlab.db_roles"):
        problems = prepare_database(db_roles.owner)  # already at head: nothing to migrate
    assert problems
    assert "too many rights" in caplog.text
    assert "DATABASE_MIGRATION_URL" in caplog.text


def test_tables_the_owner_adds_later_are_readable_and_writable_by_the_app(
    db_roles: RoleUrls, database_url: str
) -> None:
    """Default privileges cover a table a future migration creates, before the grants run again."""
    with _connect(db_roles.owner) as owner:
        owner.execute("CREATE TABLE future_probe (id bigserial PRIMARY KEY, note text)")
        owner.commit()
    try:
        with _connect(database_url) as app:
            app.execute("INSERT INTO future_probe (note) VALUES ('x')")
            assert app.execute("SELECT note FROM future_probe").fetchall() == [("x",)]
            app.execute("UPDATE future_probe SET note = 'y'")
            app.execute("DELETE FROM future_probe")
            app.rollback()
            with pytest.raises(psycopg.errors.InsufficientPrivilege):
                app.execute("TRUNCATE future_probe")
    finally:
        with _connect(db_roles.owner) as owner:
            owner.execute("DROP TABLE future_probe")
            owner.commit()


def test_ensure_roles_is_idempotent_and_hands_an_old_cluster_over_to_the_owner(
    pg_cluster: EmbeddedPostgres, db_roles: RoleUrls, database_url: str
) -> None:
    # A table the superuser made (as every table was, before the owner role existed).
    with _connect(pg_cluster.url) as su:
        su.execute("CREATE TABLE legacy_probe (id serial PRIMARY KEY)")
        su.commit()
    try:
        again = pg_cluster.ensure_roles()
        assert again == db_roles  # same roles, same passwords
        with _connect(pg_cluster.url) as su:
            owners = dict(
                su.execute(
                    "SELECT c.relname, r.rolname FROM pg_class c JOIN pg_roles r ON r.oid = c.relowner "
                    "WHERE c.relname IN ('legacy_probe', 'legacy_probe_id_seq', 'audit_event', 'clinic')"
                ).fetchall()
            )
            assert owners == dict.fromkeys(
                ("legacy_probe", "legacy_probe_id_seq", "audit_event", "clinic"), OWNER_ROLE
            )
            database_owner = su.execute(
                "SELECT r.rolname FROM pg_database d JOIN pg_roles r ON r.oid = d.datdba "
                "WHERE d.datname = current_database()"
            ).fetchone()
            assert database_owner == (OWNER_ROLE,)
            attributes = su.execute(
                "SELECT rolsuper, rolcreaterole, rolcreatedb FROM pg_roles WHERE rolname = %s", (APP_ROLE,)
            ).fetchone()
            assert attributes == (False, False, False)
        assert app_role_problems(again.app) == []
    finally:
        with _connect(pg_cluster.url) as su:
            su.execute("DROP TABLE legacy_probe")
            su.commit()


@pytest.fixture
def empty_database(pg_cluster: EmbeddedPostgres) -> Iterator[tuple[str, str]]:
    """A new database (its owner: the cluster's superuser, as in docker compose) and an app role's URL."""
    name, role = "dbsetup_probe", f"probe_app_{uuid.uuid4().hex[:6]}"
    su = make_url(pg_cluster.url)
    admin = {**libpq_kwargs(pg_cluster.url), "dbname": "postgres"}
    with psycopg.connect(**admin, autocommit=True) as conn:  # type: ignore[arg-type]
        conn.execute(f"DROP DATABASE IF EXISTS {name} WITH (FORCE)")
        conn.execute(f"CREATE DATABASE {name}")
    owner_url = su.set(database=name).render_as_string(hide_password=False)
    app_url = su.set(database=name, username=role, password="probe-secret").render_as_string(
        hide_password=False
    )
    yield owner_url, app_url
    with psycopg.connect(**admin, autocommit=True) as conn:  # type: ignore[arg-type]
        conn.execute(f"DROP DATABASE IF EXISTS {name} WITH (FORCE)")
        conn.execute(f"DROP ROLE IF EXISTS {role}")


def test_dbsetup_creates_the_app_role_migrates_and_grants(empty_database: tuple[str, str]) -> None:
    owner_url, app_url = empty_database
    env = {**os.environ, "DATABASE_URL": app_url, "DATABASE_MIGRATION_URL": owner_url}
    for _ in range(2):  # and again: nothing to do, still fine
        done = subprocess.run(
            [sys.executable, "-m", "gaitlab.platform.dbsetup"], env=env, capture_output=True, timeout=180
        )
        assert done.returncode == 0, done.stderr.decode()
    with _connect(app_url) as app:
        app.execute(
            "INSERT INTO clinic (id, name, slug, mrn_system) VALUES (gen_random_uuid(), 'P', 'p', 'u')"
        )
        app.rollback()
        for statement in REFUSED_TO_THE_APP[:4]:
            with pytest.raises(psycopg.errors.InsufficientPrivilege):
                app.execute(statement)
            app.rollback()
    assert app_role_problems(app_url) == []


def test_dbsetup_needs_both_urls() -> None:
    env = {k: v for k, v in os.environ.items() if k not in ("DATABASE_URL", "DATABASE_MIGRATION_URL")}
    done = subprocess.run(
        [sys.executable, "-m", "gaitlab.platform.dbsetup"], env=env, capture_output=True, timeout=60, cwd="/"
    )
    assert done.returncode == 2
    assert b"DATABASE_MIGRATION_URL" in done.stderr
