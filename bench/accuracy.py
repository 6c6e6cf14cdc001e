"""Accuracy of every method × sensor configuration on the fixed, seeded simulated suite (ground truth known).

    .venv/bin/python bench/accuracy.py                 # the full standard suite (~35 sessions, ~1400 steps)
    .venv/bin/python bench/accuracy.py --quick         # the small suite, for a fast look
    .venv/bin/python bench/accuracy.py --json bench/out/accuracy.json
    .venv/bin/python bench/accuracy.py --methods best --no-drift   # the biases without the sensors' slow drift
    .venv/bin/python bench/accuracy.py --methods best --seed-offset 1000   # other draws of the same sessions
    .venv/bin/python bench/accuracy.py --methods best --sensor-filter causal  # anti-aliased sensor outputs

Everything runs through :func:`gaitcore.pipeline.analyze_session` exactly as a clinic's upload does, starting
from the raw 3-axis sensor signals (the sensor → sagittal calibration is estimated, not taken from the truth).

Reported per method × configuration (straight walking = steps and samples outside the simulator's turns):
- tilt θ RMSE and max (deg), shank and thigh, straight walking (and RMSE through turns);
- step length (heel-to-heel, between heel prints as a walkway measures) mean absolute error in m and %, mean error (bias), 95 % limits of agreement;
  over matched straight-walking steps the session's means count (no flag, or only informational ones such as ``weak_anchor``); plus how many truth steps of a turn were flagged ``turning``;
- backward walking's steps on their own (not in the straight-walking means the targets are about): how many
  were flagged ``backward`` and their length error against the heel prints' distance;
- heel-strike recall and precision within ±40 ms, over the suite and per gait kind (``best``, ``paper``);
- estimated sensor biases against the simulator's truth (``best``, ``paper``; see :func:`score_biases`): the
  sagittal gyro bias b_gz and the accelerometer biases b_ax (across standing gravity) and b_ay (along it),
  after 10 s of walking (the recording cut 10 s after the walk starts) and at the end of the whole session.
Baselines: ``gyro`` (raw gyro integration, paper Fig. 11), ``static`` (no tilt tracking: the standing
orientation held, so the double integration is the paper's Fig. 10 "raw double integration"),
``complementary``, and the AHRS filters ``imufusion`` and ``madgwick`` (from well-kept libraries).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections import defaultdict
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from ahrs_baselines import register_ahrs_baselines
from gaitcore.anthropometry import SegmentLengths
from gaitcore.errors import GaitCoreError
from gaitcore.estimators.base import (
    available_methods,
    mounting_angle_from_standing,
    register_estimator,
    standing_calibration,
)
from gaitcore.pipeline import AnalysisConfig, SensorInput, SessionAnalysis, analyze_session
from gaitcore.simulate import (
    SensorErrorConfig,
    SimulatedRecording,
    simulate,
    small_suite,
    standard_suite,
)
from gaitcore.steplength import INFORMATIONAL_FLAGS
from gaitcore.types import SegmentSignals, TiltEstimate
from gaitcore.uncertainty import bias_uncertainties

HS_TOLERANCE_S = 0.040
STEP_MATCH_S = 0.10
BACKWARD_PRINT_M = 0.10
"""A backward-walking step (not the first or closing one) is scored when its heel prints go back by more
than this."""
SEED = 20261213

BIAS_METHODS = ("best", "paper")
"""Methods whose bias outputs are scored (the baselines estimate no accelerometer bias)."""
BIAS_AFTER_WALKING_S = 10.0
"""The "after 10 s of walking" horizon: the recording is cut this long after the walk starts, s."""
BIAS_REL_TOL = 0.20
"""An estimated bias is within target when ``|est − true| ≤ BIAS_REL_TOL · |true|`` …"""
BIAS_ABS_TOL = {"b_gz": math.radians(0.05), "b_ax": 0.01, "b_ay": 0.01}
"""… or, for a true offset too small for a relative error to mean anything (``BIAS_REL_TOL · |true|`` below
this), within this absolute tolerance (rad/s, m/s²): 0.05 °/s is ``best``'s own prior std of the gyro bias
left after the standing mean (``gyr_bias_prior_standing_radps``), 0.01 m/s² ≈ 1 mg (the accelerometer's noise
over a 1 s standing mean is ≈ 0.2 mg, the simulated slow drift ±3 mg). So the absolute tolerance applies for
``|true|`` < 0.25 °/s and < 0.05 m/s²."""
BIAS_COMPONENTS = ("b_gz", "b_ax", "b_ay")
BIAS_HORIZONS = ("10 s", "end")


class StaticOrientation:
    """Baseline: the standing orientation held for the whole recording (no tilt tracking at all)."""

    name = "static"

    def estimate(self, signals: SegmentSignals) -> TiltEstimate:
        cal = standing_calibration(signals)
        n = signals.n_samples
        phi0 = (
            cal.phi_rad
            if cal is not None
            else float(np.arctan2(*signals.acc_mps2[: max(1, n // 50), :2].mean(0)))
        )
        phi = np.full(n, phi0)
        bias = np.tile(cal.bias_acc_mps2 if cal is not None else np.zeros(2), (n, 1))
        psi, from_standing = mounting_angle_from_standing(phi, signals)
        return TiltEstimate(
            phi_rad=phi,
            bias_acc_mps2=bias,
            bias_gyr_z_radps=np.full(n, cal.bias_gyr_z_radps if cal is not None else 0.0),
            region=np.full(n, -1, dtype=np.int8),
            residual_mps2=np.zeros((n, 2)),
            mounting_angle_rad=psi,
            mounting_from_standing=from_standing,
        )


def lengths_of(rec: SimulatedRecording) -> SegmentLengths:
    """The patient's measured segment lengths and foot geometry, as a clinic would enter them."""
    sc = rec.scenario
    return SegmentLengths(
        left_shank_m=rec.segment_lengths_m["left_shank"],
        right_shank_m=rec.segment_lengths_m["right_shank"],
        left_thigh_m=rec.segment_lengths_m["left_thigh"],
        right_thigh_m=rec.segment_lengths_m["right_thigh"],
        heel_behind_ankle_m=sc.heel_back_m,
        ankle_height_m=sc.ankle_height_m,
        ankle_to_mtp_m=max(0.09, min(0.2, sc.toe_forward_m - 0.02)),
    )


