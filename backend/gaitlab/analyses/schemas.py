"""Request and response bodies of the analysis endpoints."""

from __future__ import annotations

import uuid
from datetime import datetime
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from gaitlab.analyses.result_schemas import (
    AnalysisParametersOut,
    FreezingOut,
    SessionMetricsOut,
)

LegLocation = Literal["left_shank", "right_shank", "left_thigh", "right_thigh"]
PelvisLocation = Literal["pelvis", "sacrum", "lumbar"]
"""A sensor worn on the pelvis (``gaitcore.conventions.PELVIS_LOCATIONS``): one at most, for the pelvis' rotation in
the 3-/4-sensor geometry."""
MappedLocation = Literal[
    "left_shank", "right_shank", "left_thigh", "right_thigh", "pelvis", "sacrum", "lumbar"
]
"""A location the analysis takes: a leg or the pelvis (one flat literal, so a wrong one gets one message)."""
AnalysisStatus = Literal["queued", "running", "done", "failed"]


class AnalysisIn(BaseModel):
    """The confirmed sensor mapping and the configuration to analyse a recording with."""

    model_config = ConfigDict(extra="forbid")

    sensors: Literal["auto", 2, 3, 4] = Field(
        default="auto",
        description="Sensor configuration: 2 (shanks), 3 (shanks + one thigh), 4 (shanks + thighs) or 'auto' "
        "(the richest the recording supports)",
        examples=[4],
    )
    thigh: Literal["left", "right"] | None = Field(
        default=None, description="The measured thigh of the 3-sensor configuration", examples=[None]
    )
    method: str = Field(
        default="best",
        min_length=1,
        max_length=40,
        description="Tilt/bias estimator: 'best' (improved) or 'paper' (Nouriani et al.)",
        examples=["best"],
    )
    mapping: dict[str, MappedLocation | None] | None = Field(
        default=None,
        description="Sensor name in the recording → leg location, or a pelvis location ('pelvis', 'sacrum', "
        "'lumbar': all three are the pelvis; one sensor at most), whose yaw gives the pelvis' rotation in the 3- "
        "and 4-sensor step geometry when the sensors share a clock (null: ignore the sensor). Default: the "
        "proposed locations of the upload",
        examples=[
            {"device_EB942CED9472": "left_shank", "device_C81F3D2E1A07": "right_shank", "lumbar": "lumbar"}
        ],
    )
    visit_id: uuid.UUID | None = Field(
        default=None,
        description="The visit the analysis is started from (the upload wizard's). When the recording is filed "
        "with another patient's visit (the same bytes were uploaded for them before), the request is refused "
        "with 409 unless `confirm_other_patient` is true",
        examples=[None],
    )
    confirm_other_patient: bool = Field(
        default=False,
        description="True: analyse the recording for the patient it is filed with although `visit_id` is "
        "another patient's visit (an explicit choice; it is almost always a wrong file)",
        examples=[False],
    )


class ReanalysisIn(BaseModel):
    """Another configuration or method for the same recording (the mapping is kept unless given)."""

    model_config = ConfigDict(extra="forbid")

    sensors: Literal["auto", 2, 3, 4] = Field(default="auto", examples=[2])
    thigh: Literal["left", "right"] | None = Field(default=None, examples=[None])
    method: str | None = Field(
        default=None, min_length=1, max_length=40, description="Default: the same method", examples=["paper"]
    )
    mapping: dict[str, MappedLocation | None] | None = Field(
        default=None,
        description="Sensor name → leg or pelvis location, as in the analysis request (default: the same mapping)",
        examples=[None],
    )


class AnalysisOut(BaseModel):
    model_config = ConfigDict(from_attributes=True)

    id: uuid.UUID = Field(description="Analysis id", examples=["5e4d3c2b-1a09-4f8e-9d7c-6b5a4f3e2d1c"])
    recording_id: uuid.UUID = Field(description="The analysed recording")
    sensors: int = Field(description="Sensor configuration (2, 3, 4)", examples=[4])
    thigh: str | None = Field(description="Measured thigh of the 3-sensor configuration", examples=[None])
    method: str = Field(description="Estimator", examples=["best"])
    algorithm_version: str = Field(description="Version of the numerical core", examples=["gaitcore-0.1.0"])
    parameters: AnalysisParametersOut = Field(description="Location mapping, body size and trace rate used")
    status: AnalysisStatus = Field(description="queued → running → done | failed", examples=["running"])
    error: str | None = Field(description="Why it failed", examples=[None])
    progress: float = Field(description="0 … 1, for the progress bar", examples=[0.5])
    attempts: int = Field(description="Times a worker started it (> 1 after a retry)", examples=[1])
    created_at: datetime = Field(description="When it was queued")
    started_at: datetime | None = Field(description="When a worker last started it")
    finished_at: datetime | None = Field(description="When it finished")


