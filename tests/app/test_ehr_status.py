"""``GET /api/v1/ehr/status``: whether an EHR is configured, so the page can disable "Send to the EHR" with
the reason (newuser2 item 10) — for every signed-in role, without the address or the token."""

from __future__ import annotations

from apihelpers import Member, add_user, signed_in
from fastapi import FastAPI
from fastapi.testclient import TestClient
from sqlalchemy.orm import Session


def test_the_status_says_whether_an_ehr_is_configured_and_nothing_more(
    app: FastAPI, api: TestClient, db_session: Session, member: Member
) -> None:
    assert api.get("/api/v1/ehr/status").json() == {"configured": False}
    app.state.settings = app.state.settings.model_copy(
        update={"ehr_fhir_base_url": "https://ehr.example/fhir", "ehr_fhir_token": "s3cret"}
    )
    answer = api.get("/api/v1/ehr/status")
    assert answer.status_code == 200
    assert answer.json() == {"configured": True}
    assert "ehr.example" not in answer.text
    assert "s3cret" not in answer.text
    with signed_in(app, add_user(db_session, member.clinic_id, "viewer")) as viewer:
        assert viewer.get("/api/v1/ehr/status").json() == {"configured": True}


def test_the_status_needs_a_sign_in(app: FastAPI) -> None:
    assert TestClient(app).get("/api/v1/ehr/status").status_code == 401