@dataclass
class Tally:
    tilt_sq: dict[str, list[float]]
    tilt_max: dict[str, float]
    tilt_turn_sq: dict[str, list[float]]
    step_err_m: list[float]
    step_true_m: list[float]
    hs_true: int = 0
    hs_found: int = 0
    hs_est: int = 0
    hs_correct: int = 0
    turn_steps: int = 0
    turn_flagged: int = 0
    failures: int = 0
    seconds: float = 0.0
    sessions: int = 0
    hs_by_kind: dict[str, list[int]] = field(default_factory=dict)
    """gait kind → [sessions, true, found (true matched), estimated, correct (estimated matched)]"""
    step_groups: list[tuple[str, str]] = field(default_factory=list)
    """(gait kind, sample rate) of each scored step in ``step_err_m``"""
    hs_by_rate: dict[str, list[int]] = field(default_factory=dict)
    """sample rate ("50 Hz", ...) → the same five counts"""
    backward_err_m: list[float] = field(default_factory=list)
    """Backward steps in the means: reported length − |heel-print distance| (lengths are reported positive
    along the direction of progression, the prints go backward)."""
    backward_true_m: list[float] = field(default_factory=list)
    backward_steps: int = 0
    backward_flagged: int = 0
    backward_tilt_sq: dict[str, list[float]] = field(default_factory=lambda: defaultdict(list))
    """Tilt error² of the measured segments while walking backward (straight, not standing), every
    configuration, by segment kind"""
    backward_tilt_max: dict[str, float] = field(default_factory=lambda: defaultdict(float))


def new_tally() -> Tally:
    return Tally(defaultdict(list), defaultdict(float), defaultdict(list), [], [])


@dataclass(frozen=True)
class BiasSample:
    """One sensor's estimated bias component against the truth at the same sample (same frame, SI units)."""

    est: float
    true: float
    held: bool
    """The estimate never left its start value: the method does not estimate this component."""
    std: float = math.nan
    """The estimator's own standard error of ``est`` (:mod:`gaitcore.uncertainty`; NaN: none)."""
    resolved: bool = False
    """The estimator resolves this bias to ``BIAS_REL_TOL`` of its value (its 2σ within it)."""


BiasKey = tuple[str, str, str, str]
"""(method/config, segment group, component, horizon)"""


def _wrap_deg(x: np.ndarray) -> np.ndarray:
    return np.degrees(np.mod(x + np.pi, 2 * np.pi) - np.pi)


def score(rec: SimulatedRecording, analysis: SessionAnalysis, tally: Tally, *, tilt: bool) -> None:
    straight = ~rec.turning & ~rec.standing
    if tilt:
        for loc, seg in analysis.segments.items():
            if seg.predicted:
                continue
            err = _wrap_deg(seg.tilt_rad - rec.tilt_rad[loc])
            kind = loc.split("_")[1]
            tally.tilt_sq[kind].extend((err[straight] ** 2).tolist())
            tally.tilt_max[kind] = max(tally.tilt_max[kind], float(np.abs(err[straight]).max(initial=0.0)))
            tally.tilt_turn_sq[kind].extend((err[rec.turning] ** 2).tolist())
    if rec.scenario.gait().backward:
        for loc, seg in analysis.segments.items():
            if seg.predicted:
                continue
            err = _wrap_deg(seg.tilt_rad - rec.tilt_rad[loc])[straight]
            kind = loc.split("_")[1]
            tally.backward_tilt_sq[kind].extend((err**2).tolist())
            tally.backward_tilt_max[kind] = max(
                tally.backward_tilt_max[kind], float(np.abs(err).max(initial=0.0))
            )
    hs_kind = tally.hs_by_kind.setdefault(rec.scenario.kind, [0, 0, 0, 0, 0])
    hs_rate = tally.hs_by_rate.setdefault(f"{rec.sample_rate_hz:g} Hz", [0, 0, 0, 0, 0])
    hs_kind[0] += 1
    hs_rate[0] += 1
    for side in ("left", "right"):
        est = analysis.heel_strikes_s[side]
        tru = rec.heel_strikes_s[side]
        found = int(sum(np.min(np.abs(est - t)) <= HS_TOLERANCE_S for t in tru)) if len(est) else 0
        correct = int(sum(np.min(np.abs(tru - e)) <= HS_TOLERANCE_S for e in est)) if len(tru) else 0
        tally.hs_true += len(tru)
        tally.hs_est += len(est)
        tally.hs_found += found
        tally.hs_correct += correct
        for i, v in enumerate((len(tru), found, len(est), correct)):
            hs_kind[i + 1] += v
            hs_rate[i + 1] += v
    truth = rec.steps
    walkway = walkway_lengths_m(rec)
    est_steps = analysis.steps
    est_t = np.array([s.heel_strike_s for s in est_steps])
    for i in range(len(truth.side)):
        if len(est_t) == 0:
            break
        j = int(np.argmin(np.abs(est_t - truth.heel_strike_s[i])))
        s = est_steps[j]
        if abs(est_t[j] - truth.heel_strike_s[i]) > STEP_MATCH_S or s.side != truth.side[i]:
            continue
        if truth.turning[i]:
            tally.turn_steps += 1
            tally.turn_flagged += int("turning" in s.flags)
            continue
        if truth.backward[i] and not truth.transition[i] and walkway[i] < -BACKWARD_PRINT_M:
            # backward walking, scored on its own (not in the targets' straight-walking means)
            tally.backward_steps += 1
            tally.backward_flagged += int("backward" in s.flags)
            if not s.flags - INFORMATIONAL_FLAGS and math.isfinite(s.length_m):
                tally.backward_err_m.append(s.length_m - abs(float(walkway[i])))
                tally.backward_true_m.append(abs(float(walkway[i])))
            continue
        # scored as the clinic sees them: a step flagged only informationally (``weak_anchor``: a 2-sensor
        # bout without a standing start) is in the session's means, so it is in the error too
        if (
            s.flags - INFORMATIONAL_FLAGS
            or truth.stumble[i]
            or truth.backward[i]
            or truth.transition[i]
            or not math.isfinite(s.length_m)
        ):
            continue
        tally.step_err_m.append(s.length_m - float(walkway[i]))
        tally.step_true_m.append(float(walkway[i]))
        tally.step_groups.append((rec.scenario.kind, f"{rec.sample_rate_hz:g} Hz"))


