"""Upload logic: dedupe by content, import (all or nothing), store the raw bytes, optionally queue analysis.

An import error stores nothing and answers 422 with the importer's message. The analysis job, when asked
for, is enqueued in the same transaction as the recording row.
"""

from __future__ import annotations

import uuid
from dataclasses import dataclass

from sqlalchemy.orm import Session

from gaitcore.conventions import LEG_LOCATIONS
from gaitlab.analyses import service as analyses_service
from gaitlab.analyses.schemas import AnalysisIn, AnalysisOut
from gaitlab.auth.service import CurrentUser
from gaitlab.errors import ApiError
from gaitlab.idempotency import service as idempotency
from gaitlab.models import Analysis, Recording
from gaitlab.recordings import Recording as ImportedRecording
from gaitlab.recordings import RecordingImportError, load_bytes, repository
from gaitlab.recordings.schemas import RecordingOut, RecordingUploadOut
from gaitlab.recordings.storage import RawFileMissingError, RawStore, StagedUpload
from gaitlab.visits.service import get_visit

MAX_FILENAME = 255


@dataclass(frozen=True)
class UploadRequest:
    visit_id: uuid.UUID
    filename: str
    staged: StagedUpload
    analyze: AnalysisIn | None
    idempotency_key: str | None
    fingerprint: str
    max_bytes: int
    trace_rate_hz: float = 20.0


def get_recording(session: Session, user: CurrentUser, recording_id: uuid.UUID) -> Recording:
    recording = repository.get(session, user.clinic_id, recording_id)
    if recording is None:
        raise ApiError(404, "not_found", f"recording {recording_id} does not exist")
    return recording


def list_recordings(session: Session, user: CurrentUser, visit_id: uuid.UUID) -> list[Recording]:
    visit = get_visit(session, user, visit_id)
    return repository.for_visit(session, user.clinic_id, visit.id)


def clean_filename(name: str | None) -> str:
    """The base name of an uploaded file (no folders), or a 422 naming what was expected."""
    base = (name or "").replace("\\", "/").rsplit("/", 1)[-1].strip()
    if not base or base in (".", "..") or len(base) > MAX_FILENAME or any(ord(c) < 32 for c in base):
        raise ApiError(
            422,
            "validation_error",
            f"query.filename: expected the file's name (1 to {MAX_FILENAME} printable characters, "
            "e.g. walk.csv), got {name!r}",
        )
    return base


def sensors_found(rec: ImportedRecording) -> list[dict[str, object]]:
    """Sensors of an import with the leg location proposed for each (None: the user must map it)."""
    return [
        {
            "name": name,
            "proposed_location": name if name in LEG_LOCATIONS else None,
            "device_id": rec.device_ids.get(name),
            "n_samples": stream.n_samples,
        }
        for name, stream in rec.sensors.items()
    ]


def _import(filename: str, data: bytes, max_bytes: int) -> ImportedRecording:
    try:
        return load_bytes(filename, data, max_bytes=max_bytes)
    except RecordingImportError as exc:
        raise ApiError(422, "import_error", str(exc)) from None


def upload_recording(
    session: Session, user: CurrentUser, store: RawStore, req: UploadRequest
) -> RecordingUploadOut:
    """Create (or find) the recording of an upload; the caller discards ``req.staged`` afterwards."""
    first = idempotency.replay(session, user, req.idempotency_key, req.fingerprint)
    if first is not None:
        return RecordingUploadOut.model_validate(first.body)
    visit = get_visit(session, user, req.visit_id)
    recording = repository.by_sha256(session, user.clinic_id, req.staged.sha256)
    created = False
    analysis: Analysis | None = None
    if recording is None:
        imported = _import(req.filename, req.staged.read(), req.max_bytes)
        store.commit(req.staged)
        first_stream = next(iter(imported.sensors.values()), None)
        duration = 0.0 if first_stream is None else first_stream.n_samples / imported.sample_rate_hz
        recording, created = repository.add_unless_exists(
            session,
            Recording(
                clinic_id=user.clinic_id,
                visit_id=visit.id,
                sha256=req.staged.sha256,
                size_bytes=req.staged.size,
                filename=req.filename,
                format=imported.format,
                sample_rate_hz=float(imported.sample_rate_hz),
                duration_s=float(duration),
                sensors=sensors_found(imported),
                device_ids=dict(imported.device_ids),
                warnings=list(imported.all_warnings),
                uploaded_by=user.id,
            ),
        )
    if created and req.analyze is not None:
        analysis = analyses_service.create_analysis(session, user, recording, req.analyze, req.trace_rate_hz)
    out = RecordingUploadOut(
        recording=RecordingOut.model_validate(recording),
        duplicate=not created,
        analysis=None if analysis is None else AnalysisOut.model_validate(analysis),
    )
    stored = idempotency.remember(
        session,
        user,
        req.idempotency_key,
        req.fingerprint,
        idempotency.StoredResponse(201 if created else 200, out.model_dump(mode="json")),
    )
    return RecordingUploadOut.model_validate(stored.body)


def raw_file(store: RawStore, recording: Recording) -> str:
    """Path of the recording's raw bytes; 404 naming the hash if the store lost it."""
    try:
        return str(store.open_path(recording.sha256))
    except RawFileMissingError as exc:
        raise ApiError(404, "not_found", str(exc)) from None
