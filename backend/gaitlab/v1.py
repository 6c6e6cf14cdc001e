"""The versioned API ``/api/v1``: every route but sign-in and the OAuth token needs a signed-in user of a
clinic (or, on the EHR read endpoints, an OAuth bearer token). Routes with patient data and the admin routes
are audited."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter

from gaitlab.analyses.endpoints import router as analyses_router
from gaitlab.audit.dependencies import AUDITED
from gaitlab.audit.endpoints import router as audit_router
from gaitlab.auth.endpoints import router as auth_router
from gaitlab.auth.oauth import router as oauth_router
from gaitlab.ehr.endpoints import router as ehr_router
from gaitlab.errors import ErrorOut
from gaitlab.patients.endpoints import router as patients_router
from gaitlab.recordings.endpoints import router as recordings_router
from gaitlab.reports.endpoints import router as reports_router
from gaitlab.settings.endpoints import router as settings_router
from gaitlab.trends.endpoints import router as trends_router
from gaitlab.users.endpoints import router as users_router
from gaitlab.visits.endpoints import router as visits_router

# Every signed-in route may refuse (gaitlab.auth.dependencies); said in the schema so that generated clients
# have the error type (an outside probe found 401 declared only on sign-in and /me).
SIGNED_IN_RESPONSES: dict[int | str, dict[str, Any]] = {
    401: {"model": ErrorOut, "description": "No session or bearer token, or an expired or revoked one"},
    403: {
        "model": ErrorOut,
        "description": "Not allowed: the role, a missing CSRF header, a cross-site request, TOTP required "
        "for an admin, or a bearer token without the scope",
    },
}

router = APIRouter(prefix="/v1")
for _sub in (auth_router, oauth_router):  # sign-in and tokens write their own entries
    router.include_router(_sub)
# Patient data and administration (users, API clients, settings, the audit trail itself): every request
# leaves audit entries, refusals included (gaitlab.audit.dependencies).
for _sub in (
    users_router,
    audit_router,
    settings_router,
    patients_router,
    visits_router,
    recordings_router,
    analyses_router,
    trends_router,
    reports_router,
    ehr_router,
):
    router.include_router(_sub, dependencies=[AUDITED], responses=SIGNED_IN_RESPONSES)
