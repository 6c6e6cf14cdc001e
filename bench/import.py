"""Benchmark: import a 1-hour, 4-sensor, 100 Hz canonical CSV (1.44 M rows); print wall time and peak memory.

Usage: ``.venv/bin/python bench/import.py [--minutes 60]``. The file is generated in a temp dir; the import
runs in a fresh subprocess so peak RSS (``ru_maxrss``) and tracemalloc peak belong to the import alone.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

LOCS = ("left_shank", "right_shank", "left_thigh", "right_thigh")
HEADER = "location,time_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_dps,gyr_y_dps,gyr_z_dps\n"

CHILD = """
import resource, sys, time, tracemalloc
from pathlib import Path
from gaitlab.importers import load_recording
trace = sys.argv[2] == "1"
if trace:
    tracemalloc.start()
t0 = time.perf_counter()
rec = load_recording([Path(sys.argv[1])])
dt = time.perf_counter() - t0
peak = tracemalloc.get_traced_memory()[1] / 1e6 if trace else float("nan")
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e3
n = sum(s.n_samples for s in rec.sensors.values())
print(f"{dt:.3f} {rss:.0f} {peak:.0f} {n} {rec.sample_rate_hz}")
"""


def generate(path: Path, minutes: float, fs_hz: float = 100.0) -> int:
    """Write an interleaved canonical CSV; return the number of data rows."""
    n = int(minutes * 60 * fs_hz)
    rng = np.random.default_rng(0)
    t = np.arange(n) / fs_hz
    with path.open("w") as f:
        f.write(HEADER)
        chunk = 60_000
        for k0 in range(0, n, chunk):
            k1 = min(n, k0 + chunk)
            m = k1 - k0
            rows = []
            for i, loc in enumerate(LOCS):
                acc = rng.normal(0, 2, (m, 3))
                acc[:, 1] += 9.81
                gyr = rng.normal(0, 100, (m, 3))
                tt = t[k0:k1] + 0.001 * i
                body = np.column_stack([tt, acc, gyr])
                lines = [
                    f"{loc},{r[0]:.4f},{r[1]:.4f},{r[2]:.4f},{r[3]:.4f},{r[4]:.3f},{r[5]:.3f},{r[6]:.3f}"
                    for r in body.tolist()
                ]
                rows.append(lines)
            f.write("\n".join(x for group in zip(*rows, strict=True) for x in group) + "\n")
    return n * len(LOCS)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--minutes", type=float, default=60.0)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "bench.csv"
        t0 = time.perf_counter()
        rows = generate(p, args.minutes)
        print(f"generated {rows:,} rows, {p.stat().st_size / 1e6:.0f} MB in {time.perf_counter() - t0:.1f} s")
        best = None
        for k in range(args.repeat):
            out = subprocess.run(
                [sys.executable, "-c", CHILD, str(p), "0"], capture_output=True, text=True, check=True
            )
            wall, rss, _, n, fs = out.stdout.split()
            print(
                f"run {k + 1}: wall {float(wall):.2f} s, peak RSS {float(rss):.0f} MB ({n} samples at {fs} Hz)"
            )
            best = float(wall) if best is None else min(best, float(wall))
        out = subprocess.run(
            [sys.executable, "-c", CHILD, str(p), "1"], capture_output=True, text=True, check=True
        )
        print(f"tracemalloc peak (numpy + Python allocations): {float(out.stdout.split()[2]):.0f} MB")
        print(f"best wall time {best:.2f} s (target ≤ 1 s), peak RSS target ≤ 400 MB")


if __name__ == "__main__":
    main()
