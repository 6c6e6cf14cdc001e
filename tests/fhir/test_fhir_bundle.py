"""The FHIR Bundles: valid R4(B) resources, deterministic, the right codes and units, resolvable references."""

from __future__ import annotations

import json
import math
import uuid
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest
from fhir.resources.R4B import get_fhir_model_class
from fhir.resources.R4B.bundle import Bundle

from gaitcore.conventions import Side
from gaitcore.metrics import session_metrics
from gaitcore.steplength import StepLength
from gaitlab.fhir import (
    METRICS,
    FhirPatient,
    FhirRecording,
    FhirVisitResult,
    dumps,
    example_visit_bundle,
    flatten_session_metrics,
    openapi_fhir_response,
    patient_bundle,
    transaction_bundle,
    visit_bundle,
)
from gaitlab.fhir.codes import LOINC, UCUM, Systems

Visit = tuple[FhirRecording, FhirVisitResult]

BASE_URL = "https://gaitlab.test"
SYS = Systems.for_base(BASE_URL)
EXPECTED_UNITS = {
    "n_steps": "{steps}",
    "n_steps_included": "{steps}",
    "step_length_mean_m": "m",
    "step_length_left_mean_m": "m",
    "step_length_right_mean_m": "m",
    "stride_length_mean_m": "m",
    "cadence_spm": "/min",
    "gait_speed_mps": "m/s",
    "step_length_asymmetry_pct": "%",
}


def validate(bundle: dict[str, Any]) -> None:
    """Parse the Bundle and each of its resources with the fhir.resources R4B models (raises if invalid)."""
    Bundle.model_validate(bundle)
    for entry in bundle["entry"]:
        resource = entry["resource"]
        get_fhir_model_class(resource["resourceType"]).model_validate(resource)


def resources(bundle: dict[str, Any], rtype: str) -> list[dict[str, Any]]:
    return [e["resource"] for e in bundle["entry"] if e["resource"]["resourceType"] == rtype]


def full_url(bundle: dict[str, Any], resource: dict[str, Any]) -> str:
    for e in bundle["entry"]:
        if e["resource"] is resource:
            return str(e["fullUrl"])
    raise AssertionError("resource not in bundle")


def references(node: Any) -> Iterator[str]:
    if isinstance(node, dict):
        if isinstance(node.get("reference"), str):
            yield node["reference"]
        for v in node.values():
            yield from references(v)
    elif isinstance(node, list):
        for v in node:
            yield from references(v)


def obs_key(obs: dict[str, Any]) -> str:
    (ident,) = obs["identifier"]
    assert ident["system"] == SYS.observation_id
    return str(ident["value"]).rsplit(":", 1)[1]


def panel_and_members(bundle: dict[str, Any]) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    obs = resources(bundle, "Observation")
    panels = [o for o in obs if obs_key(o) == "panel"]
    assert len(panels) == 1
    return panels[0], [o for o in obs if obs_key(o) != "panel"]


# -- validity -----------------------------------------------------------------------------------------------


def test_visit_bundle_is_valid_fhir(
    patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult
) -> None:
    bundle = visit_bundle(patient, recording, result, base_url=BASE_URL)
    validate(bundle)
    assert bundle["type"] == "collection"
    counts = {t: len(resources(bundle, t)) for t in ("Patient", "Device", "DocumentReference", "Provenance")}
    # three sensors + the software
    assert counts == {"Patient": 1, "Device": 4, "DocumentReference": 1, "Provenance": 1}


def test_patient_and_transaction_bundles_are_valid_fhir(
    patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult, second_visit: Visit
) -> None:
    visits = [(recording, result), second_visit]
    validate(patient_bundle(patient, visits, base_url=BASE_URL))
    validate(transaction_bundle(patient, visits, base_url=BASE_URL))
    validate(transaction_bundle(patient, visits, base_url=BASE_URL, provenance="omit"))


def test_the_validator_does_reject_bad_resources(
    patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult
) -> None:
    # negative control: the models are strict enough for these tests to mean something
    bundle = visit_bundle(patient, recording, result, base_url=BASE_URL)
    bundle["entry"][0]["resource"]["sex"] = "female"  # R4 calls it gender
    with pytest.raises(ValueError, match="sex"):
        validate(bundle)
    bundle = visit_bundle(patient, recording, result, base_url=BASE_URL)
    resources(bundle, "Provenance")[0]["recorded"] = "2025-02-01"  # an instant needs a time
    with pytest.raises(ValueError, match="recorded"):
        validate(bundle)


# -- determinism --------------------------------------------------------------------------------------------


