"""The left/right consistency check (``gaitcore.metrics.side_consistency``): sides that exchange their step
lengths inside a recording are a swap, not a symmetric gait."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gaitcore.metrics import side_consistency
from gaitcore.pipeline import AnalysisConfig
from gaitlab.analyses.runner import BodySize, analyze_recording
from gaitlab.importers import load_recording


def _walk(
    left_m: tuple[float, float], right_m: tuple[float, float], n: int = 120, sd_m: float = 0.03, seed: int = 1
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``n`` alternating steps at 0.5 s; the first half at ``(left_m[0], right_m[0])``, then ``[1]``."""
    rng = np.random.default_rng(seed)
    t = 0.5 * np.arange(n)
    sides = np.where(np.arange(n) % 2 == 0, "left", "right")
    half = np.arange(n) >= n // 2
    mean = np.where(
        sides == "left", np.where(half, left_m[1], left_m[0]), np.where(half, right_m[1], right_m[0])
    )
    return t, mean + rng.normal(0.0, sd_m, n), sides


def test_sides_exchanging_their_lengths_is_a_swap() -> None:
    t, v, s = _walk((0.53, 0.92), (0.77, 0.53))
    got = side_consistency(t, v, s)
    assert got.swapped
    assert 25.0 < got.split_s < 35.0  # the exchange is at 30 s
    assert got.before_left_m == pytest.approx(0.53, abs=0.02)
    assert got.before_right_m == pytest.approx(0.77, abs=0.02)
    assert got.after_left_m == pytest.approx(0.92, abs=0.02)
    assert got.after_right_m == pytest.approx(0.53, abs=0.02)


@pytest.mark.parametrize(
    ("left_m", "right_m"),
    [
        ((0.6, 0.6), (0.6, 0.6)),
        ((0.55, 0.55), (0.7, 0.7)),
        ((0.5, 0.6), (0.7, 0.8)),
        ((0.60, 0.62), (0.62, 0.60)),
    ],
    ids=["symmetric", "steady-asymmetry", "both-longer-later", "small-exchange"],
)
def test_a_steady_or_small_difference_is_not_a_swap(
    left_m: tuple[float, float], right_m: tuple[float, float]
) -> None:
    got = side_consistency(*_walk(left_m, right_m))
    assert not got.swapped
    assert np.isnan(got.split_s)


def test_too_few_steps_or_missing_lengths_are_not_judged() -> None:
    t, v, s = _walk((0.53, 0.92), (0.77, 0.53), n=24)
    assert not side_consistency(t, v, s).swapped  # fewer than 8 steps per side in a part
    t, v, s = _walk((0.53, 0.92), (0.77, 0.53))
    v[::3] = np.nan
    assert side_consistency(t, v, s).swapped  # NaN lengths are ignored, not propagated


@pytest.mark.shared_data
def test_hugadb_01_00_is_flagged_and_a_clean_walk_is_not(shared_data: Path) -> None:
    """HuGaDB 01_00: left 0.53 / right 0.77 m, then 0.92 / 0.53 m (4 sensors); 06_00 walks steadily."""
    found = {}
    for name in ("01_00", "06_00"):
        rec = load_recording(shared_data / f"hugadb/HuGaDB_v1_walking_{name}.txt")
        a = analyze_recording(rec, BodySize(), AnalysisConfig(sensors=4))
        used = [st for st in a.steps if not set(st.flags) & set(a.metrics.excluded_flags)]
        found[name] = side_consistency(
            [st.heel_strike_s for st in used], [st.length_m for st in used], [st.side for st in used]
        )
    swap = found["01_00"]
    assert swap.swapped
    assert 50.0 < swap.split_s < 75.0
    assert swap.before_left_m < swap.before_right_m - 0.1
    assert swap.after_left_m > swap.after_right_m + 0.1
    assert not found["06_00"].swapped
