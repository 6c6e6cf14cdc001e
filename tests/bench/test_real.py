"""bench/real.py: its scoring against analytic oracles, and the issue-20 targets on the TRIPOD treadmill walk,
on the Vicon-driven IMUs' 4- and 3-sensor steps (MAPE ≤ 2 / 3.5 % on every draw) and on their segment tilts
(4 sensors: every segment's RMSE ≤ 1.5°, max ≤ 4° outside turns).

The treadmill targets (2 sensors, each foot aligned to the walkway on its own): strides MAPE ≤ 3 % and
|bias| ≤ 2 % per foot, heel strikes ≥ 99 % within ±40 ms per side, the missing common clock reported and no
left/right step split printed. Targets the estimator does not meet yet are strict xfails with the figure
measured, so they flip when the fixes land. Skips cleanly without ``../shared/data``.
"""

from __future__ import annotations

import dataclasses
import math
import sys
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))

import cases_neura_vicon
import cases_tripod
import real
from gaitcore.steplength import StepLength
from gaitlab.analyses.runner import BodySize, analyze_recording
from gaitlab.importers import ImportedRecording, SensorStream
from gaitlab.importers.model import CLOCKS_NOT_SYNCHRONISED
from real_cases import ReferenceCase, SideReference

SIDES = ("left", "right")

# ------------------------------------------------------------------------------- the scoring, analytically


def _gait(n: int, stride_s: float, start_s: float, seed: int) -> np.ndarray:
    """Heel strikes of one foot: a stride of ``stride_s`` with ±3 % variation from one stride to the next."""
    rng = np.random.default_rng(seed)
    return start_s + np.cumsum(stride_s * (1 + 0.03 * rng.standard_normal(n)))


@pytest.mark.parametrize("offset_s", [-37.25, 0.0, 0.013, 14.7])
def test_alignment_recovers_a_known_offset_per_side(offset_s: float) -> None:
    ref = _gait(100, 1.1, 20.0, 1)
    rng = np.random.default_rng(2)
    est = ref - offset_s + 0.008 * rng.standard_normal(ref.size)  # the detector's ±8 ms jitter
    est = np.delete(est, [5, 40, 77])  # missed strikes
    est = np.sort(np.concatenate([est, [3.0, 60.123 - offset_s]]))  # spurious ones
    a = real.align_offset([est], [ref])
    assert a.offset_s == pytest.approx(offset_s, abs=0.003)
    assert a.matched == 97
    assert a.runner_up_matched < a.matched


def test_alignment_of_a_shared_clock_uses_both_sides_with_one_offset() -> None:
    left = _gait(60, 1.2, 5.0, 3)
    right = _gait(60, 1.2, 5.6, 4)
    est_l = left - 2.5 + 0.015  # left strikes detected 15 ms late
    est_r = right - 2.5 - 0.015  # right strikes 15 ms early
    a = real.align_offset([est_l, est_r], [left, right])
    # One offset for both sides: it lands between the two sides' latencies, and every strike matches.
    assert 2.5 - 0.015 - 0.001 <= a.offset_s <= 2.5 + 0.015 + 0.001
    assert a.matched == 120


def test_alignment_with_nothing_to_match() -> None:
    a = real.align_offset([np.zeros(0)], [np.array([1.0, 2.0])])
    assert math.isnan(a.offset_s)
    assert a.matched == 0


def test_agreement_of_a_known_array() -> None:
    ref = np.array([1.0, 1.2, 0.8, 1.0, np.nan])
    est = np.array([1.1, 1.2, 0.7, 0.9, 1.0])  # errors +0.1, 0, −0.1, −0.1 (the NaN pair is left out)
    a = real.agreement(est, ref)
    err = np.array([0.1, 0.0, -0.1, -0.1])
    assert a["n"] == 4
    assert a["mae_m"] == pytest.approx(0.075)
    assert a["bias_m"] == pytest.approx(-0.025)
    assert a["mape_pct"] == pytest.approx(100 * np.mean(np.abs(err) / ref[:4]))  # (10 + 0 + 12.5 + 10) / 4
    assert a["mape_pct"] == pytest.approx(8.125)
    assert a["bias_pct"] == pytest.approx((10 + 0 - 12.5 - 10) / 4)
    sd = float(np.std(err, ddof=1))
    assert a["loa_low_m"] == pytest.approx(-0.025 - 1.96 * sd)
    assert a["loa_high_m"] == pytest.approx(-0.025 + 1.96 * sd)
    assert real.agreement(np.zeros(0), np.zeros(0))["n"] == 0