def test_same_visit_gives_byte_identical_bundles(
    patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult
) -> None:
    a = dumps(visit_bundle(patient, recording, result, base_url=BASE_URL))
    # equal inputs built again from scratch (new objects, same values)
    b = dumps(visit_bundle(replace(patient), replace(recording), replace(result), base_url=BASE_URL))
    assert a == b
    assert a == json.dumps(json.loads(a), ensure_ascii=False, separators=(",", ":")).encode()


def test_full_urls_are_uuid5_urns_matching_the_resource_ids(
    patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult
) -> None:
    bundle = visit_bundle(patient, recording, result, base_url=BASE_URL)
    urls = [e["fullUrl"] for e in bundle["entry"]]
    assert len(set(urls)) == len(urls)
    for e in bundle["entry"]:
        assert e["fullUrl"].startswith("urn:uuid:")
        u = uuid.UUID(e["fullUrl"].removeprefix("urn:uuid:"))
        assert u.version == 5
        assert e["resource"]["id"] == str(u)


def test_ids_depend_on_our_ids_and_the_deployment(
    patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult
) -> None:
    a = visit_bundle(patient, recording, result, base_url=BASE_URL)
    other_analysis = visit_bundle(
        patient,
        recording,
        replace(result, analysis_id="c1b2c3d4-0000-4000-8000-0000000000ff"),
        base_url=BASE_URL,
    )
    other_site = visit_bundle(patient, recording, result, base_url="https://other.example")
    obs_urls = {e["fullUrl"] for e in a["entry"] if e["resource"]["resourceType"] == "Observation"}
    assert obs_urls.isdisjoint(e["fullUrl"] for e in other_analysis["entry"])
    assert a["entry"][0]["fullUrl"] == other_analysis["entry"][0]["fullUrl"]  # same patient
    assert {e["fullUrl"] for e in a["entry"]}.isdisjoint(e["fullUrl"] for e in other_site["entry"])


def test_patient_bundle_does_not_depend_on_visit_order(
    patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult, second_visit: Visit
) -> None:
    a = patient_bundle(patient, [(recording, result), second_visit], base_url=BASE_URL)
    b = patient_bundle(patient, [second_visit, (recording, result)], base_url=BASE_URL)
    assert dumps(a) == dumps(b)
    assert dumps(
        transaction_bundle(patient, [(recording, result), second_visit], base_url=BASE_URL)
    ) == dumps(transaction_bundle(patient, [second_visit, (recording, result)], base_url=BASE_URL))


# -- codes and units ----------------------------------------------------------------------------------------


def test_loinc_only_on_the_number_of_steps(
    patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult
) -> None:
    bundle = visit_bundle(patient, recording, result, base_url=BASE_URL)
    loinc_seen = []
    for obs in resources(bundle, "Observation"):
        for coding in obs["code"]["coding"]:
            if coding["system"] == LOINC:
                loinc_seen.append((obs_key(obs), coding["code"]))
    assert loinc_seen == [("n_steps", "55423-8")]
    # and the code table agrees: one LOINC code in the whole table
    assert [(m.key, m.loinc[0]) for m in METRICS if m.loinc] == [("n_steps", "55423-8")]


def test_every_member_has_our_code_and_a_ucum_unit(
    patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult
) -> None:
    bundle = visit_bundle(patient, recording, result, base_url=BASE_URL)
    _, members = panel_and_members(bundle)
    by_key = {m.key: m for m in METRICS}
    units = {}
    for obs in members:
        key = obs_key(obs)
        ours = [c for c in obs["code"]["coding"] if c["system"] == SYS.gait_metrics]
        assert len(ours) == 1
        assert ours[0]["code"] == by_key[key].code
        assert ours[0]["display"] == obs["code"]["text"]
        q = obs["valueQuantity"]
        assert q["system"] == UCUM
        units[key] = q["code"]
    assert units == EXPECTED_UNITS
    assert {m.ucum for m in METRICS} <= {"m", "/min", "m/s", "%", "{steps}", "s", "{episodes}"}
    assert len({m.code for m in METRICS}) == len(METRICS)


def test_values_are_rounded_and_counts_are_integers(
    patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult
) -> None:
    bundle = visit_bundle(patient, recording, result, base_url=BASE_URL)
    _, members = panel_and_members(bundle)
    values = {obs_key(o): o["valueQuantity"]["value"] for o in members}
    assert values["n_steps"] == 38
    assert isinstance(values["n_steps"], int)
    assert values["step_length_mean_m"] == 0.612
    assert values["cadence_spm"] == 103.8


