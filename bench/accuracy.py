"""Accuracy of every method × sensor configuration on the fixed, seeded simulated suite (ground truth known).

    .venv/bin/python bench/accuracy.py                 # the full standard suite (~35 sessions, ~1400 steps)
    .venv/bin/python bench/accuracy.py --quick         # the small suite, for a fast look
    .venv/bin/python bench/accuracy.py --json bench/out/accuracy.json

Everything runs through :func:`gaitcore.pipeline.analyze_session` exactly as a clinic's upload does, starting
from the raw 3-axis sensor signals (the sensor → sagittal calibration is estimated, not taken from the truth).

Reported per method × configuration (straight walking = steps and samples outside the simulator's turns):
- tilt θ RMSE and max (deg), shank and thigh, straight walking (and RMSE through turns);
- step length (heel-to-heel, between heel prints as a walkway measures) mean absolute error in m and %, mean error (bias), 95 % limits of agreement;
  over matched, unflagged straight-walking steps; plus how many truth steps of a turn were flagged ``turning``;
- heel-strike recall and precision within ±40 ms.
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
from dataclasses import dataclass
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
from gaitcore.simulate import SimulatedRecording, simulate, small_suite, standard_suite
from gaitcore.types import SegmentSignals, TiltEstimate

HS_TOLERANCE_S = 0.040
STEP_MATCH_S = 0.10
SEED = 20261213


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


def new_tally() -> Tally:
    return Tally(defaultdict(list), defaultdict(float), defaultdict(list), [], [])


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
    for side in ("left", "right"):
        est = analysis.heel_strikes_s[side]
        tru = rec.heel_strikes_s[side]
        tally.hs_true += len(tru)
        tally.hs_est += len(est)
        if len(est):
            tally.hs_found += int(sum(np.min(np.abs(est - t)) <= HS_TOLERANCE_S for t in tru))
        if len(tru):
            tally.hs_correct += int(sum(np.min(np.abs(tru - e)) <= HS_TOLERANCE_S for e in est))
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
        if (
            s.flags
            or truth.stumble[i]
            or truth.backward[i]
            or truth.transition[i]
            or not math.isfinite(s.length_m)
        ):
            continue
        tally.step_err_m.append(s.length_m - float(walkway[i]))
        tally.step_true_m.append(float(walkway[i]))


def walkway_lengths_m(rec: SimulatedRecording) -> np.ndarray:
    """Truth step length as a walkway reports it: heel print of this step minus the previous heel print.

    The simulator's ``StepTruth.length_m`` uses the trailing heel where it is at that instant (lifted and
    rolled forward in terminal stance); a walkway measures between footprints. The first step of a walk
    starts from feet side by side, where both definitions agree.
    """
    st = rec.steps
    out = np.array(st.length_m, dtype=np.float64)
    for i in range(1, len(st.side)):
        if st.side[i] != st.side[i - 1] and math.isfinite(float(st.duration_s[i])):
            out[i] = float(st.heel_x_m[i] - st.heel_x_m[i - 1])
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
    return out


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--quick", action="store_true", help="the small suite instead of the standard one")
    parser.add_argument("--methods", default="", help="comma-separated subset of methods")
    parser.add_argument("--json", help="also write the table as JSON")
    args = parser.parse_args()

    register_estimator("static", lambda **_: StaticOrientation())
    register_ahrs_baselines()
    methods = ["best", "paper", "complementary", "gyro", "static", "imufusion"]  # madgwick: --methods
    methods = [m for m in methods if m in available_methods()]
    if args.methods:
        methods = [m for m in args.methods.split(",") if m]
    scenarios = small_suite() if args.quick else standard_suite()
    started = time.perf_counter()
    recordings = [simulate(sc, seed=SEED + k) for k, sc in enumerate(scenarios)]
    n_steps = sum(len(r.steps.side) for r in recordings)
    print(
        f"suite: {len(recordings)} sessions, {n_steps} true steps, "
        f"{sum(r.duration_s for r in recordings) / 60:.1f} min of walking "
        f"(simulated in {time.perf_counter() - started:.1f} s, seed {SEED})\n"
    )
    results: dict[str, dict[str, Any]] = {}
    for method in methods:
        for config in (4, 3, 2):
            tally = new_tally()
            for rec in recordings:
                inputs = {
                    loc: SensorInput(s.acc_mps2, s.gyr_radps, s.clipped) for loc, s in rec.sensors.items()
                }
                t0 = time.perf_counter()
                try:
                    analysis = analyze_session(
                        rec.time_s, rec.sample_rate_hz, inputs, lengths_of(rec),
                        AnalysisConfig(sensors=config, thigh="left" if config == 3 else None, method=method),
                    )  # fmt: skip
                except GaitCoreError as exc:
                    tally.failures += 1
                    print(f"  {method}/{config}: {rec.scenario.name}: {exc}", file=sys.stderr)
                    continue
                tally.seconds += time.perf_counter() - t0
                tally.sessions += 1
                score(rec, analysis, tally, tilt=config == 4)
            results[f"{method}/{config}"] = summarise(tally)
    print_table(results)
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(results, indent=2, default=str) + "\n")
    return 0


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
    print("\nStep length (heel-to-heel), unflagged straight-walking steps; heel strikes ±40 ms")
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


if __name__ == "__main__":
    raise SystemExit(main())
