"""Uploads: streaming with a size limit, content addressing, Idempotency-Key, import errors, raw download."""

from __future__ import annotations

import hashlib
import uuid

import pytest
from apihelpers import make_visit, upload
from fastapi import FastAPI
from fastapi.testclient import TestClient
from sqlalchemy import func, select, text
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from gaitlab.models import Analysis, AuditEvent, RawBlob, Recording
from gaitlab.recordings.storage import CHUNK, RawFileMissingError, RawStore


def _store_files(db_session: Session) -> list[str]:
    """The hashes of the raw store's blobs."""
    return sorted(db_session.scalars(select(RawBlob.sha256)).all())


def test_upload_detects_sensors_and_proposes_locations(
    api: TestClient, walk_csv: bytes, db_session: Session
) -> None:
    visit = make_visit(api)
    response = upload(api, visit.visit_id, walk_csv)
    assert response.status_code == 201, response.text
    body = response.json()
    rec = body["recording"]
    assert body["duplicate"] is False
    assert body["analysis"] is None
    assert rec["sha256"] == hashlib.sha256(walk_csv).hexdigest()
    assert rec["size_bytes"] == len(walk_csv)
    assert rec["format"] == "canonical"
    assert rec["sample_rate_hz"] == 100.0
    assert rec["duration_s"] > 10
    found = {s["name"]: s["proposed_location"] for s in rec["sensors"]}
    assert found == {loc: loc for loc in ("left_shank", "right_shank", "left_thigh", "right_thigh")}
    assert api.get(f"/api/v1/recordings/{rec['id']}").json() == rec
    assert [r["id"] for r in api.get(f"/api/v1/visits/{visit.visit_id}/recordings").json()["items"]] == [
        rec["id"]
    ]
    assert _store_files(db_session) == [rec["sha256"]]


def test_raw_download_is_byte_identical(api: TestClient, walk_csv: bytes) -> None:
    visit = make_visit(api)
    rec = upload(api, visit.visit_id, walk_csv).json()["recording"]
    response = api.get(f"/api/v1/recordings/{rec['id']}/raw")
    assert response.status_code == 200
    assert response.content == walk_csv
    assert response.headers["x-content-sha256"] == rec["sha256"]
    assert "walk.csv" in response.headers["content-disposition"]


def test_duplicate_upload_returns_the_same_recording(
    api: TestClient, walk_csv: bytes, db_session: Session, app: FastAPI
) -> None:
    visit = make_visit(api)
    first = upload(api, visit.visit_id, walk_csv)
    other_visit = make_visit(api, when="2026-04-01T10:00:00+00:00")
    again = upload(api, other_visit.visit_id, walk_csv, name="renamed.csv")
    assert again.status_code == 200
    assert again.json()["duplicate"] is True
    assert again.json()["recording"]["id"] == first.json()["recording"]["id"]
    assert db_session.scalar(select(func.count()).select_from(Recording)) == 1
    assert len(_store_files(db_session)) == 1


def test_same_bytes_in_another_clinic_are_its_own_recording(
    api: TestClient, other_api: TestClient, walk_csv: bytes
) -> None:
    a = upload(api, make_visit(api).visit_id, walk_csv).json()["recording"]
    b = upload(other_api, make_visit(other_api).visit_id, walk_csv)
    assert b.status_code == 201
    assert b.json()["recording"]["id"] != a["id"]


def test_idempotency_key_replays_the_first_response(
    api: TestClient, walk_csv: bytes, other_walk_csv: bytes, db_session: Session
) -> None:
    visit = make_visit(api)
    key = str(uuid.uuid4())
    first = upload(api, visit.visit_id, walk_csv, idempotency_key=key, analyze="true")
    assert first.status_code == 201
    retry = upload(api, visit.visit_id, walk_csv, idempotency_key=key, analyze="true")
    assert retry.status_code == 201  # the first response, not "duplicate"
    assert retry.json() == first.json()
    assert db_session.scalar(select(func.count()).select_from(Analysis)) == 1
    reused = upload(api, visit.visit_id, other_walk_csv, idempotency_key=key)
    assert reused.status_code == 422
    assert reused.json()["error"] == "idempotency_key_reused"
    assert upload(api, visit.visit_id, walk_csv, idempotency_key="x" * 300).status_code == 422


