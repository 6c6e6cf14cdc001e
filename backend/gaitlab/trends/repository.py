"""The one query behind trends: every finished analysis of a patient's visits, with the metric values only."""

from __future__ import annotations

import uuid
from collections.abc import Sequence
from datetime import datetime
from typing import Any, NamedTuple

from sqlalchemy import ColumnElement, literal, select, text, type_coerce
from sqlalchemy.dialects.postgresql import JSONB
from sqlalchemy.orm import InstrumentedAttribute, Session

from gaitlab.models import Analysis, Recording, Visit


class TrendRow(NamedTuple):
    visit_id: uuid.UUID
    visit_at: datetime
    condition: str | None
    test: str
    analysis_id: uuid.UUID
    sensors: int
    thigh: str | None
    method: str
    values: tuple[float | None, ...]
    """The ``metrics`` asked for, in order (read from the summary document by PostgreSQL)."""
    sds: tuple[float | None, ...]
    """Their standard deviation over the steps (metrics document), ``None`` where the metric has none."""
    ns: tuple[int | None, ...]
    """How many steps each value summarises (metrics document)."""
    quality: Quality
    """What the analysis' means rest on (one per row, whatever the metrics asked for)."""
    algorithm_version: str
    """The estimator release the analysis ran with (``Analysis.algorithm_version``)."""
    body: dict[str, Any] | None
    """The body size it was run with (``Analysis.parameters["body"]``: height and segment lengths, m);
    None for an analysis that did not record it (the worker then assumed the default height: compare through
    :func:`gaitlab.analyses.runner.body_size_of`, never as documents)."""


class Quality(NamedTuple):
    """The steps behind an analysis' means and its data-quality warnings (metrics document, ``warnings``)."""

    n_steps: int | None
    """Every step found (every heel strike)."""
    n_steps_included: int | None
    """The steps that entered the means."""
    n_steps_by_flag: dict[str, int] | None
    excluded_flags: list[str] | None
    sides_swapped: bool | None
    """:func:`gaitcore.metrics.side_consistency` found the sides exchanging their lengths (None: not checked)."""
    warnings: list[str] | None
    step_mean_m: float | None
    step_sd_m: float | None
    step_n: int | None
    freezing_pct: float | None
    """``metrics.freezing.percent_time_frozen`` (None: the analysis ran without the detector)."""
    freezing_episodes: int | None
    freezing_total_s: float | None
    freezing_model: str | None
    recording_duration_s: float | None
    """The recording's length, s: what the share of time frozen is a share of."""


class Spread(NamedTuple):
    """Where a trend metric's SD and n are in ``Analysis.metrics`` (``SessionMetrics.as_dict()``)."""

    key: str
    """The metric in the document."""
    side: str | None
    """Which summary of a sided metric (``"both"``); ``None``: a scalar, without SD (n: the included steps)."""


def _spread_columns(
    doc: ColumnElement[Any], spread: Spread | None
) -> tuple[ColumnElement[float | None], ColumnElement[int | None]]:
    if spread is None:
        return literal(None), literal(None)
    if spread.side is None:
        return literal(None), doc["n_steps_included"].as_integer()
    part = doc[spread.key][spread.side]
    return part["sd"].as_float(), part["n"].as_integer()


def _detoasted(column: InstrumentedAttribute[Any], name: str) -> ColumnElement[Any]:
    """``column || '{}'``: the document decompressed once into a plain value.

    PostgreSQL decompresses a stored jsonb value again for every ``->`` applied to the column; the 24
    extractions per row below then cost more than the rest of the query. Read through a materialised CTE
    of this expression, each document is decompressed once per row (about half the query's time).
    """
    return type_coerce(column.op("||")(text("'{}'::jsonb")), JSONB).label(name)


def done_analyses(
    session: Session,
    clinic_id: uuid.UUID,
    patient_id: uuid.UUID,
    metrics: Sequence[str],
    spreads: Sequence[Spread | None] | None = None,
) -> list[TrendRow]:
    """Every finished analysis of the patient's visits, in visit order, older analyses of a visit first.

    ``spreads`` (one per metric) says where each metric's SD and n are; they are read in the same query.
    """
    k = len(metrics)
    rows_cte = (
        select(
            Visit.id.label("visit_id"),
            Visit.visit_at,
            Visit.condition,
            Visit.test,
            Analysis.id.label("analysis_id"),
            Analysis.created_at,
            Analysis.sensors,
            Analysis.thigh,
            Analysis.method,
            Analysis.warnings,
            Analysis.algorithm_version,
            Analysis.parameters["body"].label("body"),
            Recording.duration_s.label("recording_duration_s"),
            _detoasted(Analysis.summary, "summary"),
            _detoasted(Analysis.metrics, "metrics"),
        )
        .join(Recording, Recording.visit_id == Visit.id)
        .join(Analysis, Analysis.recording_id == Recording.id)
        .where(Visit.patient_id == patient_id, Visit.clinic_id == clinic_id, Analysis.status == "done")
        .cte("done_analysis")
        .prefix_with("MATERIALIZED")
    )
    c = rows_cte.c
    values = [c.summary[name].as_float() for name in metrics]
    spread_columns = [_spread_columns(c.metrics, s) for s in (spreads or [None] * k)]
    step = c.metrics["step_length_m"]["both"]
    fog = c.metrics["freezing"]
    quality = [
        c.metrics["n_steps"].as_integer(),
        c.metrics["n_steps_included"].as_integer(),
        c.metrics["n_steps_by_flag"],
        c.metrics["excluded_flags"],
        c.metrics["side_consistency"]["swapped"].as_boolean(),
        c.warnings,
        step["mean"].as_float(),
        step["sd"].as_float(),
        step["n"].as_integer(),
        fog["percent_time_frozen"].as_float(),
        fog["n_episodes"].as_integer(),
        fog["total_duration_s"].as_float(),
        fog["model_version"].as_string(),
        c.recording_duration_s,
    ]
    rows = session.execute(
        select(
            c.visit_id,
            c.visit_at,
            c.condition,
            c.test,
            c.analysis_id,
            c.sensors,
            c.thigh,
            c.method,
            *values,
            *(sd for sd, _ in spread_columns),
            *(n for _, n in spread_columns),
            *quality,
            c.algorithm_version,
            c.body,
        ).order_by(c.visit_at, c.visit_id, c.created_at)
    ).all()
    return [
        TrendRow(
            r[0],
            r[1],
            r[2],
            r[3],
            r[4],
            r[5],
            r[6],
            r[7],
            tuple(r[8 : 8 + k]),
            tuple(r[8 + k : 8 + 2 * k]),
            tuple(r[8 + 2 * k : 8 + 3 * k]),
            Quality(*r[8 + 3 * k : -2]),
            r[-2],
            r[-1],
        )
        for r in rows
    ]
