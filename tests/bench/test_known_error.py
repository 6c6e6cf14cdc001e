"""bench/known_error.py: the real-walking figure of a configuration from bench/real.py rows, on hand-made rows."""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))

import known_error

NONE = {"n": 0, "bias_m": math.nan, "ref_mean_m": math.nan}


def _agree(n: int, bias_m: float, ref_mean_m: float) -> dict[str, Any]:
    return {"n": n, "bias_m": bias_m, "ref_mean_m": ref_mean_m}


def _row(case: str, steps: dict[str, Any], strides: dict[str, Any], known: bool) -> dict[str, Any]:
    return {
        "case": case,
        "method": "best",
        "configuration": "4",
        "steps": steps,
        "strides": strides,
        "split": {"known": known},
    }


def test_the_largest_bias_of_a_session_mean_with_enough_pairs_over_the_recordings() -> None:
    rows = [
        # shared clock: the right side's mean step −0.06 m of 0.60 m (−10 %, 4 pairs) is the worst counted;
        # the left's −0.30 m rests on 2 steps and does not count
        _row(
            "a",
            {"both": _agree(6, -0.03, 0.60), "left": _agree(2, -0.30, 0.60), "right": _agree(4, -0.06, 0.60)},
            {"left": _agree(3, -0.06, 1.20), "right": _agree(3, -0.072, 1.20)},
            known=True,
        ),
        # separate clocks: no split, so the per-side steps do not count however wrong; strides −4 / +6 %
        _row(
            "b",
            {"both": NONE, "left": _agree(50, -0.5, 0.6), "right": _agree(50, -0.5, 0.6)},
            {"left": _agree(100, -0.052, 1.30), "right": _agree(100, 0.078, 1.30)},
            known=False,
        ),
        _row("c", {"both": NONE, "left": NONE, "right": NONE}, {"left": NONE, "right": NONE}, known=True),
        {"case": "d", "method": "best", "configuration": "4", "error": "ValueError: no steps"},
    ]
    got = known_error.real_table(rows)["best/4"]
    assert got["pct"] == pytest.approx(10.0, abs=1e-9)
    assert got["where"].startswith("a, step, right: -10.0 %")
    assert (got["cases"], got["without"]) == (["a", "b"], ["c"])
    assert known_error.real_table(rows, min_pairs=1)["best/4"]["pct"] == pytest.approx(50.0, abs=1e-9)
