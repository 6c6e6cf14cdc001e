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
    """A visit with at least one finished analysis, listed once (the points refer to it by ``visit_id``)."""

    visit_id: uuid.UUID
    visit_at: datetime = Field(description="When the visit took place")
    condition: str | None = Field(description="Condition of the visit", examples=["medication ON"])
    test: str = Field(description="Walking test", examples=["straight_walk"])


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
    change: float | None = Field(
        description="Change from the previous point of the same series", examples=[0.041]
    )
    mcid_level: str | None = Field(
        description="Largest MCID the change reaches (null: none reached — not clinically meaningful)",
        examples=["meaningful"],
    )


class TrendSeries(BaseModel):
    key: str = Field(description="Label of the configuration", examples=["4 sensors · best"])
    config: SeriesConfig
    points: list[TrendPoint] = Field(description="One point per visit, in time order")


class MetricTrend(BaseModel):
    metric: str = Field(description="Metric name", examples=["step_length_m"])
    label: str = Field(description="Display name", examples=["Step length"])
    unit: str = Field(description="Unit", examples=["m"])
    mcid: list[Mcid] = Field(description="Published MCIDs for Parkinson's disease (empty: none used)")
    series: list[TrendSeries] = Field(description="One series per configuration, never mixed")


class TrendsOut(BaseModel):
    patient_id: uuid.UUID
    visits: list[TrendVisit] = Field(description="The visits the points refer to, in time order")
    metrics: list[MetricTrend]

    def visit_index(self) -> dict[uuid.UUID, TrendVisit]:
        """``visits`` by id."""
        return {v.visit_id: v for v in self.visits}