def walking_start_index(rec: SimulatedRecording) -> int:
    """First sample after the initial quiet standing (the simulator's truth mask)."""
    return int(np.argmax(~rec.standing))


def cut_after_walking_start(rec: SimulatedRecording, walking_s: float) -> int | None:
    """Sample count of the recording cut ``walking_s`` after the walk starts; None when the session walks less
    than that before it stands again (its "after 10 s of walking" is not defined)."""
    k0 = walking_start_index(rec)
    k1 = k0 + round(walking_s * rec.sample_rate_hz)
    if k1 > rec.n_samples or bool(np.any(rec.standing[k0:k1])):
        return None
    return k1


def bias_group(loc: str, analysis: SessionAnalysis) -> str:
    """``"thigh"``, ``"shank, with thigh"`` (its leg's thigh is measured: the knee constraint) or ``"shank, alone"``."""
    side, segment = loc.split("_")
    if segment == "thigh":
        return "thigh"
    measured = any(loc_ == f"{side}_thigh" and not r.predicted for loc_, r in analysis.segments.items())
    return "shank, with thigh" if measured else "shank, alone"


def score_biases(
    rec: SimulatedRecording,
    analysis: SessionAnalysis,
    key: str,
    horizon: str,
    out: dict[BiasKey, list[BiasSample]],
    standing_gravity_deg: list[float] | None = None,
) -> None:
    """Each measured sensor's estimated biases at the last analysed sample against the truth there.

    The truth (:attr:`SimulatedSensor.acc_bias_mps2`, ``gyr_bias_radps``: constant offset + slow drift, in the
    sensor's own axes) is rotated into the frame the estimator worked in with the *estimated* calibration's
    ``sensor_to_sagittal`` (the pipeline's, after the leg-sign check): ``b_gz`` is its z component, ``b_ax``
    and ``b_ay`` its x and y. With a standing period that frame's y is gravity's direction while standing
    (:mod:`gaitcore.calibration`), so b_ay is the bias along standing gravity and b_ax the one across it; the
    angle between y and the true standing gravity is appended to ``standing_gravity_deg``. Where the method
    gives standard errors (:func:`gaitcore.uncertainty.bias_uncertainties`), each sample carries its own
    and whether the estimator resolves the bias to ``BIAS_REL_TOL``.
    """
    k = int(analysis.time_s.shape[0]) - 1
    k0 = walking_start_index(rec)
    uncertainties = bias_uncertainties(analysis)
    for loc, seg in analysis.segments.items():
        if seg.predicted or seg.estimate is None or seg.calibration is None:
            continue
        sensor = rec.sensors[loc]
        R = seg.calibration.sensor_to_sagittal
        true_acc = R @ sensor.acc_bias_mps2[k]
        true_gyr = R @ sensor.gyr_bias_radps[k]
        est = seg.estimate
        series = {
            "b_gz": (est.bias_gyr_z_radps, float(true_gyr[2])),
            "b_ax": (est.bias_acc_mps2[:, 0], float(true_acc[0])),
            "b_ay": (est.bias_acc_mps2[:, 1], float(true_acc[1])),
        }
        group = bias_group(loc, analysis)
        unc = uncertainties.get(loc)
        resolved = unc.resolved(BIAS_REL_TOL) if unc is not None else {}
        stds = {name: std for name, (_, std) in unc.components().items()} if unc is not None else {}
        for comp, (values, truth) in series.items():
            held = bool(np.all(values == values[0]))
            out[(key, group, comp, horizon)].append(
                BiasSample(float(values[k]), truth, held, stds.get(comp, math.nan), resolved.get(comp, False))
            )
        if standing_gravity_deg is not None and k0 > 0:
            f = (sensor.acc_mps2[:k0] - sensor.acc_bias_mps2[:k0]).mean(axis=0) @ R.T
            standing_gravity_deg.append(abs(math.degrees(math.atan2(float(f[0]), float(f[1])))))


