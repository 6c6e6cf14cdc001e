"""Recordings: streaming upload to a visit, listing, metadata, the raw file byte for byte (a recording's
analyses: :mod:`gaitlab.analyses.endpoints`)."""

from __future__ import annotations

import uuid
from collections.abc import Iterator
from typing import Annotated, Any, Literal
from urllib.parse import quote

from fastapi import APIRouter, Depends, Header, Query, Request, status
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import JSONResponse, StreamingResponse

from gaitlab.analyses.schemas import AnalysisIn
from gaitlab.audit.dependencies import AuditDep
from gaitlab.auth.dependencies import UserDep, WriterDep
from gaitlab.db import UnitOfWork, get_units
from gaitlab.errors import ApiError, ErrorOut
from gaitlab.idempotency import service as idempotency
from gaitlab.recordings import service
from gaitlab.recordings.schemas import RecordingList, RecordingOut, RecordingUploadOut
from gaitlab.recordings.storage import RawStore, UploadTooLargeError
from gaitlab.web import Responses, SessionDep, SettingsDep

router = APIRouter(tags=["recordings"])
_404: Responses = {404: {"model": ErrorOut, "description": "No such visit or recording in your clinic"}}

_UPLOAD_BODY: dict[str, Any] = {
    "requestBody": {
        "required": True,
        "description": "The raw recording file, sent as the request body (streamed; the size limit applies "
        "while reading). One CSV/text file, an APDM .h5 file, or a zip of a MetaBase export.",
        "content": {"application/octet-stream": {"schema": {"type": "string", "format": "binary"}}},
    }
}


@router.post(
    "/visits/{visit_id}/recordings",
    response_model=RecordingUploadOut,
    status_code=status.HTTP_201_CREATED,
    summary="Upload a recording to a visit",
    description="Streams the file into the raw store (in the database; SHA-256, write-once), imports it and returns the sensors "
    "found with their proposed locations (a device the clinic has confirmed before gets its remembered "
    "location). A wide CSV is read with a saved template given as `column_template_id`. The same bytes again return the existing recording (200, "
    "`duplicate: true`). With `analyze=true` the analysis is queued in the same transaction; otherwise "
    "confirm the mapping with `POST /recordings/{id}/analyses`. An `Idempotency-Key` header makes retries "
    "return the first response. Import errors answer 422 with the importer's message; nothing is stored.",
    openapi_extra=_UPLOAD_BODY,
    responses={
        200: {"model": RecordingUploadOut, "description": "These bytes were already uploaded"},
        **_404,
        413: {"model": ErrorOut, "description": "Larger than the upload limit"},
        422: {"model": ErrorOut, "description": "Not an importable recording, or a bad parameter"},
    },
)
async def upload_recording(
    visit_id: uuid.UUID,
    request: Request,
    session: SessionDep,
    user: WriterDep,
    settings: SettingsDep,
    audit: AuditDep,
    filename: Annotated[
        str, Query(description="The file's name (its extension helps the importer)", examples=["walk.csv"])
    ],
    analyze: Annotated[bool, Query(description="Queue the analysis with the proposed mapping now")] = False,
    sensors: Annotated[
        Literal["auto", "2", "3", "4"], Query(description="Configuration when analyze=true")
    ] = "auto",
    thigh: Annotated[
        Literal["left", "right"] | None, Query(description="3-sensor thigh when analyze=true")
    ] = None,
    method: Annotated[
        str, Query(min_length=1, max_length=40, description="Estimator when analyze=true")
    ] = "best",
    column_template_id: Annotated[
        uuid.UUID | None,
        Query(
            description="A wide CSV: read it with this saved column template (GET /settings/column-templates)"
        ),
    ] = None,
    idempotency_key: Annotated[
        str | None,
        Header(alias="Idempotency-Key", description="Retries with the same key return the first response"),
    ] = None,
) -> JSONResponse:
    name = service.clean_filename(filename)
    key = idempotency.check_key(idempotency_key)
    service.refuse_form_upload(name, request.headers.get("content-type"))
    declared = request.headers.get("content-length")
    if declared and declared.isdigit() and int(declared) > settings.max_upload_bytes:
        raise ApiError(
            413,
            "payload_too_large",
            f"{name}: {declared} bytes is over the upload limit of {settings.max_upload_bytes} bytes",
        )
    store = RawStore()
    try:
        staged = await store.receive(request.stream(), settings.max_upload_bytes)
    except UploadTooLargeError:
        raise ApiError(
            413,
            "payload_too_large",
            f"{name}: the upload is over the limit of {settings.max_upload_bytes} bytes",
        ) from None
    if staged.size == 0:
        staged.discard()
        raise ApiError(422, "import_error", f"{name}: the file is empty")
    options = (
        AnalysisIn(sensors="auto" if sensors == "auto" else int(sensors), thigh=thigh, method=method)
        if analyze
        else None
    )
    print_ = idempotency.fingerprint(
        "POST", request.url.path, str(sorted(request.query_params.multi_items())), staged.sha256
    )
    upload = service.UploadRequest(
        visit_id=visit_id,
        filename=name,
        staged=staged,
        analyze=options,
        idempotency_key=key,
        fingerprint=print_,
        max_bytes=settings.max_upload_bytes,
        trace_rate_hz=settings.trace_rate_hz,
        column_template_id=column_template_id,
        limits=settings.import_limits(),
    )
    try:
        out = await run_in_threadpool(service.upload_recording, session, user, store, upload)
    finally:
        staged.discard()
    if out.other_patient is not None:
        audit.also_names([out.other_patient.patient_id])  # the answer names that patient too
    return JSONResponse(out.model_dump(mode="json"), status_code=200 if out.duplicate else 201)


