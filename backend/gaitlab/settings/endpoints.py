"""``/api/v1/settings``: the clinic's sensor registry (device → location) and column-mapping templates."""

from __future__ import annotations

import uuid
from typing import Annotated

from fastapi import APIRouter, Path, Response, status

from gaitlab.auth.dependencies import AdminDep, UserDep
from gaitlab.errors import ErrorOut
from gaitlab.settings import service
from gaitlab.settings.schemas import (
    ColumnTemplateIn,
    ColumnTemplateList,
    ColumnTemplateOut,
    SensorAssignmentIn,
    SensorAssignmentList,
    SensorAssignmentOut,
    TrendSettings,
)
from gaitlab.web import Responses, SessionDep

router = APIRouter(prefix="/settings", tags=["settings"])
# Reading needs a signed-in member of the clinic (the upload wizard reads them); changing them is for the clinic's
# admins (403 for clinicians and viewers). Uploads still remember a confirmed MAC → location mapping for any
# clinician: that is recordings.service, not these endpoints.
_SENSOR_404: Responses = {404: {"model": ErrorOut, "description": "No remembered location for this device"}}
_TEMPLATE_404: Responses = {404: {"model": ErrorOut, "description": "No such column template in your clinic"}}
_403: Responses = {403: {"model": ErrorOut, "description": "Only an admin of the clinic may change settings"}}
_409: Responses = {409: {"model": ErrorOut, "description": "The clinic already has a template of that name"}}
_422: Responses = {
    422: {
        "model": ErrorOut,
        "description": "Invalid body: the column mapping's own message names what is wrong",
    }
}
DeviceId = Annotated[
    str,
    Path(
        max_length=64,
        description="MAC (any case, with or without ':') or serial; normalised to EB:94:2C:ED:94:72",
        examples=["EB:94:2C:ED:94:72"],
    ),
]


@router.get(
    "/sensors",
    response_model=SensorAssignmentList,
    summary="The clinic's sensors and their locations",
    description="Remembered when a sensor mapping is confirmed (`POST /recordings/{id}/analyses`); the next "
    "upload from a known device gets its location proposed.",
)
def list_sensors(session: SessionDep, user: UserDep) -> SensorAssignmentList:
    return SensorAssignmentList(
        items=[SensorAssignmentOut.model_validate(s) for s in service.list_sensors(session, user)]
    )


@router.get(
    "/sensors/{device_id}",
    response_model=SensorAssignmentOut,
    summary="The remembered location of a device",
    responses=_SENSOR_404,
)
def get_sensor(device_id: DeviceId, session: SessionDep, user: UserDep) -> SensorAssignmentOut:
    return SensorAssignmentOut.model_validate(service.get_sensor(session, user, device_id))


@router.put(
    "/sensors/{device_id}",
    response_model=SensorAssignmentOut,
    summary="Set where a device is worn (admin)",
    responses={**_403, 422: {"model": ErrorOut, "description": "Not a device id or not a location"}},
)
def put_sensor(
    device_id: DeviceId, body: SensorAssignmentIn, session: SessionDep, user: AdminDep
) -> SensorAssignmentOut:
    return SensorAssignmentOut.model_validate(service.put_sensor(session, user, device_id, body.location))


@router.delete(
    "/sensors/{device_id}",
    status_code=status.HTTP_204_NO_CONTENT,
    summary="Forget a device (admin)",
    responses={**_403, **_SENSOR_404},
)
def delete_sensor(device_id: DeviceId, session: SessionDep, user: AdminDep) -> Response:
    service.delete_sensor(session, user, device_id)
    return Response(status_code=status.HTTP_204_NO_CONTENT)


@router.get("/column-templates", response_model=ColumnTemplateList, summary="The clinic's column templates")
def list_templates(session: SessionDep, user: UserDep) -> ColumnTemplateList:
    return ColumnTemplateList(
        items=[ColumnTemplateOut.model_validate(t) for t in service.list_templates(session, user)]
    )


@router.post(
    "/column-templates",
    response_model=ColumnTemplateOut,
    status_code=status.HTTP_201_CREATED,
    summary="Save a column mapping as a named template (admin)",
    description="Upload a wide CSV with it: `POST /visits/{id}/recordings?column_template_id=…`.",
    responses={**_403, **_409, **_422},
)
def create_template(body: ColumnTemplateIn, session: SessionDep, user: AdminDep) -> ColumnTemplateOut:
    return ColumnTemplateOut.model_validate(service.create_template(session, user, body))


@router.get(
    "/column-templates/{template_id}",
    response_model=ColumnTemplateOut,
    summary="A column template",
    responses=_TEMPLATE_404,
)
def get_template(template_id: uuid.UUID, session: SessionDep, user: UserDep) -> ColumnTemplateOut:
    return ColumnTemplateOut.model_validate(service.get_template(session, user, template_id))


@router.put(
    "/column-templates/{template_id}",
    response_model=ColumnTemplateOut,
    summary="Rename or change a column template (admin)",
    description="Recordings already imported with it keep the mapping they were imported with.",
    responses={**_403, **_TEMPLATE_404, **_409, **_422},
)
def update_template(
    template_id: uuid.UUID, body: ColumnTemplateIn, session: SessionDep, user: AdminDep
) -> ColumnTemplateOut:
    return ColumnTemplateOut.model_validate(service.update_template(session, user, template_id, body))


@router.delete(
    "/column-templates/{template_id}",
    status_code=status.HTTP_204_NO_CONTENT,
    summary="Delete a column template (admin)",
    responses={**_403, **_TEMPLATE_404},
)
def delete_template(template_id: uuid.UUID, session: SessionDep, user: AdminDep) -> Response:
    service.delete_template(session, user, template_id)
    return Response(status_code=status.HTTP_204_NO_CONTENT)


@router.get(
    "/trends",
    response_model=TrendSettings,
    summary="What the clinic's trends and reports show",
    description="The sensor configuration and method trends, reports and FHIR exports use (other analyses "
    "stay on the session's comparison panel), and the minimum of steps behind a reliable mean.",
)
def get_trend_settings(session: SessionDep, user: UserDep) -> TrendSettings:
    return service.trend_settings(session, user.clinic_id)


@router.put(
    "/trends",
    response_model=TrendSettings,
    summary="Choose what the clinic's trends and reports show (admin)",
    responses={**_403, 422: {"model": ErrorOut, "description": "Not a configuration, method or count"}},
)
def put_trend_settings(body: TrendSettings, session: SessionDep, user: AdminDep) -> TrendSettings:
    return service.put_trend_settings(session, user, body)