def summarise_biases(samples: list[BiasSample], component: str) -> dict[str, Any]:
    """Fraction within target (relative, or absolute for tiny offsets), medians, and what was not estimated."""
    if not samples:
        return {"n": 0}
    est = np.array([b.est for b in samples])
    true = np.array([b.true for b in samples])
    err = np.abs(est - true)
    abs_tol = BIAS_ABS_TOL[component]
    tol = np.maximum(BIAS_REL_TOL * np.abs(true), abs_tol)
    finite = np.isfinite(est)
    within = finite & (err <= tol)
    std = np.array([b.std for b in samples])
    resolved = np.array([b.resolved for b in samples])
    with_std = np.isfinite(std)
    return {
        "resolved": int(np.count_nonzero(resolved)),
        # the relative target alone for the resolved ones: they claim to be within it
        "within_resolved": float(np.mean(err[resolved] <= BIAS_REL_TOL * np.abs(true[resolved])))
        if resolved.any()
        else math.nan,
        "with_std": int(np.count_nonzero(with_std)),
        "covered_2std": float(np.mean(err[with_std] <= 2.0 * std[with_std])) if with_std.any() else math.nan,
        "n": len(samples),
        "estimated": int(sum(not b.held for b in samples) - np.count_nonzero(~finite)),
        "within": float(np.mean(within)),
        "abs_tol_used": int(np.count_nonzero(BIAS_REL_TOL * np.abs(true) < abs_tol)),
        "median_abs_err": float(np.median(err[finite])) if finite.any() else math.nan,
        "p90_abs_err": float(np.percentile(err[finite], 90)) if finite.any() else math.nan,
        "median_abs_true": float(np.median(np.abs(true))),
        "median_rel_err": float(np.median(err[finite] / np.maximum(np.abs(true[finite]), 1e-12)))
        if finite.any()
        else math.nan,
    }


def bias_observability(method: str, group: str, component: str) -> str:
    """What the configuration lets the method observe (docs/observer.md §3, ``gaitcore.estimators.best``)."""
    knee = method == "best" and group != "shank, alone"
    if component == "b_gz":
        return "yes: standing mean + gravity"
    if component == "b_ay":
        return "yes: standing, ‖f − b‖ = G"
    return "yes: knee constraint" if knee else "no: a tilt offset"


def walkway_lengths_m(rec: SimulatedRecording) -> np.ndarray:
    """Truth step length as a walkway reports it: this step's heel print minus the other foot's latest one.

    The simulator's ``StepTruth.length_m`` uses the trailing heel where it is at that instant (lifted and
    rolled forward in terminal stance); a walkway measures between footprints. Both feet stand with their
    heels at 0 of the unrolled path before the walk (:func:`gaitcore.simulate.plan.make_plan`), so the
    first step's trailing print is 0 — at the first heel strike the standing foot's heel is already lifted,
    and ``length_m`` was 1–6 cm shorter than the prints' distance there (the standard suite).
    """
    st = rec.steps
    last = {"left": 0.0, "right": 0.0}
    out = np.empty(len(st.side), dtype=np.float64)
    for i in range(len(st.side)):
        side = str(st.side[i])
        out[i] = float(st.heel_x_m[i]) - last["right" if side == "left" else "left"]
        last[side] = float(st.heel_x_m[i])
    return out


