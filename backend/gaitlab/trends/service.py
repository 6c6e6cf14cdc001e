"""Trend logic: one analysis per visit (the clinic's chosen configuration and method), visits compared like
with like (same configuration, condition and test), a change judged against the MCID *and* its uncertainty.

Definitions (``docs/metrics.md``, "Trends and reports"):

* **Unreliable** — a visit whose means rest on fewer steps than the clinic's ``min_steps_for_mean``: shown
  apart, neither given a change nor used as the baseline of the next one.
* **Uncertainty** of a visit's value (± prints 1.96·u) u = √(SE² + (k·|v|/1.96)²): SE the standard error
  over the visit's steps (SD/√n; gait speed: the step length's SE relative to its mean, times the speed —
  the step times are exact to a sample) and k = e_real/(1 − e_real), e_real the configuration's error on
  real walking (:data:`REAL_ERROR_PCT`, length-based metrics only), the largest bias seen and so taken as a
  95 % bound, not one standard deviation: ± = √((1.96·SE)² + (k·v)²). e_real is relative to the reference
  and the bias runs short (every real recording's lengths came out too short): a value v short by e_real
  is v/(1 − e_real) in truth, so the ± needs e_real/(1 − e_real) of v to reach it. The ± is symmetric.
* **A real change** — between two reliable visits of the same series, |change| reaches the MCID and exceeds
  its 95 % margin 1.96·√(SE₁² + SE₂² + (e_sim·v₁)² + (e_sim·v₂)²), e_sim the configuration's per-step error
  on our simulator (:data:`SIM_ERROR_PCT`): the systematic real-walking error of one configuration on one
  person's gait is *assumed* to repeat between visits and cancel in a change (not verified on repeated
  visits with a reference; a different sensor placement or a different gait breaks it). Where the two
  visits were analysed differently — another length estimation (``algorithm_version`` without its FoG
  model id, :func:`length_version`) or another body size (height, segment lengths, as the worker reads
  them: :func:`gaitlab.analyses.runner.body_size_of`) — it cannot cancel, and the margin adds e_real's
  term to both: 1.96·√(SE₁² + SE₂² + (e_sim·v₁)² + (e_sim·v₂)² + (k·v₁/1.96)² + (k·v₂/1.96)²), never
  narrower than the margin between visits analysed alike.
* **On an older version** — a visit whose analysis ran with another length estimation than the running
  one (:func:`older_length_version`): after a software upgrade every earlier visit is one, and no change
  across the upgrade can be called real until they are re-analysed. The trends count them
  (``visits_on_older_version``) from the rows already read, so the patient page can offer the re-analysis.
"""

from __future__ import annotations

import re
import uuid
from collections.abc import Sequence
from math import isfinite, sqrt
from typing import Any, NamedTuple

import orjson
from sqlalchemy.orm import Session

import gaitcore
from gaitcore.metrics import means_coverage
from gaitlab.analyses.runner import body_size_of
from gaitlab.analyses.summary import SUMMARY_METRICS
from gaitlab.auth.service import CurrentUser
from gaitlab.errors import ApiError
from gaitlab.importers.findings import clinician_findings
from gaitlab.patients.service import get_patient
from gaitlab.settings.schemas import TrendSettings
from gaitlab.settings.service import trend_settings
from gaitlab.trends import repository
from gaitlab.trends.labels import (
    condition_label,
    config_label,
    flag_label,
    method_label,
    summarise_warnings,
    test_label,
)
from gaitlab.trends.schemas import Z_95, Mcid, TrendsOut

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
    "step_length_left_m": ("Step length, left", "m", []),
    "step_length_right_m": ("Step length, right", "m", []),
    "step_length_asymmetry_pct": ("Step length asymmetry", "%", []),
    "gait_asymmetry_pct": ("Gait asymmetry", "%", []),
    "percent_time_frozen": ("Time frozen (freezing of gait)", "% of the recording", []),
}

