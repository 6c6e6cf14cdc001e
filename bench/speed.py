"""Speed and memory of the numerical core (one core), printed as figures and ratios.

    .venv/bin/python bench/speed.py            # everything
    .venv/bin/python bench/speed.py --skip-cli # without the 1-hour `gaitlab analyze` run

1. Observer throughput (samples/s) of the paper's switched-gain kernel, the 'best' estimator and the
   complementary filter, beside imufusion's and ahrs's filters run in the same process (target ≥ 20 M/s for
   the observer kernel).
2. `gaitlab analyze` on a 1-hour, 4-sensor, 100 Hz canonical CSV: wall time and peak memory of the whole
   command (import + analysis; target ≤ 2 s, ≤ 500 MB), with the import's share reported separately.
   Peak RSS counts the libraries' mapped code as well: right after they were installed (their files all
   in the page cache) llvmlite's alone maps ≈ 120 MB instead of ≈ 40 MB, so the bench also prints the
   anonymous and file-backed shares at the end of the run.
3. The same hour in a warm process, as the analysis worker runs it (imports, numba's start and its cached
   kernels paid once per worker, not per upload): load + analysis + result document, median of 5.
4. Gain design for all regions, cold (a fresh interpreter; target ≤ 2 s).
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "bench"))


def _signals(n: int, fs: float):  # type: ignore[no-untyped-def]
    from gaitcore.conventions import G_MPS2
    from gaitcore.types import SegmentSignals

    t = np.arange(n) / fs
    phi = 0.6 * np.sin(2 * np.pi * 0.9 * t)
    rate = np.gradient(phi, 1 / fs)
    acc = np.column_stack([G_MPS2 * np.sin(phi), G_MPS2 * np.cos(phi), np.zeros(n)])
    acc += np.random.default_rng(0).normal(0, 0.05, acc.shape)
    gyr = np.column_stack([np.zeros(n), np.zeros(n), rate + 0.01])
    return SegmentSignals(t, acc, gyr, fs, "shank", standing=t < 3.0)


def throughput() -> None:
    from ahrs_baselines import register_ahrs_baselines
    from gaitcore.estimators import get_estimator
    from gaitcore.estimators.paper import PaperObserver, observer_kernel
    from gaitcore.lmi import design_gains

    fs = 100.0
    n = 2_000_000
    sig = _signals(n, fs)
    gains = design_gains(sample_rate_hz=fs)
    paper = PaperObserver()
    paper.estimate(_signals(2000, fs))  # JIT warm-up
    stack = gains.gain_stack()
    bounds = np.asarray(paper.config.lmi.switch_boundaries_rad, dtype=np.float64)
    outs = [np.empty(n) for _ in range(4)] + [np.empty(n, dtype=np.int8), np.empty(n), np.empty(n)]
    x0 = np.zeros(4)
    args = (sig.gyr_z_radps, sig.acc_x_mps2, sig.acc_y_mps2, 1 / fs, stack, bounds, 0.03, 20, x0, 1)
    observer_kernel(*args, *outs)
    t0 = time.perf_counter()
    observer_kernel(*args, *outs)
    kernel_sps = n / (time.perf_counter() - t0)
    rows = [("paper observer kernel (numba)", kernel_sps)]
    register_ahrs_baselines()
    for method, count in (
        ("paper", n),
        ("best", n),
        ("complementary", n),
        ("imufusion", 200_000),
        ("madgwick", 100_000),
    ):
        est = get_estimator(method)
        s = sig if count == n else _signals(count, fs)
        est.estimate(_signals(2000, fs))
        t0 = time.perf_counter()
        est.estimate(s)
        rows.append((f"{method} (estimate(), end to end)", count / (time.perf_counter() - t0)))
    ref = dict(rows)["imufusion (estimate(), end to end)"]
    print("Throughput, one core (samples/s; ratio to imufusion in the same process)")
    print("| estimator | samples/s | × imufusion |")
    print("|---|---|---|")
    for name, sps in rows:
        print(f"| {name} | {sps / 1e6:.2f} M | {sps / ref:.1f} |")
    print(f"target: observer kernel ≥ 20 M samples/s → {'met' if kernel_sps >= 20e6 else 'NOT met'}\n")


def one_hour_csv(path: Path) -> None:
    from gaitcore.simulate import GaitScenario, simulate
    from gaitlab.importers.canonical import write_canonical_csv

    # One continuous, straight 4.6 km walk (≈ 62 min; simulated in ≈ 10 s), cut to exactly one hour at
    # 100 Hz. (An earlier version repeated a 300 m walk end to end: its jumps at the joins are not a
    # recording any sensor makes, and they misled the estimator's propagation check.)
    walk = simulate(GaitScenario(name="hour", walk_distance_m=4600.0, turns_deg=()), seed=0)
    n = 360_000
    if walk.n_samples < n or walk.sample_rate_hz != 100.0:
        raise SystemExit(f"the simulated walk has {walk.n_samples} samples at {walk.sample_rate_hz} Hz")
    streams = {loc: (walk.time_s[:n], s.acc_mps2[:n], s.gyr_radps[:n]) for loc, s in walk.sensors.items()}
    path.write_bytes(write_canonical_csv(streams))
    print(
        f"1-hour file: {n / 100.0 / 60:.1f} min, {n * len(streams):,} rows, {path.stat().st_size / 1e6:.0f} MB"
    )


# The cold runs swing ±15 % on this machine: medians of 3 runs on one day spread 1.93–2.45 s (2026-12-23).
RUNS = 5


def cli_run() -> None:
    # Our modules' bytecode, as an install writes it (pip compiles a wheel's modules; an interpreter writes
    # it on first import, unless PYTHONDONTWRITEBYTECODE is set, as it is in this sandbox): without it every
    # run compiles them afresh, ≈ 0.06 s (2026-12-22).
    subprocess.run([sys.executable, "-m", "compileall", "-q", str(REPO / "backend")], check=True)
    bound = subprocess.run(
        [sys.executable, "-c", "from gaitlab.kernels import load_compiled_kernels; print(load_compiled_kernels())"],
        capture_output=True, text=True, check=True,
    ).stdout.strip()  # fmt: skip
    print(
        f"compiled kernels of this install (gaitlab build-kernels, make install): {bound}"
        + ("" if bound != "0" else " — none: every run below is on numba's JIT")
    )
    with tempfile.TemporaryDirectory() as tmp:
        csv = Path(tmp) / "hour.csv"
        one_hour_csv(csv)
        # The product's path first (the compiled kernels, when built), then numba's JIT alone for comparison.
        cold_runs(csv, {}, "gaitlab analyze (1 h, 4 sensors, 100 Hz)")
        cold_runs(csv, {"GAITLAB_KERNELS": "jit"}, "the same with GAITLAB_KERNELS=jit (numba's JIT only)")
        for env, label in (
            ({}, "imports and the CSV load"),
            ({"GAITLAB_KERNELS": "jit"}, "the same on the JIT"),
        ):
            code = (
                "import time, sys; from pathlib import Path; t0 = time.perf_counter();"
                "from gaitlab.kernels import load_compiled_kernels; load_compiled_kernels();"
                "from gaitlab.importers import load_recording; rec = load_recording([Path(sys.argv[1])]);"
                "print(f'{time.perf_counter() - t0:.2f}')"
            )
            proc = subprocess.run(
                [sys.executable, "-c", code, str(csv)], capture_output=True, text=True, check=True,
                env={**os.environ, **env},
            )  # fmt: skip
            print(f"  {label}: {proc.stdout.strip()} s")
        warm_run(csv)


def cold_runs(csv: Path, env: dict[str, str], label: str) -> None:
    """``RUNS`` fresh processes of the console script's own path on ``csv``: wall median and peak memory."""
    # gaitlab.cli.entry ends an analysis with os._exit; peak memory from the child's own VmHWM, printed just
    # before that exit (ru_maxrss of a vfork'ed child inherits the parent's peak).
    runner = (
        "import os, re, sys; from gaitlab import cli; _exit = os._exit;"
        "st = lambda k: re.search(k + r':\\s+(\\d+)', open('/proc/self/status').read()).group(1);"
        'os._exit = lambda code: (print(f\'anon_kb={st("RssAnon")} file_kb={st("RssFile")}\', '
        "f'peak_kb={st(\"VmHWM\")}', 'numba=' + str('numba' in sys.modules), flush=True), _exit(code));"
        "sys.argv = ['gaitlab', *sys.argv[1:]]; cli.entry()"
    )
    walls, peaks, shares = [], [], []
    numba_imported = False
    # One untimed run first: numba writes its compiled kernels to the cache on the first run after an
    # install (or after a kernel's source changes), which costs 4–7 s once; the timed runs are the ones
    # every later analysis sees. The first run's figures are printed, not hidden.
    for run in range(RUNS + 1):  # the median of the timed runs, and the highest peak
        t0 = time.perf_counter()
        proc = subprocess.run(
            [sys.executable, "-c", runner, "analyze", str(csv), "--height-m", "1.75", "--json", os.devnull],
            capture_output=True, text=True, env={**os.environ, **env},
        )  # fmt: skip
        wall_s = time.perf_counter() - t0
        if proc.returncode != 0:
            print(f"  (the command failed: {proc.stderr.strip()})")
            return
        tail = {k: float(v) for k, v in re.findall(r"(\w+_kb)=(\d+)", proc.stdout)}
        numba_imported |= "numba=True" in proc.stdout
        if run == 0:
            print(
                f"{label}: first run (fills numba's cache if it is empty or stale; not counted below): "
                f"{wall_s:.2f} s, peak RSS {tail['peak_kb'] / 1024:.0f} MB"
            )
            continue
        walls.append(wall_s)
        peaks.append(tail["peak_kb"] / 1024)
        shares.append((tail["anon_kb"] / 1024, tail["file_kb"] / 1024))
    wall, peak_mb = float(np.median(walls)), max(peaks)
    anon_mb, file_mb = shares[int(np.argmax(peaks))]
    print(
        f"{label}, {RUNS} runs: wall median {wall:.2f} s "
        f"(runs {', '.join(f'{w:.2f}' for w in walls)}; target 2 s: {'met' if wall <= 2 else 'NOT met'}), "
        f"peak RSS max {peak_mb:.0f} MB (target 500 MB: {'met' if peak_mb <= 500 else 'NOT met'}; at the "
        f"end of that run {anon_mb:.0f} MB anonymous + {file_mb:.0f} MB file-backed); numba imported: "
        f"{'yes' if numba_imported else 'no'}"
    )


