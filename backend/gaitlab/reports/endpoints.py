"""``/api/v1/patients/{id}/report`` (JSON) and ``/report.html`` (printable, Plotly charts)."""

from __future__ import annotations

import uuid
from typing import Annotated, Literal

from fastapi import APIRouter, Query
from fastapi.responses import HTMLResponse, Response

from gaitlab.auth.dependencies import UserDep
from gaitlab.errors import ErrorOut
from gaitlab.reports import service
from gaitlab.reports.schemas import ReportOut
from gaitlab.security import html_csp
from gaitlab.web import Responses, SessionDep

router = APIRouter(tags=["reports"])
_404: Responses = {404: {"model": ErrorOut, "description": "No such patient in your clinic"}}


@router.get(
    "/patients/{patient_id}/report",
    summary="The patient's longitudinal report (JSON)",
    description="Patient, visits, trends and the Plotly figure of each metric (`figures`: data + layout) — the "
    "same figures the HTML report draws.",
    response_model=ReportOut,
    response_model_exclude_unset=True,
    responses=_404,
)
def get_report(patient_id: uuid.UUID, session: SessionDep, user: UserDep) -> ReportOut:
    return service.build_report(session, user, patient_id)


@router.get(
    "/patients/{patient_id}/report.html",
    summary="The patient's longitudinal report (printable HTML)",
    response_class=Response,  # the 200 is documented as HTML; errors stay application/json
    responses={200: {"content": {"text/html": {}}, "description": "Printable HTML with the charts"}, **_404},
)
def get_report_html(
    patient_id: uuid.UUID,
    session: SessionDep,
    user: UserDep,
    plotly_js: Annotated[
        Literal["inline", "cdn"], Query(description="Embed plotly.js (works offline) or load it from its CDN")
    ] = "inline",
) -> HTMLResponse:
    html = service.render_html(session, user, patient_id, plotly_js)
    cdn = "https://cdn.plot.ly" if plotly_js == "cdn" else ""
    return HTMLResponse(html, headers={"Content-Security-Policy": html_csp(html, cdn)})
