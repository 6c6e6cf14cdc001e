"""FHIR export of a result whose shank sensors had no common clock, as stored before the clock change
(docs/metrics.md): the stored document still carries a left/right step length, an asymmetry, a double support
and a step-time asymmetry from single steps that span the two clocks. None of them is exported; a note says
why. Review 4 item 4."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from fhir.resources.R4B.bundle import Bundle

from gaitlab.fhir import (
    NO_CLOCK_HIDDEN_METRICS,
    FhirPatient,
    FhirRecording,
    FhirVisitResult,
    exported_metrics,
    session_quality_notes,
    visit_bundle,
)

LABELS = {"unsynchronised": "sensors without a common clock (no left/right split)"}


def _summary(mean: float) -> dict[str, float]:
    return {"n": 40, "mean": mean, "sd": 0.05, "cv_pct": 8.0}


def _stored_before_the_clock_change(**over: Any) -> dict[str, Any]:
    """A ``SessionMetrics.as_dict()`` document of a 2-sensor Physilog walk analysed before the change: per-step
    lengths and times split by the separate clocks (step time 0.48 / 0.80 s alternating), every step flagged."""
    doc: dict[str, Any] = {
        "n_steps": 80,
        "n_steps_included": 72,
        "n_steps_by_flag": {"unsynchronised": 80, "turning": 8},
        "excluded_flags": ["turning"],
        "step_length_m": {"both": _summary(0.62), "left": _summary(0.51), "right": _summary(0.73)},
        "stride_length_m": {"both": _summary(1.24), "left": _summary(1.23), "right": _summary(1.25)},
        "step_time_s": {"both": _summary(0.64), "left": _summary(0.48), "right": _summary(0.80)},
        "double_support_pct": {"both": _summary(31.0), "left": _summary(9.0), "right": _summary(53.0)},
        "cadence_spm": 94.0,
        "step_length_asymmetry_pct": 35.5,
        "step_time_asymmetry_pct": 50.0,
        "side_consistency": {"swapped": False},
        "clocks": {"verdict": "separate"},
    }
    doc.update(over)
    return doc


def test_an_older_no_clock_result_exports_no_left_right_split() -> None:
    for doc in (
        _stored_before_the_clock_change(),
        _stored_before_the_clock_change(clocks={"verdict": "not_checked"}),  # the flags alone say it
        _stored_before_the_clock_change(n_steps_by_flag={"turning": 8}),  # the verdict alone says it
    ):
        flat = exported_metrics(doc)
        assert {k: flat[k] for k in NO_CLOCK_HIDDEN_METRICS} == dict.fromkeys(NO_CLOCK_HIDDEN_METRICS)
        assert {
            "step_length_left_mean_m",
            "step_length_right_mean_m",
            "step_length_asymmetry_pct",
            "step_time_asymmetry_pct",
            "double_support_mean_pct",
        } <= set(NO_CLOCK_HIDDEN_METRICS)
        # what one foot's own clock measures is still exported
        assert flat["stride_length_mean_m"] == 1.24
        assert flat["step_length_mean_m"] == 0.62
        assert flat["cadence_spm"] == 94.0


def test_a_shared_clock_result_keeps_its_split() -> None:
    doc = _stored_before_the_clock_change(n_steps_by_flag={"turning": 8}, clocks={"verdict": "shared"})
    flat = exported_metrics(doc)
    assert (flat["step_length_left_mean_m"], flat["step_length_right_mean_m"]) == (0.51, 0.73)
    assert flat["double_support_mean_pct"] == 31.0
    swapped = exported_metrics({**doc, "side_consistency": {"swapped": True}})
    assert swapped["step_length_left_mean_m"] is None
    assert swapped["double_support_mean_pct"] == 31.0  # a swap hides only the step lengths


def test_the_bundle_leaves_the_split_out_and_says_why(
    patient: FhirPatient, recording: FhirRecording, result: FhirVisitResult
) -> None:
    doc = _stored_before_the_clock_change()
    stored = replace(result, metrics=exported_metrics(doc), notes=session_quality_notes(doc, [], 10, LABELS))
    bundle = visit_bundle(patient, recording, stored, base_url="https://gaitlab.example")
    Bundle.model_validate(bundle)
    text = str(bundle)
    for value in ("0.51", "0.73", "35.5", "31.0"):  # left/right length, asymmetry, double support
        assert value not in text
    panel = next(e["resource"] for e in bundle["entry"] if "hasMember" in e["resource"])
    notes = [n["text"] for n in panel["note"]]
    assert any(n.startswith("no common clock: ") and "no left/right split" in n for n in notes)
    shared = _stored_before_the_clock_change(n_steps_by_flag={"turning": 8}, clocks={"verdict": "shared"})
    assert not any("common clock" in n for n in session_quality_notes(shared, [], 10, LABELS))
