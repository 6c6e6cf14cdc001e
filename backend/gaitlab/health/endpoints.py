"""``GET /api/health``: used by compose healthchecks, load balancers and the status panel."""

from typing import Annotated

from fastapi import APIRouter, Depends
from fastapi.responses import JSONResponse
from sqlalchemy import Engine

from gaitlab.db import get_db_engine
from gaitlab.health.schemas import HealthOut
from gaitlab.health.service import check_health

router = APIRouter(tags=["health"])


@router.get(
    "/health",
    response_model=HealthOut,
    summary="Service health",
    description="Version, database reachability and migration head. 200 when healthy, 503 when degraded.",
    responses={503: {"model": HealthOut, "description": "Database unreachable or not fully migrated"}},
)
def health(engine: Annotated[Engine, Depends(get_db_engine)]) -> JSONResponse:
    result = check_health(engine)
    return JSONResponse(result.model_dump(), status_code=200 if result.status == "ok" else 503)


@router.head("/health", include_in_schema=False)
def health_head(engine: Annotated[Engine, Depends(get_db_engine)]) -> JSONResponse:
    """The same status for monitors that check with HEAD (the server sends no body for HEAD)."""
    return health(engine)
