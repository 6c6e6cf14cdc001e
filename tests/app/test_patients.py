"""Patients: create, read, update, search and page; MRN unique per clinic; other clinics' patients are 404."""

from __future__ import annotations

import uuid
from collections.abc import Callable

from apihelpers import make_visit, upload
from fastapi import FastAPI
from fastapi.testclient import TestClient
from sqlalchemy import select
from sqlalchemy.orm import Session

from gaitlab.models import AuditEvent


def _create(api: TestClient, **fields: object) -> dict:  # type: ignore[type-arg]
    body = {"mrn": "MRN-1", "name": "Ada Example", **fields}
    response = api.post("/api/v1/patients", json=body)
    assert response.status_code == 201, response.text
    return response.json()  # type: ignore[no-any-return]


def test_create_and_read(api: TestClient) -> None:
    created = _create(
        api,
        birth_date="1950-01-02",
        sex="female",
        height_m=1.65,
        shank_left_m=0.41,
        thigh_left_m=0.43,
        diagnosis="PD",
    )
    assert created["sex"] == "female"
    read = api.get(f"/api/v1/patients/{created['id']}")
    assert read.status_code == 200
    assert read.json() == created


def test_duplicate_mrn_is_409_in_the_same_clinic_only(api: TestClient, other_api: TestClient) -> None:
    first = _create(api)
    again = api.post("/api/v1/patients", json={"mrn": "MRN-1", "name": "Someone Else"})
    assert again.status_code == 409
    assert again.json()["error"] == "conflict"
    assert "MRN-1" in again.json()["detail"]
    assert first["id"] in again.json()["detail"]
    assert other_api.post("/api/v1/patients", json={"mrn": "MRN-1", "name": "B's patient"}).status_code == 201


def test_validation_errors_are_422_with_the_field_named(api: TestClient) -> None:
    for body, field in (
        ({"name": "No MRN"}, "mrn"),
        ({"mrn": "X", "name": "Tall", "height_m": 3.5}, "height_m"),
        ({"mrn": "X", "name": "S", "sex": "robot"}, "sex"),
        ({"mrn": "X", "name": "S", "unknown_field": 1}, "unknown_field"),
        ({"mrn": "   ", "name": "S"}, "mrn"),
    ):
        response = api.post("/api/v1/patients", json=body)
        assert response.status_code == 422, body
        assert response.json()["error"] == "validation_error"
        assert field in response.json()["detail"]


def test_other_clinic_sees_404(api: TestClient, other_api: TestClient) -> None:
    patient = _create(api)
    for response in (
        other_api.get(f"/api/v1/patients/{patient['id']}"),
        other_api.patch(f"/api/v1/patients/{patient['id']}", json={"name": "Hijack"}),
    ):
        assert response.status_code == 404
        assert response.json()["error"] == "not_found"
    assert other_api.get("/api/v1/patients").json()["total"] == 0
    assert api.get(f"/api/v1/patients/{uuid.uuid4()}").status_code == 404
    assert api.get("/api/v1/patients/not-a-uuid").status_code == 422


def test_update(api: TestClient) -> None:
    patient = _create(api, height_m=1.6)
    _create(api, mrn="MRN-2")
    response = api.patch(f"/api/v1/patients/{patient['id']}", json={"height_m": 1.62, "notes": "new cane"})
    assert response.status_code == 200
    assert response.json()["height_m"] == 1.62
    assert response.json()["notes"] == "new cane"
    assert response.json()["name"] == "Ada Example"
    cleared = api.patch(f"/api/v1/patients/{patient['id']}", json={"notes": None})
    assert cleared.json()["notes"] is None
    conflict = api.patch(f"/api/v1/patients/{patient['id']}", json={"mrn": "MRN-2"})
    assert conflict.status_code == 409
    assert api.patch(f"/api/v1/patients/{patient['id']}", json={"name": None}).status_code == 422
    assert api.patch(f"/api/v1/patients/{patient['id']}", json={"height_m": -1}).status_code == 422