WARM_RUNS = 5


def warm_run(csv: Path) -> None:
    """The hour as the worker analyses an upload: in a process that has analysed one before."""
    code = (
        "import sys, time; from pathlib import Path;"
        "from gaitlab.kernels import load_compiled_kernels; load_compiled_kernels();"
        "from gaitlab.analyses.document import analysis_document;"
        "from gaitlab.analyses.runner import BodySize, analyze_recording;"
        "from gaitlab.importers import load_recording; from gaitcore.pipeline import AnalysisConfig;"
        "run = lambda: analysis_document(analyze_recording(load_recording([Path(sys.argv[1])]),"
        " BodySize(height_m=1.75), AnalysisConfig()), trace_rate_hz=10.0);"
        "run(); walls = [];"
        f"[(t := time.perf_counter(), run(), walls.append(time.perf_counter() - t)) for _ in range({WARM_RUNS})];"
        "print(' '.join(f'{w:.3f}' for w in walls))"
    )
    proc = subprocess.run([sys.executable, "-c", code, str(csv)], capture_output=True, text=True)
    if proc.returncode != 0:
        print(f"  (the warm run failed: {proc.stderr.strip()})")
        return
    walls = [float(w) for w in proc.stdout.split()]
    wall = float(np.median(walls))
    print(
        f"the same hour in a warm process (the worker's path: load + analysis + document), {WARM_RUNS} runs: "
        f"median {wall:.2f} s (runs {', '.join(f'{w:.2f}' for w in walls)}; target 2 s: "
        f"{'met' if wall <= 2 else 'NOT met'})"
    )


def gain_design_cold() -> None:
    code = "import time; t0=time.perf_counter(); from gaitcore.lmi import design_gains; g=design_gains(sample_rate_hz=100.0); print(f'{time.perf_counter()-t0:.2f} {g.success}')"
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout.split()
    print(
        f"gain design, all regions, cold: {out[0]} s, certified: {out[1]} (target 2 s: {'met' if float(out[0]) <= 2 else 'NOT met'})"
    )


def machine_reference() -> None:
    """This machine's own speed at the time of the run: its figures swing 2–5× from day to day."""
    code = "import time; t = time.perf_counter(); s = 0\nfor i in range(10_000_000): s += i\nprint(time.perf_counter() - t)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    print(f"machine reference: a pure-Python loop of 10⁷ additions took {float(out):.2f} s\n")


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--skip-cli", action="store_true")
    args = parser.parse_args()
    machine_reference()
    gain_design_cold()
    throughput()
    if not args.skip_cli:
        cli_run()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
