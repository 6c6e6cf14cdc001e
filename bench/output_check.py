"""Whether a speed change left the analysis' output as it was: one code version writes a summary, another
compares against it.

    # before (main's checkout), then after (this worktree); the same command, two code versions
    PYTHONPATH=/work/main/backend .venv/bin/python bench/output_check.py --write /tmp/before.json
    PYTHONPATH=backend .venv/bin/python bench/output_check.py --compare /tmp/before.json

What is summarised, in user units (ms, mm, 0.01 %), and compared exactly after rounding:
- a simulated 6-minute straight walk whose legs stop and tremble at 5 Hz three times (6, 8 and 10 s; 1 rad/s about the knee axis), analysed
  with 4, 3 and 2 sensors with the shipped FoG model: each step (heel strike ms, length and stride mm, flags),
  each shank's heel strikes and toe-offs (ms), the FoG episodes (start and end ms), % time frozen (0.01 %),
  the metrics' mean step length (mm);
- ``--hour-csv FILE`` (optional): a canonical CSV through the app's loader and ``analyze_recording`` (the
  1-hour file of ``bench/speed.py``), the same summary;
- with ``../shared/data``: every pd-fog-apdm trial and healthy walk (``fog_data``) through ``detect_freezing``
  alone: episodes, % time frozen.
The per-sample FoG probability is compared too: its largest absolute difference fails above
``--probability-tolerance`` (default 1e-9; float rounding gives ~1e-12), above 0 with ``--exact``.
A case of the reference missing from the new run (e.g. ``../shared/data`` not mounted), a case missing from the
reference, or a probability of another length or missing on one side fails as well (exit 1).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "bench"))


def _summary(analysis: Any) -> dict[str, Any]:
    t = analysis.time_s - analysis.time_s[0]
    fr = analysis.freezing
    return {
        "steps": [
            [
                st.side,
                round(1000 * float(t[st.heel_strike_idx])),
                round(1000 * st.length_m),
                _mm(st.stride_m),
                sorted(st.flags),
            ]
            for st in analysis.steps
        ],
        "events": {
            side: {
                "hs_ms": [round(1000 * float(t[i])) for i in ev.heel_strike_idx],
                "to_ms": [round(1000 * float(t[i])) for i in ev.toe_off_idx if i >= 0],
            }
            for side, ev in analysis.shank_events.items()
        },
        "mean_step_mm": _mm(analysis.metrics.step_length_m.both.mean),
        **_fog(fr),
    }


def _mm(v: float | None) -> int | None:
    return None if v is None or not np.isfinite(v) else round(1000 * v)


def _fog(fr: Any) -> dict[str, Any]:
    if fr is None:
        return {"fog": None}
    return {
        "fog": {
            "episodes_ms": [[round(1000 * e.start_s), round(1000 * e.end_s)] for e in fr.episodes],
            "percent_frozen_x100": round(100 * fr.percent_time_frozen),
        },
        "_probability": fr.probability,
    }


def trembling_walk() -> tuple[Any, dict[str, Any]]:
    """A 6-minute simulated walk with three stops trembling at 5 Hz (60–66, 150–158, 250–260 s)."""
    from gaitcore.pipeline import SensorInput
    from gaitcore.simulate import GaitScenario, simulate

    rec = simulate(GaitScenario(name="walk", walk_distance_m=480.0, turns_deg=()), seed=3)
    t = rec.time_s
    rng = np.random.default_rng(0)
    inputs = {}
    for loc, s in rec.sensors.items():
        acc, gyr = s.acc_mps2.copy(), s.gyr_radps.copy()
        for lo, hi in ((60.0, 66.0), (150.0, 158.0), (250.0, 260.0)):
            burst = (t >= lo) & (t < hi)
            i0 = int(np.flatnonzero(burst)[0])
            tremor = np.sin(2 * np.pi * 5.0 * t[burst])[:, None]
            k = int(burst.sum())
            acc[burst] = acc[i0] + 1.5 * tremor * np.array([0.3, 1.0, 0.2]) + rng.normal(0, 0.05, (k, 3))
            gyr[burst] = 1.0 * tremor * np.array([0.1, 0.1, 1.0]) + rng.normal(0, 0.01, (k, 3))
        inputs[loc] = SensorInput(acc, gyr, s.clipped)
    return rec, inputs


def collect(hour_csv: Path | None) -> dict[str, Any]:
    from accuracy import lengths_of
    from gaitcore.pipeline import AnalysisConfig, analyze_session
    from gaitlab.analyses.fog_model import load_fog_model, with_fog_model

    out: dict[str, Any] = {}
    rec, inputs = trembling_walk()
    for n in (4, 3, 2):
        config = with_fog_model(AnalysisConfig(sensors=n, thigh="left" if n == 3 else None))  # type: ignore[arg-type]
        analysis = analyze_session(rec.time_s, rec.sample_rate_hz, inputs, lengths_of(rec), config)
        out[f"trembling walk, {n} sensors"] = _summary(analysis)
    if hour_csv is not None:
        from gaitlab.analyses.runner import BodySize, analyze_recording
        from gaitlab.importers import load_recording

        analysis = analyze_recording(load_recording([hour_csv]), BodySize(height_m=1.75), AnalysisConfig())
        out[f"{hour_csv.name} (analyze_recording)"] = _summary(analysis)
    import fog_data

    if fog_data.available():
        from gaitcore.fog import detect_freezing

        model, config = load_fog_model()
        for trial in [*fog_data.fog_trials(), *fog_data.healthy_walks()]:
            sensors = {"left_shank": trial.left, "right_shank": trial.right}
            out[f"detect_freezing {trial.name}"] = _fog(
                detect_freezing(sensors, trial.sample_rate_hz, model, config)
            )
    return out


PROBABILITY_TOLERANCE = 1e-9
"""Largest per-sample FoG probability difference still "the same" (float rounding across versions: ~1e-12)."""


def compare(
    got: dict[str, Any],
    ref: dict[str, Any],
    probabilities: dict[str, np.ndarray],
    ref_probabilities: dict[str, np.ndarray],
    tolerance: float = PROBABILITY_TOLERANCE,
) -> tuple[list[str], int]:
    """Lines to print and the number of failed cases: a case only on one side, a summary that differs, a FoG
    probability only on one side, of another shape or more than ``tolerance`` apart."""
    lines: list[str] = []
    failed = 0
    for name in sorted(set(ref) - set(got)):
        lines.append(f"  {name}: MISSING from this run (in the reference)")
        failed += 1
    for name, summary in got.items():
        if name not in ref:
            lines.append(f"  {name}: MISSING from the reference")
            failed += 1
            continue
        diff = [
            key for key in sorted(set(summary) | set(ref[name])) if summary.get(key) != ref[name].get(key)
        ]
        mine, theirs = probabilities.get(name), ref_probabilities.get(name)
        dp_text = "none"
        if mine is None and theirs is None:
            pass
        elif mine is None or theirs is None:
            diff.append("FoG probability (only in " + ("the reference" if mine is None else "this run") + ")")
        elif np.shape(mine) != np.shape(theirs):
            diff.append(f"FoG probability (shape {np.shape(mine)} vs {np.shape(theirs)} in the reference)")
        else:
            a, b = np.asarray(mine, dtype=float), np.asarray(theirs, dtype=float)
            nan_a, nan_b = np.isnan(a), np.isnan(b)
            dp = float(np.max(np.abs(a - b)[~(nan_a | nan_b)], initial=0.0))
            dp_text = f"{dp:.1e}"
            if (nan_a != nan_b).any():
                diff.append("FoG probability (NaN at other samples)")
            elif dp > tolerance:
                diff.append(f"FoG probability (max |Δ| {dp:.1e} > {tolerance:.0e})")
        n_steps = len(summary.get("steps", []))
        fog = summary.get("fog") or {}
        lines.append(
            f"  {name}: {'SAME' if not diff else 'DIFFERENT in ' + ', '.join(diff)}"
            f" ({n_steps} steps, {len(fog.get('episodes_ms', []))} FoG episodes, "
            f"{fog.get('percent_frozen_x100', 0) / 100:.2f} % frozen; FoG probability max |Δ| {dp_text})"
        )
        failed += bool(diff)
    return lines, failed


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--write", type=Path, metavar="JSON")
    group.add_argument("--compare", type=Path, metavar="JSON")
    parser.add_argument("--hour-csv", type=Path)
    parser.add_argument(
        "--probability-tolerance",
        type=float,
        default=PROBABILITY_TOLERANCE,
        help="largest FoG probability difference still the same (default %(default)g)",
    )
    parser.add_argument("--exact", action="store_true", help="FoG probabilities must be identical")
    args = parser.parse_args()
    import gaitcore

    print(f"gaitcore from {Path(gaitcore.__file__).parent}")
    got = collect(args.hour_csv)
    probabilities = {k: v.pop("_probability") for k, v in got.items() if "_probability" in v}
    if args.write:
        np.savez_compressed(args.write.with_suffix(".npz"), **probabilities)
        args.write.write_text(json.dumps(got))
        print(f"{len(got)} cases written to {args.write}")
        return 0
    ref = json.loads(args.compare.read_text())
    npz_path = args.compare.with_suffix(".npz")
    ref_p: dict[str, np.ndarray] = {}
    if npz_path.exists():  # without it every FoG probability is "only in this run"
        with np.load(npz_path) as npz:
            ref_p = {k: npz[k] for k in npz.files}
    else:
        print(f"  {npz_path}: not found (the reference's FoG probabilities)")
    got = json.loads(json.dumps(got))  # the same types as the file's (tuples as lists)
    tolerance = 0.0 if args.exact else args.probability_tolerance
    lines, failed = compare(got, ref, probabilities, ref_p, tolerance)
    print("\n".join(lines))
    cases = len(set(got) | set(ref))
    print(
        f"{cases - failed} of {cases} cases the same in user units ({len(ref)} in the reference, {len(got)} here)"
    )
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
