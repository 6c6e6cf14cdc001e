"""Where the knee constraint's b_x errors come from: one simulated session, its error sources taken away one
at a time (the simulator's truth known; the same seed as ``bench/accuracy.py``).

    .venv/bin/python bench/knee_ablation.py                                   # the suite's 10 s misses
    .venv/bin/python bench/knee_ablation.py normal-straight-medium-100hz ...  # any standard-suite sessions

For the session cut 10 s after its walk starts, the `best` pipeline (4 sensors) is run on:

- ``as simulated``;
- ``no noise`` — the sensors' white noise off (the simulator draws it either way, so everything else is
  the same), and with the noise on the accelerometers or the gyros only;
- ``no impacts`` — the heel-strike transients subtracted (the simulator records them);
- ``true tilts`` — the knee fit given the simulator's tilts (offset to the estimate's, as ψ is estimated);

and the knee fit alone on ``perfect inputs``: the true sagittal frames, tilts and gyro biases, no noise,
drift or impacts, the constant offsets left in. Printed: each sensor's b_x error, m/s² (estimate − truth at
the cut, in the frame the estimate is in).
"""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import accuracy
import gaitcore.pipeline as pipeline
from gaitcore.knee import fit_knee_constraint
from gaitcore.simulate import SimulatedRecording, simulate, standard_suite
from gaitcore.types import SegmentSignals, TiltEstimate

MISSES = (
    "stumble-tall-200hz",
    "fast-turn-small-200hz",
    "pd-freeze2-small-128hz",
    "normal-turn-tall-50hz",
)
"""The 4-sensor b_x misses after 10 s on 2026-12-18 (``bench/accuracy.py``)."""


def b_x_errors(rec: SimulatedRecording, cut: int) -> dict[str, float]:
    """The pipeline's b_x against the truth at the cut, per sensor, m/s²."""
    analysis = accuracy.analyse(rec, "best", 4, cut)
    k = int(analysis.time_s.shape[0]) - 1
    out = {}
    for loc, seg in analysis.segments.items():
        assert seg.estimate is not None
        assert seg.calibration is not None
        truth = seg.calibration.sensor_to_sagittal @ rec.sensors[loc].acc_bias_mps2[k]
        out[loc] = float(seg.estimate.bias_acc_mps2[k, 0] - truth[0])
    return out


def mixed(rec: SimulatedRecording, quiet: SimulatedRecording, acc: bool, gyr: bool) -> SimulatedRecording:
    """``quiet`` (the same session without noise) with ``rec``'s accelerometer and/or gyro noise added back."""
    sensors = {}
    for loc, s in rec.sensors.items():
        q = quiet.sensors[loc]
        sensors[loc] = replace(
            s,
            acc_mps2=q.acc_mps2 + (s.acc_mps2 - q.acc_mps2 if acc else 0.0),
            gyr_radps=q.gyr_radps + (s.gyr_radps - q.gyr_radps if gyr else 0.0),
        )
    return replace(rec, sensors=sensors)


def without_impacts(rec: SimulatedRecording) -> SimulatedRecording:
    sensors = {loc: replace(s, acc_mps2=s.acc_mps2 - s.impact_acc_mps2) for loc, s in rec.sensors.items()}
    return replace(rec, sensors=sensors)


def with_true_tilts(rec: SimulatedRecording, cut: int) -> dict[str, float]:
    """:func:`b_x_errors` with the knee fit handed the simulator's tilts (each offset to its estimate's median)."""
    original = pipeline.fit_knee_constraint

    def truth_of(sig: SegmentSignals) -> np.ndarray:
        norm = np.linalg.norm(sig.gyr_radps[:200], axis=1)  # rotation-invariant: finds the sensor
        for loc, s in rec.sensors.items():
            if np.allclose(norm, np.linalg.norm(s.gyr_radps[:200], axis=1)):
                return rec.tilt_rad[loc][: sig.n_samples]
        raise LookupError("sensor not found")

    def true_tilt(sig: SegmentSignals, est: TiltEstimate) -> TiltEstimate:
        theta = truth_of(sig)
        walking = ~rec.standing[: sig.n_samples]
        offset = float(np.median(np.angle(np.exp(1j * (est.phi_rad[walking] - theta[walking])))))
        return replace(est, phi_rad=theta + offset)

    def fit(sh, esh, th, eth):  # type: ignore[no-untyped-def]
        return original(sh, true_tilt(sh, esh), th, true_tilt(th, eth))

    pipeline.fit_knee_constraint = fit
    try:
        return b_x_errors(rec, cut)
    finally:
        pipeline.fit_knee_constraint = original


