"""The typed parts of an analysis result: its parameters and its session metrics (``docs/metrics.md``).

The stored ``Analysis.metrics`` JSON is ``gaitcore.metrics.SessionMetrics.as_dict()`` plus the parts
:func:`gaitlab.analyses.document.analysis_document` adds (``side_consistency``, ``clocks``, ``pelvis_rotation``,
``freezing``). An analysis stored before a part existed lacks it: those fields default to None and are left
out of the served JSON when the stored document lacks them (the result endpoint dumps ``exclude_unset``).
:func:`read_metrics` is the one typed reader of a stored document. :func:`sides_swapped` and
:func:`no_common_clock` answer the two questions every consumer asks of it — on the stored JSON, so a partial or
older document (the CLI's, the FHIR export's) can ask too; the model's methods call them. The trends query reads
the same path (``side_consistency.swapped``) in SQL.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Literal

from pydantic import BaseModel, Field


class BodySizeOut(BaseModel):
    """The patient's body size an analysis ran with (null: not known then)."""

    height_m: float | None = Field(default=None, description="Body height, m", examples=[1.72])
    shank_m: float | None = Field(
        default=None, description="Shank length (mean of the sides), m; null unless the thigh is known too"
    )
    thigh_m: float | None = Field(
        default=None, description="Thigh length (mean of the sides), m; null unless the shank is known too"
    )


class AnalysisParametersOut(BaseModel):
    """What an analysis was run with besides its configuration."""

    mapping: dict[str, str] = Field(
        default_factory=dict,
        description="Sensor name in the recording → leg or pelvis location it was analysed as",
        examples=[{"device_EB942CED9472": "left_shank", "device_C81F3D2E1A07": "right_shank"}],
    )
    body: BodySizeOut | None = Field(default=None, description="Body size used for the step geometry")
    trace_rate_hz: float | None = Field(
        default=None, description="Rate the chart traces were stored at, Hz", examples=[20.0]
    )


class SummaryOut(BaseModel):
    """Mean, sample SD (ddof = 1) and coefficient of variation of one quantity (null: too few values)."""

    mean: float | None = Field(description="Mean, in the metric's unit (null: no value)", examples=[0.61])
    sd: float | None = Field(description="Sample standard deviation, the metric's unit (null: < 2 values)")
    cv_pct: float | None = Field(description="100 · sd / mean, % (null: < 2 values or mean 0)")
    n: int = Field(description="Number of values behind the mean", examples=[64])


class SidedSummaryOut(BaseModel):
    """A summary over both sides and per side (the side of the striking foot or of the gait cycle)."""

    both: SummaryOut
    left: SummaryOut
    right: SummaryOut


class SideConsistencyOut(BaseModel):
    """Whether the left and right step lengths exchange their values inside the recording
    (``gaitcore.metrics.side_consistency``; the four means and the split are null when no split qualifies)."""

    swapped: bool = Field(
        description="True: the sides swap — the left/right values and asymmetry are not reported"
    )
    split_s: float | None = Field(description="Time of the strongest swap from the start, s")
    before_left_m: float | None = Field(description="Left mean step length before the split, m")
    before_right_m: float | None = Field(description="Right mean step length before the split, m")
    after_left_m: float | None = Field(description="Left mean step length after the split, m")
    after_right_m: float | None = Field(description="Right mean step length after the split, m")


ClockVerdict = Literal["separate", "disagree", "suspicious", "shared", "unknown", "not_checked"]


class ClocksOut(BaseModel):
    """Whether the shank sensors share a clock (``gaitcore.sync``). Only ``verdict`` when not checked."""

    verdict: ClockVerdict = Field(
        description="separate: the recording says there is no common clock (steps flagged `unsynchronised`); "
        "disagree / suspicious: the signals say very probably / possibly not (a warning); shared: consistent; "
        "unknown: too few gait cycles; not_checked",
        examples=["shared"],
    )
    gait_cycles: int | None = Field(
        default=None, description="Gait cycles that gave both double supports", examples=[58]
    )
    right_lag_s: float | None = Field(
        default=None,
        description="Estimated lag of the right shank's clock behind the left's, s (> 0: right events late)",
    )
    double_support_after_left_s: float | None = Field(
        default=None, description="Median of (right toe-off − left heel strike), s"
    )
    double_support_after_right_s: float | None = Field(
        default=None, description="Median of (left toe-off − right heel strike), s"
    )


class PelvisRotationOut(BaseModel):
    """Which source gave the pelvis' rotation about the vertical in the 3-/4-sensor step geometry."""

    source: str | None = Field(
        description="A pelvis sensor's location ('lumbar', 'sacrum', 'pelvis'), 'thighs', or null (not used: "
        "both hips at one sagittal position)",
        examples=["lumbar"],
    )
    amplitude_deg: float | None = Field(
        description="Half the 5–95 % range of the rotation over walking outside turns, degrees (null: none)",
        examples=[4.2],
    )


class FreezingEpisodeOut(BaseModel):
    start_s: float = Field(description="Start from the start of the recording, s", examples=[12.4])
    end_s: float = Field(description="End, s", examples=[15.1])
    duration_s: float = Field(description="Duration, s", examples=[2.7])