def test_list_search_and_pagination(api: TestClient) -> None:
    for i in range(7):
        _create(api, mrn=f"M{i:03d}", name=f"Patient {i}")
    _create(api, mrn="Z-9", name="Zoe 100%_sure")
    page = api.get("/api/v1/patients", params={"limit": 3, "offset": 0}).json()
    assert page["total"] == 8
    assert len(page["items"]) == 3
    assert page["limit"] == 3
    names = [p["name"] for p in page["items"]]
    assert names == sorted(names)
    rest = api.get("/api/v1/patients", params={"limit": 3, "offset": 6}).json()
    assert len(rest["items"]) == 2

    def search(**body: object) -> dict:  # type: ignore[type-arg]
        response = api.post("/api/v1/patients/search", json=body)
        assert response.status_code == 200, response.text
        return response.json()  # type: ignore[no-any-return]

    by_name = search(q="patient 3")
    assert by_name["total"] == 1
    assert [p["mrn"] for p in by_name["items"]] == ["M003"]
    by_mrn = search(q="z-9")
    assert [p["name"] for p in by_mrn["items"]] == ["Zoe 100%_sure"]
    assert search(q="m00")["total"] == 7
    assert search(q="100%_")["total"] == 1
    assert search(q="%")["total"] == 1
    assert search(q=None)["total"] == 8
    assert search(q="  ")["total"] == 8
    assert search()["total"] == 8
    first = search(q="m00", page=1, page_size=3)
    assert (first["total"], first["limit"], first["offset"]) == (7, 3, 0)
    assert [p["mrn"] for p in first["items"]] == ["M000", "M001", "M002"]
    third = search(q="m00", page=3, page_size=3)
    assert third["offset"] == 6
    assert [p["mrn"] for p in third["items"]] == ["M006"]
    assert search(q="m00", page=4, page_size=3)["items"] == []
    for bad in ({"page": 0}, {"page_size": 0}, {"page_size": 201}, {"q": "x" * 201}, {"limit": 3}):
        assert api.post("/api/v1/patients/search", json=bad).status_code == 422, bad
    assert api.get("/api/v1/patients", params={"limit": 0}).status_code == 422


def test_search_text_is_refused_in_the_query_string(app: FastAPI, api: TestClient) -> None:
    """No patient data in URLs: ``GET /patients?q=`` is not a search (422, pointing at the POST)."""
    _create(api, mrn="M-1", name="Ada Example")
    _create(api, mrn="M-2", name="Bob Example")
    response = api.get("/api/v1/patients", params={"q": "Ada"})
    assert response.status_code == 422, response.text
    assert "POST /api/v1/patients/search" in response.json()["detail"]
    assert "Ada" not in response.text
    assert api.get("/api/v1/patients").json()["total"] == 2
    operation = app.openapi()["paths"]["/api/v1/patients"]["get"]
    assert "q" not in {p["name"] for p in operation.get("parameters", [])}


def test_search_needs_the_csrf_header(api: TestClient) -> None:
    _create(api)
    token = api.headers.pop("X-CSRF-Token")
    try:
        response = api.post("/api/v1/patients/search", json={"q": "Ada"})
        assert response.status_code == 403
        assert response.json()["error"] == "csrf_failed"
    finally:
        api.headers["X-CSRF-Token"] = token
    assert api.post("/api/v1/patients/search", json={"q": "Ada"}).json()["total"] == 1


def test_an_edit_is_audited_and_a_change_of_body_size_can_reanalyse_the_visits(
    api: TestClient, walk_csv: bytes, run_jobs: Callable[[], int], db_session: Session
) -> None:
    """Issue 23 item 2: the patient's edit leaves an audit entry; the re-analysis queues one new analysis per
    recording and configuration already analysed, which uses the new height."""
    visit = make_visit(api)
    queued = upload(api, visit.visit_id, walk_csv, analyze="true").json()["analysis"]
    paper = api.post(f"/api/v1/analyses/{queued['id']}/reanalyze", json={"sensors": 2, "method": "paper"})
    assert paper.status_code == 202
    run_jobs()
    edited = api.patch(f"/api/v1/patients/{visit.patient_id}", json={"height_m": 1.9, "diagnosis": "PD"})
    assert edited.status_code == 200
    entries = db_session.scalars(
        select(AuditEvent).where(
            AuditEvent.patient_id == uuid.UUID(visit.patient_id), AuditEvent.action == "update"
        )
    ).all()
    assert [(e.resource, e.outcome) for e in entries] == [("PATCH /api/v1/patients/{patient_id}", "success")]

    response = api.post(f"/api/v1/patients/{visit.patient_id}/reanalyze")
    assert response.status_code == 202, response.text
    again = response.json()["items"]
    assert sorted((a["sensors"], a["method"]) for a in again) == [(2, "paper"), (4, "best")]
    assert all(a["status"] == "queued" and a["parameters"]["body"]["height_m"] == 1.9 for a in again)
    run_jobs()
    first = api.get(f"/api/v1/analyses/{queued['id']}/result").json()
    redone = next(a for a in again if a["sensors"] == 4)
    second = api.get(f"/api/v1/analyses/{redone['id']}/result").json()
    assert first["analysis"]["parameters"]["body"]["height_m"] == 1.7, "the earlier result is kept"
    assert second["summary"]["step_length_m"] != first["summary"]["step_length_m"]
    assert api.post(f"/api/v1/patients/{uuid.uuid4()}/reanalyze").status_code == 404