@router.get(
    "/visits/{visit_id}/recordings",
    response_model=RecordingList,
    summary="Recordings of a visit",
    responses=_404,
)
def list_recordings(visit_id: uuid.UUID, session: SessionDep, user: UserDep) -> RecordingList:
    return RecordingList(
        items=[RecordingOut.model_validate(r) for r in service.list_recordings(session, user, visit_id)]
    )


@router.get("/recordings/{recording_id}", response_model=RecordingOut, summary="A recording", responses=_404)
def get_recording(recording_id: uuid.UUID, session: SessionDep, user: UserDep) -> RecordingOut:
    return RecordingOut.model_validate(service.get_recording(session, user, recording_id))


@router.get(
    "/recordings/{recording_id}/raw",
    summary="Download the raw file, byte for byte",
    response_class=StreamingResponse,
    responses={
        200: {"content": {"application/octet-stream": {}}, "description": "The uploaded bytes"},
        **_404,
    },
)
def download_raw(
    recording_id: uuid.UUID,
    session: SessionDep,
    user: UserDep,
    units: Annotated[UnitOfWork, Depends(get_units)],
) -> StreamingResponse:
    recording = service.get_recording(session, user, recording_id)
    store = RawStore()
    size = service.raw_size(session, store, recording)
    sha = recording.sha256

    def chunks() -> Iterator[bytes]:
        # A transaction of its own: the stream outlives the request's session.
        with units() as reading:
            yield from store.iter_chunks(reading, sha)

    return StreamingResponse(
        chunks(),
        media_type="application/octet-stream",
        headers={
            "Content-Length": str(size),
            "Content-Disposition": _attachment(recording.filename),
            "ETag": f'"{sha}"',
            "X-Content-SHA256": sha,
        },
    )


def _attachment(filename: str) -> str:
    """``Content-Disposition`` of a download named ``filename`` (RFC 6266; as Starlette's FileResponse)."""
    quoted = quote(filename)
    if quoted != filename:
        return f"attachment; filename*=utf-8''{quoted}"
    return f'attachment; filename="{filename}"'