SIM_ERROR_PCT: dict[tuple[str, int], float] = {
    ("best", 4): 1.0,
    ("best", 3): 2.4,
    ("best", 2): 3.0,
    ("paper", 4): 54.9,
    ("paper", 3): 43.8,
    ("paper", 2): 47.7,
    ("complementary", 4): 2.2,
    ("complementary", 3): 3.1,
    ("complementary", 2): 4.1,
    ("gyro", 4): 26.4,
    ("gyro", 3): 20.1,
    ("gyro", 2): 29.5,
}
"""The configuration's step-length error on our simulator: its mean absolute error in % of the true step on
the simulated standard suite (``bench/accuracy.py --methods best,paper,complementary,gyro``, 2026-12-24 at
``5e12b66``; ``docs/metrics.md``, "Trends and reports"). The best case — the simulator's gait and mountings
are the ones the method was built on. It is a per-step error, not divided by √n, so in a change's margin
(next to the two SEs, which already carry the random error of the steps) it is a cautious allowance for
what does not cancel between two visits measured the same way; it measures nothing about how the sensors
were placed at either visit."""

REAL_ERROR_PCT: dict[tuple[str, int], float] = {
    ("best", 4): 8.4,
    ("best", 3): 11.4,
    ("best", 2): 18.6,
    ("paper", 4): 78.4,
    ("paper", 3): 82.4,
    ("paper", 2): 83.3,
    ("complementary", 4): 25.3,
    ("complementary", 3): 9.9,
    ("complementary", 2): 26.2,
    ("gyro", 4): 47.1,
    ("gyro", 3): 48.7,
    ("gyro", 2): 72.6,
}
"""The configuration's error on real walking: the largest |bias| in % of a session-level length quantity (the
session's mean step length, each foot's mean stride, each side's mean step where the split is known; bias of
the mean over the matched pairs, quantities of at least 3 pairs) over the recordings of the real-recording
bench — the TRIPOD treadmill (Physilog, 2 sensors, strides against the walkway) and six IMU sets synthesised
from the Neura Vicon walk S03 (4 / 3 / 2 sensors) — from ``bench/real.py --methods best paper complementary
gyro --json`` through ``bench/known_error.py``, 2026-12-24 at ``5e12b66`` (where each figure comes from:
``docs/metrics.md``). A worst case, so it is taken as a 95 % bound: a session's lengths on real walking were off
by up to this much of the reference, systematically, whatever its number of steps, and short on every
recording; applied to the measured value it becomes :func:`known_error_fraction` (e/(1 − e)) of it, and
± (1.96·u) prints √((1.96·SE)² + (that × value)²), symmetric all the same."""


def real_error_pct(method: str, sensors: int) -> float | None:
    """The configuration's real-walking error (%), or — for a method the real-recording bench has not run —
    a floor: the larger of its simulator figure and ``best``'s real-walking figure for that sensor count.
    None for a method with neither figure."""
    real = REAL_ERROR_PCT.get((method, sensors))
    if real is not None:
        return real
    sim = SIM_ERROR_PCT.get((method, sensors))
    return None if sim is None else max(sim, REAL_ERROR_PCT.get(("best", sensors), 0.0))


def known_error_fraction(pct: float) -> float:
    """The real-walking error as a fraction of the *measured* value: e/(1 − e), e = ``pct``/100 relative to
    the reference. A value short by e is v/(1 − e) in truth, v·e/(1 − e) above it (a value long by e is
    v·e/(1 + e) below it, less). Infinite for e ≥ 1: such an error bounds nothing."""
    e = pct / 100.0
    return e / (1.0 - e) if e < 1.0 else float("inf")


LENGTH_BASED = frozenset(
    {"step_length_m", "stride_length_m", "step_length_left_m", "step_length_right_m", "gait_speed_mps"}
)


def _spread(name: str) -> repository.Spread:
    """Where the SD and n of a trend metric are in the metrics document (see ``SUMMARY_METRICS``)."""
    key, side = SUMMARY_METRICS[name]
    return repository.Spread(key, side)


SPLIT_METRICS = frozenset(
    {"step_length_left_m", "step_length_right_m", "step_length_asymmetry_pct", "double_support_pct"}
)
"""Trend metrics that need the left/right step split: null for a visit whose shank sensors had no common
clock (``TrendAnalysis.split_unknown``). An analysis stored before the pipeline knew this still carries
split-based values in its summary (docs/metrics.md, "Sensors without a common clock"); they are not shown."""

NO_SPREAD = frozenset({"percent_time_frozen"})
"""Trend metrics without an SD or n over the steps: the time frozen is a share of the recording's samples
(``metrics.freezing``, summary ``percent_time_frozen``), not a mean of steps."""

