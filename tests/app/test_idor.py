"""No IDOR anywhere: every route of the OpenAPI schema refuses anonymous callers (401) and, called by an admin
of another clinic with the ids of this clinic's data, answers 403/404 (never 2xx with the data)."""

from __future__ import annotations

import re
import uuid
from collections.abc import Callable

import pyotp
from apihelpers import add_member, add_user, make_visit, signed_in, upload
from fastapi import FastAPI
from fastapi.testclient import TestClient
from sqlalchemy.orm import Session

OPEN_ROUTES = {"/api/v1/auth/login", "/api/v1/auth/logout", "/api/v1/oauth/token"}
SELF_ROUTES = {"/api/v1/auth/me", "/api/v1/auth/totp", "/api/v1/auth/totp/confirm"}
"""Routes about the caller's own account (no ids of anyone else's data)."""
BODIES = {
    "/api/v1/patients/{patient_id}": {"notes": "x"},
    "/api/v1/patients/{patient_id}/visits": {"visit_at": "2026-01-01T10:00:00Z"},
    "/api/v1/visits/{visit_id}": {"notes": "x"},
    "/api/v1/recordings/{recording_id}/analyses": {"sensors": 2},
    "/api/v1/analyses/{analysis_id}/reanalyze": {"sensors": 2},
}


def test_every_route_refuses_anonymous_and_other_clinics(
    app: FastAPI,
    api: TestClient,
    client: TestClient,
    db_session: Session,
    walk_csv: bytes,
    run_jobs: Callable[[], int],
) -> None:
    visit = make_visit(api, mrn="SECRET-MRN-42")
    uploaded = upload(api, visit.visit_id, walk_csv, analyze="true").json()
    run_jobs()
    ids = {
        "patient_id": visit.patient_id,
        "visit_id": visit.visit_id,
        "recording_id": uploaded["recording"]["id"],
        "analysis_id": uploaded["analysis"]["id"],
    }
    secrets_of_a = [*ids.values(), "SECRET-MRN-42"]

    other = add_member(db_session, f"x{uuid.uuid4().hex[:8]}")
    totp = pyotp.random_base32()
    attacker_account = add_user(db_session, other.clinic_id, "admin", totp_secret=totp)
    attacker = signed_in(app, attacker_account, totp=pyotp.TOTP(totp).now())
    checked = 0
    for route, operations in app.openapi()["paths"].items():
        if not route.startswith("/api/v1") or route in OPEN_ROUTES:
            continue
        params = re.findall(r"\{([^}]+)\}", route)
        path = route
        for name in params:
            path = path.replace("{" + name + "}", ids.get(name, str(uuid.uuid4())))
        for method in operations:
            kwargs: dict[str, object] = {"params": {"filename": "x.csv"}}
            if method in ("post", "put", "patch"):
                kwargs["json"] = BODIES.get(route, {})
            anonymous = client.request(method.upper(), path, **kwargs)  # type: ignore[arg-type]
            assert anonymous.status_code == 401, f"anonymous {method} {route}: {anonymous.status_code}"
            response = attacker.request(method.upper(), path, **kwargs)  # type: ignore[arg-type]
            where = f"{method.upper()} {route}: {response.status_code} {response.text[:200]}"
            if any(p in ids for p in params):
                assert response.status_code in (403, 404), where
            else:
                assert response.status_code < 500, where
                if route not in SELF_ROUTES:
                    assert not any(s in response.text for s in secrets_of_a), where
            checked += 1
    assert checked >= 30
    # and the data is still there for its own clinic
    assert api.get(f"/api/v1/patients/{visit.patient_id}").status_code == 200