def summarise(t: Tally) -> dict[str, Any]:
    err = np.asarray(t.step_err_m)
    true = np.asarray(t.step_true_m)
    out: dict[str, Any] = {"failures": t.failures, "seconds": round(t.seconds, 2), "sessions": t.sessions}
    for kind in ("shank", "thigh"):
        sq = t.tilt_sq.get(kind)
        out[f"{kind}_rmse_deg"] = math.sqrt(float(np.mean(sq))) if sq else math.nan
        out[f"{kind}_max_deg"] = t.tilt_max.get(kind, math.nan) if sq else math.nan
        tq = t.tilt_turn_sq.get(kind)
        out[f"{kind}_turn_rmse_deg"] = math.sqrt(float(np.mean(tq))) if tq else math.nan
    out["steps"] = int(err.size)
    out["mae_m"] = float(np.mean(np.abs(err))) if err.size else math.nan
    out["mae_pct"] = float(np.mean(np.abs(err) / true) * 100) if err.size else math.nan
    out["bias_m"] = float(np.mean(err)) if err.size else math.nan
    sd = float(np.std(err, ddof=1)) if err.size > 1 else math.nan
    out["loa_m"] = (out["bias_m"] - 1.96 * sd, out["bias_m"] + 1.96 * sd)
    out["hs_recall"] = t.hs_found / t.hs_true if t.hs_true else math.nan
    out["hs_precision"] = t.hs_correct / t.hs_est if t.hs_est else math.nan
    out["turn_steps_flagged"] = f"{t.turn_flagged}/{t.turn_steps}"
    out["hs_by_kind"] = {k: list(v) for k, v in t.hs_by_kind.items()}
    for axis, name in ((0, "step_mae_pct_by_kind"), (1, "step_mae_pct_by_rate")):
        labels = np.array([g[axis] for g in t.step_groups])
        out[name] = {
            str(g): [
                int(np.sum(labels == g)),
                float(np.mean(np.abs(err[labels == g]) / true[labels == g]) * 100),
            ]
            for g in dict.fromkeys(labels.tolist())
        }
    out["hs_by_rate"] = {
        k: list(v) for k, v in sorted(t.hs_by_rate.items(), key=lambda kv: float(kv[0][:-3]))
    }
    bw, bw_true = np.asarray(t.backward_err_m), np.asarray(t.backward_true_m)
    out["backward"] = {
        "steps": t.backward_steps,
        "flagged": t.backward_flagged,
        "scored": int(bw.size),
        "mae_m": float(np.mean(np.abs(bw))) if bw.size else math.nan,
        "mae_pct": float(np.mean(np.abs(bw) / bw_true) * 100) if bw.size else math.nan,
        "bias_m": float(np.mean(bw)) if bw.size else math.nan,
    }
    for kind in ("shank", "thigh"):
        sq = t.backward_tilt_sq.get(kind)
        out["backward"][f"{kind}_rmse_deg"] = math.sqrt(float(np.mean(sq))) if sq else math.nan
        out["backward"][f"{kind}_max_deg"] = t.backward_tilt_max.get(kind, math.nan) if sq else math.nan
    return out


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--quick", action="store_true", help="the small suite instead of the standard one")
    parser.add_argument("--methods", default="", help="comma-separated subset of methods")
    parser.add_argument("--json", help="also write the table as JSON")
    parser.add_argument(
        "--no-drift",
        action="store_true",
        help="the same sessions and noise with the sensors' slow bias drift off (their constant offsets only): "
        "what of the bias error is the drift a constant offset does not follow",
    )
    parser.add_argument(
        "--seed-offset",
        type=int,
        default=0,
        help="shift every session's seed by this much: the same sessions with other draws of the sensor "
        "errors and gait variability (how much of a figure is the draw)",
    )
    parser.add_argument(
        "--sensor-filter",
        choices=("default", "off", "causal", "compensated"),
        default="default",
        help="the simulated sensors' output stage (SensorErrorConfig.anti_alias): point-sampled ('off'), "
        "low-passed on the internal grid and decimated ('causal': the filter's delay in the samples; "
        "'compensated': shifted back by it), or the simulator's default",
    )
    parser.add_argument(
        "--sensor-filter-order",
        type=int,
        default=None,
        help="Butterworth order of that filter (default: SensorErrorConfig's)",
    )
    args = parser.parse_args()

    register_estimator("static", lambda **_: StaticOrientation())
    register_ahrs_baselines()
    methods = ["best", "paper", "complementary", "gyro", "static", "imufusion"]  # madgwick: --methods
    methods = [m for m in methods if m in available_methods()]
    if args.methods:
        methods = [m for m in args.methods.split(",") if m]
    scenarios = small_suite() if args.quick else standard_suite()
    if args.no_drift:
        scenarios = [replace(sc, errors=sc.errors.without_drift()) for sc in scenarios]
    filt = (args.sensor_filter, args.sensor_filter_order)
    scenarios = [replace(sc, errors=with_sensor_filter(sc.errors, *filt)) for sc in scenarios]
    started = time.perf_counter()
    seed = SEED + args.seed_offset
    recordings = [simulate(sc, seed=seed + k) for k, sc in enumerate(scenarios)]
    n_steps = sum(len(r.steps.side) for r in recordings)
    print(
        f"suite: {len(recordings)} sessions, {n_steps} true steps, "
        f"{sum(r.duration_s for r in recordings) / 60:.1f} min of walking "
        f"(simulated in {time.perf_counter() - started:.1f} s, seed {seed})"
        + (
            "; the sensors' slow bias drift OFF (--no-drift): the truth is the constant offset"
            if args.no_drift
            else ""
        )
        + f"; sensor output stage: {describe_sensor_filter(scenarios[0].errors)}\n"
    )
    results: dict[str, dict[str, Any]] = {}
    bias: dict[BiasKey, list[BiasSample]] = defaultdict(list)
    bias_failures: dict[str, int] = defaultdict(int)
    gravity_deg: list[float] = []
    cuts = {id(rec): cut_after_walking_start(rec, BIAS_AFTER_WALKING_S) for rec in recordings}
    for method in methods:
        for config in (4, 3, 2):
            key = f"{method}/{config}"
            tally = new_tally()
            for rec in recordings:
                t0 = time.perf_counter()
                try:
                    analysis = analyse(rec, method, config)
                except GaitCoreError as exc:
                    tally.failures += 1
                    print(f"  {key}: {rec.scenario.name}: {exc}", file=sys.stderr)
                    continue
                tally.seconds += time.perf_counter() - t0
                tally.sessions += 1
                score(rec, analysis, tally, tilt=config == 4)
                if method not in BIAS_METHODS:
                    continue
                score_biases(rec, analysis, key, "end", bias, gravity_deg if key == "best/4" else None)
                cut = cuts[id(rec)]
                if cut is None:
                    continue
                try:  # what the estimate knows after 10 s of walking: the recording cut there
                    score_biases(rec, analyse(rec, method, config, cut), key, "10 s", bias)
                except GaitCoreError as exc:
                    bias_failures[key] += 1
                    print(f"  {key} (cut at 10 s of walking): {rec.scenario.name}: {exc}", file=sys.stderr)
            results[key] = summarise(tally)
    bias_results = {
        "/".join(k): summarise_biases(v, k[2])
        | {"observable": bias_observability(k[0].split("/")[0], k[1], k[2])}
        for k, v in bias.items()
    }
    print_table(results)
    print_backward(results)
    print_hs_by_kind(results, recordings)
    print_hs_by_kind(results, recordings, by="rate")
    print_steps_by_group(results)
    print_bias_table(bias_results, sum(c is not None for c in cuts.values()), len(recordings), bias_failures)
    if gravity_deg:
        print(
            f"\n(Frame check: the estimated calibration's y axis is within {max(gravity_deg):.2f}° of the true "
            f"standing gravity for all {len(gravity_deg)} sensors (median {float(np.median(gravity_deg)):.2f}°): "
            "b_ay is the bias along standing gravity, b_ax the one across it.)"
        )
    long_results = {} if args.quick else long_walks(no_drift=args.no_drift, sensor_filter=filt)
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        payload = {
            "no_drift": args.no_drift,
            "sensor_filter": describe_sensor_filter(scenarios[0].errors),
            "seed": seed,
            "methods": results,
            "biases": bias_results,
            "long_walks": long_results,
        }
        Path(args.json).write_text(json.dumps(payload, indent=2, default=str) + "\n")
    return 0


