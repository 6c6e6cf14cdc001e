"""The session result's caveats in the FHIR panel (issue 23 items 5, 8): steps used of found and why, an
unreliable mean, a left/right swap, the data-quality warnings — as ``Observation.note``, valid FHIR R4."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from fhir.resources.R4B import get_fhir_model_class
from fhir.resources.R4B.bundle import Bundle

from gaitlab.fhir import FhirPatient, FhirRecording, FhirVisitResult, session_quality_notes, visit_bundle

LABELS = {"turning": "turning", "bout_start": "first step of a walk"}


def _metrics(used: int, swapped: bool = False) -> dict[str, Any]:
    return {
        "n_steps": 116,
        "n_steps_included": used,
        "n_steps_by_flag": {"turning": 71, "bout_start": 10, "backward": 3},
        "excluded_flags": ["bout_start", "turning"],
        "side_consistency": {"swapped": swapped},
    }


def test_notes_say_the_steps_used_the_reasons_and_the_warnings() -> None:
    notes = session_quality_notes(_metrics(35), ["sample rate assumed: 58 Hz"], 10, LABELS)
    assert notes == (
        "35 of 116 steps used in the means; left out: 71 turning, 10 first step of a walk",
        "partial: the means rest on 30 % of the steps (fewer than half); they describe the steps left in, not "
        "the whole session",
        "data quality: sample rate assumed: 58 Hz",
    )
    # 60 of 116: more than half, no such note
    assert not any(n.startswith("partial") for n in session_quality_notes(_metrics(60), [], 10, LABELS))


def test_notes_say_an_unreliable_mean_and_a_swap() -> None:
    notes = session_quality_notes(_metrics(6, swapped=True), [], 10, LABELS)
    assert notes[1] == "unreliable: fewer than 10 steps in the means (the clinic's minimum)"
    assert notes[2].startswith("partial: the means rest on 5 % of the steps")
    assert "exchange their step lengths" in notes[3]
    assert session_quality_notes({}, [], 10, LABELS) == ()  # an older document: nothing invented


def test_a_freezing_result_carries_its_caveat() -> None:
    metrics = {**_metrics(35), "freezing": {"percent_time_frozen": 12.0, "n_episodes": 2}}
    notes = session_quality_notes(metrics, [], 10, LABELS)
    assert any(n.startswith("freezing of gait: detected") and "not yet validated" in n for n in notes)
    assert not any("freezing" in n for n in session_quality_notes(_metrics(35), [], 10, LABELS))


def test_the_panel_carries_the_notes_and_stays_valid(
    patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult
) -> None:
    noted = replace(
        result, notes=session_quality_notes(_metrics(35), ["clipping on 9 % of samples"], 10, LABELS)
    )
    bundle = visit_bundle(patient, recording, noted, base_url="https://gaitlab.example")
    Bundle.model_validate(bundle)
    for entry in bundle["entry"]:
        get_fhir_model_class(entry["resource"]["resourceType"]).model_validate(entry["resource"])
    panel = next(e["resource"] for e in bundle["entry"] if "hasMember" in e["resource"])
    assert [n["text"] for n in panel["note"]] == list(noted.notes)
    plain = visit_bundle(patient, recording, result, base_url="https://gaitlab.example")
    assert all("note" not in e["resource"] for e in plain["entry"])  # no notes: no empty element