class FreezingOut(BaseModel):
    """Freezing of gait found from the shank sensors (gaitcore.fog; docs/metrics.md)."""

    model_version: str = Field(description="The detector's model (part of the algorithm version)")
    percent_time_frozen: float = Field(
        description="Share of the recording inside an episode, %", examples=[8.5]
    )
    n_episodes: int = Field(description="Number of episodes", examples=[3])
    mean_duration_s: float | None = Field(description="Mean episode duration, s (null: none)", examples=[2.9])
    longest_duration_s: float | None = Field(description="Longest episode, s (null: none)", examples=[4.2])
    total_duration_s: float = Field(description="Time inside episodes, s", examples=[8.7])
    n_steps_freezing: int = Field(
        description="Steps inside an episode (flagged `freezing`; informational: still in the means until the "
        "detector is validated on patients it was not trained on)",
        examples=[6],
    )
    episodes: list[FreezingEpisodeOut] = Field(description="The episodes in time order")


class SessionMetricsOut(BaseModel):
    """Session gait metrics (``gaitcore.metrics.SessionMetrics``; definitions in docs/metrics.md).

    Means are over the steps without an excluded flag; null where there are too few steps, or where the
    quantity needs one clock and the shank sensors have none (``clocks.verdict`` "separate": no left/right
    split). Symmetry indices are signed ``100 (L − R) / mean(L, R)`` (> 0: left larger); asymmetries are their
    absolute value.
    """

    n_steps: int = Field(
        description="Every step of the table (every heel strike), flagged or not", examples=[74]
    )
    n_steps_left: int = Field(description="Steps struck by the left foot")
    n_steps_right: int = Field(description="Steps struck by the right foot")
    n_steps_included: int = Field(
        description="Steps that entered the means (no excluded flag)", examples=[60]
    )
    n_steps_by_flag: dict[str, int] = Field(
        description="How many steps carry each flag", examples=[{"turning": 8}]
    )
    excluded_flags: list[str] = Field(description="The flags that kept a step out of the means")
    step_length_m: SidedSummaryOut = Field(description="Heel-to-heel step length, m")
    stride_length_m: SidedSummaryOut = Field(
        description="Stride length (the striking foot's displacement), m"
    )
    step_time_s: SidedSummaryOut = Field(description="Heel strike → next contralateral heel strike, s")
    stride_time_s: SidedSummaryOut = Field(description="Heel strike → next same-side heel strike, s")
    stance_pct: SidedSummaryOut = Field(description="Stance as % of the side's gait cycle")
    swing_pct: SidedSummaryOut = Field(description="Swing as % of the side's gait cycle")
    double_support_pct: SidedSummaryOut = Field(description="Double support as % of the side's gait cycle")
    cadence_spm: float | None = Field(description="Steps per minute of walking", examples=[108.0])
    gait_speed_mps: float | None = Field(description="Σ step length / Σ step time, m/s", examples=[1.1])
    walking_time_s: float | None = Field(description="Σ step time over the included steps, s")
    distance_m: float | None = Field(description="Σ step length over the included steps, m")
    step_length_symmetry_index_pct: float | None = Field(description="Signed step-length symmetry index, %")
    step_length_asymmetry_pct: float | None = Field(description="Step-length asymmetry |SI|, %")
    step_time_symmetry_index_pct: float | None = Field(description="Signed step-time symmetry index, %")
    step_time_asymmetry_pct: float | None = Field(description="Step-time asymmetry |SI|, %")
    swing_time_symmetry_index_pct: float | None = Field(description="Signed swing-time symmetry index, %")
    swing_time_asymmetry_pct: float | None = Field(description="Swing-time asymmetry |SI|, %")
    gait_asymmetry_pct: float | None = Field(
        description="Plotnik et al. (2007) gait asymmetry 100 · |ln(swing_R / swing_L)|, %"
    )
    definitions: str = Field(default="docs/metrics.md", description="Where the definitions are")
    side_consistency: SideConsistencyOut | None = Field(
        default=None, description="Left/right swap check of the steps in the means (absent: stored before it)"
    )
    clocks: ClocksOut | None = Field(
        default=None, description="Whether the shank sensors share a clock (absent: stored before the check)"
    )
    pelvis_rotation: PelvisRotationOut | None = Field(
        default=None, description="The pelvis rotation's source and size (absent: stored before it)"
    )
    freezing: FreezingOut | None = Field(
        default=None, description="Freezing of gait (absent: the analysis ran without the detector)"
    )

    def sides_swapped(self) -> bool:
        """:func:`sides_swapped` of these metrics."""
        return sides_swapped(self.model_dump(include={"side_consistency"}))

    def no_common_clock(self) -> bool:
        """:func:`no_common_clock` of these metrics."""
        return no_common_clock(self.model_dump(include={"clocks", "n_steps_by_flag"}))


def read_metrics(stored: Mapping[str, Any]) -> SessionMetricsOut:
    """The typed metrics of a stored or CLI-written document (``Analysis.metrics``, ``doc["metrics"]``)."""
    return SessionMetricsOut.model_validate(stored)


def sides_swapped(stored: Mapping[str, Any]) -> bool:
    """Whether the left and right step lengths swap inside the recording (``side_consistency.swapped``;
    False when not checked: an analysis stored before the check)."""
    return bool((stored.get("side_consistency") or {}).get("swapped"))


def no_common_clock(stored: Mapping[str, Any]) -> bool:
    """Whether the shank sensors had no common clock: ``clocks.verdict`` "separate", or steps flagged
    ``unsynchronised`` (an analysis stored before the clock check)."""
    verdict = (stored.get("clocks") or {}).get("verdict")
    return verdict == "separate" or bool((stored.get("n_steps_by_flag") or {}).get("unsynchronised"))