LONG_WALKS = ((400.0, 1), (800.0, 0), (1200.0, 2))
"""(distance m, seed) of the continuous straight walks — standing only at the start and the end (a six-minute
walk test has this shape; the standard suite's sessions walk under a minute between standing periods)."""


def with_sensor_filter(errors: SensorErrorConfig, mode: str, order: int | None = None) -> SensorErrorConfig:
    """``errors`` with the output stage ``--sensor-filter`` asks for (``"default"``: as they are) and, when
    given, the filter's order (``--sensor-filter-order``)."""
    if order is not None:
        errors = replace(errors, anti_alias_order=order)
    if mode == "default":
        return errors
    if mode == "off":
        return replace(errors, anti_alias=False)
    return replace(errors, anti_alias=True, anti_alias_delay_compensated=mode == "compensated")


def describe_sensor_filter(errors: SensorErrorConfig) -> str:
    """One line: point-sampled, or the anti-aliasing filter in effect."""
    if not errors.anti_alias:
        return "point-sampled (no anti-aliasing filter)"
    delay = "delay compensated" if errors.anti_alias_delay_compensated else "causal, delay kept"
    return (
        f"Butterworth order {errors.anti_alias_order}, -3 dB at {errors.anti_alias_cutoff_ratio:g} x fs "
        f"on the >= 1 kHz internal grid, decimated ({delay})"
    )


def long_walks(
    no_drift: bool = False, sensor_filter: tuple[str, int | None] = ("default", None)
) -> dict[str, dict[str, Any]]:
    """``best`` on the long continuous walks, 4/3/2 sensors: θ and step length against the truth (without the
    sensors' slow bias drift with ``no_drift``, as ``--no-drift`` does for the suite; the sensors' output
    stage as ``--sensor-filter``)."""
    from gaitcore.simulate import GaitScenario

    errors = SensorErrorConfig().without_drift() if no_drift else SensorErrorConfig()
    errors = with_sensor_filter(errors, *sensor_filter)
    started = time.perf_counter()
    recordings = [
        simulate(
            GaitScenario(name=f"continuous-{d:.0f}m", walk_distance_m=d, turns_deg=(), errors=errors),
            seed=seed,
        )
        for d, seed in LONG_WALKS
    ]
    minutes = ", ".join(f"{r.duration_s / 60:.1f}" for r in recordings)
    print(
        f"\nLong continuous walks, `best` ({len(recordings)} straight walks of {minutes} min, "
        f"{sum(len(r.steps.side) for r in recordings)} true steps; simulated in {time.perf_counter() - started:.1f} s)"
    )
    print(
        "| sensors | steps | MAE (cm) | MAE (%) | mean error (cm) | 95 % LoA (cm) | θ shank RMSE / max | θ thigh RMSE / max |"
    )
    print("|---|---|---|---|---|---|---|---|")
    out: dict[str, dict[str, Any]] = {}
    for config in (4, 3, 2):
        tally = new_tally()
        for rec in recordings:
            score(rec, analyse(rec, "best", config), tally, tilt=config == 4)
        r = summarise(tally)
        out[f"best/{config}"] = r
        tilt = (
            f"{_f(r['shank_rmse_deg'], '.2f')} / {_f(r['shank_max_deg'], '.1f')} | "
            f"{_f(r['thigh_rmse_deg'], '.2f')} / {_f(r['thigh_max_deg'], '.1f')}"
            if config == 4
            else "— | —"
        )
        lo, hi = (100 * x for x in r["loa_m"])
        print(
            f"| {config} | {r['steps']} | {_f(100 * r['mae_m'], '.1f')} | {_f(r['mae_pct'], '.1f')} | "
            f"{_f(100 * r['bias_m'], '+.1f')} | {_f(lo, '+.1f')} … {_f(hi, '+.1f')} | {tilt} |"
        )
    return out


