"""Code systems, identifier systems and the metric → code table of the FHIR export (see ``docs/ehr.md``).

Every metric has a code in GaitLab's own CodeSystem (``{base_url}/fhir/CodeSystem/gait-metrics``), a display
and a UCUM unit. LOINC is added only where a LOINC term really exists for the quantity: the number of steps
(55423-8, "Number of steps in unspecified time Pedometer"). No other LOINC code is used: gait speed, step
length, cadence … have no LOINC term we could verify, and inventing codes would mislead the EHR. Nor do the
freezing-of-gait quantities (% time frozen, episodes and their durations; ``metrics.freezing``): no LOINC or
SNOMED CT term for them could be verified, so they are in GaitLab's own CodeSystem only.

The flat metric keys (``step_length_mean_m`` …) are derived from :meth:`gaitcore.metrics.SessionMetrics.as_dict`:
a scalar field keeps its name (``cadence_spm``); a per-side summary ``{quantity}_{unit}`` becomes
``{quantity}[_{side}]_{statistic}_{unit}`` (``step_length_m`` → ``both.mean`` → ``step_length_mean_m``,
``left.mean`` → ``step_length_left_mean_m``, ``both.cv_pct`` → ``step_length_cv_pct``).
:func:`flatten_session_metrics` does that conversion.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Final

DEFAULT_BASE_URL: Final = "https://gaitlab.example"
"""Placeholder public base URL of a GaitLab deployment (a deployment passes its own)."""

UCUM: Final = "http://unitsofmeasure.org"
LOINC: Final = "http://loinc.org"
OBSERVATION_CATEGORY: Final = "http://terminology.hl7.org/CodeSystem/observation-category"
V2_IDENTIFIER_TYPE: Final = "http://terminology.hl7.org/CodeSystem/v2-0203"
PROVENANCE_PARTICIPANT_TYPE: Final = "http://terminology.hl7.org/CodeSystem/provenance-participant-type"
V3_DATA_OPERATION: Final = "http://terminology.hl7.org/CodeSystem/v3-DataOperation"

PANEL_CODE: Final = "gait-panel"
PANEL_DISPLAY: Final = "Instrumented gait analysis panel"
TEST_COMPONENT_CODE: Final = "walking-test"
CONDITION_COMPONENT_CODE: Final = "test-condition"


@dataclass(frozen=True)
class Systems:
    """The URIs GaitLab mints under a deployment's public base URL (``https://host``, no trailing slash).

    Code systems live under ``{base}/fhir/CodeSystem/…``, identifier systems under ``{base}/fhir/sid/…``.
    """

    base_url: str

    @classmethod
    def for_base(cls, base_url: str) -> Systems:
        """Systems of the deployment at ``base_url`` (must be an absolute http(s) URL)."""
        url = base_url.rstrip("/")
        if not url.startswith(("https://", "http://")):
            raise ValueError(f"base_url must be an absolute http(s) URL, got {base_url!r}")
        return cls(url)

    @property
    def fhir(self) -> str:
        return f"{self.base_url}/fhir"

    # code systems
    @property
    def gait_metrics(self) -> str:
        return f"{self.fhir}/CodeSystem/gait-metrics"

    @property
    def recording_format(self) -> str:
        return f"{self.fhir}/CodeSystem/recording-format"

    @property
    def analysis_method(self) -> str:
        return f"{self.fhir}/CodeSystem/analysis-method"

    @property
    def sensor_location(self) -> str:
        return f"{self.fhir}/CodeSystem/sensor-location"

    @property
    def device_property(self) -> str:
        return f"{self.fhir}/CodeSystem/device-property"

    # identifier systems
    @property
    def patient_id(self) -> str:
        return f"{self.fhir}/sid/patient-id"

    @property
    def recording_id(self) -> str:
        return f"{self.fhir}/sid/recording-id"

    @property
    def recording_sha256(self) -> str:
        return f"{self.fhir}/sid/recording-sha256"

    @property
    def sensor_id(self) -> str:
        return f"{self.fhir}/sid/sensor-id"

    @property
    def recording_sensor(self) -> str:
        return f"{self.fhir}/sid/recording-sensor"

    @property
    def software(self) -> str:
        return f"{self.fhir}/sid/software"

    @property
    def observation_id(self) -> str:
        return f"{self.fhir}/sid/observation-id"


@dataclass(frozen=True)
class MetricCode:
    """How one flat metric key is exported.

    ``source`` is its path in ``SessionMetrics.as_dict()``; ``decimals`` the rounding of the exported value
    (``0``: an integer count).
    """

    key: str
    code: str
    display: str
    ucum: str
    unit: str
    source: tuple[str, ...]
    decimals: int
    loinc: tuple[str, str] | None = None


def _m(
    key: str,
    code: str,
    display: str,
    ucum: str,
    unit: str,
    source: tuple[str, ...],
    decimals: int,
    loinc: tuple[str, str] | None = None,
) -> MetricCode:
    return MetricCode(key, code, display, ucum, unit, source, decimals, loinc)


METRICS: Final[tuple[MetricCode, ...]] = (
    _m(
        "n_steps",
        "number-of-steps",
        "Number of steps",
        "{steps}",
        "steps",
        ("n_steps",),
        0,
        ("55423-8", "Number of steps in unspecified time Pedometer"),
    ),
    _m(
        "n_steps_included",
        "number-of-steps-included",
        "Number of steps included in the means",
        "{steps}",
        "steps",
        ("n_steps_included",),
        0,
    ),
    _m(
        "step_length_mean_m",
        "step-length",
        "Step length, mean",
        "m",
        "m",
        ("step_length_m", "both", "mean"),
        3,
    ),
    _m(
        "step_length_left_mean_m",
        "step-length-left",
        "Step length, left, mean",
        "m",
        "m",
        ("step_length_m", "left", "mean"),
        3,
    ),
    _m(
        "step_length_right_mean_m",
        "step-length-right",
        "Step length, right, mean",
        "m",
        "m",
        ("step_length_m", "right", "mean"),
        3,
    ),
    _m(
        "step_length_cv_pct",
        "step-length-cv",
        "Step length, coefficient of variation",
        "%",
        "%",
        ("step_length_m", "both", "cv_pct"),
        1,
    ),
    _m(
        "stride_length_mean_m",
        "stride-length",
        "Stride length, mean",
        "m",
        "m",
        ("stride_length_m", "both", "mean"),
        3,
    ),
    _m("step_time_mean_s", "step-time", "Step time, mean", "s", "s", ("step_time_s", "both", "mean"), 3),
    _m(
        "stride_time_mean_s",
        "stride-time",
        "Stride time, mean",
        "s",
        "s",
        ("stride_time_s", "both", "mean"),
        3,
    ),
    _m(
        "stride_time_cv_pct",
        "stride-time-cv",
        "Stride time, coefficient of variation",
        "%",
        "%",
        ("stride_time_s", "both", "cv_pct"),
        1,
    ),
    _m(
        "stance_mean_pct",
        "stance-phase",
        "Stance phase, % of gait cycle",
        "%",
        "%",
        ("stance_pct", "both", "mean"),
        1,
    ),
    _m(
        "swing_mean_pct",
        "swing-phase",
        "Swing phase, % of gait cycle",
        "%",
        "%",
        ("swing_pct", "both", "mean"),
        1,
    ),
    _m(
        "double_support_mean_pct",
        "double-support",
        "Double support, % of gait cycle",
        "%",
        "%",
        ("double_support_pct", "both", "mean"),
        1,
    ),
    _m("cadence_spm", "cadence", "Cadence", "/min", "steps/min", ("cadence_spm",), 1),
    _m("gait_speed_mps", "gait-speed", "Gait speed", "m/s", "m/s", ("gait_speed_mps",), 3),
    _m("walking_time_s", "walking-time", "Walking time", "s", "s", ("walking_time_s",), 2),
    _m("distance_m", "walking-distance", "Distance walked", "m", "m", ("distance_m",), 2),
    _m(
        "step_length_asymmetry_pct",
        "step-length-asymmetry",
        "Step length asymmetry",
        "%",
        "%",
        ("step_length_asymmetry_pct",),
        1,
    ),
    _m(
        "step_time_asymmetry_pct",
        "step-time-asymmetry",
        "Step time asymmetry",
        "%",
        "%",
        ("step_time_asymmetry_pct",),
        1,
    ),
    _m(
        "swing_time_asymmetry_pct",
        "swing-time-asymmetry",
        "Swing time asymmetry",
        "%",
        "%",
        ("swing_time_asymmetry_pct",),
        1,
    ),
    _m(
        "gait_asymmetry_pct",
        "gait-asymmetry",
        "Gait asymmetry (Plotnik)",
        "%",
        "%",
        ("gait_asymmetry_pct",),
        1,
    ),
    # freezing of gait (gaitcore.fog): no LOINC or SNOMED CT term for these quantities could be verified
    _m(
        "freezing_time_pct",
        "freezing-of-gait-time",
        "Freezing of gait, % of recording time",
        "%",
        "%",
        ("freezing", "percent_time_frozen"),
        1,
    ),
    _m(
        "freezing_episodes",
        "freezing-of-gait-episodes",
        "Freezing of gait, number of episodes",
        "{episodes}",
        "episodes",
        ("freezing", "n_episodes"),
        0,
    ),
    _m(
        "freezing_episode_mean_s",
        "freezing-of-gait-episode-duration",
        "Freezing of gait, mean episode duration",
        "s",
        "s",
        ("freezing", "mean_duration_s"),
        1,
    ),
    _m(
        "freezing_episode_longest_s",
        "freezing-of-gait-episode-longest",
        "Freezing of gait, longest episode",
        "s",
        "s",
        ("freezing", "longest_duration_s"),
        1,
    ),
)
"""Every exported metric, in export order."""

METRICS_BY_KEY: Final[Mapping[str, MetricCode]] = {m.key: m for m in METRICS}


def _finite(value: Any) -> float | None:
    if value is None or isinstance(value, bool) or not isinstance(value, int | float):
        return None
    v = float(value)
    return v if math.isfinite(v) else None


def flatten_session_metrics(metrics: Mapping[str, Any]) -> dict[str, float | None]:
    """Flat metric keys of :data:`METRICS` from ``SessionMetrics.as_dict()`` (missing / NaN → None)."""
    out: dict[str, float | None] = {}
    for m in METRICS:
        node: Any = metrics
        for part in m.source:
            node = node.get(part) if isinstance(node, Mapping) else None
        out[m.key] = _finite(node)
    return out


def export_value(metric: MetricCode, value: float | None) -> int | float | None:
    """The value as exported: rounded to the metric's decimals, an ``int`` for counts; None if not finite."""
    v = _finite(value)
    if v is None:
        return None
    if metric.decimals == 0:
        return round(v)
    return round(v, metric.decimals)
