"""The analysis result and the report are typed in the OpenAPI schema, and what is served validates against it.

References: the stored row (``Analysis.metrics``, the step table) for the served values, and an analysis stored
before the metrics' later parts existed (no ``side_consistency``, ``clocks``, ``pelvis_rotation``, ``freezing``,
no per-step ``stride_m``) for the compatibility of older results.
"""

from __future__ import annotations

import uuid
from collections.abc import Callable
from typing import Any

from apihelpers import make_visit, upload
from fastapi.testclient import TestClient
from sqlalchemy import update
from sqlalchemy.orm import Session

from gaitlab.analyses.schemas import AnalysisResult
from gaitlab.models import Analysis, Step
from gaitlab.reports.schemas import ReportOut

LATER_PARTS = ("side_consistency", "clocks", "pelvis_rotation", "freezing")
"""Parts of the stored metrics an analysis stored before them lacks (``gaitlab.analyses.document``)."""


def _analysed(api: TestClient, walk_csv: bytes, run_jobs: Callable[[], int]) -> tuple[str, str]:
    visit = make_visit(api)
    response = upload(api, visit.visit_id, walk_csv, analyze="true")
    assert response.status_code == 201, response.text
    assert run_jobs() == 1
    return response.json()["analysis"]["id"], str(visit.visit_id)


def _property(schemas: dict[str, Any], model: str, field: str) -> dict[str, Any]:
    prop: dict[str, Any] = schemas[model]["properties"][field]
    return prop


def _types(prop: dict[str, Any]) -> set[str]:
    """The JSON types (or referenced schema names) a property allows."""
    options = prop.get("anyOf", [prop])
    return {o["$ref"].rsplit("/", 1)[-1] if "$ref" in o else o["type"] for o in options}


def test_the_openapi_schema_names_the_result_metrics_and_report_fields(client: TestClient) -> None:
    spec = client.get("/api/openapi.json").json()
    schemas = spec["components"]["schemas"]
    result_ref = spec["paths"]["/api/v1/analyses/{analysis_id}/result"]["get"]["responses"]["200"]
    assert _types(result_ref["content"]["application/json"]["schema"]) == {"AnalysisResult"}
    assert _types(_property(schemas, "AnalysisResult", "metrics")) == {"SessionMetricsOut"}
    assert _types(_property(schemas, "AnalysisOut", "parameters")) == {"AnalysisParametersOut"}
    metrics = schemas["SessionMetricsOut"]
    expected = {
        "n_steps": {"integer"},
        "n_steps_included": {"integer"},
        "step_length_m": {"SidedSummaryOut"},
        "stride_length_m": {"SidedSummaryOut"},
        "double_support_pct": {"SidedSummaryOut"},
        "cadence_spm": {"number", "null"},
        "gait_speed_mps": {"number", "null"},
        "step_length_asymmetry_pct": {"number", "null"},
        "side_consistency": {"SideConsistencyOut", "null"},
        "clocks": {"ClocksOut", "null"},
        "pelvis_rotation": {"PelvisRotationOut", "null"},
        "freezing": {"FreezingOut", "null"},
    }
    assert {k: _types(metrics["properties"][k]) for k in expected} == expected
    # every field has a description (units in the names and words), the later parts are not required
    assert all(p.get("description") for p in metrics["properties"].values())
    assert not set(LATER_PARTS) & set(metrics["required"])
    assert _types(_property(schemas, "SidedSummaryOut", "left")) == {"SummaryOut"}
    assert _types(_property(schemas, "SummaryOut", "mean")) == {"number", "null"}
    assert _types(_property(schemas, "SummaryOut", "n")) == {"integer"}
    assert _types(_property(schemas, "SideConsistencyOut", "swapped")) == {"boolean"}
    assert set(_property(schemas, "ClocksOut", "verdict")["enum"]) >= {"separate", "shared", "not_checked"}
    assert _types(_property(schemas, "BodySizeOut", "height_m")) == {"number", "null"}

    report_ref = spec["paths"]["/api/v1/patients/{patient_id}/report"]["get"]["responses"]["200"]
    assert _types(report_ref["content"]["application/json"]["schema"]) == {"ReportOut"}
    assert _types(_property(schemas, "ReportOut", "tables")) == {"ReportTablesOut"}
    assert _types(_property(schemas, "ReportOut", "trends")) == {"TrendsOut"}
    assert _types(_property(schemas, "ReportTablesOut", "visits")) == {"ReportTableOut"}
    cells = _property(schemas, "ReportRowOut", "cells")
    assert (cells["type"], cells["items"]["type"]) == ("array", "string")


def test_a_served_result_validates_and_carries_the_stored_metrics(
    api: TestClient, walk_csv: bytes, run_jobs: Callable[[], int], db_session: Session
) -> None:
    analysis_id, _ = _analysed(api, walk_csv, run_jobs)
    served = api.get(f"/api/v1/analyses/{analysis_id}/result").json()
    model = AnalysisResult.model_validate(served)
    row = db_session.get(Analysis, uuid.UUID(analysis_id))
    assert row is not None
    assert served["metrics"] == row.metrics  # the stored document, key for key
    assert served["analysis"]["parameters"] == row.parameters
    assert set(LATER_PARTS) - {"freezing"} <= set(served["metrics"])
    assert model.metrics.n_steps == len(model.steps)
    assert model.coverage.n_included == row.metrics["n_steps_included"]


def test_an_older_stored_analysis_without_the_later_fields_still_serves(
    api: TestClient, walk_csv: bytes, run_jobs: Callable[[], int], db_session: Session
) -> None:
    analysis_id, _ = _analysed(api, walk_csv, run_jobs)
    row = db_session.get(Analysis, uuid.UUID(analysis_id))
    assert row is not None
    older = {k: v for k, v in row.metrics.items() if k not in LATER_PARTS}
    row.metrics = older
    db_session.execute(update(Step).where(Step.analysis_id == row.id).values(stride_m=None))
    db_session.flush()
    db_session.expire_all()

    response = api.get(f"/api/v1/analyses/{analysis_id}/result")
    assert response.status_code == 200, response.text
    served = response.json()
    model = AnalysisResult.model_validate(served)
    assert served["metrics"] == older  # nothing added, nothing lost
    assert served["freezing"] is None
    assert all(s["stride_m"] is None for s in served["steps"])
    assert model.metrics.side_consistency is None
    assert not model.metrics.sides_swapped()
    assert model.coverage.n_steps == older["n_steps"]
    assert model.coverage.n_included == older["n_steps_included"]


def test_the_served_report_validates_and_keeps_the_row_flags_where_they_belong(
    api: TestClient, walk_csv: bytes, run_jobs: Callable[[], int]
) -> None:
    _, visit_id = _analysed(api, walk_csv, run_jobs)
    patient_id = api.get(f"/api/v1/visits/{visit_id}").json()["patient_id"]
    served = api.get(f"/api/v1/patients/{patient_id}/report").json()
    report = ReportOut.model_validate(served)
    assert [str(v.id) for v in report.visits] == [visit_id]
    (row,) = served["tables"]["visits"]["rows"]
    assert set(row) == {"analysis_id", "unreliable", "cells"}
    assert len(row["cells"]) == len(served["tables"]["visits"]["columns"])
    for table in ("quality", "freezing"):
        assert all(set(r) == {"analysis_id", "cells"} for r in served["tables"][table]["rows"])
