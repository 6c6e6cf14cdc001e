"""The versioned API ``/api/v1``: every route but sign-in needs a signed-in user of a clinic."""

from __future__ import annotations

from fastapi import APIRouter

from gaitlab.analyses.endpoints import router as analyses_router
from gaitlab.auth.endpoints import router as auth_router
from gaitlab.patients.endpoints import router as patients_router
from gaitlab.recordings.endpoints import router as recordings_router
from gaitlab.reports.endpoints import router as reports_router
from gaitlab.trends.endpoints import router as trends_router
from gaitlab.visits.endpoints import router as visits_router

router = APIRouter(prefix="/v1")
for _sub in (
    auth_router,
    patients_router,
    visits_router,
    recordings_router,
    analyses_router,
    trends_router,
    reports_router,
):
    router.include_router(_sub)