# -- structure ----------------------------------------------------------------------------------------------


def test_panel_has_one_member_per_metric_present(
    patient: FhirPatient,
    recording: FhirRecording,
    result: FhirVisitResult,
    metrics_a: dict[str, float | None],
) -> None:
    bundle = visit_bundle(patient, recording, result, base_url=BASE_URL)
    panel, members = panel_and_members(bundle)
    present = {k for k, v in metrics_a.items() if v is not None and math.isfinite(v)}
    assert len(panel["hasMember"]) == len(present) == len(members)
    assert {obs_key(o) for o in members} == present
    assert {r["reference"] for r in panel["hasMember"]} == {full_url(bundle, o) for o in members}
    assert "valueQuantity" not in panel
    assert {c["valueString"] for c in panel["component"]} == {"10 m walk", "OFF medication"}


def test_no_metrics_gives_a_panel_without_members(
    patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult
) -> None:
    empty = replace(result, metrics={"n_steps": None}, condition=None)
    bundle = visit_bundle(patient, recording, empty, base_url=BASE_URL)
    validate(bundle)
    panel, members = panel_and_members(bundle)
    assert members == []
    assert "hasMember" not in panel
    assert [c["valueString"] for c in panel["component"]] == ["10 m walk"]


def test_references_resolve_inside_the_bundle(
    patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult, second_visit: Visit
) -> None:
    for bundle in (
        visit_bundle(patient, recording, result, base_url=BASE_URL),
        patient_bundle(patient, [(recording, result), second_visit], base_url=BASE_URL),
        transaction_bundle(patient, [(recording, result), second_visit], base_url=BASE_URL),
    ):
        urls = {e["fullUrl"] for e in bundle["entry"]}
        refs = set(references(bundle))
        assert refs
        assert refs <= urls


def test_observations_derive_from_the_recording_and_provenance_links_them(
    patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult
) -> None:
    bundle = visit_bundle(patient, recording, result, base_url=BASE_URL)
    (doc,) = resources(bundle, "DocumentReference")
    (pat,) = resources(bundle, "Patient")
    (prov,) = resources(bundle, "Provenance")
    software = [d for d in resources(bundle, "Device") if d["identifier"][0]["system"] == SYS.software]
    assert len(software) == 1
    doc_url, pat_url, sw_url = full_url(bundle, doc), full_url(bundle, pat), full_url(bundle, software[0])
    observations = resources(bundle, "Observation")
    for obs in observations:
        assert obs["status"] == "final"
        assert obs["derivedFrom"] == [{"reference": doc_url}]
        assert obs["subject"] == {"reference": pat_url}
        assert obs["device"] == {"reference": sw_url}
        assert obs["effectiveDateTime"] == "2025-02-01T09:00:00+01:00"
        assert obs["category"][0]["coding"][0]["code"] == "exam"
    assert {t["reference"] for t in prov["target"]} == {full_url(bundle, o) for o in observations}
    assert [a["who"]["reference"] for a in prov["agent"]] == [sw_url]
    assert prov["entity"] == [{"role": "source", "what": {"reference": doc_url}}]
    assert prov["recorded"] == "2025-02-01T09:31:05+01:00"


def test_document_reference_carries_the_sha256_as_identifier(
    patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult
) -> None:
    bundle = visit_bundle(patient, recording, result, base_url=BASE_URL)
    (doc,) = resources(bundle, "DocumentReference")
    assert {"system": SYS.recording_sha256, "value": "a" * 64} in doc["identifier"]
    attachment = doc["content"][0]["attachment"]
    assert "hash" not in attachment  # R4 hash is base64 SHA-1: we do not have it, we do not fake it
    assert attachment["url"] == f"{BASE_URL}/api/v1/recordings/{recording.id}/raw"
    assert attachment["size"] == 1_234_567
    assert attachment["contentType"] == "application/x-hdf5"
    assert doc["date"] == "2025-02-01T09:30:00+01:00"
    sensors = [d for d in resources(bundle, "Device") if d["identifier"][0]["system"] != SYS.software]
    assert {a["reference"] for a in doc["author"]} == {full_url(bundle, d) for d in sensors}


def test_one_device_per_sensor_and_one_for_the_software(
    patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult
) -> None:
    bundle = visit_bundle(patient, recording, result, base_url=BASE_URL)
    idents = sorted(
        (d["identifier"][0]["system"], d["identifier"][0]["value"]) for d in resources(bundle, "Device")
    )
    assert idents == sorted(
        [
            (SYS.sensor_id, "00:1B:44:11:3A:B7"),
            (SYS.sensor_id, "00:1B:44:11:3A:B8"),
            # left_thigh has no MAC in the file: identified by recording and placement
            (SYS.recording_sensor, f"{recording.id}:left_thigh"),
            (SYS.software, "gaitlab-0.9.1"),
        ]
    )
    (sw,) = [d for d in resources(bundle, "Device") if d["identifier"][0]["system"] == SYS.software]
    assert sw["version"] == [{"value": "0.9.1"}]