SPREADS: dict[str, repository.Spread | None] = {
    name: None if name in NO_SPREAD else _spread(name) for name in TREND_METRICS
}
"""Step length, stride length, step time and double support have an SD over the steps; the scalar metrics
(gait speed, cadence, asymmetries) have only n, the included steps they are computed from."""

Config = tuple[int, str | None, str]


def series_key(sensors: int, thigh: str | None, method: str) -> str:
    return f"{sensors} sensors{f' ({thigh} thigh)' if thigh else ''} · {method}"


def shown_label(settings: TrendSettings) -> str:
    which = (
        "the most sensors of each visit"
        if settings.trend_sensors is None
        else f"{settings.trend_sensors} sensors"
    )
    return f"{which}, {method_label(settings.trend_method)}"


def _level(change: float | None, mcids: Sequence[Mcid]) -> str | None:
    if change is None:
        return None
    reached = [m for m in mcids if abs(change) >= m.value - 1e-12]
    return max(reached, key=lambda m: m.value).label if reached else None


def _finite(value: float | None) -> float | None:
    return value if value is not None and isfinite(value) else None


def chosen_rows(rows: Sequence[repository.TrendRow], settings: TrendSettings) -> list[repository.TrendRow]:
    """One analysis per visit: the clinic's method, its configuration (or the most sensors the visit has),
    the newest of those. Rows come in visit order, older analyses first; so does the result."""
    best: dict[uuid.UUID, repository.TrendRow] = {}
    for row in rows:
        if row.method != settings.trend_method:
            continue
        if settings.trend_sensors is not None and row.sensors != settings.trend_sensors:
            continue
        held = best.get(row.visit_id)
        if held is None or row.sensors >= held.sensors:
            best[row.visit_id] = row
    return list(best.values())


def _quality(row: repository.TrendRow, min_steps: int, current: str) -> dict[str, Any]:
    q = row.quality
    version = length_version(row.algorithm_version)
    excluded = set(q.excluded_flags or [])
    by_flag = {f: n for f, n in (q.n_steps_by_flag or {}).items() if f in excluded and n}
    used = q.n_steps_included
    coverage = (
        None if used is None or q.n_steps is None else means_coverage(used, q.n_steps, min_steps).as_dict()
    )
    return {
        "analysis_id": str(row.analysis_id),
        "visit_id": str(row.visit_id),
        "config": {"sensors": row.sensors, "thigh": row.thigh, "method": row.method},
        "config_label": config_label(row.sensors, row.thigh, row.method),
        "n_steps_found": q.n_steps,
        "n_steps_used": used,
        "exclusions": [
            {"flag": f, "label": flag_label(f), "count": n}
            for f, n in sorted(by_flag.items(), key=lambda fn: (-fn[1], fn[0]))
        ],
        "warnings": summarise_warnings(
            clinician_findings([str(w) for w in (q.warnings or [])], after_import=True)
        ),
        "sides_swapped": q.sides_swapped,
        "reliable": used is not None and used >= min_steps,
        "share_used": None if coverage is None else coverage["share"],
        "partial": False if coverage is None else coverage["partial"],
        "split_unknown": bool((q.n_steps_by_flag or {}).get("unsynchronised")),
        "freezing": None
        if q.freezing_pct is None
        else {
            "percent_time_frozen": q.freezing_pct,
            "n_episodes": q.freezing_episodes or 0,
            "total_duration_s": q.freezing_total_s,
            "analysed_duration_s": q.recording_duration_s,
            "model_version": q.freezing_model,
        },
        "length_version": version,
        "older_version": older_length_version(version, current),
    }


class Shares(NamedTuple):
    """Standard uncertainties of one visit's value, each None where nothing is known."""

    value: float | None
    """Of the value itself: SE ⊕ the real-walking error (a 95 % bound, /1.96); ± prints 1.96 × this."""
    alike: float | None
    """Its share of a change to a visit analysed alike: SE ⊕ the simulator error (the systematic part is
    assumed to cancel)."""
    differently: float | None
    """Its share of a change to a visit analysed differently: ``alike`` ⊕ the real-walking term of
    ``value`` — never below ``alike``."""