def test_nearest_and_windows() -> None:
    idx, d = real.nearest(np.array([0.0, 1.04, 5.0]), np.array([3.0, 1.0, 0.1]))
    assert idx.tolist() == [2, 1, 0]
    np.testing.assert_allclose(d, [0.1, -0.04, -2.0])
    assert real.in_windows(np.array([0.5, 1.5, 3.0]), [(1.0, 2.0), (2.9, 3.1)]).tolist() == [
        False,
        True,
        True,
    ]


def _step(
    side: str, t: float, length: float, stride: float = math.nan, flags: tuple[str, ...] = ()
) -> StepLength:
    return StepLength(side, 0, 0, t, 0.5, length_m=length, stride_m=stride, flags=frozenset(flags))  # type: ignore[arg-type]


def test_stride_is_measured_or_the_sum_of_two_steps() -> None:
    steps = [_step("left", 0.0, 0.60), _step("right", 0.5, 0.65), _step("left", 1.0, 0.62, stride=1.30)]
    assert real.stride_of(steps, 1) == pytest.approx(1.25)
    assert real.stride_of(steps, 2) == pytest.approx(1.30)
    assert math.isnan(real.stride_of(steps, 0))
    flagged = [_step("left", 0.0, 0.60, flags=("turning",)), _step("right", 0.5, 0.65)]
    assert math.isnan(real.stride_of(flagged, 1))


def test_a_step_whose_split_is_unknown_counts_for_its_stride_only() -> None:
    if not real.SPLIT_FLAGS:
        pytest.skip("the estimator has no split flags")
    flag = next(iter(real.SPLIT_FLAGS))
    s = _step("left", 0.0, 0.6, stride=1.2, flags=(flag,))
    assert real.counted_stride(s)
    assert not real.counted(s)
    assert not real.counted_stride(_step("left", 0.0, 0.6, stride=1.2, flags=("turning",)))


def test_clock_reported_levels() -> None:
    def analysis(check: object = None, *warnings: str) -> Any:
        return SimpleNamespace(clock_check=check, warnings=warnings)

    assert real.clock_reported(analysis()) == "no"
    assert real.clock_reported(analysis(None, f"{CLOCKS_NOT_SYNCHRONISED}: each file …")) == "yes"
    assert real.clock_reported(analysis(SimpleNamespace(disagree=True, suspicious=False))) == "yes"
    assert real.clock_reported(analysis(SimpleNamespace(disagree=False, suspicious=True))) == "possible"
    assert real.clock_reported(analysis(None, "the shank sensors may not share a clock")) == "possible"


