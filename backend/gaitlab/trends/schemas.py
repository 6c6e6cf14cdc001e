"""Response bodies of the trend endpoint."""

from __future__ import annotations

import uuid
from datetime import datetime

from pydantic import BaseModel, Field


class Mcid(BaseModel):
    label: str = Field(description="Size of the change", examples=["small"])
    value: float = Field(
        description="Minimal clinically important difference, in the metric's unit", examples=[0.06]
    )
    source: str = Field(
        description="Where the figure comes from", examples=["published MCID of gait speed in PD"]
    )


class SeriesConfig(BaseModel):
    sensors: int = Field(description="Sensor configuration", examples=[4])
    thigh: str | None = Field(description="3-sensor thigh", examples=[None])
    method: str = Field(description="Estimator", examples=["best"])


class TrendVisit(BaseModel):
    """A visit with an analysis in the trends, listed once (the points refer to it by ``visit_id``)."""

    visit_id: uuid.UUID
    visit_at: datetime = Field(description="When the visit took place")
    condition: str | None = Field(description="Condition of the visit", examples=["medication ON"])
    test: str = Field(description="Walking test", examples=["straight_walk"])
    test_label: str = Field(description="The walking test in words", examples=["straight walk"])


class Exclusion(BaseModel):
    flag: str = Field(description="Step flag that kept steps out of the means", examples=["turning"])
    label: str = Field(description="The reason in words", examples=["turning"])
    count: int = Field(description="Steps carrying it (a step may carry several)", examples=[71])


class TrendFreezing(BaseModel):
    """Freezing of gait in one visit's recording (``metrics.freezing``, docs/metrics.md) and what it rests on."""

    percent_time_frozen: float = Field(
        description="Share of the recording inside an episode, %", examples=[8.5]
    )
    n_episodes: int = Field(description="Number of episodes", examples=[3])
    total_duration_s: float | None = Field(description="Time inside episodes, s", examples=[8.7])
    analysed_duration_s: float | None = Field(
        description="The recording's length the share is taken of, s (null: not known)", examples=[102.4]
    )
    model_version: str | None = Field(description="The detector's model", examples=["fog-hgb2-083cdc75"])


class TrendAnalysis(BaseModel):
    """What one visit's values rest on: the steps used and found, why the others were left out, warnings."""

    analysis_id: uuid.UUID
    visit_id: uuid.UUID
    config: SeriesConfig
    config_label: str = Field(examples=["4 sensors (shanks and thighs), default method"])
    n_steps_found: int | None = Field(description="Every step found in the recording", examples=[116])
    n_steps_used: int | None = Field(description="The steps the means rest on", examples=[35])
    exclusions: list[Exclusion] = Field(description="Why steps were left out, most frequent first")
    warnings: list[str] = Field(
        description="The session's data-quality warnings (assumed sample rate, identical columns, clipping, "
        "a duplicated-looking sensor, a left/right swap, …)"
    )
    sides_swapped: bool | None = Field(
        description="Left and right exchange their step lengths inside the recording (null: not checked, an "
        "older analysis); its left/right values and asymmetry are then left out"
    )
    reliable: bool = Field(
        description="At least the clinic's minimum of steps (``settings.min_steps_for_mean``) in the means"
    )
    share_used: float | None = Field(
        default=None, description="n_steps_used / n_steps_found (null: not known)", examples=[0.30]
    )
    split_unknown: bool = Field(
        default=False,
        description="The shank sensors had no common clock (steps flagged ``unsynchronised``): each foot's "
        "strides are known, the left/right step split, its asymmetry and double support are not: their "
        "points (step length left and right, step length asymmetry, double support) are null, also for an "
        "analysis stored before the split was known that still carries values for them",
    )
    partial: bool = Field(
        default=False,
        description="The means rest on fewer than half of the steps found (gaitcore.metrics.MEANS_MIN_SHARE): "
        "they describe the steps left in (steady straight walking), not the whole session",
    )
    freezing: TrendFreezing | None = Field(
        default=None,
        description="Freezing of gait found in the recording (null: the analysis ran without the detector)",
    )
    length_version: str = Field(
        description="The step-length estimation it ran with: ``algorithm_version`` without its "
        'freezing-of-gait model id ("+fog-…"), the part that decides whether two visits were analysed alike',
        examples=["gaitcore-0.3.3"],
    )
    older_version: bool = Field(
        description="Analysed with another step-length estimation than the running one "
        "(``TrendsOut.current_length_version``) and not a newer one: its changes to visits analysed with "
        "the running version carry the real-walking error until the visit is re-analysed "
        "(POST /patients/{patient_id}/reanalyze)"
    )


Z_95 = 1.96
"""Standard uncertainties times this give the 95 % margins the page, the report and the API print."""


