"""bench/output_check.py: a comparison that fails on missing cases, probability differences and shape mismatches."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))

import output_check


def _case(episodes: list[list[int]]) -> dict[str, Any]:
    return {"fog": {"episodes_ms": episodes, "percent_frozen_x100": 1234}}


REF = {
    "walk": {"steps": [["left", 500, 600, 1200, []]], "mean_step_mm": 600},
    "trial A": _case([[1000, 2500]]),
}
P = {"trial A": np.array([0.1, 0.2, 0.9])}


def _compare(
    got: dict[str, Any], probabilities: dict[str, np.ndarray], tolerance: float = 1e-9
) -> tuple[list[str], int]:
    return output_check.compare(got, REF, probabilities, P, tolerance)


def test_the_same_output_passes() -> None:
    lines, failed = _compare({k: dict(v) for k, v in REF.items()}, {"trial A": P["trial A"] + 1e-12})
    assert failed == 0
    assert all("SAME" in line for line in lines)


def test_a_case_missing_from_either_side_fails() -> None:
    # ../shared/data not mounted: the FoG trial vanishes from the new run
    lines, failed = _compare({"walk": REF["walk"]}, {})
    assert failed == 1
    assert any("trial A: MISSING from this run" in line for line in lines)
    # a case the reference does not have
    lines, failed = _compare({**REF, "trial B": _case([])}, dict(P))
    assert failed == 1
    assert any("trial B: MISSING from the reference" in line for line in lines)


def test_a_probability_difference_above_the_tolerance_fails_and_any_with_exact() -> None:
    moved = {"trial A": np.array([0.1, 0.2, 0.9 + 1e-6])}  # the episodes unchanged, the probability not
    assert _compare(dict(REF), moved)[1] == 1
    assert _compare(dict(REF), moved, tolerance=1e-5)[1] == 0
    tiny = {"trial A": np.array([0.1, 0.2, 0.9 + 1e-15])}
    assert _compare(dict(REF), tiny, tolerance=0.0)[1] == 1  # --exact
    assert _compare(dict(REF), {"trial A": P["trial A"].copy()}, tolerance=0.0)[1] == 0


def test_a_probability_of_another_length_or_only_on_one_side_fails_without_crashing() -> None:
    lines, failed = _compare(dict(REF), {"trial A": np.array([0.1, 0.2])})
    assert failed == 1
    assert "shape (2,) vs (3,)" in lines[-1]
    lines, failed = _compare(dict(REF), {})
    assert failed == 1
    assert "only in the reference" in lines[-1]
    lines, failed = _compare(dict(REF), {"trial A": np.array([0.1, np.nan, 0.9])})
    assert failed == 1


def test_a_summary_that_differs_fails() -> None:
    lines, failed = _compare({**REF, "walk": {**REF["walk"], "mean_step_mm": 601}}, dict(P))
    assert failed == 1
    assert "walk: DIFFERENT in mean_step_mm" in lines[0]