def test_oversize_upload_is_413_and_stores_nothing(
    api: TestClient, app: FastAPI, db_session: Session
) -> None:
    visit = make_visit(api)
    big = b"location,time_s\n" + b"0" * (app.state.settings.max_upload_bytes + 10)
    response = upload(api, visit.visit_id, big)
    assert response.status_code == 413
    assert response.json()["error"] == "payload_too_large"
    assert "walk.csv" in response.json()["detail"]

    def chunks():  # type: ignore[no-untyped-def]  # no Content-Length: the limit applies while reading
        for i in range(0, len(big), 65536):
            yield big[i : i + 65536]

    streamed = api.post(
        f"/api/v1/visits/{visit.visit_id}/recordings",
        params={"filename": "walk.csv"},
        content=chunks(),
        headers={"Content-Type": "application/octet-stream"},
    )
    assert streamed.status_code == 413
    assert db_session.scalar(select(func.count()).select_from(Recording)) == 0
    assert _store_files(db_session) == []


def test_import_errors_are_422_with_the_importers_message_and_store_nothing(
    api: TestClient, app: FastAPI, db_session: Session
) -> None:
    visit = make_visit(api)
    bad = upload(api, visit.visit_id, b"hello,world\n1,2\n", name="notes.csv")
    assert bad.status_code == 422
    assert bad.json()["error"] == "import_error"
    assert "notes.csv" in bad.json()["detail"]
    assert "unrecognised header" in bad.json()["detail"]
    empty = upload(api, visit.visit_id, b"", name="empty.csv")
    assert empty.status_code == 422
    assert upload(api, visit.visit_id, b"x", name="").status_code == 422
    assert db_session.scalar(select(func.count()).select_from(Recording)) == 0
    assert _store_files(db_session) == []


def test_other_clinic_cannot_upload_to_or_read_recordings(
    api: TestClient, other_api: TestClient, walk_csv: bytes
) -> None:
    visit = make_visit(api)
    rec = upload(api, visit.visit_id, walk_csv).json()["recording"]
    assert upload(other_api, visit.visit_id, walk_csv).status_code == 404
    for path in (
        f"/api/v1/recordings/{rec['id']}",
        f"/api/v1/recordings/{rec['id']}/raw",
        f"/api/v1/recordings/{rec['id']}/analyses",
        f"/api/v1/recordings/{rec['id']}/comparison",
        f"/api/v1/visits/{visit.visit_id}/recordings",
    ):
        assert other_api.get(path).status_code == 404, path
    assert other_api.post(f"/api/v1/recordings/{rec['id']}/analyses", json={}).status_code == 404
    assert upload(api, str(uuid.uuid4()), walk_csv).status_code == 404


def test_a_zip_upload_is_imported_and_downloaded_as_sent(api: TestClient, walk_csv: bytes) -> None:
    import io
    import zipfile

    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("session/walk.csv", walk_csv)
    data = buffer.getvalue()
    response = upload(api, make_visit(api).visit_id, data, name="session.zip")
    assert response.status_code == 201, response.text
    rec = response.json()["recording"]
    assert rec["format"] == "canonical"
    assert rec["size_bytes"] == len(data)
    assert api.get(f"/api/v1/recordings/{rec['id']}/raw").content == data


