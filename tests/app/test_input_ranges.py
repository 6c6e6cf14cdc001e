"""Values an outside probe found the database refusing (or storing) where the API should have: a page offset
beyond bigint, a visit time that is no date in UTC, a date of birth in the future."""

from __future__ import annotations

from datetime import UTC, datetime, timedelta

from apihelpers import make_visit
from fastapi.testclient import TestClient
from sqlalchemy import func, select
from sqlalchemy.orm import Session

from gaitlab.models import Patient, Visit


def test_an_offset_past_any_page_is_an_empty_page(api: TestClient, admin_api: TestClient) -> None:
    make_visit(api, mrn="OFF-1")
    huge = 10**19  # beyond PostgreSQL's bigint: was 422 "a value is not valid for the database: bigint …"
    page = api.get("/api/v1/patients", params={"offset": huge})
    assert page.status_code == 200, page.text
    assert page.json() == {"items": [], "total": 1, "limit": 50, "offset": huge}
    audit = admin_api.get("/api/v1/audit", params={"offset": huge})
    assert audit.status_code == 200, audit.text
    assert audit.json()["items"] == []
    assert audit.json()["offset"] == huge


def test_a_visit_time_outside_the_utc_calendar_names_the_field(api: TestClient, db_session: Session) -> None:
    visit = make_visit(api, mrn="VT-1")
    before = db_session.scalar(select(func.count()).select_from(Visit))
    detail = "Value error, expected a date and time between 0001-01-01 and 9999-12-31 in UTC"
    for when in ("0001-01-01T00:00:00+14:00", "9999-12-31T23:00:00-12:00"):
        created = api.post(f"/api/v1/patients/{visit.patient_id}/visits", json={"visit_at": when})
        assert created.status_code == 422, created.text
        assert created.json() == {"error": "validation_error", "detail": f"body.visit_at: {detail}"}
        moved = api.patch(f"/api/v1/visits/{visit.visit_id}", json={"visit_at": when})
        assert moved.status_code == 422, moved.text
        assert moved.json()["detail"] == f"body.visit_at: {detail}"
    assert db_session.scalar(select(func.count()).select_from(Visit)) == before
    # the calendar's own ends are fine
    for when in ("0001-01-01T12:00:00Z", "9999-12-31T12:00:00+01:00"):
        created = api.post(f"/api/v1/patients/{visit.patient_id}/visits", json={"visit_at": when})
        assert created.status_code == 201, created.text


def test_a_date_of_birth_in_the_future_is_refused(api: TestClient, db_session: Session) -> None:
    before = db_session.scalar(select(func.count()).select_from(Patient))
    future = (datetime.now(UTC) + timedelta(days=3)).date().isoformat()
    created = api.post(
        "/api/v1/patients", json={"mrn": "BD-1", "name": "Ada", "height_m": 1.7, "birth_date": future}
    )
    assert created.status_code == 422, created.text
    assert created.json() == {
        "error": "validation_error",
        "detail": f"body.birth_date: {future} is in the future; expected the date of birth",
    }
    assert db_session.scalar(select(func.count()).select_from(Patient)) == before
    today = datetime.now(UTC).date().isoformat()  # born today somewhere: accepted
    patient = api.post(
        "/api/v1/patients", json={"mrn": "BD-2", "name": "Ada", "height_m": 1.7, "birth_date": today}
    )
    assert patient.status_code == 201, patient.text
    changed = api.patch(f"/api/v1/patients/{patient.json()['id']}", json={"birth_date": "2999-01-01"})
    assert changed.status_code == 422, changed.text
    assert (
        changed.json()["detail"] == "body.birth_date: 2999-01-01 is in the future; expected the date of birth"
    )
    assert api.get(f"/api/v1/patients/{patient.json()['id']}").json()["birth_date"] == today


def test_a_column_template_delimiter_must_be_able_to_separate_numbers(admin_api: TestClient) -> None:
    """Found by the probe: a newline or a digit was accepted as a template's delimiter (the template then
    read every file as one column, or split the numbers themselves)."""
    from test_settings import _mapping

    for delimiter in ("\n", "0", ".", "-", "e"):
        mapping = {**_mapping(), "delimiter": delimiter}
        response = admin_api.post(
            "/api/v1/settings/column-templates", json={"name": "Lab", "mapping": mapping}
        )
        assert response.status_code == 422, (delimiter, response.text)
        assert response.json()["detail"] == (
            f"body.mapping: mapping 'Lab': delimiter {delimiter!r} cannot separate numbers (it may not be a "
            "letter, digit, '.', '+', '-', quote or line break); expected e.g. ',', ';' or a tab"
        )
    for delimiter in (";", "\t", "|"):
        mapping = {**_mapping(), "delimiter": delimiter}
        response = admin_api.post(
            "/api/v1/settings/column-templates", json={"name": f"Lab {delimiter!r}", "mapping": mapping}
        )
        assert response.status_code == 201, (delimiter, response.text)
