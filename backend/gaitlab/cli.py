"""The ``gaitlab`` command line: ``run`` (the app), ``serve`` (its web server only), ``analyze`` (one recording), ``openapi`` (the schema)."""

from __future__ import annotations

import argparse
import gc
import json
import os
import sys
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Literal

import orjson


def _cmd_run(_: argparse.Namespace) -> int:
    from gaitlab.config import get_settings
    from gaitlab.platform.runner import run

    return run(get_settings())


def _cmd_serve(args: argparse.Namespace) -> int:
    from gaitlab.config import get_settings
    from gaitlab.platform.runner import serve

    settings = get_settings()
    if args.host is not None:
        settings.host = args.host
    if args.port is not None:
        settings.port = args.port
    return serve(settings)


def _cmd_openapi(args: argparse.Namespace) -> int:
    from gaitlab.app import create_app

    schema = create_app().openapi()
    text = json.dumps(schema, indent=2, sort_keys=True) + "\n"
    if args.out == "-":
        sys.stdout.write(text)
    else:
        Path(args.out).write_text(text)
    return 0


def _cmd_build_kernels(args: argparse.Namespace) -> int:
    from gaitlab.kernels import KernelBuildError, build_compiled_kernels

    try:
        report = build_compiled_kernels(Path(args.out) if args.out else None)
    except (KernelBuildError, OSError) as e:
        print(f"gaitlab build-kernels: {e}; the kernels stay on numba's JIT", file=sys.stderr)
        return 1
    print(
        f"compiled {report.signatures} signatures of {len(report.kernels)} kernels ahead of time in "
        f"{report.seconds:.1f} s: {report.path}"
    )
    if report.not_exercised:
        print(f"not on the analysis path (JIT when called): {', '.join(report.not_exercised)}")
    return 0


def _parse_map(items: Sequence[str]) -> dict[str, str]:
    mapping: dict[str, str] = {}
    for item in items:
        mac, sep, loc = item.partition("=")
        if not sep or not mac.strip() or not loc.strip():
            raise ValueError(f"--map {item!r}: expected MAC=location, e.g. EB:94:2C:ED:94:72=left_shank")
        mapping[mac.strip()] = loc.strip()
    return mapping


def _summary(doc: dict[str, Any]) -> str:
    from gaitcore.metrics import means_coverage
    from gaitlab.analyses.result_schemas import sides_swapped
    from gaitlab.settings.schemas import TrendSettings

    metrics = doc["metrics"]
    steps = doc["steps"]
    excluded = set(metrics.get("excluded_flags", ()))
    kept_out = sum(1 for s in steps if excluded & set(s["flags"]))
    lines = [
        f"GaitLab {doc['version']}: {doc['config']['sensors']}-sensor configuration"
        + (f" ({doc['config']['thigh']} thigh)" if doc["config"]["thigh"] else "")
        + f", method {doc['config']['method']}, {doc['sample_rate_hz']:g} Hz",
        f"steps: {len(steps)} ({kept_out} kept out of the means by their flags)",
    ]
    used, found = metrics.get("n_steps_included"), metrics.get("n_steps")
    if isinstance(used, int) and isinstance(found, int) and found > 0:
        coverage = means_coverage(used, found, TrendSettings().min_steps_for_mean)
        lines.append(
            f"the means rest on {used} of {found} steps ({round(100 * coverage.share)} %)"
            + (" — partial: fewer than half of the steps, not the whole walk" if coverage.partial else "")
            + (
                f" — unreliable: fewer than {TrendSettings().min_steps_for_mean} steps"
                if coverage.few
                else ""
            )
        )
    for side in ("left", "right"):
        summary = (metrics.get("step_length_m") or {}).get(side) or {}
        mean, n = summary.get("mean"), summary.get("n", 0)
        text = f"{mean:.3f} m" if isinstance(mean, (int, float)) else "n/a"
        swapped = sides_swapped(metrics)
        lines.append(
            f"mean step length {side}: {text} ({n} steps in the mean)"
            + (" — not reliable: the sides swap inside the recording (see the warning)" if swapped else "")
        )
    cadence = metrics.get("cadence_spm")
    if isinstance(cadence, (int, float)):
        lines.append(f"cadence: {cadence:.1f} steps/min")
    pelvis = metrics.get("pelvis_rotation")
    if isinstance(pelvis, dict) and pelvis.get("source"):
        source = "the thighs" if pelvis["source"] == "thighs" else f"the {pelvis['source']} sensor"
        amplitude = pelvis.get("amplitude_deg")
        lines.append(
            f"pelvis rotation in the leg geometry: from {source}"
            + (f" (±{amplitude:.1f}°)" if isinstance(amplitude, (int, float)) else "")
        )
    freezing = metrics.get("freezing")
    if isinstance(freezing, dict):
        if freezing["n_episodes"]:
            lines.append(
                f"freezing of gait: {freezing['percent_time_frozen']:.1f} % of the time, "
                f"{freezing['n_episodes']} episodes (mean {freezing['mean_duration_s']:.1f} s, longest "
                f"{freezing['longest_duration_s']:.1f} s)"
            )
        else:
            lines.append("freezing of gait: none detected")
    counts: dict[str, int] = {}
    for s in steps:
        for flag in s["flags"]:
            counts[flag] = counts.get(flag, 0) + 1
    if counts:
        lines.append(
            "flags: "
            + ", ".join(
                f"{k} {v}{'' if k in excluded else ' (informational)'}" for k, v in sorted(counts.items())
            )
        )
    lines += [f"warning: {w}" for w in doc["warnings"]]
    return "\n".join(lines)


