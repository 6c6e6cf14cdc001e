"""Pushing the transaction to a (tiny, in-process) FHIR server: idempotent, clear errors."""

from __future__ import annotations

import socket
from typing import Any

import pytest
from fhir.resources.R4B import get_fhir_model_class

from gaitlab.fhir import (
    FhirPatient,
    FhirPushError,
    FhirRecording,
    FhirVisitResult,
    push_transaction,
    transaction_bundle,
)

BASE_URL = "https://gaitlab.test"
Visit = tuple[FhirRecording, FhirVisitResult]


def _refs(node: Any) -> list[str]:
    if isinstance(node, dict):
        own = [node["reference"]] if isinstance(node.get("reference"), str) else []
        return own + [r for v in node.values() for r in _refs(v)]
    if isinstance(node, list):
        return [r for v in node for r in _refs(v)]
    return []


def test_push_twice_creates_nothing_the_second_time(
    fhir_server: Any, patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult
) -> None:
    tx = transaction_bundle(patient, [(recording, result)], base_url=BASE_URL)
    first = push_transaction(tx, fhir_server.base_url, token=None, timeout_s=5)
    n = len(tx["entry"])
    assert first.status_code == 200
    assert len(first.entries) == n
    assert len(first.created) == n
    after_first = fhir_server.count()
    assert after_first["Patient"] == 1
    assert after_first["Provenance"] == 1
    assert sum(after_first.values()) == n

    second = push_transaction(tx, fhir_server.base_url, token=None, timeout_s=5)
    assert second.created == ()
    assert fhir_server.count() == after_first
    # the second push answers with the same resources
    strip = [e.location.rsplit("/_history/", 1)[0] for e in first.entries if e.location]
    assert [e.location.rsplit("/_history/", 1)[0] for e in second.entries if e.location] == strip
    # Provenance was rewritten in place (PUT at its deterministic id), not duplicated
    (prov,) = fhir_server.store["Provenance"].values()
    assert prov["meta"]["versionId"] == "2"


def test_pushed_resources_reference_each_other_by_server_id(
    fhir_server: Any, patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult
) -> None:
    tx = transaction_bundle(patient, [(recording, result)], base_url=BASE_URL)
    push_transaction(tx, fhir_server.base_url, token=None, timeout_s=5)
    stored = {f"{t}/{rid}": r for t, rs in fhir_server.store.items() for rid, r in rs.items()}
    for resource in stored.values():
        get_fhir_model_class(resource["resourceType"]).model_validate(resource)
        for ref in _refs(resource):
            assert ref in stored, ref  # no urn:uuid left, every target exists on the server


def test_a_later_visit_reuses_patient_devices_and_creates_only_new_results(
    fhir_server: Any,
    patient: FhirPatient,
    recording: FhirRecording,
    result: FhirVisitResult,
    second_visit: Visit,
) -> None:
    push_transaction(
        transaction_bundle(patient, [(recording, result)], base_url=BASE_URL),
        fhir_server.base_url,
        timeout_s=5,
    )
    before = fhir_server.count()
    # the patient bundle of both visits: the first visit's resources already exist
    tx = transaction_bundle(patient, [(recording, result), second_visit], base_url=BASE_URL)
    pushed = push_transaction(tx, fhir_server.base_url, timeout_s=5)
    created: dict[str, int] = {}
    for e in pushed.created:
        assert e.resource_type is not None
        created[e.resource_type] = created.get(e.resource_type, 0) + 1
    _, res2 = second_visit
    n_obs = 1 + sum(v is not None for v in res2.metrics.values())
    # new: the second recording, its own left_thigh sensor, its observations and provenance
    assert created == {"DocumentReference": 1, "Device": 1, "Observation": n_obs, "Provenance": 1}
    after = fhir_server.count()
    assert after["Patient"] == before["Patient"] == 1
    assert after["Observation"] == before["Observation"] + n_obs


def test_push_without_provenance_is_idempotent_too(
    fhir_server: Any, patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult
) -> None:
    tx = transaction_bundle(patient, [(recording, result)], base_url=BASE_URL, provenance="omit")
    push_transaction(tx, fhir_server.base_url, timeout_s=5)
    counts = fhir_server.count()
    assert "Provenance" not in counts
    assert push_transaction(tx, fhir_server.base_url, timeout_s=5).created == ()
    assert fhir_server.count() == counts


def test_bearer_token_is_sent(
    fhir_server: Any, patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult
) -> None:
    fhir_server.required_token = "s3cret"
    tx = transaction_bundle(patient, [(recording, result)], base_url=BASE_URL)
    with pytest.raises(FhirPushError, match=r"HTTP 401.*invalid or missing bearer token") as err:
        push_transaction(tx, fhir_server.base_url, token="wrong", timeout_s=5)
    assert err.value.status_code == 401
    assert err.value.outcome is not None
    assert err.value.outcome["resourceType"] == "OperationOutcome"
    assert push_transaction(tx, fhir_server.base_url, token="s3cret", timeout_s=5).created


def test_server_operation_outcome_is_reported(
    fhir_server: Any, patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult
) -> None:
    fhir_server.fail_with = (
        422,
        {
            "resourceType": "OperationOutcome",
            "issue": [
                {
                    "severity": "error",
                    "code": "processing",
                    "diagnostics": "Observation.code: unknown system",
                },
                {"severity": "warning", "code": "informational", "details": {"text": "second issue"}},
            ],
        },
    )
    tx = transaction_bundle(patient, [(recording, result)], base_url=BASE_URL)
    with pytest.raises(FhirPushError) as err:
        push_transaction(tx, fhir_server.base_url, timeout_s=5)
    message = str(err.value)
    assert "HTTP 422" in message
    assert "error/processing: Observation.code: unknown system" in message
    assert "warning/informational: second issue" in message
    assert fhir_server.count() == {}


def test_unresolvable_reference_fails_the_whole_transaction(
    fhir_server: Any, patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult
) -> None:
    tx = transaction_bundle(patient, [(recording, result)], base_url=BASE_URL)
    tx["entry"] = [e for e in tx["entry"] if e["resource"]["resourceType"] != "DocumentReference"]
    with pytest.raises(FhirPushError, match="unresolved reference"):
        push_transaction(tx, fhir_server.base_url, timeout_s=5)
    assert fhir_server.count() == {}  # all or nothing


def test_unreachable_server() -> None:
    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    tx = {"resourceType": "Bundle", "type": "transaction", "entry": []}
    with pytest.raises(FhirPushError, match="could not reach") as err:
        push_transaction(tx, f"http://127.0.0.1:{port}", timeout_s=2)
    assert err.value.status_code is None


def test_bad_arguments_are_refused_before_sending() -> None:
    tx = {"resourceType": "Bundle", "type": "transaction", "entry": []}
    with pytest.raises(ValueError, match="plain http"):
        push_transaction(tx, "http://ehr.example.org/fhir", token="t", timeout_s=1)
    with pytest.raises(ValueError, match="transaction"):
        push_transaction(
            {"resourceType": "Bundle", "type": "collection"}, "https://ehr.example.org", timeout_s=1
        )
    with pytest.raises(ValueError, match="absolute"):
        push_transaction(tx, "ehr.example.org/fhir", timeout_s=1)
