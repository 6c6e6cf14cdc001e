"""``/api/v1/patients/{id}/fhir``, ``/api/v1/visits/{id}/fhir`` and the push to the EHR (``docs/ehr.md``)."""

from __future__ import annotations

import uuid

from fastapi import APIRouter, Response
from fastapi.concurrency import run_in_threadpool

from gaitlab.auth.dependencies import ReaderDep, WriterDep
from gaitlab.downloads import attachment
from gaitlab.ehr import service
from gaitlab.ehr.schemas import PushOut
from gaitlab.errors import ApiError, ErrorOut
from gaitlab.fhir import (
    FHIR_JSON,
    FhirPushError,
    dumps,
    example_visit_bundle,
    openapi_fhir_response,
    push_transaction,
)
from gaitlab.patients.service import get_patient
from gaitlab.web import Responses, SessionDep, SettingsDep

router = APIRouter(tags=["ehr"])
_EXAMPLE = example_visit_bundle()
_404: Responses = {404: {"model": ErrorOut, "description": "No such patient or visit in your clinic"}}
_AUTH = (
    " Callers: a signed-in user, or an EHR client with `Authorization: Bearer <token>` (scope "
    "`patient/*.read`, from `POST /api/v1/oauth/token`)."
)


class FhirResponse(Response):
    media_type = FHIR_JSON


@router.get(
    "/patients/{patient_id}/fhir",
    response_class=Response,  # the 200 is documented as FHIR JSON; errors stay application/json
    summary="The patient's gait results as a FHIR R4 Bundle",
    description="A `collection` Bundle: Patient (the clinic's MRN), Devices (sensors, algorithm version), a "
    "DocumentReference per raw recording (SHA-256), an Observation panel per analysed visit with one "
    "Observation per metric (UCUM units, GaitLab codes, LOINC where one exists), and a Provenance." + _AUTH,
    responses={200: openapi_fhir_response("FHIR R4 Bundle (collection)", _EXAMPLE), **_404},
)
def patient_fhir(
    patient_id: uuid.UUID, session: SessionDep, user: ReaderDep, settings: SettingsDep
) -> FhirResponse:
    bundle, name = service.patient_fhir(session, user, patient_id, settings.public_base_url)
    return FhirResponse(dumps(bundle), headers={"Content-Disposition": attachment(name)})


@router.get(
    "/visits/{visit_id}/fhir",
    response_class=Response,  # the 200 is documented as FHIR JSON; errors stay application/json
    summary="One visit's gait results as a FHIR R4 Bundle",
    description="The Bundle of one visit (its analysis in the clinic's chosen configuration and method, as in "
    "its trends: `GET /settings/trends`)." + _AUTH,
    responses={
        200: openapi_fhir_response("FHIR R4 Bundle (collection)", _EXAMPLE),
        **_404,
        409: {"model": ErrorOut, "description": "The visit has no finished analysis yet"},
    },
)
def visit_fhir(
    visit_id: uuid.UUID, session: SessionDep, user: ReaderDep, settings: SettingsDep
) -> FhirResponse:
    bundle, name = service.visit_fhir(session, user, visit_id, settings.public_base_url)
    return FhirResponse(dumps(bundle), headers={"Content-Disposition": attachment(name)})


@router.post(
    "/patients/{patient_id}/fhir/push",
    response_model=PushOut,
    summary="Push the patient's results to the EHR (FHIR transaction)",
    description="Sends a `transaction` Bundle of conditional creates (idempotent: a resubmission creates "
    "nothing new) to the configured `EHR_FHIR_BASE_URL`.",
    responses={
        **_404,
        409: {"model": ErrorOut, "description": "Nothing analysed to push"},
        502: {"model": ErrorOut, "description": "The EHR refused the transaction or could not be reached"},
        503: {
            "model": ErrorOut,
            "description": "No EHR is configured (`ehr_not_configured`; a busy database answers "
            "`service_unavailable`)",
        },
    },
)
async def push_patient(
    patient_id: uuid.UUID, session: SessionDep, user: WriterDep, settings: SettingsDep
) -> PushOut:
    get_patient(session, user, patient_id)  # 404 first: nothing about the EHR to callers of other clinics
    if not settings.ehr_fhir_base_url:
        raise ApiError(503, "ehr_not_configured", "no EHR is configured (set EHR_FHIR_BASE_URL)")
    bundle = await run_in_threadpool(
        service.patient_transaction, session, user, patient_id, settings.public_base_url
    )
    try:
        result = await run_in_threadpool(
            push_transaction, bundle, settings.ehr_fhir_base_url, token=settings.ehr_fhir_token
        )
    except (FhirPushError, ValueError) as exc:
        raise ApiError(502, "ehr_push_failed", str(exc)) from None
    return PushOut(
        fhir_base_url=settings.ehr_fhir_base_url,
        status_code=result.status_code,
        entries=len(result.entries),
        created=len(result.created),
    )