class TrendPoint(BaseModel):
    visit_id: uuid.UUID = Field(description="The visit (its date, condition and test are in ``visits``)")
    analysis_id: uuid.UUID = Field(description="The analysis the value comes from (newest of the visit)")
    value: float | None = Field(description="The metric", examples=[0.58])
    sd: float | None = Field(
        description="Standard deviation of the metric over the included steps of the session (step length, "
        "stride length, step time, double support); null for metrics without one (gait speed, cadence, "
        "asymmetries) or with fewer than 2 steps",
        examples=[0.045],
    )
    n: int | None = Field(
        description="How many steps the value summarises (the included steps of the session)",
        examples=[42],
    )
    uncertainty: float | None = Field(
        description="Standard uncertainty of the visit's value (± prints 1.96 × this): its standard error "
        "over the steps (SD/√n; gait speed: the step length's, relatively) combined with the configuration's "
        "error on real walking (length-based metrics: the largest systematic error of its session-level "
        "lengths on the recordings with a reference, docs/metrics.md), taken as a 95 % bound: with e that "
        "error relative to the reference, 1.96 × this = √((1.96·SE)² + (e/(1 − e) × value)²) — the lengths "
        "came out too short on every such recording, and a value short by e is value/(1 − e) in truth. The "
        "± is symmetric all the same. Null where neither is known",
        examples=[0.009],
    )
    reliable: bool = Field(description="The value rests on at least the clinic's minimum of steps")
    change: float | None = Field(
        description="Change from the previous reliable point of the same series (same configuration, "
        "condition and test); null for the first one and for unreliable points",
        examples=[0.041],
    )
    compared_with: uuid.UUID | None = Field(description="The visit the change is measured from")
    change_margin: float | None = Field(
        description="95 % margin of the change: 1.96 × the two visits' standard errors combined with the "
        "configuration's per-step error on our simulator (length-based metrics), not with its real-walking "
        "error — the systematic error of one configuration on one person's gait is assumed to repeat between "
        "visits and cancel in the change. That is an assumption, not verified on repeated visits with a "
        "reference; a different sensor placement or a changed gait breaks it. Where the two analyses ran "
        "with another length estimation (algorithm_version without its freezing-of-gait model id, "
        '"+fog-…") or another body size (height, segment lengths) it cannot cancel, and the margin adds '
        "both visits' real-walking error to that (never narrower than between visits analysed alike); "
        "re-analysing the older visits (POST /patients/{patient_id}/reanalyze) makes them alike again. A "
        "smaller change may be measurement noise",
        examples=[0.025],
    )
    mcid_level: str | None = Field(
        description="Largest MCID the change reaches (null: none reached — not clinically meaningful)",
        examples=["meaningful"],
    )
    real_change: bool | None = Field(
        description="The change reaches the MCID and exceeds its margin: a real change (null: no change or "
        "no MCID for this metric)"
    )

    def margin_95(self) -> float | None:
        """± this around ``value`` is its 95 % margin; None without a value or an uncertainty."""
        if self.value is None or self.uncertainty is None:
            return None
        return Z_95 * self.uncertainty


class TrendSeries(BaseModel):
    key: str = Field(
        description="Configuration, condition and test of the series",
        examples=["4 sensors · best · medication ON · straight_walk"],
    )
    label: str = Field(description="The series in words", examples=["medication ON · straight walk"])
    config: SeriesConfig
    condition: str | None = Field(description="Condition of its visits", examples=["medication ON"])
    test: str = Field(description="Walking test of its visits", examples=["straight_walk"])
    points: list[TrendPoint] = Field(description="One point per visit, in time order")


class MetricTrend(BaseModel):
    metric: str = Field(description="Metric name", examples=["step_length_m"])
    label: str = Field(description="Display name", examples=["Step length"])
    unit: str = Field(description="Unit", examples=["m"])
    mcid: list[Mcid] = Field(description="Published MCIDs for Parkinson's disease (empty: none used)")
    series: list[TrendSeries] = Field(
        description="One series per configuration, condition and test: visits are compared like with like"
    )


class TrendsShown(BaseModel):
    trend_sensors: int | None = Field(
        description="Configuration shown (null: the most sensors of each visit)"
    )
    trend_method: str = Field(description="Method shown", examples=["best"])
    min_steps_for_mean: int = Field(
        description="Fewer steps in the means: the visit is unreliable", examples=[20]
    )
    label: str = Field(examples=["the most sensors of each visit, default method"])


class TrendsOut(BaseModel):
    patient_id: uuid.UUID
    shown: TrendsShown = Field(
        description="The clinic's choice of analyses (settings); others are not in here"
    )
    visits: list[TrendVisit] = Field(description="The visits the points refer to, in time order")
    analyses: list[TrendAnalysis] = Field(description="The analyses the points come from, one per visit")
    current_length_version: str = Field(
        description="The step-length estimation new analyses run with (gaitcore's ``ALGORITHM_VERSION``)",
        examples=["gaitcore-0.3.3"],
    )
    visits_on_older_version: int = Field(
        description="How many of ``analyses`` (one per visit) have ``older_version``: after a software "
        "upgrade, the visits to re-analyse before a change across the upgrade can be called real",
        examples=[0],
    )
    metrics: list[MetricTrend]

    def visit_index(self) -> dict[uuid.UUID, TrendVisit]:
        """``visits`` by id."""
        return {v.visit_id: v for v in self.visits}

    def analysis_index(self) -> dict[uuid.UUID, TrendAnalysis]:
        """``analyses`` by id."""
        return {a.analysis_id: a for a in self.analyses}