def analyse(rec: SimulatedRecording, method: str, config: int, n: int | None = None) -> SessionAnalysis:
    """The pipeline on the raw signals of ``rec`` (its first ``n`` samples when given), as an upload runs."""
    k = rec.n_samples if n is None else n
    inputs = {
        loc: SensorInput(s.acc_mps2[:k], s.gyr_radps[:k], s.clipped[:k]) for loc, s in rec.sensors.items()
    }
    return analyze_session(
        rec.time_s[:k], rec.sample_rate_hz, inputs, lengths_of(rec),
        AnalysisConfig(sensors=config, thigh="left" if config == 3 else None, method=method),  # type: ignore[arg-type]
    )  # fmt: skip


def _f(x: float, fmt: str) -> str:
    return "—" if not isinstance(x, (int, float)) or not math.isfinite(x) else format(x, fmt)


def print_table(results: dict[str, dict[str, Any]]) -> None:
    print("Tilt θ, straight walking (4-sensor runs; deg)")
    print(
        "| method | shank RMSE | shank max | thigh RMSE | thigh max | shank RMSE in turns | thigh RMSE in turns |"
    )
    print("|---|---|---|---|---|---|---|")
    for key, r in results.items():
        if key.endswith("/4"):
            print(
                f"| {key[:-2]} | {_f(r['shank_rmse_deg'], '.2f')} | {_f(r['shank_max_deg'], '.1f')} | "
                f"{_f(r['thigh_rmse_deg'], '.2f')} | {_f(r['thigh_max_deg'], '.1f')} | "
                f"{_f(r['shank_turn_rmse_deg'], '.1f')} | {_f(r['thigh_turn_rmse_deg'], '.1f')} |"
            )
    print(
        "\nStep length (heel-to-heel), straight-walking steps in the means (unflagged or only informational flags); heel strikes ±40 ms"
    )
    print(
        "| method | sensors | steps | MAE (cm) | MAE (%) | mean error (cm) | 95 % LoA (cm) | HS recall | HS precision | turn steps flagged | failed sessions | s/session |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for key, r in results.items():
        method, config = key.split("/")
        lo, hi = r["loa_m"]
        n_sessions = max(1, int(r.get("sessions", 1)))
        print(
            f"| {method} | {config} | {r['steps']} | {_f(r['mae_m'] * 100, '.1f')} | {_f(r['mae_pct'], '.1f')} | "
            f"{_f(r['bias_m'] * 100, '+.1f')} | {_f(lo * 100, '+.1f')} … {_f(hi * 100, '+.1f')} | "
            f"{_f(r['hs_recall'] * 100, '.1f')} % | {_f(r['hs_precision'] * 100, '.1f')} % | "
            f"{r['turn_steps_flagged']} | {r['failures']} | {_f(r['seconds'] / max(n_sessions, 1), '.2f')} |"
        )


def print_backward(results: dict[str, dict[str, Any]]) -> None:
    """Backward walking's steps (not in the targets' straight-walking means): their lengths and flags."""
    print(
        "\nBackward walking (steps whose heel prints go back > 10 cm; lengths are reported positive with the "
        "'backward' flag; scored: in the means, i.e. unflagged or only informational flags; θ: the measured "
        "segments of the backward sessions, straight walking, every configuration)"
    )
    print(
        "| method | sensors | backward steps | flagged backward | scored | MAE (cm) | MAE (%) | mean error (cm) "
        "| θ shank RMSE / max (deg) | θ thigh RMSE / max (deg) |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for key, r in results.items():
        method, config = key.split("/")
        b = r["backward"]
        tilt = " | ".join(
            f"{_f(b.get(f'{kind}_rmse_deg', math.nan), '.2f')} / {_f(b.get(f'{kind}_max_deg', math.nan), '.1f')}"
            for kind in ("shank", "thigh")
        )
        print(
            f"| {method} | {config} | {b['steps']} | {b['flagged']} | {b['scored']} | "
            f"{_f(b['mae_m'] * 100, '.1f')} | {_f(b['mae_pct'], '.1f')} | {_f(b['bias_m'] * 100, '+.1f')} | {tilt} |"
        )


HS_KIND_KEYS = ("best/4", "best/3", "best/2", "paper/4")


def print_hs_by_kind(
    results: dict[str, dict[str, Any]], recordings: list[SimulatedRecording], by: str = "kind"
) -> None:
    """Heel-strike recall / precision per gait kind (``by="kind"``) or per sample rate (``by="rate"``)."""
    keys = [k for k in HS_KIND_KEYS if k in results]
    if not keys:
        return
    if by == "kind":
        groups = list(dict.fromkeys(rec.scenario.kind for rec in recordings))
        title, column = "gait kind", "kind"
    else:
        groups = list(results[keys[0]]["hs_by_rate"])
        title, column = "sample rate", "rate"
    print(f"\nHeel strikes per {title}, ±40 ms: recall / precision (missed, extra)")
    print(f"| {column} | sessions | true HS | " + " | ".join(keys) + " |")
    print("|---|---|---|" + "---|" * len(keys))
    for group in [*groups, "all"]:
        cells = []
        sessions = true = 0
        for key in keys:
            counts = results[key][f"hs_by_{column}"]
            parts = [v for k, v in counts.items() if group in ("all", k)]
            if not parts:
                cells.append("—")
                continue
            n_sess, n_true, found, n_est, correct = (sum(p[i] for p in parts) for i in range(5))
            sessions, true = max(sessions, n_sess), max(true, n_true)
            rec_pct = 100 * found / n_true if n_true else math.nan
            prec_pct = 100 * correct / n_est if n_est else math.nan
            cells.append(
                f"{_f(rec_pct, '.1f')} / {_f(prec_pct, '.1f')} % ({n_true - found}, {n_est - correct})"
            )
        label = f"**{group}**" if group == "all" else group
        print(f"| {label} | {sessions} | {true} | " + " | ".join(cells) + " |")


def print_steps_by_group(results: dict[str, dict[str, Any]]) -> None:
    """Step-length MAE (%) of the scored straight-walking steps per gait kind and per sample rate."""
    keys = [k for k in HS_KIND_KEYS if k in results]
    if not keys:
        return
    for name, title in (("step_mae_pct_by_kind", "gait kind"), ("step_mae_pct_by_rate", "sample rate")):
        groups = list(dict.fromkeys(g for k in keys for g in results[k][name]))
        if name.endswith("rate"):
            groups.sort(key=lambda g: float(g[:-3]))
        print(
            f"\nStep length MAE per {title} (scored straight-walking steps; backward walking: its own table)"
        )
        print(f"| {title} | " + " | ".join(keys) + " |")
        print("|---|" + "---|" * len(keys))
        for g in groups:
            cells = []
            for k in keys:
                n, mae = results[k][name].get(g, [0, math.nan])
                cells.append(f"{_f(mae, '.1f')} % ({n})")
            print(f"| {g} | " + " | ".join(cells) + " |")


_BIAS_GROUPS = {
    4: ("shank, with thigh", "thigh"),
    3: ("shank, with thigh", "shank, alone", "thigh"),
    2: ("shank, alone",),
}


def _bias_value(x: float, component: str) -> str:
    return _f(math.degrees(x) if component == "b_gz" else x, ".3f")


def _pct(r: dict[str, Any]) -> str:
    return f"{100 * r['within']:.0f} %" if r["n"] else "—"


def _val(r: dict[str, Any], name: str, component: str) -> str:
    return _bias_value(r[name], component) if r["n"] else "—"


def _resolved(r: dict[str, Any]) -> str:
    if not r["n"] or not r["with_std"]:
        return "—"
    if not r["resolved"]:
        return f"0 of {r['n']}"
    return f"{r['resolved']} of {r['n']} → {100 * r['within_resolved']:.0f} %"


def _covered(r: dict[str, Any]) -> str:
    return f"{100 * r['covered_2std']:.0f} %" if r["n"] and r["with_std"] else "—"


def print_bias_table(
    bias: dict[str, dict[str, Any]], n_cut: int, n_sessions: int, failures: dict[str, int]
) -> None:
    """Estimated biases against the truth: fraction within target, median errors, observability."""
    if not bias:
        return
    print(
        f"\nBiases against the simulator's truth (constant offset + drift at that sample, rotated into the "
        f"estimated sagittal frame); after 10 s of walking = the recording cut 10 s after the walk starts "
        f"({n_cut} of {n_sessions} sessions walk that long), end = the whole session's last sample. "
        f"Within target: |est − true| ≤ 20 % of |true|, or ≤ 0.05 °/s (b_gz) / 0.01 m/s² (b_ax, b_ay) "
        f"where 20 % of |true| is smaller (count in 'abs. tol.'). b_gz in °/s, b_ax (⊥ standing gravity) "
        f"and b_ay (∥ standing gravity) in m/s². Resolved: the estimator's own standard error says the bias "
        f"is determined to 20 %: 2σ ≤ 20 % of |est| (gaitcore.uncertainty; b_ax, b_ay with the knee constraint: "
        f"the fit's sandwich; otherwise the smoother's posterior) — 'within' is then the 20 % target alone; "
        f"'2σ covers': |est − true| ≤ 2σ."
    )
    print(
        "| method | sensors | segment | bias | observable | sensors (10 s / end) | within target, 10 s "
        "| within target, end | median abs. error, 10 s | median abs. error, end | 90th pct abs. error, end "
        "| median abs. true | abs. tol. (10 s) | resolved, 10 s: sensors → within 20 % | 2σ covers the error, 10 s / end |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for method in BIAS_METHODS:
        for config in (4, 3, 2):
            key = f"{method}/{config}"
            for group in _BIAS_GROUPS[config]:
                for comp in BIAS_COMPONENTS:
                    ten = bias.get(f"{key}/{group}/{comp}/10 s", {"n": 0})
                    end = bias.get(f"{key}/{group}/{comp}/end", {"n": 0})
                    if not ten["n"] and not end["n"]:
                        continue
                    ref = end if end["n"] else ten
                    observable = ref["observable"]
                    if ref["estimated"] == 0:
                        observable = f"not estimated (held at its start value); {observable}"
                    print(
                        f"| {method} | {config} | {group} | {comp} | {observable} | {ten['n']} / {end['n']} | "
                        f"{_pct(ten)} | {_pct(end)} | {_val(ten, 'median_abs_err', comp)} | {_val(end, 'median_abs_err', comp)} | "
                        f"{_val(end, 'p90_abs_err', comp)} | {_val(ref, 'median_abs_true', comp)} | "
                        f"{ten.get('abs_tol_used', '—')} | {_resolved(ten)} | {_covered(ten)} / {_covered(end)} |"
                    )
    failed = {k: v for k, v in failures.items() if v}
    if failed:
        print(f"(cut recordings that failed to analyse: {failed})")


if __name__ == "__main__":
    raise SystemExit(main())