def uncertainties(
    name: str, row: repository.TrendRow, value: float, sd: float | None, n: int | None
) -> Shares:
    """The visit value's :class:`Shares` (see the module docstring)."""
    se: float | None = None
    if sd is not None and n is not None and n >= 2:
        se = sd / sqrt(n)
    elif name == "gait_speed_mps":
        q = row.quality
        if q.step_sd_m is not None and q.step_n is not None and q.step_n >= 2 and q.step_mean_m:
            se = abs(value) * (q.step_sd_m / sqrt(q.step_n)) / abs(q.step_mean_m)
    length = name in LENGTH_BASED
    real_pct = real_error_pct(row.method, row.sensors) if length else None
    sim_pct = SIM_ERROR_PCT.get((row.method, row.sensors)) if length else None
    real = None if real_pct is None else abs(value) * known_error_fraction(real_pct) / Z_95
    sim = None if sim_pct is None else abs(value) * sim_pct / 100.0

    def combined(*terms: float | None) -> float | None:
        known = [t for t in terms if t is not None]
        if not known:
            return None
        total = sqrt(sum(t**2 for t in known))
        return total if isfinite(total) else None  # an error of 100 % or more: no bound at all

    return Shares(combined(se, real), combined(se, sim), combined(se, sim, real))


def change_margin(before: Shares, after: Shares, alike: bool) -> float | None:
    """The 95 % margin of the change between two visits: 1.96·√ of their ``alike`` shares squared, or of
    their ``differently`` shares where they were not :func:`measured_alike`; None where either is unknown."""
    a, b = (before.alike, after.alike) if alike else (before.differently, after.differently)
    return None if a is None or b is None else Z_95 * sqrt(a**2 + b**2)


def length_version(algorithm_version: str) -> str:
    """The part of an ``algorithm_version`` that can change lengths: without the freezing-of-gait model id
    the pipeline appends (``"gaitcore-0.3.3+fog-hgb2-aad71a0b"`` → ``"gaitcore-0.3.3"``;
    ``gaitcore.pipeline.analyze_session``). The FoG model only flags steps ``freezing``, an informational
    flag that never keeps a step out of the means (``gaitcore.steplength.INFORMATIONAL_FLAGS``)."""
    return _FOG_PART.sub("", algorithm_version)


_FOG_PART = re.compile(r"\+fog-[^+]*")
_RELEASE = re.compile(r"^(?P<name>.*?)-(?P<release>\d+(?:\.\d+)*)$")


def current_length_version() -> str:
    """The length estimation new analyses run with: gaitcore's ``ALGORITHM_VERSION`` (read at call time)."""
    return length_version(gaitcore.ALGORITHM_VERSION)


def older_length_version(version: str, current: str) -> bool:
    """An analysis' length version (:func:`length_version`) is one to re-analyse: another than ``current``,
    and not a newer release of the same estimator (``"gaitcore-0.3.1"`` < ``"gaitcore-0.3.10"``, compared
    by number). A version that is not a release of the same estimator (another name, a development build)
    counts as older: re-analysing brings it to the running one, and until then it is not alike to it."""
    if version == current:
        return False
    a, b = _RELEASE.match(version), _RELEASE.match(current)
    if a is None or b is None or a["name"] != b["name"]:
        return True
    release = tuple(int(p) for p in a["release"].split("."))
    running = tuple(int(p) for p in b["release"].split("."))
    return release < running


def measured_alike(a: repository.TrendRow, b: repository.TrendRow) -> bool:
    """The two analyses ran with the same length estimation and the same body size, so a systematic error of
    the configuration on the person's gait can cancel in their change (see the module docstring).

    Body sizes are compared as the worker reads them (:func:`~gaitlab.analyses.runner.body_size_of`): a
    missing body and one with every size unknown are the same run. Two analyses without any known size are
    alike: both ran with the same lengths assumed from the default height, so the error of that assumption
    is the same at both visits, a part of the systematic error assumed to cancel."""
    return length_version(a.algorithm_version) == length_version(b.algorithm_version) and body_size_of(
        a.body
    ) == body_size_of(b.body)