def test_score_analysis_of_a_known_analysis() -> None:
    """A hand-made analysis against a hand-made reference: offsets, exclusions, flags and errors as built."""
    n = 20
    ref_hs = {"left": 10.0 + 1.2 * np.arange(n), "right": 10.6 + 1.2 * np.arange(n)}
    side_ref = {
        sd: SideReference(ref_hs[sd], np.full(n, 1.2), np.full(n, 0.6)) for sd in SIDES
    }  # strides 1.2 m, steps 0.6 m
    t_rec0 = 100.0  # the recording's clock at the analysis' time 0; reference clock = recording clock + 5 s
    lag = {"left": 0.0, "right": 0.1}  # the right sensor's clock runs 0.1 s behind the left
    err = {"left": 0.03, "right": -0.06}  # each step this much too long, each stride twice that
    steps = []
    for k in range(n):
        for sd in SIDES:
            t = float(ref_hs[sd][k]) - 5.0 - t_rec0 + lag[sd]
            flags = ("turning",) if (sd == "left" and k == 7) else ()
            steps.append(_step(sd, t, 0.6 + err[sd], stride=1.2 + 2 * err[sd], flags=flags))
    steps.sort(key=lambda s: s.heel_strike_s)
    stream = SensorStream(
        "left_shank",
        t_rec0 + np.arange(3000) / 100.0,
        np.zeros((3000, 3)),
        np.zeros((3000, 3)),
        100.0,
        np.zeros(3000, bool),
    )
    recording = ImportedRecording("canonical", (), 100.0, {"left_shank": stream, "right_shank": stream})
    case = ReferenceCase(
        name="known",
        recording=recording,
        height_m=1.7,
        configurations=("2",),
        left=side_ref["left"],
        right=side_ref["right"],
        clock="per_side",
        exclude_s=((ref_hs["right"][3] - 0.1, ref_hs["right"][3] + 0.1),),  # one right strike kept out
    )
    nan_summary = SimpleNamespace(mean=math.nan)
    analysis: Any = SimpleNamespace(
        segments={"left_shank": None, "right_shank": None},
        heel_strikes_s={sd: np.array([s.heel_strike_s for s in steps if s.side == sd]) for sd in SIDES},
        steps=tuple(steps),
        metrics=SimpleNamespace(step_length_m=SimpleNamespace(left=nan_summary, right=nan_summary)),
        warnings=(),
        clock_check=SimpleNamespace(disagree=True, suspicious=False),
        time_s=np.arange(3000) / 100.0,
    )
    row = real.score_analysis(case, analysis)
    # Offsets are reference − recording clock: 5 s, and 0.1 s less for the right sensor's lagging clock.
    assert row["offset_s"]["left"] == pytest.approx(5.0, abs=1e-6)
    assert row["offset_s"]["right"] == pytest.approx(5.0 - 0.1, abs=1e-6)
    assert row["heel_strikes"]["left"]["aligned"]["recall_pct"] == 100.0
    assert row["heel_strikes"]["right"]["n_reference"] == n - 1
    assert row["strides"]["left"]["n"] == n - 1  # the turning step is out
    assert row["strides"]["left"]["n_flagged"] == 1
    assert row["strides"]["right"]["n"] == n - 1  # the excluded strike is out
    assert row["strides"]["left"]["bias_pct"] == pytest.approx(100 * 0.06 / 1.2)
    assert row["strides"]["right"]["bias_pct"] == pytest.approx(-100 * 0.12 / 1.2)
    assert row["strides"]["right"]["mape_pct"] == pytest.approx(10.0)
    assert row["steps"]["both"]["mae_m"] == pytest.approx((19 * 0.03 + 19 * 0.06) / 38)
    assert row["split"]["known"] is False
    assert row["clock_reported"] == "yes"


# ------------------------------------------------------------------------------ the treadmill, for real


@pytest.fixture(scope="module")
def treadmill(shared_data: Path) -> tuple[ReferenceCase, dict[str, Any]]:
    found = cases_tripod.cases(shared_data)
    if not found:
        pytest.skip(f"TRIPOD treadmill data not under {shared_data}")
    case = found[0]
    (row,) = real.run_case(case, methods=("best",))
    assert "error" not in row, row.get("error")
    return case, row


def test_treadmill_reference_is_read_as_the_walkway_states_it(
    treadmill: tuple[ReferenceCase, dict[str, Any]],
) -> None:
    case, _ = treadmill
    assert case.clock == "per_side"
    assert case.configurations == ("2",)
    assert case.height_m == pytest.approx(1.725)
    assert case.recording.shared_clock is False
    # Rows 1–2 (R then L: the protocol starts with the right foot) are contacts without step lengths.
    assert case.right.heel_strikes_s[0] < case.left.heel_strikes_s[0]
    assert math.isnan(case.right.stride_lengths_m[0])
    assert math.isnan(case.left.stride_lengths_m[0])
    assert np.isfinite(case.right.stride_lengths_m[1:]).all()
    # The walk: 219 contacts, about 1.2–1.3 m strides at 3.7 km/h.
    assert case.left.heel_strikes_s.size + case.right.heel_strikes_s.size == 219
    assert 1.15 < float(np.nanmedian(case.left.stride_lengths_m)) < 1.35


