"""Upload logic: dedupe by content, import (all or nothing), store the raw bytes, optionally queue analysis.

The raw bytes go into the database (:mod:`gaitlab.recordings.storage`) in the request's transaction.

An import error stores nothing and answers 422 with the importer's message. The analysis job, when asked
for, is enqueued in the same transaction as the recording row.
"""

from __future__ import annotations

import unicodedata
import uuid
from collections.abc import Mapping
from dataclasses import dataclass

from sqlalchemy.orm import Session

from gaitcore.conventions import LEG_LOCATIONS, PELVIS_LOCATIONS
from gaitlab.analyses import service as analyses_service
from gaitlab.analyses.schemas import AnalysisIn, AnalysisOut
from gaitlab.auth.service import CurrentUser
from gaitlab.errors import ApiError
from gaitlab.idempotency import service as idempotency
from gaitlab.importers import ColumnMapping, ImportedRecording, ImportLimits, RecordingImportError, load_bytes
from gaitlab.models import Analysis, Recording, Visit
from gaitlab.recordings import repository
from gaitlab.recordings.schemas import FiledWith, RecordingOut, RecordingUploadOut
from gaitlab.recordings.storage import RawStore, StagedUpload
from gaitlab.settings import service as settings_service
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
    column_template_id: uuid.UUID | None = None
    limits: ImportLimits | None = None
    """Every import limit (the settings' :meth:`~gaitlab.config.Settings.import_limits`); None: the defaults
    with ``max_bytes``."""


def get_recording(session: Session, user: CurrentUser, recording_id: uuid.UUID) -> Recording:
    recording = repository.get(session, user.clinic_id, recording_id)
    if recording is None:
        raise ApiError(404, "not_found", f"recording {recording_id} does not exist")
    return recording


def list_recordings(session: Session, user: CurrentUser, visit_id: uuid.UUID) -> list[Recording]:
    visit = get_visit(session, user, visit_id)
    return repository.for_visit(session, user.clinic_id, visit.id)


_INVISIBLE_CATEGORIES = frozenset({"Cc", "Zl", "Zp"})
"""Unicode categories refused in file names: control characters, line and paragraph separators."""

_INVISIBLE_CHARACTERS = frozenset(
    [chr(c) for c in range(0x202A, 0x202F)]  # bidi embeddings and overrides (U+202E: "walk\u202ecsv.exe")
    + [chr(c) for c in range(0x2066, 0x206A)]  # bidi isolates
    + ["\u200e", "\u200f", "\u061c", "\u200b", "\u2060", "\ufeff"]  # marks, zero-width space / joiner, BOM
)
"""Format characters refused in file names: those that reorder what is shown or hide in it. The other
format characters stay allowed: the zero-width (non-)joiners U+200C / U+200D are part of Persian and Indic
names and of emoji."""

FORM_TYPES = ("multipart/form-data",)
"""Bodies refused as uploads: a browser form's parts are not the file. ``application/x-www-form-urlencoded``
is taken as the file itself: ``curl --data-binary @walk.csv`` sends it with that type by default."""


def clean_filename(name: str | None) -> str:
    """The base name of an uploaded file (no folders), or a 422 naming what was expected."""
    base = (name or "").replace("\\", "/").rsplit("/", 1)[-1].strip()
    if (
        not base
        or base in (".", "..")
        or len(base) > MAX_FILENAME
        or any(c in _INVISIBLE_CHARACTERS or unicodedata.category(c) in _INVISIBLE_CATEGORIES for c in base)
    ):
        raise ApiError(
            422,
            "validation_error",
            f"query.filename: expected the file's name (1 to {MAX_FILENAME} printable characters, "
            f"e.g. walk.csv), got {(name or '')[:100]!r}",
        )
    return base


def refuse_form_upload(filename: str, content_type: str | None) -> None:
    """415 for an upload sent as a multipart form: the recording endpoint takes the file itself as the body
    (any other content type, ``application/x-www-form-urlencoded`` included, is read as the file)."""
    media = (content_type or "").split(";", 1)[0].strip().lower()
    if media in FORM_TYPES:
        raise ApiError(
            415,
            "unsupported_media_type",
            f"{filename}: the upload was sent as a form ({media}); send the file itself as the request body "
            "(Content-Type: application/octet-stream), and several files as one zip",
        )


