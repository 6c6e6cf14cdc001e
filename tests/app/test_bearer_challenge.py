"""RFC 6750 §3: a 401 of a route that takes bearer tokens carries ``WWW-Authenticate: Bearer`` (with
``error="invalid_token"`` for a token that is no longer good), so an EHR's OAuth library knows to fetch a new
token. An outside probe found none on the anonymous 401 nor on a revoked client's."""

from __future__ import annotations

from typing import Any

import pytest
from apihelpers import make_visit
from fastapi import FastAPI
from fastapi.testclient import TestClient


@pytest.fixture
def ehr_client(admin_api: TestClient) -> dict[str, Any]:
    created = admin_api.post("/api/v1/api-clients", json={"name": "EHR", "scopes": ["patient/*.read"]})
    assert created.status_code == 201, created.text
    return dict(created.json())


def test_401s_of_the_read_routes_challenge_for_a_bearer_token(
    app: FastAPI, client: TestClient, api: TestClient, admin_api: TestClient, ehr_client: dict[str, Any]
) -> None:
    visit = make_visit(api)
    anonymous = client.get(f"/api/v1/patients/{visit.patient_id}/fhir")
    assert anonymous.status_code == 401
    assert anonymous.headers["www-authenticate"] == 'Bearer realm="gaitlab"'
    assert anonymous.json()["error"] == "unauthorized"
    malformed = client.get("/api/v1/patients", headers={"Authorization": "Token abc"})
    assert malformed.status_code == 401
    assert 'error="invalid_token"' in malformed.headers["www-authenticate"]
    form = {"grant_type": "client_credentials", **{k: ehr_client[k] for k in ("client_id", "client_secret")}}
    bearer = {
        "Authorization": f"Bearer {client.post('/api/v1/oauth/token', data=form).json()['access_token']}"
    }
    with TestClient(app) as ehr:
        assert ehr.get(f"/api/v1/visits/{visit.visit_id}", headers=bearer).status_code == 200
        assert admin_api.post(f"/api/v1/api-clients/{ehr_client['id']}/revoke").status_code == 200
        revoked = ehr.get(f"/api/v1/visits/{visit.visit_id}", headers=bearer)
    assert revoked.status_code == 401
    assert revoked.headers["www-authenticate"].startswith("Bearer ")
    assert 'error="invalid_token"' in revoked.headers["www-authenticate"]