def test_treadmill_each_side_aligns_to_the_walkway(treadmill: tuple[ReferenceCase, dict[str, Any]]) -> None:
    _, row = treadmill
    for sd in SIDES:
        n_ref = row["heel_strikes"][sd]["n_reference"]
        assert row["offset_matched"][sd] >= 0.9 * n_ref
        assert (
            row["offset_matched"][sd] > row["offset_runner_up_matched"][sd] + 5
        )  # one offset, not a stride off
    # The two shank clocks differ (the README: 50–170 ms by the walkway): the per-side offsets show it.
    assert 0.05 < abs(row["offset_s"]["left"] - row["offset_s"]["right"]) < 0.3


@pytest.mark.xfail(strict=True, reason="measured 2026-12-24: stride MAPE left 5.6 %, right 4.2 % (2 sensors)")
@pytest.mark.parametrize("side", SIDES)
def test_treadmill_strides_within_3_pct(treadmill: tuple[ReferenceCase, dict[str, Any]], side: str) -> None:
    _, row = treadmill
    s = row["strides"][side]
    assert s["n"] >= 0.9 * row["heel_strikes"][side]["n_reference"]
    assert s["mape_pct"] <= 3.0


@pytest.mark.xfail(
    strict=True, reason="measured 2026-12-24: stride bias left −5.5 %, right −4.0 % (2 sensors)"
)
@pytest.mark.parametrize("side", SIDES)
def test_treadmill_stride_bias_within_2_pct(
    treadmill: tuple[ReferenceCase, dict[str, Any]], side: str
) -> None:
    _, row = treadmill
    assert abs(row["strides"][side]["bias_pct"]) <= 2.0


@pytest.mark.parametrize(
    "side",
    [
        "left",  # met since a shank that does not see its impacts takes none (97.2 → 99.1 %)
        pytest.param(
            "right",
            marks=pytest.mark.xfail(
                strict=True, reason="measured 2026-12-24: 98.2 % within ±40 ms (2 misses)"
            ),
        ),
    ],
)
def test_treadmill_heel_strikes_99_pct_within_40_ms(
    treadmill: tuple[ReferenceCase, dict[str, Any]], side: str
) -> None:
    _, row = treadmill
    assert row["heel_strikes"][side]["aligned"]["recall_pct"] >= 99.0


@pytest.mark.parametrize("side", SIDES)
def test_treadmill_holds_at_least_todays_figures(
    treadmill: tuple[ReferenceCase, dict[str, Any]], side: str
) -> None:
    """Floors a little under the figures measured on 2026-12-24 (stride MAPE 5.6 / 4.2 %, bias −5.5 / −4.0 %,
    heel strikes 97.2 / 98.2 %): a regression fails here while the strict xfails above wait for the targets."""
    _, row = treadmill
    assert row["strides"][side]["mape_pct"] <= 7.0
    assert abs(row["strides"][side]["bias_pct"]) <= 7.0
    assert row["heel_strikes"][side]["aligned"]["recall_pct"] >= 96.0


def test_treadmill_missing_clock_reported_and_no_step_split(
    treadmill: tuple[ReferenceCase, dict[str, Any]],
) -> None:
    _, row = treadmill
    assert row["clock_reported"] == "yes"
    assert not row["split"]["known"]
    assert row["steps"]["left"]["n"] == row["steps"]["right"]["n"] == 0  # no step counted as a known split


def test_treadmill_missing_clock_found_from_the_signals(
    treadmill: tuple[ReferenceCase, dict[str, Any]],
) -> None:
    """Without the importer's flag (the same files converted, say, to canonical CSV) the analysis must still say
    the clocks disagree (whether it then withholds the split is the estimator's decision: the check alone
    cannot tell separate clocks from a strongly asymmetric gait)."""
    case, _ = treadmill
    unflagged = dataclasses.replace(
        case,
        recording=dataclasses.replace(case.recording, warnings=(), shared_clock=True),
    )
    (row,) = real.run_case(unflagged, methods=("best",))
    assert "error" not in row
    assert row["clock_reported"] == "yes"


# --------------------------------------------------------------- the Vicon-driven IMUs: the leg geometry


VICON_DRAWS = [f"vicon-s03-{rate:g}hz-seed{seed}" for seed, rate in cases_neura_vicon.DRAWS]