def test_reanalysing_a_patient_twice_before_the_worker_ran_queues_each_configuration_once(
    api: TestClient, walk_csv: bytes, run_jobs: Callable[[], int]
) -> None:
    """A second press of "Re-analyse the visits" (or the notice shown again after a reload) returns the analyses
    already waiting instead of queuing duplicates; after another change of body size it queues new ones."""
    visit = make_visit(api)
    queued = upload(api, visit.visit_id, walk_csv, analyze="true").json()["analysis"]
    run_jobs()
    assert api.patch(f"/api/v1/patients/{visit.patient_id}", json={"height_m": 1.9}).status_code == 200
    first = api.post(f"/api/v1/patients/{visit.patient_id}/reanalyze").json()["items"]
    second = api.post(f"/api/v1/patients/{visit.patient_id}/reanalyze").json()["items"]
    assert len(first) == 1
    assert [a["id"] for a in second] == [a["id"] for a in first]
    runs = api.get(f"/api/v1/recordings/{queued['recording_id']}/analyses").json()["items"]
    assert len(runs) == 2, "the original and one re-analysis, not two"

    assert api.patch(f"/api/v1/patients/{visit.patient_id}", json={"height_m": 1.6}).status_code == 200
    third = api.post(f"/api/v1/patients/{visit.patient_id}/reanalyze").json()["items"]
    assert len(third) == 1
    assert third[0]["id"] != first[0]["id"]
    assert third[0]["parameters"]["body"]["height_m"] == 1.6
    run_jobs()
    runs = api.get(f"/api/v1/recordings/{queued['recording_id']}/analyses").json()["items"]
    assert len(runs) == 3
    assert all(r["status"] == "done" for r in runs)


def test_one_analysed_visit_has_no_step_length_trend_whatever_its_comparison_runs(
    api: TestClient, walk_csv: bytes, run_jobs: Callable[[], int]
) -> None:
    """Issue 23 item 10: one visit analysed in two configurations is no change over time (the list showed
    "↑ longer" between the default and a comparison run of the same visit)."""
    visit = make_visit(api)
    queued = upload(api, visit.visit_id, walk_csv, analyze="true").json()["analysis"]
    api.post(f"/api/v1/analyses/{queued['id']}/reanalyze", json={"sensors": 2, "method": "paper"})
    run_jobs()
    steps = {
        (r["sensors"], r["method"]): api.get(f"/api/v1/analyses/{r['id']}/result").json()["summary"]
        for r in api.get(f"/api/v1/recordings/{queued['recording_id']}/analyses").json()["items"]
    }
    assert abs(steps[(4, "best")]["step_length_m"] - steps[(2, "paper")]["step_length_m"]) > 0.036
    listed = api.get("/api/v1/patients").json()["items"]
    assert [p["step_length_trend"] for p in listed] == [None]


def test_the_patient_list_trend_follows_the_clinics_chosen_method(
    api: TestClient, walk_csv: bytes, other_walk_csv: bytes, run_jobs: Callable[[], int]
) -> None:
    """Two visits analysed with the paper's method, the default method on one only: the list shows no trend
    (the clinic's trends show the default method), not the paper's method's change between the two."""
    first = make_visit(api)
    queued = upload(api, first.visit_id, walk_csv, analyze="true").json()["analysis"]  # 4 sensors, best
    paper = {"sensors": 2, "method": "paper"}
    assert api.post(f"/api/v1/analyses/{queued['id']}/reanalyze", json=paper).status_code == 202
    later = make_visit(api, when="2026-06-01T10:00:00+00:00")
    assert (
        upload(api, later.visit_id, other_walk_csv, analyze="true", sensors="2", method="paper").status_code
        == 201
    )
    run_jobs()
    listed = api.get("/api/v1/patients").json()["items"]
    assert [p["step_length_trend"] for p in listed] == [None]