def perfect_inputs(sc_index: int) -> dict[str, float]:
    """The knee fit alone on perfect inputs (see the module docstring), b_x error per sensor, m/s²."""
    sc = standard_suite()[sc_index]
    rec = simulate(replace(sc, errors=sc.errors.offsets_only()), seed=accuracy.SEED + sc_index)
    n = accuracy.cut_after_walking_start(rec, accuracy.BIAS_AFTER_WALKING_S)
    assert n is not None

    def perfect(loc: str) -> tuple[SegmentSignals, TiltEstimate, np.ndarray]:
        s = rec.sensors[loc]
        R = s.sensor_to_sagittal
        sig = SegmentSignals(
            rec.time_s[:n],
            s.acc_mps2[:n] @ R.T,
            s.gyr_radps[:n] @ R.T,
            rec.sample_rate_hz,
            s.segment,
            standing=rec.standing[:n],
        )
        est = TiltEstimate(
            rec.tilt_rad[loc][:n] + s.mounting_angle_rad,
            np.zeros((n, 2)),
            (s.gyr_bias_radps[:n] @ R.T)[:, 2],
            np.zeros(n, dtype=np.int8),
            np.zeros((n, 2)),
            s.mounting_angle_rad,
            True,
        )
        return sig, est, R @ s.acc_bias_mps2[0]

    out = {}
    for side in ("left", "right"):
        sh, esh, b_s = perfect(f"{side}_shank")
        th, eth, b_t = perfect(f"{side}_thigh")
        fit = fit_knee_constraint(sh, esh, th, eth)
        if fit is None:
            continue
        out[f"{side}_shank"] = float(fit.bias_shank_mps2[0] - b_s[0])
        out[f"{side}_thigh"] = float(fit.bias_thigh_mps2[0] - b_t[0])
    return out


def main() -> int:
    names = sys.argv[1:] or list(MISSES)
    suite = standard_suite()
    index = {sc.name: k for k, sc in enumerate(suite)}
    for name in names:
        if name not in index:
            raise SystemExit(f"{name!r}: not a standard-suite session (bench/accuracy.py lists them)")
        k = index[name]
        sc = suite[k]
        rec = simulate(sc, seed=accuracy.SEED + k)
        cut = accuracy.cut_after_walking_start(rec, accuracy.BIAS_AFTER_WALKING_S)
        if cut is None:
            print(f"{name}: walks less than 10 s before standing again")
            continue
        quiet = simulate(replace(sc, errors=sc.errors.without_noise()), seed=accuracy.SEED + k)
        rows = {
            "as simulated": b_x_errors(rec, cut),
            "no noise": b_x_errors(quiet, cut),
            "accelerometer noise only": b_x_errors(mixed(rec, quiet, acc=True, gyr=False), cut),
            "gyro noise only": b_x_errors(mixed(rec, quiet, acc=False, gyr=True), cut),
            "no impacts": b_x_errors(without_impacts(rec), cut),
            "no noise, no impacts": b_x_errors(without_impacts(quiet), cut),
            "true tilts": with_true_tilts(rec, cut),
            "perfect inputs (knee fit alone)": perfect_inputs(k),
        }
        locs = list(rows["as simulated"])
        print(f"\n{name}: b_x error after 10 s of walking, m/s²")
        print("| inputs | " + " | ".join(locs) + " |")
        print("|---|" + "---|" * len(locs))
        for label, errs in rows.items():
            print(f"| {label} | " + " | ".join(f"{errs.get(loc, float('nan')):+.4f}" for loc in locs) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
