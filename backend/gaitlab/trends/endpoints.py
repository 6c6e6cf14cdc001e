"""``/api/v1/patients/{id}/trends``."""

from __future__ import annotations

import uuid
from typing import Annotated

from fastapi import APIRouter, Query
from fastapi.responses import Response

from gaitlab.auth.dependencies import UserDep
from gaitlab.errors import ErrorOut
from gaitlab.trends import service
from gaitlab.trends.schemas import TrendsOut
from gaitlab.web import SessionDep

router = APIRouter(tags=["trends"])


@router.get(
    "/patients/{patient_id}/trends",
    response_model=TrendsOut,
    summary="A patient's metrics per visit over time",
    description="One analysis per visit — the clinic's chosen configuration and method (`/settings/trends`) — "
    "and one series per configuration, condition and test: visits are compared like with like. Each visit "
    "says its steps used of found, why the others were left out and its data-quality warnings; below the "
    "clinic's minimum of steps it is unreliable. Each point carries its uncertainty, its change from the "
    "previous reliable visit of the series with that change's 95 % margin, the published minimal clinically "
    "important difference for PD it reaches (step length 3.6 cm; gait speed 0.06 m/s small, 0.14 m/s "
    "moderate), and whether it is a real change (beyond both). Definitions: docs/metrics.md.",
    responses={404: {"model": ErrorOut, "description": "No such patient in your clinic"}},
)
def get_trends(
    patient_id: uuid.UUID,
    session: SessionDep,
    user: UserDep,
    metric: Annotated[list[str] | None, Query(description="Only these metrics (repeatable)")] = None,
) -> Response:
    return Response(service.trend_json(session, user, patient_id, metric), media_type="application/json")
