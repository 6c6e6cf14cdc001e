"""Uploads an outside probe got through, or got a confusing answer for: each is now a clear 4xx that names
the file and what was expected, and stores nothing (no recording, raw blob or analysis)."""

from __future__ import annotations

from apihelpers import make_visit, upload
from fastapi.testclient import TestClient
from sqlalchemy import func, select
from sqlalchemy.orm import Session

from gaitlab.models import Analysis, RawBlob, Recording
from gaitlab.recordings.service import clean_filename


def _stored(db_session: Session) -> tuple[int, int, int]:
    return (
        db_session.scalar(select(func.count()).select_from(Recording)) or 0,
        db_session.scalar(select(func.count()).select_from(RawBlob)) or 0,
        db_session.scalar(select(func.count()).select_from(Analysis)) or 0,
    )


def _replace_field(csv: bytes, line: int, column: int, value: str) -> bytes:
    lines = csv.decode().split("\n")
    parts = lines[line - 1].split(",")
    parts[column] = value
    lines[line - 1] = ",".join(parts)
    return "\n".join(lines).encode()


def test_a_value_no_sensor_measures_is_refused_and_nothing_is_stored(
    api: TestClient, db_session: Session, walk_csv: bytes
) -> None:
    visit = make_visit(api, mrn="VAL-1")
    before = _stored(db_session)
    corrupt = _replace_field(walk_csv, 101, 2, "1e308")  # line 101: a left_shank row, acc_x_mps2
    response = upload(api, visit.visit_id, corrupt, analyze="true")
    assert response.status_code == 422, response.text
    assert response.json() == {
        "error": "import_error",
        "detail": "walk.csv: left_shank: line 101, column acc_x_mps2: 1e+308 m/s² is beyond the range of any "
        "body-worn sensor (1 such value(s)); expected |acceleration| ≤ 2452 m/s² (250 g) and |angular "
        "rate| ≤ 87.3 rad/s (5000 °/s)",
    }
    infinite = upload(api, visit.visit_id, _replace_field(walk_csv, 101, 5, "-inf"), analyze="true")
    assert infinite.status_code == 422, infinite.text
    assert infinite.json()["detail"].startswith(
        "walk.csv: left_shank: line 101, column gyr_x_dps: -inf is not a measurement"
    )
    assert _stored(db_session) == before


def test_a_form_upload_is_refused_with_what_to_send_instead(
    api: TestClient, db_session: Session, walk_csv: bytes
) -> None:
    visit = make_visit(api, mrn="FORM-1")
    before = _stored(db_session)
    response = api.post(
        f"/api/v1/visits/{visit.visit_id}/recordings",
        params={"filename": "walk.csv"},
        files={"file": ("walk.csv", walk_csv, "text/csv")},
    )
    assert response.status_code == 415, response.text
    assert response.json() == {
        "error": "unsupported_media_type",
        "detail": "walk.csv: the upload was sent as a form (multipart/form-data); send the file itself as "
        "the request body (Content-Type: application/octet-stream), and several files as one zip",
    }
    assert _stored(db_session) == before
    # the file itself, as documented, is taken
    assert upload(api, visit.visit_id, walk_csv).status_code == 201


def test_a_raw_body_sent_as_urlencoded_is_taken_as_the_file(api: TestClient, walk_csv: bytes) -> None:
    """``curl --data-binary @walk.csv URL`` (no -H): curl labels the raw file application/x-www-form-urlencoded."""
    visit = make_visit(api, mrn="FORM-2")
    response = api.post(
        f"/api/v1/visits/{visit.visit_id}/recordings",
        params={"filename": "walk.csv"},
        content=walk_csv,
        headers={"Content-Type": "application/x-www-form-urlencoded"},
    )
    assert response.status_code == 201, response.text
    assert response.json()["recording"]["filename"] == "walk.csv"


def test_file_names_with_invisible_characters_are_refused(
    api: TestClient, db_session: Session, walk_csv: bytes
) -> None:
    visit = make_visit(api, mrn="NAME-1")
    before = _stored(db_session)
    refused = ("walk\u202ecsv.exe", "walk\u2067.csv", "walk\u200f.csv", "walk\u200b.csv", "\ufeffwalk.csv")
    for name in (*refused, "walk\x7f.csv", "walk\u2028.csv"):
        response = upload(api, visit.visit_id, walk_csv, name=name)
        assert response.status_code == 422, (name, response.text)
        assert response.json()["detail"] == (
            "query.filename: expected the file's name (1 to 255 printable characters, e.g. walk.csv), "
            f"got {name!r}"
        )
    assert _stored(db_session) == before
    accented = upload(api, visit.visit_id, walk_csv, name="marche_über_Çà.csv")
    assert accented.status_code == 201, accented.text
    assert accented.json()["recording"]["filename"] == "marche_über_Çà.csv"
    # zero-width non-joiner / joiner: part of Persian and Indic spellings and of emoji sequences (the same
    # file under another name would be a duplicate upload, so the name check itself is asked)
    persian, emoji = "\u0631\u0627\u0647\u200c\u0631\u0641\u062a\u0646.csv", "\U0001f9d1\u200d\U0001f9af.csv"
    for name in (persian, emoji, "\u0915\u094d\u200d\u0937.csv"):
        assert clean_filename(name) == name
