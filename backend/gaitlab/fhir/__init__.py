"""FHIR R4 export of gait results: Bundles for the EHR endpoints and pushes to an EHR (``docs/ehr.md``)."""

from __future__ import annotations

from gaitlab.analyses.result_schemas import no_common_clock
from gaitlab.fhir.bundle import (
    FHIR_JSON,
    NO_CLOCK_HIDDEN_METRICS,
    SWAP_HIDDEN_METRICS,
    FhirPatient,
    FhirRecording,
    FhirVisitResult,
    dumps,
    example_visit_bundle,
    exported_metrics,
    identifier_query,
    openapi_fhir_response,
    patient_bundle,
    session_quality_notes,
    transaction_bundle,
    visit_bundle,
)
from gaitlab.fhir.codes import DEFAULT_BASE_URL, METRICS, MetricCode, Systems, flatten_session_metrics
from gaitlab.fhir.push import FhirPushError, PushEntry, PushResult, push_transaction

__all__ = [
    "DEFAULT_BASE_URL",
    "FHIR_JSON",
    "METRICS",
    "NO_CLOCK_HIDDEN_METRICS",
    "SWAP_HIDDEN_METRICS",
    "FhirPatient",
    "FhirPushError",
    "FhirRecording",
    "FhirVisitResult",
    "MetricCode",
    "PushEntry",
    "PushResult",
    "Systems",
    "dumps",
    "example_visit_bundle",
    "exported_metrics",
    "flatten_session_metrics",
    "identifier_query",
    "no_common_clock",
    "openapi_fhir_response",
    "patient_bundle",
    "push_transaction",
    "session_quality_notes",
    "transaction_bundle",
    "visit_bundle",
]