@pytest.fixture(scope="module")
def vicon_geometry(shared_data: Path) -> dict[tuple[str, str, bool], dict[str, Any]]:
    """The 4- and 3-sensor rows of every Vicon-driven draw (``bench/cases_neura_vicon.py``) by (case, cfg,
    pelvis_rotation): the leg sensors alone (``4``, ``3``), with the synthesised sacrum sensor (``4p``, ``3p``),
    and the 4 leg sensors with the opt-in thighs' pelvis rotation."""
    found = cases_neura_vicon.cases(shared_data)
    if not found:
        pytest.skip(f"neura-vicon data not under {shared_data}")
    rows = {}
    for case in found:
        configurations = ("4", "3", "4p", "3p")
        for row in real.run_case(dataclasses.replace(case, configurations=configurations), methods=("best",)):
            assert "error" not in row, row.get("error")
            rows[(case.name, row["configuration"], False)] = row
        config = dataclasses.replace(real.config_for("4", "best"), pelvis_rotation=True)
        analysis = analyze_recording(case.recording, BodySize(height_m=case.height_m), config)
        rows[(case.name, "4", True)] = real.score_analysis(case, analysis)
    return rows


# ------------------------------------------------------- the Vicon-driven IMU sets, 4 sensors: segment tilt

VICON_THIGHS = ("left_thigh", "right_thigh")


@pytest.fixture(scope="module")
def vicon_four(shared_data: Path) -> list[tuple[ReferenceCase, dict[str, Any]]]:
    """The six synthesised draws of ``bench/cases_neura_vicon.py``, analysed with 4 sensors and the opt-in
    ``AnalysisConfig.thigh_axes`` (the default's tilts: ``vicon_geometry``)."""
    found = cases_neura_vicon.cases(shared_data)
    if not found:
        pytest.skip(f"Neura Vicon markers not under {shared_data}")
    out = []
    config = dataclasses.replace(real.config_for("4", "best"), thigh_axes=True)
    for case in found:
        analysis = analyze_recording(case.recording, BodySize(height_m=case.height_m), config)
        out.append((case, real.score_analysis(case, analysis)))
    return out


def test_vicon_thighs_hold_at_least_todays_figures(
    vicon_four: list[tuple[ReferenceCase, dict[str, Any]]],
) -> None:
    """Floors a little over the figures measured on 2026-12-24 with each thigh's axis from its two joints
    (thigh tilt RMSE 0.41–4.57°, the right thighs 0.77–2.26° where ψ from standing gave 8.6–8.8°; 4-sensor
    strides MAPE 2.2–4.5 %, 5.3–6.3 % by default): a regression fails here while the strict xfail below waits."""
    for case, row in vicon_four:
        for loc in VICON_THIGHS:
            assert row["tilt"][loc]["rmse_deg"] <= 5.0, (case.name, loc, row["tilt"][loc])
        assert row["tilt"]["right_thigh"]["rmse_deg"] <= 3.0, (case.name, row["tilt"]["right_thigh"])
        for side in SIDES:
            assert row["strides"][side]["mape_pct"] <= 5.5, (case.name, side, row["strides"][side])


@pytest.mark.xfail(
    strict=True,
    reason="measured 2026-12-24: 4.6–5.2 % (with the opt-in AnalysisConfig.pelvis_rotation 2.5–4.0 %)",
)
@pytest.mark.parametrize("name", VICON_DRAWS)
def test_vicon_four_sensor_steps_within_2_pct(
    vicon_geometry: dict[tuple[str, str, bool], dict[str, Any]], name: str
) -> None:
    assert vicon_geometry[(name, "4", False)]["steps"]["both"]["mape_pct"] <= 2.0


@pytest.mark.xfail(strict=True, reason="measured 2026-12-24: 9.2–11.7 %")
@pytest.mark.parametrize("name", VICON_DRAWS)
def test_vicon_three_sensor_steps_within_3_5_pct(
    vicon_geometry: dict[tuple[str, str, bool], dict[str, Any]], name: str
) -> None:
    assert vicon_geometry[(name, "3", False)]["steps"]["both"]["mape_pct"] <= 3.5


