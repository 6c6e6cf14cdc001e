"""The two error tables behind a trend value's ± and a change's margin (``gaitlab.trends.service``).

    .venv/bin/python bench/accuracy.py --methods best,paper,complementary,gyro --json /tmp/accuracy.json
    .venv/bin/python bench/real.py --methods best paper complementary gyro --no-plots --json /tmp/real.json
    .venv/bin/python bench/known_error.py /tmp/accuracy.json /tmp/real.json

- **simulator** (per method × sensors): the per-step step-length MAE in % on the simulated suite
  (``mae_pct`` of ``bench/accuracy.py --json``) — the error of one step on the gait and mountings the method
  was built on. It is not divided by √n, so it is not a session mean's random error (a visit's standard
  error already carries that), and it measures nothing about how the sensors sat at two visits: in a
  change's margin it is a cautious allowance for what does not cancel between visits analysed alike;
- **real walking** (per method × sensors): over the recordings of ``bench/real.py --json``, the largest
  |bias| in % of a session-level length quantity — the session's mean step length (both sides), each foot's
  mean stride and, where the split is known, each side's mean step — as the bias of the mean,
  ``mean(IMU − reference) / mean(reference)`` over the matched pairs. A quantity counts when it rests on at
  least :data:`MIN_PAIRS` pairs: the mean of one or two steps is mostly that step's own random error (which a
  visit's standard error carries), not the session's systematic error. The worst case over the recordings,
  so a trend value's ± takes it as a 95 % bound, not one standard deviation; for ``best`` each of these
  worst biases was negative (lengths short; docs/metrics.md).
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

MIN_PAIRS = 3
"""Fewest matched pairs (steps or strides) a quantity's bias rests on to count as a session-level figure."""


def session_biases(row: dict[str, Any], min_pairs: int = MIN_PAIRS) -> list[tuple[str, float, int]]:
    """(quantity, bias of its mean in % of the reference's mean, pairs) of one case × configuration × method."""
    quantities = [("step, both sides", row["steps"]["both"])]
    quantities += [(f"stride, {side}", row["strides"][side]) for side in ("left", "right")]
    if row["split"]["known"]:
        quantities += [(f"step, {side}", row["steps"][side]) for side in ("left", "right")]
    out = []
    for name, a in quantities:
        bias, ref = a.get("bias_m"), a.get("ref_mean_m")
        if a["n"] < min_pairs or bias is None or ref is None or not math.isfinite(bias) or not ref:
            continue
        out.append((name, 100.0 * bias / ref, int(a["n"])))
    return out


def real_table(rows: Sequence[dict[str, Any]], min_pairs: int = MIN_PAIRS) -> dict[str, dict[str, Any]]:
    """``"method/sensors"`` → the largest |bias| (%), where it is, and the cases that had a counted quantity."""
    out: dict[str, dict[str, Any]] = {}
    for row in rows:
        if "error" in row:
            continue
        key = f"{row['method']}/{row['configuration']}"
        entry = out.setdefault(key, {"pct": 0.0, "where": None, "cases": [], "without": []})
        found = session_biases(row, min_pairs)
        if not found:
            entry["without"].append(row["case"])
            continue
        entry["cases"].append(row["case"])
        name, pct, n = max(found, key=lambda q: abs(q[1]))
        if abs(pct) > entry["pct"]:
            entry.update(pct=abs(pct), where=f"{row['case']}, {name}: {pct:+.1f} % (n = {n})")
    return out


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("accuracy", type=Path, help="bench/accuracy.py --json output")
    p.add_argument("real", type=Path, nargs="+", help="bench/real.py --json output(s)")
    p.add_argument("--min-pairs", type=int, default=MIN_PAIRS)
    args = p.parse_args(argv)
    sim = {k: v["mae_pct"] for k, v in json.loads(args.accuracy.read_text())["methods"].items()}
    rows = [r for path in args.real for r in json.loads(path.read_text())]
    real = real_table(rows, args.min_pairs)
    print(
        f"| method / sensors | simulator MAE % | real-walking largest bias % (n ≥ {args.min_pairs}) | where | cases |"
    )
    print("|---|---|---|---|---|")
    for key in sorted(set(sim) | set(real)):
        r = real.get(key)
        sim_txt = f"{sim[key]:.1f}" if key in sim else "—"
        if r is None or r["where"] is None:
            print(f"| {key} | {sim_txt} | — | | |")
            continue
        without = f"; none counted in {', '.join(r['without'])}" if r["without"] else ""
        print(f"| {key} | {sim_txt} | {r['pct']:.1f} | {r['where']} | {len(r['cases'])}{without} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
