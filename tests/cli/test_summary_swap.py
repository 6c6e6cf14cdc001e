"""The CLI's summary does not present per-side means of a recording whose sides swap as trustworthy."""

from __future__ import annotations

from typing import Any

from gaitlab.cli import _summary


def _doc(swapped: bool) -> dict[str, Any]:
    side = {"mean": 0.68, "sd": 0.1, "cv_pct": 15.0, "n": 120}
    return {
        "version": "test",
        "config": {"sensors": 4, "thigh": None, "method": "best"},
        "sample_rate_hz": 58.0,
        "steps": [],
        "metrics": {
            "excluded_flags": [],
            "step_length_m": {"both": side, "left": side, "right": side},
            "side_consistency": {"swapped": swapped},
        },
        "warnings": [],
    }


def test_a_swap_marks_the_per_side_means() -> None:
    lines = _summary(_doc(True)).splitlines()
    sided = [line for line in lines if line.startswith("mean step length")]
    assert len(sided) == 2
    assert all("the sides swap inside the recording" in line for line in sided)
    assert "swap" not in _summary(_doc(False))


def test_the_summary_says_what_the_means_rest_on_and_flags_a_minority() -> None:
    doc = _doc(False)
    doc["metrics"] |= {"n_steps": 74, "n_steps_included": 12}
    assert "the means rest on 12 of 74 steps (16 %) — partial: fewer than half" in _summary(doc)
    doc["metrics"] |= {"n_steps_included": 60}
    line = next(x for x in _summary(doc).splitlines() if x.startswith("the means rest on"))
    assert line == "the means rest on 60 of 74 steps (81 %)"
