"""Analyses: start one of a recording, list and compare a recording's, and ``/api/v1/analyses/{id}``: status
and progress, result, steps as CSV, re-analysis."""

from __future__ import annotations

import uuid

from fastapi import APIRouter, status
from fastapi.responses import Response

from gaitlab.analyses import results, service
from gaitlab.analyses.schemas import (
    AnalysisIn,
    AnalysisList,
    AnalysisOut,
    AnalysisResult,
    Comparison,
    ReanalysisIn,
)
from gaitlab.auth.dependencies import UserDep, WriterDep
from gaitlab.downloads import attachment
from gaitlab.errors import ErrorOut
from gaitlab.recordings import service as recordings_service
from gaitlab.web import Responses, SessionDep, SettingsDep

router = APIRouter()
_404: Responses = {404: {"model": ErrorOut, "description": "No such analysis in your clinic"}}
_404_RECORDING: Responses = {
    404: {"model": ErrorOut, "description": "No such visit or recording in your clinic"}
}
_409: Responses = {
    409: {"model": ErrorOut, "description": "The analysis is not done (queued, running or failed)"}
}


@router.get(
    "/analyses/{analysis_id}",
    tags=["analyses"],
    response_model=AnalysisOut,
    summary="Status and progress of an analysis",
    responses=_404,
)
def get_analysis(analysis_id: uuid.UUID, session: SessionDep, user: UserDep) -> AnalysisOut:
    return AnalysisOut.model_validate(service.get_analysis(session, user, analysis_id))


@router.get(
    "/analyses/{analysis_id}/result",
    tags=["analyses"],
    response_model=AnalysisResult,
    summary="Result: steps, metrics and chart traces",
    responses={**_404, **_409},
)
def get_result(analysis_id: uuid.UUID, session: SessionDep, user: UserDep) -> Response:
    # Serialised by the model itself (pydantic-core, one pass); FastAPI's own path would convert the
    # thousands of trace values to Python objects first. ``exclude_unset``: a metrics part an older analysis
    # lacks stays absent, as it is stored.
    body = results.result(session, user, analysis_id).model_dump_json(exclude_unset=True)
    return Response(body, media_type="application/json")


@router.get(
    "/analyses/{analysis_id}/steps.csv",
    tags=["analyses"],
    summary="The step table as CSV",
    response_class=Response,
    responses={
        200: {"content": {"text/csv": {}}, "description": "index,side,heel_strike_s,…"},
        **_404,
        **_409,
    },
)
def get_steps_csv(analysis_id: uuid.UUID, session: SessionDep, user: UserDep) -> Response:
    text, name = results.steps_csv(session, user, analysis_id)
    return Response(
        text, media_type="text/csv; charset=utf-8", headers={"Content-Disposition": attachment(name)}
    )


@router.post(
    "/analyses/{analysis_id}/reanalyze",
    tags=["analyses"],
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


@router.post(
    "/recordings/{recording_id}/analyses",
    tags=["recordings"],  # the API docs' group of /recordings/{id}, as before the move
    response_model=AnalysisOut,
    status_code=status.HTTP_202_ACCEPTED,
    summary="Confirm the mapping and configuration; queue the analysis",
    description="Each call creates a new analysis (results are never overwritten). The confirmed location of "
    "each device (MAC / serial) is remembered for the clinic: its next uploads propose it.",
    responses={
        **_404_RECORDING,
        422: {"model": ErrorOut, "description": "Bad mapping, method or configuration"},
    },
)
def create_analysis(
    recording_id: uuid.UUID, body: AnalysisIn, session: SessionDep, user: WriterDep, settings: SettingsDep
) -> AnalysisOut:
    recording = recordings_service.get_recording(session, user, recording_id)
    analysis = service.create_analysis(session, user, recording, body, settings.trace_rate_hz)
    recordings_service.remember_mapping(session, user, recording, analysis.parameters["mapping"])
    return AnalysisOut.model_validate(analysis)


@router.get(
    "/recordings/{recording_id}/analyses",
    tags=["recordings"],  # the API docs' group of /recordings/{id}, as before the move
    response_model=AnalysisList,
    summary="Analyses of a recording",
    responses=_404_RECORDING,
)
def list_analyses(recording_id: uuid.UUID, session: SessionDep, user: UserDep) -> AnalysisList:
    recording = recordings_service.get_recording(session, user, recording_id)
    return AnalysisList(
        items=[AnalysisOut.model_validate(a) for a in service.list_analyses(session, user, recording)]
    )


@router.get(
    "/recordings/{recording_id}/comparison",
    tags=["recordings"],  # the API docs' group of /recordings/{id}, as before the move
    response_model=Comparison,
    summary="Compare configurations side by side",
    description="The newest finished analysis of each configuration (sensors, thigh, method) of the recording, "
    "metric by metric, with the spread between them.",
    responses=_404_RECORDING,
)
def compare(recording_id: uuid.UUID, session: SessionDep, user: UserDep) -> Comparison:
    recording = recordings_service.get_recording(session, user, recording_id)
    return results.compare(session, user, recording)
