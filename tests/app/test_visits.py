"""Visits of a patient: create, list, read, update; validation and tenancy."""

from __future__ import annotations

import uuid

from fastapi.testclient import TestClient


def _patient(api: TestClient) -> str:
    response = api.post("/api/v1/patients", json={"mrn": "V-1", "name": "Vic Visit"})
    assert response.status_code == 201
    return str(response.json()["id"])


def test_create_list_read_update(api: TestClient) -> None:
    pid = _patient(api)
    a = api.post(
        f"/api/v1/patients/{pid}/visits",
        json={
            "visit_at": "2026-01-10T09:00:00+01:00",
            "condition": "medication OFF",
            "test": "timed_up_and_go",
        },
    )
    assert a.status_code == 201, a.text
    b = api.post(f"/api/v1/patients/{pid}/visits", json={"visit_at": "2026-02-10T09:00:00Z"})
    assert b.status_code == 201
    assert b.json()["test"] == "straight_walk"
    listed = api.get(f"/api/v1/patients/{pid}/visits").json()["items"]
    assert [v["id"] for v in listed] == [b.json()["id"], a.json()["id"]]  # newest first
    vid = a.json()["id"]
    assert api.get(f"/api/v1/visits/{vid}").json()["condition"] == "medication OFF"
    patched = api.patch(f"/api/v1/visits/{vid}", json={"condition": "medication ON", "notes": "after lunch"})
    assert patched.status_code == 200
    assert patched.json()["condition"] == "medication ON"
    assert patched.json()["test"] == "timed_up_and_go"


def test_validation(api: TestClient) -> None:
    pid = _patient(api)
    for body, field in (
        ({"visit_at": "2026-01-10T09:00:00"}, "visit_at"),  # no UTC offset
        ({"visit_at": "2026-01-10T09:00:00Z", "test": "marathon"}, "test"),
        ({}, "visit_at"),
    ):
        response = api.post(f"/api/v1/patients/{pid}/visits", json=body)
        assert response.status_code == 422, body
        assert field in response.json()["detail"]
    vid = api.post(f"/api/v1/patients/{pid}/visits", json={"visit_at": "2026-01-10T09:00:00Z"}).json()["id"]
    assert api.patch(f"/api/v1/visits/{vid}", json={"test": None}).status_code == 422


def test_other_clinic_and_unknown_ids_are_404(api: TestClient, other_api: TestClient) -> None:
    pid = _patient(api)
    vid = api.post(f"/api/v1/patients/{pid}/visits", json={"visit_at": "2026-01-10T09:00:00Z"}).json()["id"]
    assert other_api.get(f"/api/v1/visits/{vid}").status_code == 404
    assert other_api.patch(f"/api/v1/visits/{vid}", json={"notes": "x"}).status_code == 404
    assert other_api.get(f"/api/v1/patients/{pid}/visits").status_code == 404
    assert (
        other_api.post(
            f"/api/v1/patients/{pid}/visits", json={"visit_at": "2026-01-10T09:00:00Z"}
        ).status_code
        == 404
    )
    assert (
        api.post(
            f"/api/v1/patients/{uuid.uuid4()}/visits", json={"visit_at": "2026-01-10T09:00:00Z"}
        ).status_code
        == 404
    )
