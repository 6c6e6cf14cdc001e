"""OAuth 2 client authentication by HTTP Basic (``client_secret_basic``): RFC 6749 §2.3.1 requires a server
to support it for clients with a password, and many EHR integration engines send it by default. An outside
probe got 422 "body.client_id: Field required" for it, while the 401 of a wrong secret advertises
``WWW-Authenticate: Basic``."""

from __future__ import annotations

import base64
from typing import Any
from urllib.parse import quote_plus

import pytest
from apihelpers import make_visit
from fastapi import FastAPI
from fastapi.testclient import TestClient


@pytest.fixture
def ehr_client(admin_api: TestClient) -> dict[str, Any]:
    created = admin_api.post("/api/v1/api-clients", json={"name": "Basic EHR", "scopes": ["patient/*.read"]})
    assert created.status_code == 201, created.text
    return dict(created.json())


def _basic(client_id: str, secret: str) -> dict[str, str]:
    pair = f"{quote_plus(client_id)}:{quote_plus(secret)}".encode()
    return {"Authorization": f"Basic {base64.b64encode(pair).decode()}"}


def test_a_token_by_http_basic_reads_the_clinics_patient(
    app: FastAPI, client: TestClient, api: TestClient, ehr_client: dict[str, Any]
) -> None:
    visit = make_visit(api)
    got = client.post(
        "/api/v1/oauth/token",
        data={"grant_type": "client_credentials", "scope": "patient/*.read"},
        headers=_basic(ehr_client["client_id"], ehr_client["client_secret"]),
    )
    assert got.status_code == 200, got.text
    assert got.json()["scope"] == "patient/*.read"
    bearer = {"Authorization": f"Bearer {got.json()['access_token']}"}
    with TestClient(app) as ehr:
        assert ehr.get(f"/api/v1/patients/{visit.patient_id}", headers=bearer).status_code == 200


def test_http_basic_refusals(client: TestClient, ehr_client: dict[str, Any]) -> None:
    form = {"grant_type": "client_credentials"}
    wrong = client.post("/api/v1/oauth/token", data=form, headers=_basic(ehr_client["client_id"], "guess"))
    assert wrong.status_code == 401
    assert wrong.json()["error"] == "invalid_client"
    assert wrong.headers["www-authenticate"].startswith("Basic")
    malformed = client.post("/api/v1/oauth/token", data=form, headers={"Authorization": "Basic !!!"})
    assert malformed.status_code == 401
    assert malformed.json()["error"] == "invalid_client"
    # both ways at once (RFC 6749 §2.3: a client must not use more than one)
    both = client.post(
        "/api/v1/oauth/token",
        data={**form, "client_id": ehr_client["client_id"], "client_secret": ehr_client["client_secret"]},
        headers=_basic(ehr_client["client_id"], ehr_client["client_secret"]),
    )
    assert both.status_code == 400
    assert both.json()["error"] == "invalid_request"
    none = client.post("/api/v1/oauth/token", data=form)
    assert none.status_code == 401
    assert none.json()["error"] == "invalid_client"
    assert set(none.json()) == {"error", "detail"}
    # the form (client_secret_post) still works
    posted = client.post(
        "/api/v1/oauth/token",
        data={**form, "client_id": ehr_client["client_id"], "client_secret": ehr_client["client_secret"]},
    )
    assert posted.status_code == 200, posted.text