def test_raw_store_streams_large_blobs_in_slices_and_stores_the_same_bytes_once(
    db_session: Session,
) -> None:
    store = RawStore()
    data = bytes(range(256)) * (10 * CHUNK // 256 // 4) + b"tail"  # 2.5 MiB and a bit: 3 slices
    staged = store.stage_bytes(data)
    again = store.stage_bytes(data)
    try:
        store.put(db_session, staged)
        store.put(db_session, again)  # the same bytes: kept as is
    finally:
        staged.discard()
        again.discard()
    assert db_session.scalar(select(func.count()).select_from(RawBlob)) == 1
    assert store.size(db_session, staged.sha256) == len(data)
    pieces = list(store.iter_chunks(db_session, staged.sha256))
    assert [len(p) for p in pieces] == [CHUNK, CHUNK, len(data) - 2 * CHUNK]
    assert b"".join(pieces) == data
    assert store.read(db_session, staged.sha256) == data
    storage = db_session.scalar(
        text("SELECT attstorage FROM pg_attribute WHERE attrelid = 'raw_blob'::regclass AND attname = 'data'")
    )
    assert storage == "e"  # EXTERNAL: slices read only their TOAST chunks
    assert store.delete_unreferenced(db_session, [staged.sha256]) == [staged.sha256]
    assert not store.exists(db_session, staged.sha256)
    with pytest.raises(RawFileMissingError):
        store.read(db_session, staged.sha256)


def test_a_recording_cannot_lose_its_blob(api: TestClient, walk_csv: bytes, db_session: Session) -> None:
    rec = upload(api, make_visit(api).visit_id, walk_csv).json()["recording"]
    assert RawStore().delete_unreferenced(db_session, [rec["sha256"]]) == []  # still referenced
    with pytest.raises(IntegrityError), db_session.begin_nested():
        db_session.execute(text("DELETE FROM raw_blob WHERE sha256 = :s"), {"s": rec["sha256"]})


def test_the_same_bytes_for_another_patient_name_the_patient_and_need_a_confirmation(
    api: TestClient, walk_csv: bytes, db_session: Session
) -> None:
    """Issue 23 item 3: a recording filed for patient A, uploaded again from patient B's visit, names A and
    its visit, and its analysis is refused (409) from B's visit unless the clinician confirms."""
    first = make_visit(api, mrn="MRN-A")
    assert upload(api, first.visit_id, walk_csv).status_code == 201
    patient_b = api.post("/api/v1/patients", json={"mrn": "MRN-B", "name": "Bea Other"}).json()
    visit_b = api.post(
        f"/api/v1/patients/{patient_b['id']}/visits", json={"visit_at": "2026-04-01T09:00:00+00:00"}
    ).json()
    again = upload(api, visit_b["id"], walk_csv)
    assert again.status_code == 200
    body = again.json()
    assert body["duplicate"] is True
    other = body["other_patient"]
    assert (other["patient_id"], other["patient_name"], other["patient_mrn"]) == (
        first.patient_id,
        "Ada Example",
        "MRN-A",
    )
    assert other["visit_id"] == first.visit_id
    assert other["visit_at"].startswith("2026-03-01T10:00:00")
    assert other["condition"] == "medication ON"
    # the answer showed patient A's name to B's visit: the audit trail says so, for both patients
    shown = set(
        db_session.scalars(
            select(AuditEvent.patient_id).where(
                AuditEvent.resource == "POST /api/v1/visits/{visit_id}/recordings",
                AuditEvent.resource_id == visit_b["id"],
            )
        )
    )
    assert shown == {uuid.UUID(first.patient_id), uuid.UUID(patient_b["id"])}

    url = f"/api/v1/recordings/{body['recording']['id']}/analyses"
    refused = api.post(url, json={"visit_id": visit_b["id"]})
    assert refused.status_code == 409, refused.text
    assert refused.json()["error"] == "other_patient"
    assert "Ada Example (MRN MRN-A)" in refused.json()["detail"]
    assert "2026-03-01 10:00 UTC" in refused.json()["detail"]
    assert api.get(url).json()["items"] == [], "nothing queued"
    confirmed = api.post(url, json={"visit_id": visit_b["id"], "confirm_other_patient": True})
    assert confirmed.status_code == 202, confirmed.text
    # from the recording's own visit (or its own patient's) no confirmation is asked
    assert api.post(url, json={"visit_id": first.visit_id}).status_code == 202
    # the same patient uploading again: no other patient to name
    same = upload(api, make_visit(api, mrn="MRN-A", when="2026-05-01T10:00:00+00:00").visit_id, walk_csv)
    assert same.json()["other_patient"] is None
