"""Session metrics of a hand-built step table equal hand-computed numbers."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from gaitcore.errors import SignalError
from gaitcore.metrics import Summary, means_coverage, session_metrics, symmetry_index_pct
from gaitcore.steplength import StepLength


def _table() -> list[StepLength]:
    # Left steps 0.70 m, right steps 0.60 m; step time 0.5 s (left) and 0.6 s (right).
    rows = [StepLength("right", 100, -1, 1.0, math.nan, 0.30, flags=frozenset({"bout_start"}))]
    t = 1.0
    for k in range(8):
        side = "left" if k % 2 == 0 else "right"
        dur = 0.5 if side == "left" else 0.6
        t += dur
        flags = frozenset({"turning"}) if k == 7 else frozenset()
        rows.append(
            StepLength(
                side,
                round(100 * t),
                round(100 * (t - dur)),
                t,
                dur,
                0.70 if side == "left" else 0.60,
                flags=flags,
            )
        )  # type: ignore[arg-type]
    return rows


def test_hand_built_table() -> None:
    steps = _table()
    # Times: HS right 1.0; left 1.5, right 2.1, left 2.6, right 3.2, left 3.7, right 4.3, left 4.8, right 5.4 (turning)
    to = {"left": [1.1, 2.2, 3.3, 4.4], "right": [1.6, 2.7, 3.8, 4.9]}
    m = session_metrics(steps, to)
    assert (m.n_steps, m.n_steps_left, m.n_steps_right, m.n_steps_included) == (9, 4, 5, 7)
    assert m.n_steps_by_flag == {"bout_start": 1, "turning": 1}
    assert m.step_length_m.left.mean == pytest.approx(0.70)
    assert m.step_length_m.right.mean == pytest.approx(0.60)
    assert m.step_length_m.both.mean == pytest.approx((4 * 0.7 + 3 * 0.6) / 7)
    assert m.step_length_m.left.sd == pytest.approx(0.0, abs=1e-12)
    sd = float(np.std([0.7] * 4 + [0.6] * 3, ddof=1))
    assert m.step_length_m.both.sd == pytest.approx(sd)
    assert m.step_length_m.both.cv_pct == pytest.approx(100 * sd / m.step_length_m.both.mean)
    assert m.step_time_s.left.mean == pytest.approx(0.5)
    assert m.step_time_s.right.mean == pytest.approx(0.6)
    # Strides: every included step whose predecessor is included: 6 (steps 2..7), each 1.3 m in 1.1 s.
    assert m.stride_length_m.both.n == 6
    assert m.stride_length_m.both.mean == pytest.approx(1.3)
    assert m.stride_time_s.both.mean == pytest.approx(1.1)
    walking = 4 * 0.5 + 3 * 0.6
    assert m.walking_time_s == pytest.approx(walking)
    assert m.cadence_spm == pytest.approx(60 * 7 / walking)
    assert m.gait_speed_mps == pytest.approx((4 * 0.7 + 3 * 0.6) / walking)
    assert m.step_length_symmetry_index_pct == pytest.approx(100 * 0.1 / 0.65)
    assert m.step_length_asymmetry_pct == pytest.approx(100 * 0.1 / 0.65)
    assert m.step_time_symmetry_index_pct == pytest.approx(-100 * 0.1 / 0.55)
    # Left cycle 1.5 → 2.6: own TO 2.2, right TO 1.6, right HS 2.1 → stance 0.7, swing 0.4, DS 0.1 + 0.1.
    assert m.stance_pct.left.mean == pytest.approx(100 * 0.7 / 1.1)
    assert m.swing_pct.left.mean == pytest.approx(100 * 0.4 / 1.1)
    assert m.double_support_pct.left.mean == pytest.approx(100 * 0.2 / 1.1)
    # Right cycle 2.1 → 3.2: own TO 2.7, left TO 2.2, left HS 2.6 → stance 0.6, swing 0.5, DS 0.1 + 0.1.
    assert m.stance_pct.right.mean == pytest.approx(100 * 0.6 / 1.1)
    assert m.swing_pct.right.mean == pytest.approx(100 * 0.5 / 1.1)
    assert m.gait_asymmetry_pct == pytest.approx(100 * abs(math.log(0.5 / 0.4)))
    assert m.swing_time_symmetry_index_pct == pytest.approx(100 * (0.4 - 0.5) / 0.45)
    d = m.as_dict()
    json.dumps(d)  # JSON-ready (NaN → None)
    assert d["step_length_m"]["left"]["mean"] == pytest.approx(0.7)
    assert d["cadence_spm"] == pytest.approx(m.cadence_spm)


def test_including_flagged_steps_and_no_toe_offs() -> None:
    m = session_metrics(_table(), exclude_flags=())
    assert m.n_steps_included == 8  # the bout start has no duration, so it cannot enter
    assert math.isnan(m.stance_pct.both.mean)
    assert m.stance_pct.both.n == 0
    assert m.as_dict()["stance_pct"]["both"]["mean"] is None


def test_summary_and_symmetry_helpers() -> None:
    s = Summary.of([1.0, 2.0, 3.0, float("nan")])
    assert (s.mean, s.sd, s.n) == (2.0, 1.0, 3)
    assert s.cv_pct == pytest.approx(50.0)
    assert math.isnan(Summary.of([]).mean)
    assert math.isnan(Summary.of([1.0]).sd)
    assert symmetry_index_pct(1.1, 0.9) == pytest.approx(20.0)
    assert math.isnan(symmetry_index_pct(float("nan"), 1.0))


def test_rejects_unordered_steps() -> None:
    rows = _table()
    with pytest.raises(SignalError):
        session_metrics([rows[2], rows[1]])


def _phase_rows_reference(hs, to, included_end):  # type: ignore[no-untyped-def]
    """The definition, cycle by cycle: one own toe-off, one contralateral toe-off and heel strike, in order."""
    rows = []
    for side in ("left", "right"):
        other = "right" if side == "left" else "left"
        h = hs[side]
        for i in range(h.shape[0] - 1):
            a, b = float(h[i]), float(h[i + 1])
            if b not in included_end[side]:
                continue
            own = to[side][(to[side] > a) & (to[side] < b)]
            oto = to[other][(to[other] > a) & (to[other] < b)]
            ohs = hs[other][(hs[other] > a) & (hs[other] < b)]
            if own.size != 1 or oto.size != 1 or ohs.size != 1:
                continue
            c, ot, oh = float(own[0]), float(oto[0]), float(ohs[0])
            if a < ot < oh < c < b:
                rows.append((side, b - a, c - a, b - c, (ot - a) + (c - oh)))
    return rows


def test_phase_rows_match_the_cycle_by_cycle_definition() -> None:
    from gaitcore.metrics import _phase_rows

    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.45, 0.6, 400))
    hs = {"left": t[0::2].copy(), "right": t[1::2].copy()}
    to = {s: hs[s][:-1] + rng.uniform(0.55, 0.75, hs[s].shape[0] - 1) for s in hs}
    # irregular cycles: missed and extra events, an empty side
    to["left"] = np.delete(to["left"], [5, 6, 40])
    to["right"] = np.sort(np.append(to["right"], [t[100] + 0.01, t[101] + 0.02]))
    hs["right"] = np.delete(hs["right"], [70])
    included = {s: set(hs[s][1:][rng.uniform(size=hs[s].shape[0] - 1) < 0.9].tolist()) for s in hs}
    got = _phase_rows(hs, to, included)
    want = _phase_rows_reference(hs, to, included)
    assert len(want) > 250
    assert got == want
    empty = {"left": np.zeros(0), "right": hs["right"]}
    assert _phase_rows(empty, to, included) == _phase_rows_reference(empty, to, included)


def test_without_a_common_clock_the_step_time_is_half_of_each_stride() -> None:
    # The _table walk (left steps 0.5 s, right 0.6 s: every stride 1.1 s) with the right clock 0.2 s late:
    # each step's time alternates 0.7 / 0.4 s, but each foot's strides are on its own clock.
    rows = _table()
    shifted = [s.heel_strike_s + (0.2 if s.side == "right" else 0.0) for s in rows]
    steps = [
        StepLength(
            s.side,
            s.heel_strike_idx,
            s.start_idx,
            shifted[i],
            shifted[i] - shifted[i - 1] if i else math.nan,
            s.length_m,
            flags=s.flags | {"unsynchronised"},
        )
        for i, s in enumerate(rows)
    ]
    assert {round(s.duration_s, 3) for s in steps[1:]} == {0.3, 0.8}  # the split the data cannot give
    m = session_metrics(steps, exclude_flags={"turning", "bout_start"})
    assert m.step_time_s.both.mean == pytest.approx(0.55)  # the truth: (0.5 + 0.6) / 2
    assert m.step_time_s.both.sd == pytest.approx(0.0, abs=1e-12)  # every stride is 1.1 s
    assert m.step_time_s.left.n == m.step_time_s.right.n == 0
    assert math.isnan(m.step_time_symmetry_index_pct)
    assert m.step_length_m.both.mean == pytest.approx(0.65)


@pytest.mark.parametrize(
    ("used", "found", "partial", "few"),
    [
        (12, 74, True, False),
        (37, 74, False, False),
        (36, 74, True, False),
        (9, 12, False, True),
        (0, 0, False, True),  # no steps: none left out, so not partial (only few)
    ],
)
def test_means_coverage_partial_below_half_of_the_steps(
    used: int, found: int, partial: bool, few: bool
) -> None:
    c = means_coverage(used, found, min_steps=10)
    assert (c.partial, c.few) == (partial, few)
    assert c.as_dict()["share"] == (None if found == 0 else pytest.approx(used / found))