def test_patient_resource(patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult) -> None:
    (pat,) = resources(visit_bundle(patient, recording, result, base_url=BASE_URL), "Patient")
    mrn = pat["identifier"][0]
    assert (mrn["system"], mrn["value"], mrn["type"]["coding"][0]["code"]) == (
        patient.mrn_system,
        "MRN-0042",
        "MR",
    )
    assert pat["gender"] == "female"
    assert pat["birthDate"] == "1948-11-02"
    assert pat["name"] == [{"use": "official", "family": "Doe", "given": ["Jane"]}]


def test_patient_bundle_shares_patient_and_devices(
    patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult, second_visit: Visit
) -> None:
    bundle = patient_bundle(patient, [(recording, result), second_visit], base_url=BASE_URL)
    assert len(resources(bundle, "Patient")) == 1
    # same two MAC-identified sensors and same software in both visits; left_thigh is per recording
    assert len(resources(bundle, "Device")) == 2 + 1 + 2
    assert len(resources(bundle, "DocumentReference")) == 2
    assert len(resources(bundle, "Provenance")) == 2
    panels = [o for o in resources(bundle, "Observation") if obs_key(o) == "panel"]
    assert [p["effectiveDateTime"] for p in panels] == [
        "2025-02-01T09:00:00+01:00",
        "2025-05-06T14:00:00+02:00",
    ]


# -- transaction --------------------------------------------------------------------------------------------


def test_transaction_uses_conditional_creates_on_identifiers(
    patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult
) -> None:
    tx = transaction_bundle(patient, [(recording, result)], base_url=BASE_URL)
    assert tx["type"] == "transaction"
    conds = {}
    for e in tx["entry"]:
        r, req = e["resource"], e["request"]
        if r["resourceType"] == "Provenance":
            assert req == {"method": "PUT", "url": f"Provenance/{r['id']}"}
            assert e["fullUrl"] == f"urn:uuid:{r['id']}"
            continue
        assert req["method"] == "POST"
        assert req["url"] == r["resourceType"]
        assert "id" not in r
        conds[req["ifNoneExist"]] = r
    assert len(conds) == len(tx["entry"]) - 1  # every key distinct
    assert f"identifier={patient.mrn_system}|MRN-0042" in conds
    assert f"identifier={SYS.recording_sha256}|{'a' * 64}" in conds
    assert f"identifier={SYS.observation_id}|{result.analysis_id}:n_steps" in conds
    assert f"identifier={SYS.observation_id}|{result.analysis_id}:panel" in conds
    # the key is the resource's own identifier
    for cond, r in conds.items():
        system, value = cond.removeprefix("identifier=").split("|")
        assert {"system": system, "value": value} in [
            {"system": i["system"], "value": i["value"]} for i in r["identifier"]
        ]


def test_transaction_can_leave_provenance_out(
    patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult
) -> None:
    tx = transaction_bundle(patient, [(recording, result)], base_url=BASE_URL, provenance="omit")
    assert all(e["request"]["method"] == "POST" for e in tx["entry"])
    assert not [e for e in tx["entry"] if e["resource"]["resourceType"] == "Provenance"]


def test_identifier_values_are_escaped_in_conditional_queries(
    patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult
) -> None:
    odd = replace(patient, mrn="A|B,C&D 1")
    tx = transaction_bundle(odd, [(recording, result)], base_url=BASE_URL)
    assert tx["entry"][0]["request"]["ifNoneExist"] == f"identifier={odd.mrn_system}|A%5C%7CB%5C%2CC%26D%201"


# -- inputs -------------------------------------------------------------------------------------------------


