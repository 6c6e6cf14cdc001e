"""Schema-based fuzzing of the whole API (schemathesis): no request may end in a server error (5xx).

Every operation of ``/api/openapi.json`` is fuzzed in-process (ASGI) against the real, rolled-back test
database, signed in as a clinician of a seeded clinic that already has a patient, a visit, a recording and a
finished analysis — so that half of the generated cases carry those ids and reach past the 404s (the admin-only
operations run as an admin of that clinic, signed in with TOTP). Generation is
derandomized and bounded (``MAX_EXAMPLES`` per operation, no shrinking), so CI is deterministic.

Besides "no 5xx" the responses are checked against the documented response schemas (status code, content
type, body). Run just this module with ``pytest -q tests/app/test_fuzz.py``; ``FUZZ_EXAMPLES=100`` digs deeper.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any

import hypothesis
import pyotp
import pytest
import schemathesis
from apihelpers import Member, add_user, make_visit, signed_in, upload
from fastapi import FastAPI
from hypothesis import strategies as st
from schemathesis.core.failures import FailureGroup
from schemathesis.specs.openapi.checks import (
    content_type_conformance,
    response_schema_conformance,
    status_code_conformance,
)
from sqlalchemy.orm import Session

MAX_EXAMPLES = int(os.environ.get("FUZZ_EXAMPLES", "20"))


def no_server_error(ctx: Any, response: schemathesis.Response, case: schemathesis.Case) -> bool:
    """No 5xx — but for one the operation documents as a state of the deployment, not a bug (the EHR push
    answers 503 while no EHR is configured, 502 when the EHR fails; health answers 503 without a database)."""
    status = response.status_code
    documented = case.operation.responses.status_codes
    if status >= 500 and str(status) not in documented:
        raise AssertionError(f"server error {status}: {response.text[:500]}")
    return True


CHECKS = [no_server_error, status_code_conformance, content_type_conformance, response_schema_conformance]
# Operations that end the signed-in session or remove the seeded rows run last (each operation signs in anew).
LAST = ("POST /api/v1/auth/logout", "DELETE ")
# Admin-only operations are fuzzed as an admin of the same clinic (with TOTP), or they would only ever 403.
ADMIN_ONLY = ("/api/v1/users", "/api/v1/api-clients", "/api/v1/audit", "/api/v1/settings")

pytestmark = pytest.mark.db


def _order(label: str) -> tuple[bool, str]:
    return (label.startswith(LAST), label)


def _known_ids(app: FastAPI, member: Member, walk_csv: bytes, run_jobs: Callable[[], int]) -> dict[str, str]:
    """Ids of the seeded clinic's rows: a patient, a visit, a recording and its finished analysis."""
    with signed_in(app, member) as api:
        visit = make_visit(api, mrn="FUZZ-1")
        known = {"patient_id": visit.patient_id, "visit_id": visit.visit_id}
        response = upload(api, visit.visit_id, walk_csv, analyze="true")
        assert response.status_code == 201, response.text
        body = response.json()
        assert run_jobs() == 1
        return {**known, "recording_id": body["recording"]["id"], "analysis_id": body["analysis"]["id"]}


def _credentials(api: Any) -> tuple[dict[str, str], dict[str, str]]:
    return {"X-CSRF-Token": api.cookies["gaitlab_csrf"]}, dict(api.cookies.items())


def _fuzz(
    operation: Any, known: dict[str, str], headers: dict[str, str], cookies: dict[str, str], codes: list[int]
) -> str | None:
    """Fuzz one operation (half the cases with the seeded rows' ids); its first failure, if any."""
    path_names = {p.name for p in operation.path_parameters}
    fixed = {name: value for name, value in known.items() if name in path_names}
    strategy = operation.as_strategy()
    if fixed:
        strategy = st.one_of(strategy, operation.as_strategy(path_parameters=fixed))

    @hypothesis.given(case=strategy)
    @hypothesis.settings(
        max_examples=MAX_EXAMPLES,
        derandomize=True,
        database=None,
        deadline=None,
        phases=[hypothesis.Phase.explicit, hypothesis.Phase.generate],  # no shrinking: bounded time
        suppress_health_check=list(hypothesis.HealthCheck),
        report_multiple_bugs=False,
    )
    def fuzz(case: Any) -> None:
        response = case.call(headers=headers, cookies=cookies)
        codes.append(response.status_code)
        case.validate_response(response, checks=CHECKS, headers=headers)

    try:
        fuzz()
    except (Exception, FailureGroup) as exc:  # FailureGroup: the checks' findings (a BaseExceptionGroup)
        return f"{operation.label}: {type(exc).__name__}: {exc}"[:3000]
    return None


def test_no_operation_answers_with_a_server_error(
    app: FastAPI, db_session: Session, member: Member, walk_csv: bytes, run_jobs: Callable[[], int]
) -> None:
    # The fuzzer's wrong passwords, codes and client secrets (login, TOTP enrolment, OAuth token) count as
    # failed sign-ins from one address; the back-off is tested elsewhere and must not refuse the sign-ins here.
    app.state.settings = app.state.settings.model_copy(
        update={"login_max_failures_pair": 1_000_000, "login_max_failures_ip": 1_000_000}
    )
    known = _known_ids(app, member, walk_csv, run_jobs)
    secret = pyotp.random_base32()
    admin = add_user(db_session, member.clinic_id, "admin", totp_secret=secret)
    with signed_in(app, admin, totp=pyotp.TOTP(secret).now()) as admin_api:
        admin_credentials = _credentials(admin_api)
    schema = schemathesis.openapi.from_asgi("/api/openapi.json", app)
    operations = sorted((op.ok() for op in schema.get_all_operations()), key=lambda op: _order(op.label))
    assert len(operations) > 40
    failures: list[str] = []
    statuses: dict[str, list[int]] = {}
    for operation in operations:
        if operation.path.startswith(ADMIN_ONLY):
            headers, cookies = admin_credentials
        else:
            with signed_in(app, member) as api:  # anew: an earlier operation may have ended the session
                headers, cookies = _credentials(api)
        failure = _fuzz(operation, known, headers, cookies, statuses.setdefault(operation.label, []))
        if failure:
            failures.append(failure)
    if os.environ.get("FUZZ_STATS"):
        for label, codes in statuses.items():
            print(label, len(codes), sorted(set(codes)))
    assert not failures, "\n\n".join(failures)


def test_nul_characters_are_a_validation_error_not_a_server_error(api: Any) -> None:
    """Found by the fuzzer: PostgreSQL text cannot hold NUL, which the request validation let through."""
    response = api.post("/api/v1/patients/search", json={"q": "a\x00b"})
    assert response.status_code == 422, response.text
    assert response.json() == {
        "error": "validation_error",
        "detail": "text values must not contain NUL (0x00) characters",
    }


def test_a_bad_upload_filename_is_named_in_the_detail(api: Any) -> None:
    visit = make_visit(api, mrn="FUZZ-2")
    response = upload(api, visit.visit_id, b"x", name="..")
    assert response.status_code == 422
    assert response.json()["detail"].endswith("got '..'")