def trend_json(
    session: Session, user: CurrentUser, patient_id: uuid.UUID, metrics: Sequence[str] | None = None
) -> bytes:
    """The trends as JSON shaped like :class:`TrendsOut`, built from the rows as plain lists and dicts and encoded by orjson.

    Each point carries the value's SD over the steps, n and its uncertainty (read in the same query as the
    values, never one query per point). The visits and their analyses are listed once and the points refer
    to them by id, which keeps a patient with 500 visits × 10 metrics compact.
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
    settings = trend_settings(session, user.clinic_id)
    spreads = [SPREADS[name] for name in wanted]
    rows = chosen_rows(
        repository.done_analyses(session, user.clinic_id, patient.id, wanted, spreads), settings
    )
    # Like with like: one series per configuration, condition and test.
    groups: dict[tuple[Config, str, str], list[repository.TrendRow]] = {}
    for row in rows:
        condition = (row.condition or "").strip()
        groups.setdefault(((row.sensors, row.thigh, row.method), condition.casefold(), row.test), []).append(
            row
        )
    keys = sorted(groups, key=lambda g: (-g[0][0], g[0][1] or "", g[0][2], g[1], g[2]))
    several_configs = len({g[0] for g in keys}) > 1
    visits = [
        {
            "visit_id": str(r.visit_id),
            "visit_at": r.visit_at,
            "condition": r.condition,
            "test": r.test,
            "test_label": test_label(r.test),
        }
        for r in rows
    ]
    current = current_length_version()
    analyses = [_quality(r, settings.min_steps_for_mean, current) for r in rows]
    reliable = {a["analysis_id"]: a["reliable"] for a in analyses}
    split_unknown = {a["analysis_id"] for a in analyses if a["split_unknown"]}
    out_metrics = []
    for column, name in enumerate(wanted):
        label, unit, mcids = TREND_METRICS[name]
        smallest = min((m.value for m in mcids), default=None)
        series = []
        for key in keys:
            (cfg, _, test) = key
            members = groups[key]
            shown_condition: str | None = (members[0].condition or "").strip() or None
            points = []
            previous: tuple[float, Shares, repository.TrendRow] | None = None
            for row in members:
                analysis_id = str(row.analysis_id)
                value = _finite(row.values[column])
                sd = _finite(row.sds[column])
                n = row.ns[column]
                if name in SPLIT_METRICS and analysis_id in split_unknown:
                    value = sd = n = None  # an older no-clock analysis' split-based summary value
                ok = reliable[analysis_id]
                shares = None if value is None else uncertainties(name, row, value, sd, n)
                u = None if shares is None else shares.value
                change = margin = None
                compared_with = None
                if value is not None and shares is not None and ok:
                    if previous is not None:
                        change = _finite(value - previous[0])
                        compared_with = str(previous[2].visit_id)
                        margin = change_margin(previous[1], shares, measured_alike(previous[2], row))
                    previous = (value, shares, row)
                level = _level(change, mcids) if mcids else None
                real = None
                if change is not None and smallest is not None:
                    real = level is not None and margin is not None and abs(change) > margin
                points.append(
                    {
                        "visit_id": str(row.visit_id),
                        "analysis_id": analysis_id,
                        "value": value,
                        "sd": sd,
                        "n": n,
                        "uncertainty": u,
                        "reliable": ok,
                        "change": change,
                        "compared_with": compared_with,
                        "change_margin": margin,
                        "mcid_level": level,
                        "real_change": real,
                    }
                )
            words = f"{condition_label(shown_condition)} · {test_label(test)}"
            series.append(
                {
                    "key": f"{series_key(*cfg)} · {shown_condition or '-'} · {test}",
                    "label": f"{words} · {config_label(*cfg)}" if several_configs else words,
                    "config": {"sensors": cfg[0], "thigh": cfg[1], "method": cfg[2]},
                    "condition": shown_condition,
                    "test": test,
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
    shown = {**settings.model_dump(), "label": shown_label(settings)}
    return orjson.dumps(
        {
            "patient_id": str(patient.id),
            "shown": shown,
            "visits": visits,
            "analyses": analyses,
            "current_length_version": current,
            "visits_on_older_version": sum(a["older_version"] for a in analyses),
            "metrics": out_metrics,
        }
    )


def patient_trends(
    session: Session, user: CurrentUser, patient_id: uuid.UUID, metrics: Sequence[str] | None = None
) -> TrendsOut:
    """The trends as models (the report's charts and tables use them)."""
    return TrendsOut.model_validate_json(trend_json(session, user, patient_id, metrics))