AUTO_TRACE_RATE_HZ = 25.0
"""Trace rate of the JSON for recordings longer than :data:`AUTO_TRACE_FULL_RATE_S` (``--trace-rate-hz``)."""
AUTO_TRACE_FULL_RATE_S = 600.0
"""Recordings up to this long keep every sample in the JSON traces by default, s."""


def _trace_rate_hz(requested: float | None, duration_s: float) -> float | None:
    """The trace rate for :func:`analysis_document` (None = every sample)."""
    if requested is None:
        return AUTO_TRACE_RATE_HZ if duration_s > AUTO_TRACE_FULL_RATE_S else None
    if requested < 0:
        raise ValueError(f"--trace-rate-hz: expected a rate >= 0 (0 = every sample), got {requested:g}")
    return None if requested == 0 else requested


@contextmanager
def _gc_paused() -> Iterator[None]:
    """Python's cyclic garbage collector off meanwhile (and back on after, as it was).

    One analysis builds no garbage cycles worth collecting, but its thousands of steps and document entries
    triggered ≈ 390 collections in an hour's analysis (0.12 s; the full ones walk numba's objects).
    """
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


def _cmd_analyze(args: argparse.Namespace) -> int:
    with _gc_paused():
        return _analyze(args)


def _analyze(args: argparse.Namespace) -> int:
    from gaitcore.pipeline import AnalysisConfig
    from gaitlab.analyses.document import analysis_document
    from gaitlab.analyses.runner import BodySize, analyze_recording, tune_allocator
    from gaitlab.importers import load_recording
    from gaitlab.kernels import load_compiled_kernels

    tune_allocator()  # before the import: its freed blocks would otherwise raise glibc's mmap threshold
    load_compiled_kernels()  # this install's compiled kernels, if built: then numba is never imported
    recording = load_recording(
        [Path(p) for p in args.recording], mac_map=_parse_map(args.map) or None, assumed_rate_hz=args.rate_hz
    )
    sensors: Literal["auto", 2, 3, 4] = {"auto": "auto", "2": 2, "3": 3, "4": 4}[args.config]  # type: ignore[assignment]
    config = AnalysisConfig(sensors=sensors, thigh=args.thigh, method=args.method)
    analysis = analyze_recording(
        recording, BodySize(height_m=args.height_m, shank_m=args.shank_m, thigh_m=args.thigh_m), config
    )
    del recording  # its arrays are not needed any more (peak memory while building the JSON)
    duration_s = float(analysis.time_s[-1] - analysis.time_s[0]) if analysis.time_s.size else 0.0
    doc = analysis_document(analysis, trace_rate_hz=_trace_rate_hz(args.trace_rate_hz, duration_s))
    del analysis
    print(_summary(doc))
    if args.json:
        # orjson: ≈ 10× faster than json.dumps on the hour-long document; the document has no NaN (None).
        encoded = orjson.dumps(doc, option=orjson.OPT_APPEND_NEWLINE)
        del doc
        with open(args.json, "wb") as f:
            f.write(encoded)
    global _FAST_EXIT
    _FAST_EXIT = True
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="gaitlab", description="GaitLab: IMU gait analysis for clinics")
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run the app (embedded PostgreSQL unless DATABASE_URL is set)")
    run.set_defaults(func=_cmd_run)
    serve = sub.add_parser(
        "serve",
        help="run the web server only, with the app's uvicorn settings (DATABASE_URL, migrated; the Docker "
        "image's server)",
    )
    serve.add_argument("--host", help="address to bind (default: HOST, 127.0.0.1)")
    serve.add_argument("--port", type=int, help="port (default: PORT, 8000)")
    serve.set_defaults(func=_cmd_serve)
    analyze = sub.add_parser("analyze", help="analyse a recording and print a summary (optionally JSON)")
    analyze.add_argument("recording", nargs="+", help="file(s), a folder or a zip (any supported format)")
    analyze.add_argument(
        "--config", choices=["auto", "2", "3", "4"], default="auto", help="sensor configuration"
    )
    analyze.add_argument("--thigh", choices=["left", "right"], help="the measured thigh (3 sensors)")
    analyze.add_argument("--method", default="best", help="estimator: best (default) or paper")
    analyze.add_argument("--height-m", type=float, help="body height, m (segment lengths by Winter's ratios)")
    analyze.add_argument("--shank-m", type=float, help="measured shank length, m")
    analyze.add_argument("--thigh-m", type=float, help="measured thigh length, m")
    analyze.add_argument("--map", action="append", default=[], metavar="MAC=location", help="MetaBase device")
    analyze.add_argument("--rate-hz", type=float, help="sample rate of files without timestamps (HuGaDB)")
    analyze.add_argument("--json", metavar="OUT", help="write the full result as JSON")
    analyze.add_argument(
        "--trace-rate-hz",
        type=float,
        metavar="HZ",
        help=(
            "sample rate of the per-sample traces (tilt, biases) in the JSON; 0 = every sample. Default: every "
            f"sample for recordings up to {AUTO_TRACE_FULL_RATE_S / 60:.0f} min, {AUTO_TRACE_RATE_HZ:g} Hz "
            "(chart resolution) for longer ones"
        ),
    )
    analyze.set_defaults(func=_cmd_analyze)
    kernels = sub.add_parser(
        "build-kernels",
        help="compile the analysis kernels ahead of time for this install (make install does)",
    )
    kernels.add_argument(
        "--out",
        help="output folder (default: the installed gaitlab package, the only place they are loaded from)",
    )
    kernels.set_defaults(func=_cmd_build_kernels)
    openapi = sub.add_parser("openapi", help="write the OpenAPI schema as JSON")
    openapi.add_argument("--out", default="-", help="output file (default: standard output)")
    openapi.set_defaults(func=_cmd_openapi)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except (ValueError, OSError) as exc:  # bad input: one clear line, no traceback
        print(f"gaitlab {args.command}: error: {exc}", file=sys.stderr)
        return 2


_FAST_EXIT = False
"""Set by a finished ``analyze``: :func:`entry` then ends the process without the interpreter's teardown."""


def entry() -> None:
    """The ``gaitlab`` console script: :func:`main`, then exit.

    After ``analyze`` (its output written, flushed and closed) the process ends with ``os._exit``: tearing
    down an hour's analysis objects, numba and LLVM took ≈ 0.1 s that nobody waits for. Other commands exit
    normally (``run`` relies on its clean-up handlers).
    """
    code = main()
    if _FAST_EXIT:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    raise SystemExit(code)


if __name__ == "__main__":
    entry()