def sensors_found(
    rec: ImportedRecording, remembered: Mapping[str, str] | None = None
) -> list[dict[str, object]]:
    """Sensors of an import with the leg or pelvis location proposed for each (None: the user must map it).

    ``remembered`` (device id → location, the clinic's sensor registry) comes first: a known device gets its
    remembered location proposed (None when that is neither a leg nor a pelvis location); other sensors named
    by a leg or pelvis location (the importers name APDM's "Lumbar" ``lumbar`` and Physilog's ``SA``
    ``sacrum``) propose it. A location is proposed for one sensor only (the first one), and the pelvis
    (:data:`~gaitcore.conventions.PELVIS_LOCATIONS`, one place) for one sensor only.
    """
    known = remembered or {}
    proposals: dict[str, tuple[str | None, str]] = {}
    taken: set[str] = set()

    def free(loc: str) -> bool:
        if loc in PELVIS_LOCATIONS:
            return not taken.intersection(PELVIS_LOCATIONS)
        return loc in LEG_LOCATIONS and loc not in taken

    for name in rec.sensors:
        device = rec.device_ids.get(name)
        if device is not None and device in known:
            loc = known[device]
            ok = free(loc)
            proposals[name] = (loc if ok else None, "remembered")
            taken.update([loc] if ok else [])
    for name in rec.sensors:
        if name not in proposals and free(name):
            proposals[name] = (name, "file")
            taken.add(name)
    out: list[dict[str, object]] = []
    for name, stream in rec.sensors.items():
        device = rec.device_ids.get(name)
        location, origin = proposals.get(name, (None, None))
        out.append(
            {
                "name": name,
                "proposed_location": location,
                "proposed_from": origin,
                "remembered_location": known.get(device) if device is not None else None,
                "device_id": device,
                "n_samples": stream.n_samples,
            }
        )
    return out


def _import(
    filename: str, data: bytes, limits: ImportLimits, column_mapping: ColumnMapping | None = None
) -> ImportedRecording:
    try:
        return load_bytes(filename, data, limits=limits, column_mapping=column_mapping)
    except RecordingImportError as exc:
        raise ApiError(422, "import_error", str(exc)) from None


def remember_mapping(
    session: Session, user: CurrentUser, recording: Recording, mapping: Mapping[str, str]
) -> None:
    """Remember the confirmed location of each of the recording's devices for the clinic's next uploads."""
    devices = {str(s["name"]): s.get("device_id") for s in recording.sensors}
    settings_service.remember_locations(
        session,
        user,
        {str(devices[name]): loc for name, loc in mapping.items() if devices.get(name)},
    )


def _other_patient(
    session: Session, user: CurrentUser, recording: Recording, visit: Visit
) -> FiledWith | None:
    """Whose the recording is when it is filed with another patient than ``visit``'s (None: the same one)."""
    context = repository.recording_context(session, user.clinic_id, recording.id)
    if context is None:
        raise ApiError(404, "not_found", f"recording {recording.id} does not exist")
    _, filed, patient = context
    if patient.id == visit.patient_id:
        return None
    return FiledWith(
        patient_id=patient.id,
        patient_name=patient.name,
        patient_mrn=patient.mrn,
        visit_id=filed.id,
        visit_at=filed.visit_at,
        condition=filed.condition,
    )


def upload_recording(
    session: Session, user: CurrentUser, store: RawStore, req: UploadRequest
) -> RecordingUploadOut:
    """Create (or find) the recording of an upload; the caller discards ``req.staged`` afterwards."""
    first = idempotency.replay(session, user, req.idempotency_key, req.fingerprint)
    if first is not None:
        return RecordingUploadOut.model_validate(first.body)
    visit = get_visit(session, user, req.visit_id)
    column_mapping = (
        None
        if req.column_template_id is None
        else settings_service.template_mapping(session, user, req.column_template_id)
    )
    recording = repository.by_sha256(session, user.clinic_id, req.staged.sha256)
    created = False
    analysis: Analysis | None = None
    if recording is None:
        imported = _import(
            req.filename,
            req.staged.read(),
            req.limits or ImportLimits(max_bytes=req.max_bytes),
            column_mapping,
        )
        remembered = settings_service.remembered_locations(
            session, user.clinic_id, imported.device_ids.values()
        )
        store.put(session, req.staged)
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
                sensors=sensors_found(imported, remembered),
                device_ids=dict(imported.device_ids),
                warnings=list(imported.all_warnings),
                column_mapping=(
                    column_mapping.to_dict()
                    if column_mapping is not None and imported.format == "wide_csv"
                    else None
                ),
                uploaded_by=user.id,
            ),
        )
    if created and req.analyze is not None:
        analysis = analyses_service.create_analysis(session, user, recording, req.analyze, req.trace_rate_hz)
    out = RecordingUploadOut(
        recording=RecordingOut.model_validate(recording),
        duplicate=not created,
        other_patient=None if created else _other_patient(session, user, recording, visit),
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


def raw_size(session: Session, store: RawStore, recording: Recording) -> int:
    """Size of the recording's stored raw bytes; 404 naming the hash if the store has none."""
    size = store.size(session, recording.sha256)
    if size is None:
        raise ApiError(404, "not_found", f"raw file {recording.sha256} is not in the raw store")
    return size
