"""Tilt accuracy of every registered estimator on the simulated suite, per segment and scenario kind.

Run::

    .venv/bin/python bench/tilt_compare.py                 # small suite, seeds 0 1, core methods
    .venv/bin/python bench/tilt_compare.py --suite standard --ahrs --seeds 0

For each method, segment (shank/thigh) and scenario kind it prints, over the non-standing samples:

``θ``   RMSE / max |error| of ``TiltEstimate.tilt_rad`` (θ = φ − ψ, ψ from standing as shipped). This includes
        the error of the standing assumption θ ≈ 0 (the simulator's standing posture leans and flexes the knee
        by a few degrees), which no single-sensor estimator can remove (the pipeline can, with the shank and thigh
        of a leg: the knee-joint constraint of ``gaitcore.knee`` — measured by ``bench/accuracy.py``).
``θ*``  the same with ψ taken as ``mean(φ̂ − θ_true)`` over standing: the estimator's own error.
``turn`` (θ*) on the samples after the first turn only (kinds with turns): does a turn corrupt what follows?

Signals are the simulator's sensors rotated into the *true* sagittal frame (``sensor.sagittal``); with
``--misalign-deg A`` the frame is additionally rotated by A° about the sensor's x axis (a calibration error),
which is what makes a planar model fail in turns. Also prints the per-sensor runtime.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from gaitcore.estimators import available_methods, get_estimator
from gaitcore.simulate import GaitScenario, simulate, small_suite, standard_suite
from gaitcore.types import SegmentSignals

FloatArray = np.ndarray


def misaligned(sig: SegmentSignals, angle_deg: float) -> SegmentSignals:
    """``sig`` with its frame rotated by ``angle_deg`` about x (a sagittal-axis calibration error)."""
    a = math.radians(angle_deg)
    R = np.array([[1.0, 0.0, 0.0], [0.0, math.cos(a), -math.sin(a)], [0.0, math.sin(a), math.cos(a)]])
    return SegmentSignals(
        sig.time_s,
        np.ascontiguousarray(sig.acc_mps2 @ R.T),
        np.ascontiguousarray(sig.gyr_radps @ R.T),
        sig.sample_rate_hz,
        sig.segment,
        sig.standing,
    )


def wrap(x: FloatArray) -> FloatArray:
    return np.asarray((x + np.pi) % (2 * np.pi) - np.pi)


def run(
    methods: list[str], scenarios: list[GaitScenario], seeds: list[int], misalign_deg: float
) -> tuple[dict[tuple[str, str, str, str], list[FloatArray]], dict[str, list[float]]]:
    """Errors (deg) keyed by (method, segment, kind, metric) and per-sensor runtimes (s) by method."""
    errs: dict[tuple[str, str, str, str], list[FloatArray]] = defaultdict(list)
    times: dict[str, list[float]] = defaultdict(list)
    estimators = {m: get_estimator(m) for m in methods}
    for sc in scenarios:
        for seed in seeds:
            rec = simulate(sc, seed)
            moving = ~rec.standing
            after_turn = np.zeros(rec.n_samples, dtype=bool)
            if rec.turning.any():
                last = int(np.nonzero(rec.turning)[0][-1])
                after_turn[last + 1 :] = True
                after_turn &= moving
            for loc, sensor in rec.sensors.items():
                sig = sensor.sagittal(standing=rec.standing)
                if misalign_deg:
                    sig = misaligned(sig, misalign_deg)
                theta = rec.tilt_rad[loc]
                for m, est in estimators.items():
                    t0 = time.perf_counter()
                    out = est.estimate(sig)
                    times[m].append(time.perf_counter() - t0)
                    e = np.degrees(wrap(out.tilt_rad - theta))
                    psi_star = math.atan2(
                        float(np.sin(out.phi_rad - theta)[rec.standing].mean()),
                        float(np.cos(out.phi_rad - theta)[rec.standing].mean()),
                    )
                    e_star = np.degrees(wrap(out.phi_rad - psi_star - theta))
                    key = (m, sensor.segment, sc.kind)
                    errs[(*key, "theta")].append(e[moving])
                    errs[(*key, "theta*")].append(e_star[moving])
                    if after_turn.any():
                        errs[(*key, "after_turn")].append(e_star[after_turn])
    return errs, times


def summarize(errs: dict[tuple[str, str, str, str], list[FloatArray]], times: dict[str, list[float]]) -> str:
    """Table text: RMSE / max (deg) per method × segment × kind."""
    lines = []
    methods = sorted({k[0] for k in errs}, key=lambda m: (m != "best", m))
    kinds = sorted({k[2] for k in errs})
    header = (
        f"{'method':<14}{'segment':<8}{'kind':<12}{'θ rmse/max':>16}{'θ* rmse/max':>16}{'after turn':>16}"
    )
    lines.append(header)
    for m in methods:
        for seg in ("shank", "thigh"):
            for kind in [*kinds, "ALL"]:
                ks = kinds if kind == "ALL" else [kind]
                cells = []
                for metric in ("theta", "theta*", "after_turn"):
                    arrs = [a for k in ks for a in errs.get((m, seg, k, metric), [])]
                    if not arrs:
                        cells.append(f"{'-':>16}")
                        continue
                    x = np.concatenate(arrs)
                    cells.append(f"{math.sqrt(float(np.mean(x**2))):>8.2f}/{float(np.max(np.abs(x))):<7.2f}")
                lines.append(f"{m:<14}{seg:<8}{kind:<12}{''.join(cells)}")
        t = np.array(times[m])
        lines.append(
            f"{m:<14}runtime per sensor: median {1e3 * np.median(t):.1f} ms, max {1e3 * t.max():.1f} ms"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--suite", choices=("small", "standard"), default="small")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    ap.add_argument("--methods", nargs="*", default=None, help="default: every registered method")
    ap.add_argument("--ahrs", action="store_true", help="also register imufusion/madgwick/mahony (slow)")
    ap.add_argument("--misalign-deg", type=float, default=0.0)
    ap.add_argument("--kinds", nargs="*", default=None, help="only these scenario kinds")
    args = ap.parse_args(argv)
    if args.ahrs:
        from ahrs_baselines import register_ahrs_baselines

        register_ahrs_baselines()
    methods = args.methods if args.methods else list(available_methods())
    scenarios = small_suite() if args.suite == "small" else standard_suite()
    if args.kinds:
        scenarios = [s for s in scenarios if s.kind in args.kinds]
    for m in methods:  # compile / warm up outside the timing
        get_estimator(m)
    errs, times = run(methods, scenarios, args.seeds, args.misalign_deg)
    print(summarize(errs, times))


if __name__ == "__main__":
    main()