def test_flatten_session_metrics_reads_real_session_metrics() -> None:
    steps = []
    t = 0.0
    for k in range(12):
        side: Side = "left" if k % 2 == 0 else "right"
        t += 0.55
        steps.append(
            StepLength(side, round(100 * t), round(100 * (t - 0.55)), t, 0.55, 0.6 if side == "left" else 0.5)
        )
    sm = session_metrics(steps)
    flat = flatten_session_metrics(sm.as_dict())
    assert list(flat) == [m.key for m in METRICS]
    assert flat["n_steps"] == sm.n_steps
    assert flat["step_length_mean_m"] == pytest.approx(sm.step_length_m.both.mean)
    assert flat["step_length_left_mean_m"] == pytest.approx(0.6)
    assert flat["step_length_right_mean_m"] == pytest.approx(0.5)
    assert flat["cadence_spm"] == pytest.approx(sm.cadence_spm)
    assert flat["step_length_asymmetry_pct"] == pytest.approx(sm.step_length_asymmetry_pct)
    assert flat["stance_mean_pct"] is None  # no toe-offs given: NaN in the core, None here
    # every source path of the table exists in as_dict() (the freezing of gait is the analysis document's own
    # part, gaitlab.analyses.document.freezing_metrics: absent, it is not exported)
    d = sm.as_dict()
    assert flat["freezing_time_pct"] is None
    for m in METRICS:
        if m.source[0] == "freezing":
            continue
        node: Any = d
        for part in m.source:
            assert part in node, m
            node = node[part]


def test_freezing_of_gait_is_exported_in_our_code_system_only(
    patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult
) -> None:
    freezing = {
        "model_version": "fog-test",
        "percent_time_frozen": 12.345,
        "n_episodes": 3,
        "mean_duration_s": 2.47,
        "longest_duration_s": 4.02,
        "total_duration_s": 7.4,
        "n_steps_freezing": 5,
        "episodes": [],
    }
    flat = flatten_session_metrics({"n_steps": 40, "freezing": freezing})
    bundle = visit_bundle(patient, recording, replace(result, metrics=flat), base_url=BASE_URL)
    validate(bundle)
    _, members = panel_and_members(bundle)
    by_key = {obs_key(o): o for o in members}
    expected = {
        "freezing_time_pct": (12.3, "%", "freezing-of-gait-time"),
        "freezing_episodes": (3, "{episodes}", "freezing-of-gait-episodes"),
        "freezing_episode_mean_s": (2.5, "s", "freezing-of-gait-episode-duration"),
        "freezing_episode_longest_s": (4.0, "s", "freezing-of-gait-episode-longest"),
    }
    for key, (value, ucum, code) in expected.items():
        obs = by_key[key]
        assert obs["valueQuantity"]["value"] == value
        assert obs["valueQuantity"]["code"] == ucum
        assert [(c["system"], c["code"]) for c in obs["code"]["coding"]] == [(SYS.gait_metrics, code)]
    assert isinstance(by_key["freezing_episodes"]["valueQuantity"]["value"], int)
    # a session without an episode exports 0 % and 0 episodes, and no durations
    none = {**freezing, "percent_time_frozen": 0.0, "n_episodes": 0, "mean_duration_s": None,
            "longest_duration_s": None}  # fmt: skip
    flat = flatten_session_metrics({"n_steps": 40, "freezing": none})
    _, members = panel_and_members(
        visit_bundle(patient, recording, replace(result, metrics=flat), base_url=BASE_URL)
    )
    keys = {obs_key(o) for o in members}
    assert {"freezing_time_pct", "freezing_episodes"} <= keys
    assert not {"freezing_episode_mean_s", "freezing_episode_longest_s"} & keys


def test_inputs_are_checked(patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult) -> None:
    with pytest.raises(ValueError, match="unknown metric"):
        replace(result, metrics={"step_length_m": 0.6})
    with pytest.raises(ValueError, match="timezone-aware"):
        replace(result, performed_at=result.performed_at.replace(tzinfo=None))
    with pytest.raises(ValueError, match="sha256"):
        replace(recording, sha256_hex="abc")
    with pytest.raises(ValueError, match="URI"):
        replace(patient, mrn_system="clinic mrns")
    with pytest.raises(ValueError, match="sex"):
        replace(patient, sex="f")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="belongs to patient"):
        visit_bundle(patient, recording, replace(result, patient_id="someone-else"), base_url=BASE_URL)
    with pytest.raises(ValueError, match="base_url"):
        visit_bundle(patient, recording, result, base_url="gaitlab.example")


def test_openapi_example_is_a_valid_bundle() -> None:
    example = example_visit_bundle()
    validate(example)
    response = openapi_fhir_response("The visit as a FHIR R4 Bundle", example)
    assert response["content"]["application/fhir+json"]["example"] == example
    json.dumps(response)  # JSON-ready for the OpenAPI document


def test_docs_list_every_code() -> None:
    docs = (Path(__file__).resolve().parents[2] / "docs" / "ehr.md").read_text()
    for m in METRICS:
        assert f"| `{m.key}` | `{m.code}` | {m.display} | `{m.ucum}` |" in docs, m.key
