"""Trend logic: newest analysis per (visit, configuration); change between visits against the MCID."""

from __future__ import annotations

import uuid
from collections.abc import Sequence
from math import isfinite
from typing import Any

import orjson
from sqlalchemy.orm import Session

from gaitlab.analyses.service import SUMMARY_METRICS
from gaitlab.auth.service import CurrentUser
from gaitlab.errors import ApiError
from gaitlab.patients.service import get_patient
from gaitlab.trends import repository
from gaitlab.trends.schemas import Mcid, TrendsOut

_PD_STEP = "published MCID of step length in Parkinson's disease: 3.6 cm"
_PD_SPEED = "published MCIDs of gait speed in Parkinson's disease: 0.06 m/s (small), 0.14 m/s (moderate)"

TREND_METRICS: dict[str, tuple[str, str, list[Mcid]]] = {
    "step_length_m": ("Step length", "m", [Mcid(label="meaningful", value=0.036, source=_PD_STEP)]),
    "gait_speed_mps": (
        "Gait speed",
        "m/s",
        [
            Mcid(label="small", value=0.06, source=_PD_SPEED),
            Mcid(label="moderate", value=0.14, source=_PD_SPEED),
        ],
    ),
    "stride_length_m": ("Stride length", "m", []),
    "cadence_spm": ("Cadence", "steps/min", []),
    "step_time_s": ("Step time", "s", []),
    "double_support_pct": ("Double support", "% of cycle", []),
    "step_length_asymmetry_pct": ("Step length asymmetry", "%", []),
    "gait_asymmetry_pct": ("Gait asymmetry", "%", []),
}


def _spread(name: str) -> repository.Spread:
    """Where the SD and n of a trend metric are in the metrics document (see ``SUMMARY_METRICS``)."""
    key, side = SUMMARY_METRICS[name]
    return repository.Spread(key, side)


SPREADS: dict[str, repository.Spread] = {name: _spread(name) for name in TREND_METRICS}
"""Step length, stride length, step time and double support have an SD over the steps; the scalar metrics
(gait speed, cadence, asymmetries) have only n, the included steps they are computed from."""


def series_key(sensors: int, thigh: str | None, method: str) -> str:
    return f"{sensors} sensors{f' ({thigh} thigh)' if thigh else ''} · {method}"


def _level(change: float | None, mcids: Sequence[Mcid]) -> str | None:
    if change is None:
        return None
    reached = [m for m in mcids if abs(change) >= m.value - 1e-12]
    return max(reached, key=lambda m: m.value).label if reached else None


def trend_json(
    session: Session, user: CurrentUser, patient_id: uuid.UUID, metrics: Sequence[str] | None = None
) -> bytes:
    """The trends as JSON shaped like :class:`TrendsOut`, built from the rows as plain lists and dicts and encoded by orjson.

    Each point carries the value's SD over the steps and n (read in the same query as the values, never
    one query per point). The visits are listed once (``visits``) and the points refer to them by id, which
    keeps a patient with 500 visits × 2 configurations × 8 metrics (8000 points) compact (≈ 1.5 MB).
    """
    patient = get_patient(session, user, patient_id)
    wanted = list(metrics) if metrics else list(TREND_METRICS)
    unknown = [m for m in wanted if m not in TREND_METRICS]
    if unknown:
        raise ApiError(
            422,
            "validation_error",
            f"query.metric: unknown metric(s) {unknown}; expected some of {list(TREND_METRICS)}",
        )
    # Newest analysis per (configuration, visit); rows come in visit order, older analyses first.
    latest: dict[tuple[int, str | None, str], dict[uuid.UUID, repository.TrendRow]] = {}
    order: dict[uuid.UUID, int] = {}
    spreads = [SPREADS[name] for name in wanted]
    for row in repository.done_analyses(session, user.clinic_id, patient.id, wanted, spreads):
        latest.setdefault((row.sensors, row.thigh, row.method), {})[row.visit_id] = row
        order.setdefault(row.visit_id, len(order))
    configs = sorted(latest, key=lambda c: (-c[0], c[1] or "", c[2]))
    # Plain lists and dicts encoded in one orjson call (its floats: the shortest round-trip repr, as json's).
    visits: dict[uuid.UUID, dict[str, Any]] = {}
    ids: dict[tuple[int, str | None, str], list[tuple[str, str, repository.TrendRow]]] = {}
    for cfg in configs:
        rows = []
        for row in latest[cfg].values():
            visit_id = str(row.visit_id)
            if row.visit_id not in visits:
                visits[row.visit_id] = {
                    "visit_id": visit_id,
                    "visit_at": row.visit_at,
                    "condition": row.condition,
                    "test": row.test,
                }
            rows.append((visit_id, str(row.analysis_id), row))
        ids[cfg] = rows
    out_metrics = []
    for column, name in enumerate(wanted):
        label, unit, mcids = TREND_METRICS[name]
        series = []
        for cfg in configs:
            points = []
            previous: float | None = None
            for visit_id, analysis_id, row in ids[cfg]:
                value = row.values[column]
                if value is not None and not isfinite(value):
                    value = None
                sd = row.sds[column]
                change: float | None = None
                if value is not None:
                    if previous is not None:
                        change = value - previous
                    previous = value
                points.append(
                    {
                        "visit_id": visit_id,
                        "analysis_id": analysis_id,
                        "value": value,
                        "sd": sd if sd is not None and isfinite(sd) else None,
                        "n": row.ns[column],
                        "change": change if change is not None and isfinite(change) else None,
                        "mcid_level": _level(change, mcids) if mcids else None,
                    }
                )
            series.append(
                {
                    "key": series_key(*cfg),
                    "config": {"sensors": cfg[0], "thigh": cfg[1], "method": cfg[2]},
                    "points": points,
                }
            )
        out_metrics.append(
            {
                "metric": name,
                "label": label,
                "unit": unit,
                "mcid": [m.model_dump() for m in mcids],
                "series": series,
            }
        )
    # Every series is in visit order, so the union of their visits is too (rows come sorted by visit).
    ordered = sorted(visits, key=lambda v: order[v])
    return orjson.dumps(
        {"patient_id": str(patient.id), "visits": [visits[v] for v in ordered], "metrics": out_metrics}
    )


def patient_trends(
    session: Session, user: CurrentUser, patient_id: uuid.UUID, metrics: Sequence[str] | None = None
) -> TrendsOut:
    """The trends as models (the report's charts use them)."""
    return TrendsOut.model_validate_json(trend_json(session, user, patient_id, metrics))
