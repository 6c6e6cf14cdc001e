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
    description="One series per configuration (sensors, thigh, method) — configurations are never mixed in one "
    "line. Each point carries its change from the previous visit and whether it reaches the published "
    "minimal clinically important difference for PD (step length 3.6 cm; gait speed 0.06 m/s small, 0.14 m/s moderate).",
    responses={404: {"model": ErrorOut, "description": "No such patient in your clinic"}},
)
def get_trends(
    patient_id: uuid.UUID,
    session: SessionDep,
    user: UserDep,
    metric: Annotated[list[str] | None, Query(description="Only these metrics (repeatable)")] = None,
) -> Response:
    return Response(service.trend_json(session, user, patient_id, metric), media_type="application/json")