class AnalysisList(BaseModel):
    items: list[AnalysisOut] = Field(description="Analyses of the recording, newest first")


class StepOut(BaseModel):
    index: int = Field(description="0-based index in time order", examples=[3])
    side: Literal["left", "right"] = Field(description="Striking foot", examples=["left"])
    heel_strike_s: float = Field(description="Heel-strike time from the start, s", examples=[4.21])
    length_m: float | None = Field(
        description="Heel-to-heel step length, m; null where it is not known (``unsynchronised``: the "
        "left/right split of a stride needs one clock)",
        examples=[0.612],
    )
    duration_s: float | None = Field(
        description="Step time (contralateral heel strike to this one), s; null for the first step and where "
        "it is not known (``unsynchronised``: the two heel strikes are on two clocks)",
        examples=[0.55],
    )
    stride_m: float | None = Field(
        default=None,
        description="The striking foot's measured stride (its heel-print displacement since its previous heel "
        "strike), m; null where not measured (3 and 4 sensors: the sum of two steps)",
        examples=[1.224],
    )
    flags: list[str] = Field(
        description="Why the step may be excluded from the means", examples=[["turning"]]
    )


class SegmentTraces(BaseModel):
    tilt_deg: list[float | None] = Field(description="Segment tilt θ, degrees")
    bias: dict[str, list[float | None]] = Field(
        description="Estimated biases (acc_x_mps2, acc_y_mps2, gyr_z_dps)"
    )
    predicted: bool = Field(description="True for the 3-sensor configuration's predicted thigh")


class Traces(BaseModel):
    rate_hz: float = Field(description="Rate of the (downsampled) traces, Hz", examples=[20.0])
    time_s: list[float | None] = Field(description="Time of each trace sample, s")
    segments: dict[str, SegmentTraces] = Field(description="Per segment location")
    heel_strikes_s: dict[str, list[float | None]] = Field(description="Heel-strike times per side, s")


class MeansCoverageOut(BaseModel):
    """How much of the session the means rest on (``docs/metrics.md``, "What a mean rests on")."""

    n_steps: int = Field(description="Every step found", examples=[74])
    n_included: int = Field(description="The steps the means rest on", examples=[12])
    share: float | None = Field(description="n_included / n_steps (null: no steps)", examples=[0.162])
    partial: bool = Field(
        description="The means rest on fewer than half of the steps (gaitcore.metrics.MEANS_MIN_SHARE): they "
        "describe the steps left in (steady straight walking), not the whole session"
    )
    few: bool = Field(
        description="Fewer steps in the means than the clinic's minimum (settings.min_steps_for_mean): unreliable"
    )
    min_steps: int = Field(description="The clinic's minimum of steps behind a reliable mean", examples=[10])


class AnalysisResult(BaseModel):
    analysis: AnalysisOut
    steps: list[StepOut] = Field(description="The step table")
    metrics: SessionMetricsOut = Field(description="Session metrics (docs/metrics.md)")
    summary: dict[str, float | None] = Field(description="The scalar metrics trends use")
    coverage: MeansCoverageOut = Field(description="How much of the session the means rest on")
    warnings: list[str] = Field(description="Findings of import and analysis")
    traces: Traces = Field(description="Chart traces (tilt and bias per segment, heel strikes)")
    freezing: FreezingOut | None = Field(
        default=None, description="Freezing-of-gait episodes (null: the analysis ran without the detector)"
    )


class ComparisonRow(BaseModel):
    metric: str = Field(description="Metric name", examples=["step_length_m"])
    values: dict[str, float | None] = Field(description="Analysis id → value")
    spread: float | None = Field(description="max − min over the configurations", examples=[0.021])


class Comparison(BaseModel):
    recording_id: uuid.UUID
    analyses: list[AnalysisOut] = Field(description="Finished analyses compared (one per configuration)")
    rows: list[ComparisonRow] = Field(description="One row per metric, one column per analysis")