@pytest.mark.parametrize("name", VICON_DRAWS)
def test_vicon_geometry_holds_todays_figures(
    vicon_geometry: dict[tuple[str, str, bool], dict[str, Any]], name: str
) -> None:
    """Floors a little under today's figures (4 sensors: MAPE 4.6–5.2 %, bias −4.1…−5.2 %; 3 sensors
    9.2–11.7 %)."""
    four = vicon_geometry[(name, "4", False)]["steps"]["both"]
    assert four["mape_pct"] <= 5.7
    assert abs(four["bias_pct"]) <= 5.7
    assert vicon_geometry[(name, "3", False)]["steps"]["both"]["mape_pct"] <= 12.5


@pytest.mark.parametrize("name", VICON_DRAWS)
def test_vicon_four_sensor_steps_with_the_pelvis_rotation(
    vicon_geometry: dict[tuple[str, str, bool], dict[str, Any]], name: str
) -> None:
    """The opt-in hip lead (ψ from the thighs' yaw): MAPE 2.5–4.0 %, bias −0.3…−2.1 % measured. On this synthesis
    the thighs turn with the pelvis by construction (``MocapImuConfig.lateral_axis="pelvis"``): a check of the
    geometry and of ψ̂, not evidence that real thighs give ψ (``docs/observer.md``)."""
    four = vicon_geometry[(name, "4", True)]["steps"]["both"]
    assert four["mape_pct"] <= 4.5
    assert abs(four["bias_pct"]) <= 3.0
    assert four["mape_pct"] < vicon_geometry[(name, "4", False)]["steps"]["both"]["mape_pct"]


@pytest.mark.xfail(
    strict=True,
    reason="measured 2026-12-24 with thigh_axes: worst segment tilt RMSE 3.9–4.6° per draw (left shank "
    "3.9–4.1°, left thigh up to 4.6°), max up to 7.9° (by default: right thigh 8.6–8.8°)",
)
def test_vicon_tilt_within_target_on_every_segment(
    vicon_four: list[tuple[ReferenceCase, dict[str, Any]]],
) -> None:
    for _, row in vicon_four:
        for tilt in row["tilt"].values():
            assert tilt["rmse_deg"] <= 1.5
            assert tilt["max_deg"] <= 4.0


def test_vicon_thigh_axes_are_opt_in(
    vicon_geometry: dict[tuple[str, str, bool], dict[str, Any]],
    vicon_four: list[tuple[ReferenceCase, dict[str, Any]]],
) -> None:
    """By default the thighs keep ψ from standing (right thigh 8.6–8.8° RMSE measured); with the option every
    draw's right thigh is closer (0.77–2.26°)."""
    for case, row in vicon_four:
        default = vicon_geometry[(case.name, "4", False)]["tilt"]["right_thigh"]["rmse_deg"]
        assert default > 7.0
        assert row["tilt"]["right_thigh"]["rmse_deg"] < default - 5.0


@pytest.mark.parametrize("name", VICON_DRAWS)
def test_vicon_steps_with_the_sacrum_sensor(
    vicon_geometry: dict[tuple[str, str, bool], dict[str, Any]], name: str
) -> None:
    """ψ from the synthesised sacrum sensor (the default when a recording has a pelvis sensor): 4 sensors step
    MAPE 2.6–4.3 %, bias −1.3…−2.4 %, strides 2.4–3.6 % measured (4.6–5.2 %, −4.1…−5.2 %, 5.3–6.3 % without
    it); 3 sensors 8.7–11.2 % (9.2–11.7 % without). Floors a little over those figures, and the 4 sensors must be
    better with it than without on every draw."""
    four = vicon_geometry[(name, "4p", False)]
    without = vicon_geometry[(name, "4", False)]
    assert four["steps"]["both"]["mape_pct"] <= 4.8
    assert abs(four["steps"]["both"]["bias_pct"]) <= 3.0
    assert four["steps"]["both"]["mape_pct"] < without["steps"]["both"]["mape_pct"]
    for side in SIDES:
        assert four["strides"][side]["mape_pct"] <= 4.2, (side, four["strides"][side])
    assert vicon_geometry[(name, "3p", False)]["steps"]["both"]["mape_pct"] <= 12.0
