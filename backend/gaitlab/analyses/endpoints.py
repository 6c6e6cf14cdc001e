"""``/api/v1/analyses``: status and progress, result, steps as CSV, re-analysis."""

from __future__ import annotations

import uuid

from fastapi import APIRouter, status
from fastapi.responses import Response

from gaitlab.analyses import service
from gaitlab.analyses.schemas import AnalysisOut, AnalysisResult, ReanalysisIn
from gaitlab.auth.dependencies import UserDep, WriterDep
from gaitlab.downloads import attachment
from gaitlab.errors import ErrorOut
from gaitlab.web import Responses, SessionDep, SettingsDep

router = APIRouter(prefix="/analyses", tags=["analyses"])
_404: Responses = {404: {"model": ErrorOut, "description": "No such analysis in your clinic"}}
_409: Responses = {
    409: {"model": ErrorOut, "description": "The analysis is not done (queued, running or failed)"}
}


@router.get(
    "/{analysis_id}",
    response_model=AnalysisOut,
    summary="Status and progress of an analysis",
    responses=_404,
)
def get_analysis(analysis_id: uuid.UUID, session: SessionDep, user: UserDep) -> AnalysisOut:
    return AnalysisOut.model_validate(service.get_analysis(session, user, analysis_id))


@router.get(
    "/{analysis_id}/result",
    response_model=AnalysisResult,
    summary="Result: steps, metrics and chart traces",
    responses={**_404, **_409},
)
def get_result(analysis_id: uuid.UUID, session: SessionDep, user: UserDep) -> Response:
    # Serialised by the model itself (pydantic-core, one pass); FastAPI's own path would convert the
    # thousands of trace values to Python objects first. ``exclude_unset``: a metrics part an older analysis
    # lacks stays absent, as it is stored.
    body = service.result(session, user, analysis_id).model_dump_json(exclude_unset=True)
    return Response(body, media_type="application/json")


@router.get(
    "/{analysis_id}/steps.csv",
    summary="The step table as CSV",
    response_class=Response,
    responses={
        200: {"content": {"text/csv": {}}, "description": "index,side,heel_strike_s,…"},
        **_404,
        **_409,
    },
)
def get_steps_csv(analysis_id: uuid.UUID, session: SessionDep, user: UserDep) -> Response:
    text, name = service.steps_csv(session, user, analysis_id)
    return Response(
        text, media_type="text/csv; charset=utf-8", headers={"Content-Disposition": attachment(name)}
    )


@router.post(
    "/{analysis_id}/reanalyze",
    response_model=AnalysisOut,
    status_code=status.HTTP_202_ACCEPTED,
    summary="Analyse the same recording again with another configuration or method",
    description="Creates and queues a new analysis; the original and its results stay unchanged.",
    responses={**_404, 422: {"model": ErrorOut, "description": "Bad configuration for this recording"}},
)
def reanalyze(
    analysis_id: uuid.UUID, body: ReanalysisIn, session: SessionDep, user: WriterDep, settings: SettingsDep
) -> AnalysisOut:
    return AnalysisOut.model_validate(
        service.reanalyze(session, user, analysis_id, body, settings.trace_rate_hz)
    )
