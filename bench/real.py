"""Every recording with a reference system, scored the same way (issue 20).

    .venv/bin/python bench/real.py                       # every case whose data is present
    .venv/bin/python bench/real.py --json bench/out/real.json --out bench/out/
    .venv/bin/python bench/real.py --cases tripod --methods best

Cases come from providers (:data:`PROVIDERS`: modules with ``cases(data_dir) -> list[ReferenceCase]``, each
returning ``[]`` when its data is absent; interface in ``bench/real_cases.py``). Each case runs through the
app's own path, :func:`gaitlab.analyses.runner.analyze_recording` with :class:`BodySize` and
:class:`AnalysisConfig`, for every sensor configuration the case allows, with the default method and the
paper's (``method="paper"``) side by side. Scored per case × configuration × method:

- clock alignment by matching heel strikes (:func:`align_offset`): one offset for both sides when the IMUs
  and the reference share a clock (``clock="shared"``; the heel-strike figures are also given on the raw
  clock, where a common detector latency is not absorbed), one per side otherwise (``"per_side"``);
- heel-strike recall within ±40 ms and the median offset of the detected strikes, per side (after a
  per-side alignment that median is ≈ 0 by construction: a constant detector latency is not observable
  without a common clock; with one offset for both sides it shows each side's latency relative to the mean);
- per-step and per-side step length and per-side stride length against the reference: MAE, MAPE, bias,
  95 % limits of agreement (:func:`agreement`), over the steps the analysis counts in its means (no flag,
  or informational flags only), matched to the reference's heel strikes within ±0.2 s after alignment;
- the analysis' left/right mean step lengths beside the reference's, and whether it reported that the
  sensors do not share a clock (:func:`clock_reported`: yes / possible / no);
- tilt RMSE and max against the reference's segment angles where the case has them;
- one Bland–Altman plot per case (PNG, matplotlib) into ``--out`` (default ``bench/out/``, git-ignored).

A case's ``exclude_s`` windows are read on the reference's clock for the heel strikes and steps and on the
recording's clock for the tilt (the same clock in the shared-clock cases that carry angles). The
3-sensor configuration measures the thigh the recording has (the first, ``left``, when it has both). ``4p`` and
``3p`` (cases whose recording has a pelvis sensor) are the 4 and 3 leg sensors with the pelvis sensor's ψ
(``AnalysisConfig.pelvis_sensor``); ``4`` and ``3`` leave it out.
"""

from __future__ import annotations

import argparse
import importlib
import json
import math
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from gaitcore import steplength
from gaitcore.conventions import Side
from gaitcore.pipeline import AnalysisConfig, SessionAnalysis
from gaitcore.steplength import INFORMATIONAL_FLAGS, StepLength
from gaitlab.analyses.runner import BodySize, analyze_recording
from gaitlab.importers.model import CLOCKS_NOT_SYNCHRONISED
from real_cases import ReferenceCase, SideReference

HS_TOLERANCE_S = 0.040
"""A heel strike is found when the analysis has one within ±40 ms of the reference's (after alignment)."""
STEP_MATCH_S = 0.20
"""An analysed step is the reference's step when their heel strikes are within ±0.2 s (a third of a step)."""
ALIGN_RESOLUTION_S = 0.005
"""Grid of the coarse offset search, s."""
DEFAULT_METHODS = ("best", "paper")
PROVIDERS = ("cases_tripod", "cases_neura_vicon")
SIDES: tuple[Side, Side] = ("left", "right")
DEFAULT_DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data"
DEFAULT_OUT = Path(__file__).resolve().parent / "out"
SPLIT_FLAGS: frozenset[str] = getattr(steplength, "SPLIT_FLAGS", frozenset())
"""Flags under which a step's share of its stride is unknown (the sensors' clocks disagree): such a step is
in the stride scores, never in the step-length ones (an estimator without them: empty)."""


# ------------------------------------------------------------------------------------------ scoring core


@dataclass(frozen=True)
class Alignment:
    """The offset found by :func:`align_offset`: ``reference time ≈ estimate + offset_s`` (in :func:`score_analysis`
    the estimates are on the recording's clock)."""

    offset_s: float
    matched: int
    """Reference heel strikes within the tolerance at ``offset_s``."""
    runner_up_matched: int
    """The most matched at any offset at least ``min_separation_s`` away (a stride off, on periodic gait)."""


def _count_within(ref_s: np.ndarray, est_s: np.ndarray, tol_s: float) -> np.ndarray:
    """For each reference time, whether an estimate lies within ±``tol_s`` (both sorted or not)."""
    if est_s.size == 0 or ref_s.size == 0:
        return np.zeros(ref_s.shape[0], dtype=bool)
    e = np.sort(est_s)
    k = np.clip(np.searchsorted(e, ref_s), 1, e.size - 1) if e.size > 1 else np.zeros(ref_s.size, np.int64)
    d = np.minimum(np.abs(e[k] - ref_s), np.abs(e[np.maximum(k - 1, 0)] - ref_s))
    return np.asarray(d <= tol_s)


def nearest(ref_s: np.ndarray, est_s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Index of the nearest estimate to each reference time, and ``est − ref`` there (s; NaN if none)."""
    n = ref_s.shape[0]
    if est_s.size == 0:
        return np.full(n, -1, np.int64), np.full(n, math.nan)
    order = np.argsort(est_s)
    e = est_s[order]
    k = np.searchsorted(e, ref_s)
    lo = np.clip(k - 1, 0, e.size - 1)
    hi = np.clip(k, 0, e.size - 1)
    pick = np.where(np.abs(e[lo] - ref_s) <= np.abs(e[hi] - ref_s), lo, hi)
    return order[pick], e[pick] - ref_s


def align_offset(
    est_s: Sequence[np.ndarray],
    ref_s: Sequence[np.ndarray],
    *,
    tol_s: float = HS_TOLERANCE_S,
    resolution_s: float = ALIGN_RESOLUTION_S,
    min_separation_s: float = 0.3,
) -> Alignment:
    """The clock offset that matches the most heel strikes, each estimate list against its reference list.

    All pairwise differences ``ref − est`` (of each pair of lists) are histogrammed at ``resolution_s``; the
    offset whose ±``tol_s`` window holds the most is the coarse estimate, refined to the median residual of
    the strikes it matches (three passes). Pass one list per side for a per-side alignment, or both sides'
    lists for one common offset. Periodic gait also matches at offsets one stride away; the start and end
    of the walk break the tie, and ``runner_up_matched`` shows the margin.
    """
    diffs = [np.subtract.outer(r, e).ravel() for e, r in zip(est_s, ref_s, strict=True) if e.size and r.size]
    if not diffs:
        return Alignment(math.nan, 0, 0)
    d = np.concatenate(diffs)
    lo = float(d.min()) - tol_s
    n_bins = math.ceil((float(d.max()) + tol_s - lo) / resolution_s) + 1
    hist = np.bincount(((d - lo) / resolution_s).astype(np.int64), minlength=n_bins).astype(np.float64)
    half = round(tol_s / resolution_s)
    window = np.convolve(hist, np.ones(2 * half + 1), mode="same")
    best = int(np.argmax(window))
    offset = lo + (best + 0.5) * resolution_s

    def matched(o: float) -> int:
        return int(sum(int(_count_within(r, e + o, tol_s).sum()) for e, r in zip(est_s, ref_s, strict=True)))

    for _ in range(3):
        res = []
        for e, r in zip(est_s, ref_s, strict=True):
            _, dd = nearest(e + offset, r)  # for each shifted estimate: its nearest reference strike − it
            res.append(dd[np.abs(dd) <= tol_s])
        allres = np.concatenate(res) if res else np.zeros(0)
        if allres.size == 0:
            break
        offset += float(np.median(allres))
    far = np.abs((np.arange(n_bins) + 0.5) * resolution_s + lo - offset) >= min_separation_s
    runner = (
        lo + (int(np.argmax(np.where(far, window, -1.0))) + 0.5) * resolution_s if far.any() else math.nan
    )
    return Alignment(
        offset_s=float(offset),
        matched=matched(offset),
        runner_up_matched=matched(runner) if math.isfinite(runner) else 0,
    )


def agreement(est: np.ndarray, ref: np.ndarray) -> dict[str, float]:
    """Agreement of paired values (m): n, MAE, MAPE (%), bias (mean est − ref, m and % of ref), 95 % LoA.

    MAPE and the percentage bias are means of the per-pair ``(est − ref) / ref``; the limits of agreement
    are ``bias ± 1.96 sd`` (Bland & Altman, sample sd). NaN where there are too few pairs.
    """
    e = np.asarray(est, dtype=np.float64)
    r = np.asarray(ref, dtype=np.float64)
    ok = np.isfinite(e) & np.isfinite(r) & (r != 0)
    e, r = e[ok], r[ok]
    n = int(e.size)
    if n == 0:
        nan = math.nan
        return {"n": 0, "mae_m": nan, "mape_pct": nan, "bias_m": nan, "bias_pct": nan, "loa_low_m": nan,
                "loa_high_m": nan, "ref_mean_m": nan}  # fmt: skip
    err = e - r
    sd = float(err.std(ddof=1)) if n >= 2 else math.nan
    bias = float(err.mean())
    return {
        "n": n,
        "mae_m": float(np.abs(err).mean()),
        "mape_pct": float(100.0 * np.mean(np.abs(err) / r)),
        "bias_m": bias,
        "bias_pct": float(100.0 * np.mean(err / r)),
        "loa_low_m": bias - 1.96 * sd,
        "loa_high_m": bias + 1.96 * sd,
        "ref_mean_m": float(r.mean()),
    }


def in_windows(t_s: np.ndarray, windows: Sequence[tuple[float, float]]) -> np.ndarray:
    """Whether each time lies in one of the (start, end) windows."""
    out = np.zeros(t_s.shape[0], dtype=bool)
    for a, b in windows:
        out |= (t_s >= a) & (t_s <= b)
    return out


def counted(step: StepLength) -> bool:
    """The analysis counts this step's length in its means (finite, no flag but informational ones)."""
    return math.isfinite(step.length_m) and not step.flags - INFORMATIONAL_FLAGS


def counted_stride(step: StepLength) -> bool:
    """The analysis counts the stride ending at this step (flags that only doubt the step split allowed)."""
    return not step.flags - INFORMATIONAL_FLAGS - SPLIT_FLAGS


def stride_of(steps: Sequence[StepLength], k: int) -> float:
    """The striking foot's stride ending at step ``k``: measured, else this step plus the previous one."""
    s = steps[k]
    if math.isfinite(s.stride_m):
        return s.stride_m
    if k > 0:
        p = steps[k - 1]
        if (
            p.side != s.side
            and p.bout == s.bout
            and counted_stride(p)
            and math.isfinite(s.length_m + p.length_m)
        ):
            return s.length_m + p.length_m
    return math.nan


def _nanmean(x: np.ndarray) -> float:
    return float(np.mean(x[np.isfinite(x)])) if np.isfinite(x).any() else math.nan


def _wrap_deg(x: np.ndarray) -> np.ndarray:
    return np.asarray((x + 180.0) % 360.0 - 180.0)


def clock_reported(analysis: SessionAnalysis) -> str:
    """What the analysis says of the shank clocks: ``"yes"`` they disagree (its clock check, or the importer's
    :data:`CLOCKS_NOT_SYNCHRONISED` warning, or the analysis' own sentence for such a recording, which replaces
    it), ``"possible"`` (a check that only suspects it, or another
    warning naming the clocks), ``"no"``."""
    check = getattr(analysis, "clock_check", None)
    if (check is not None and getattr(check, "disagree", None)) or any(
        CLOCKS_NOT_SYNCHRONISED in w or "recorded without a common clock" in w for w in analysis.warnings
    ):
        return "yes"
    if (check is not None and getattr(check, "suspicious", False)) or any(
        "clock" in w.lower() for w in analysis.warnings
    ):
        return "possible"
    return "no"


def score_analysis(case: ReferenceCase, analysis: SessionAnalysis) -> dict[str, Any]:
    """Score one analysis of ``case`` against its reference (the figures of the module docstring)."""
    first = next(iter(s for loc, s in case.recording.sensors.items() if loc in analysis.segments))
    t0 = float(first.time_s[0])  # the analysis' time 0 on the recording's clock
    refs: Mapping[str, SideReference] = {"left": case.left, "right": case.right}
    keep = {sd: ~in_windows(np.asarray(refs[sd].heel_strikes_s, np.float64), case.exclude_s) for sd in SIDES}
    est_hs = {sd: np.asarray(analysis.heel_strikes_s[sd], np.float64) + t0 for sd in SIDES}
    ref_hs = {sd: np.asarray(refs[sd].heel_strikes_s, np.float64)[keep[sd]] for sd in SIDES}
    if case.clock == "shared":
        a = align_offset([est_hs[sd] for sd in SIDES], [ref_hs[sd] for sd in SIDES])
        alignments = {sd: a for sd in SIDES}
    else:
        alignments = {sd: align_offset([est_hs[sd]], [ref_hs[sd]]) for sd in SIDES}
    offsets = {sd: alignments[sd].offset_s if math.isfinite(alignments[sd].offset_s) else 0.0 for sd in SIDES}
    out: dict[str, Any] = {
        "clock": case.clock,
        "offset_s": {sd: alignments[sd].offset_s for sd in SIDES},
        "offset_matched": {sd: alignments[sd].matched for sd in SIDES},
        "offset_runner_up_matched": {sd: alignments[sd].runner_up_matched for sd in SIDES},
        "heel_strikes": {},
        "steps": {},
        "strides": {},
    }
    step_pairs: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    stride_pairs: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    n_flagged = {}
    for sd in SIDES:
        ref = refs[sd]
        r_t = ref_hs[sd]
        hs: dict[str, Any] = {"n_reference": int(r_t.size), "n_detected": int(est_hs[sd].size)}
        for label, o in (("aligned", offsets[sd]), ("raw", 0.0)):
            if label == "raw" and case.clock != "shared":
                continue
            _, dd = nearest(r_t, est_hs[sd] + o)
            within = np.abs(dd) <= HS_TOLERANCE_S
            near = np.abs(dd) <= STEP_MATCH_S
            hs[label] = {
                "recall_pct": float(100.0 * within.mean()) if r_t.size else math.nan,
                "median_offset_ms": float(1000.0 * np.median(dd[near])) if near.any() else math.nan,
            }
        out["heel_strikes"][sd] = hs
        steps = [s for s in analysis.steps if s.side == sd]
        all_idx = {id(s): k for k, s in enumerate(analysis.steps)}
        st_t = np.array([s.heel_strike_s for s in steps], np.float64) + t0 + offsets[sd]
        r_step = np.asarray(ref.step_lengths_m, np.float64)[keep[sd]]
        r_stride = np.asarray(ref.stride_lengths_m, np.float64)[keep[sd]]
        idx, dd = nearest(r_t, st_t)
        e_step, e_stride, rs, rr = [], [], [], []
        flagged = 0
        for j in range(r_t.size):
            if idx[j] < 0 or not abs(dd[j]) <= STEP_MATCH_S:
                continue
            s = steps[int(idx[j])]
            if counted(s):
                e_step.append(s.length_m)
                rs.append(r_step[j])
            if counted_stride(s):
                e_stride.append(stride_of(analysis.steps, all_idx[id(s)]))
                rr.append(r_stride[j])
            else:
                flagged += 1
        n_flagged[sd] = flagged
        step_pairs[sd] = (np.array(e_step), np.array(rs))
        stride_pairs[sd] = (np.array(e_stride), np.array(rr))
        out["steps"][sd] = agreement(*step_pairs[sd])
        out["strides"][sd] = agreement(*stride_pairs[sd])
        out["strides"][sd]["n_flagged"] = flagged
    both_e = np.concatenate([step_pairs[sd][0] for sd in SIDES])
    both_r = np.concatenate([step_pairs[sd][1] for sd in SIDES])
    out["steps"]["both"] = agreement(both_e, both_r)
    m = analysis.metrics.step_length_m
    out["split"] = {
        "analysis_left_m": m.left.mean,
        "analysis_right_m": m.right.mean,
        "reference_left_m": _nanmean(np.asarray(case.left.step_lengths_m, np.float64)[keep["left"]]),
        "reference_right_m": _nanmean(np.asarray(case.right.step_lengths_m, np.float64)[keep["right"]]),
        "known": bool(math.isfinite(m.left.mean) and math.isfinite(m.right.mean)),
    }
    out["clock_reported"] = clock_reported(analysis)
    out["tilt"] = {}
    for loc, (t_ref, th_ref) in case.tilt_deg.items():
        seg = analysis.segments.get(loc)  # type: ignore[call-overload,unused-ignore]
        if seg is None or seg.predicted:
            continue
        t_ref = np.asarray(t_ref, np.float64)
        t_an = t_ref - t0
        ok = (t_an >= analysis.time_s[0]) & (t_an <= analysis.time_s[-1]) & ~in_windows(t_ref, case.exclude_s)
        ok &= np.isfinite(np.asarray(th_ref, np.float64))
        if not ok.any():
            continue
        est = np.interp(t_an[ok], analysis.time_s, np.degrees(seg.tilt_rad))
        err = _wrap_deg(est - np.asarray(th_ref, np.float64)[ok])
        out["tilt"][loc] = {"rmse_deg": float(np.sqrt(np.mean(err**2))), "max_deg": float(np.abs(err).max())}
    out["_pairs"] = {"steps": step_pairs, "strides": stride_pairs}
    return out


# --------------------------------------------------------------------------------------------- running


def collect_cases(
    data_dir: Path, providers: Sequence[str] = PROVIDERS
) -> tuple[list[ReferenceCase], list[str]]:
    """Every provider's cases (a provider module that does not exist yet is noted, not an error)."""
    cases: list[ReferenceCase] = []
    notes: list[str] = []
    for name in providers:
        try:
            mod = importlib.import_module(name)
        except ModuleNotFoundError as e:
            if e.name != name:
                raise
            notes.append(f"provider {name}: not present")
            continue
        found: list[ReferenceCase] = mod.cases(data_dir)
        if not found:
            notes.append(f"provider {name}: no data under {data_dir}")
        cases.extend(found)
    return cases, notes


OPTIONS: dict[str, Any] = {}
"""``AnalysisConfig`` fields set for every analysis (``--set``; e.g. the opt-in ``thigh_axes``)."""


def config_for(configuration: str, method: str) -> AnalysisConfig:
    """The analysis configuration for a case's sensor configuration and a method: the app's defaults except
    ``pelvis_sensor``. "4", "3", "2" are the leg sensors alone: they force ``pelvis_sensor=False`` (a pelvis
    sensor in the recording is not used), although the app's and the CLI's default is True — so a case with a
    pelvis sensor is analysed by the app as its "4p"/"3p" row, not its "4"/"3" row. "4p", "3p" keep the
    default (True: the pelvis sensor's ψ, when its run-time check passes). ``--set`` options apply to every row
    and may override ``pelvis_sensor`` too."""
    options = {"pelvis_sensor": configuration.endswith("p"), **OPTIONS}
    return AnalysisConfig(sensors=int(configuration.rstrip("p")), method=method, **options)  # type: ignore[arg-type]


def _option(text: str) -> tuple[str, Any]:
    """``FIELD=VALUE`` → (field, bool or float)."""
    key, _, value = text.partition("=")
    if value.lower() in ("true", "false"):
        return key, value.lower() == "true"
    return key, float(value)


def run_case(case: ReferenceCase, methods: Sequence[str] = DEFAULT_METHODS) -> list[dict[str, Any]]:
    """Analyse and score ``case`` for each configuration it allows and each method."""
    rows = []
    for cfg in case.configurations:
        for method in methods:
            t = time.perf_counter()
            row: dict[str, Any] = {"case": case.name, "configuration": cfg, "method": method}
            try:
                analysis = analyze_recording(
                    case.recording, BodySize(height_m=case.height_m), config_for(cfg, method)
                )
            except Exception as e:  # a failing analysis is a result of the bench, not a crash of it
                row["error"] = f"{type(e).__name__}: {e}"
                rows.append(row)
                continue
            row.update(score_analysis(case, analysis))
            row["analysis_s"] = time.perf_counter() - t
            rows.append(row)
    return rows


def _pct(x: float) -> str:
    return f"{'—':>5}" if not math.isfinite(x) else f"{x:5.1f}"


def _cm(x: float) -> str:
    return f"{'—':>5}" if not math.isfinite(x) else f"{100 * x:+5.1f}"


def print_case(case: ReferenceCase, rows: list[dict[str, Any]]) -> None:
    """One table per recording."""
    print(f"\n## {case.name}  ({case.source}; clock: {case.clock}; height {case.height_m:.3f} m)")
    for w in case.recording.warnings:
        print(f"   import: {w[:150]}")
    print(
        "cfg method | offset L / R s     | HS ±40 ms L / R % (median ms)   | stride MAPE L / R %, bias L / R % | "
        "step MAE cm (%), bias cm, LoA cm      | split L / R m (ref)        | clock"
    )
    for r in rows:
        head = f"{r['configuration']:>3} {r['method']:<6}"
        if "error" in r:
            print(f"{head} | analysis failed: {r['error'][:140]}")
            continue
        o = r["offset_s"]
        hs = r["heel_strikes"]
        st = r["strides"]
        sp = r["steps"]["both"]
        spl = r["split"]
        hs_txt = " / ".join(
            f"{_pct(hs[sd]['aligned']['recall_pct'])} ({hs[sd]['aligned']['median_offset_ms']:+.0f})"
            for sd in SIDES
        )
        print(
            f"{head} | {o['left']:+8.3f} / {o['right']:+8.3f} | {hs_txt:<31} | "
            f"{_pct(st['left']['mape_pct'])} / {_pct(st['right']['mape_pct'])}, "
            f"{_pct(st['left']['bias_pct'])} / {_pct(st['right']['bias_pct'])}  | "
            f"{100 * sp['mae_m']:4.1f} ({_pct(sp['mape_pct'])}), {_cm(sp['bias_m'])}, "
            f"[{_cm(sp['loa_low_m'])}, {_cm(sp['loa_high_m'])}] | "
            f"{spl['analysis_left_m']:.2f} / {spl['analysis_right_m']:.2f} "
            f"({spl['reference_left_m']:.2f} / {spl['reference_right_m']:.2f}) | "
            f"{r['clock_reported']}"
        )
        if case.clock == "shared":
            raw = " / ".join(
                f"{_pct(hs[sd]['raw']['recall_pct'])} ({hs[sd]['raw']['median_offset_ms']:+.0f})"
                for sd in SIDES
            )
            print(f"{'':10} | raw clock (no offset): HS ±40 ms L / R % (median ms) {raw}")
        for loc, tl in r["tilt"].items():
            print(f"{'':10} | tilt {loc}: RMSE {tl['rmse_deg']:.2f}°, max {tl['max_deg']:.1f}°")
        print(
            f"{'':10} | n: reference strikes L/R {hs['left']['n_reference']}/{hs['right']['n_reference']}, "
            f"strides scored {st['left']['n']}/{st['right']['n']} (flagged {st['left']['n_flagged']}/"
            f"{st['right']['n_flagged']}); offset matches {r['offset_matched']['left']}/"
            f"{r['offset_matched']['right']} (runner-up {r['offset_runner_up_matched']['left']}/"
            f"{r['offset_runner_up_matched']['right']}); {r['analysis_s']:.1f} s"
        )


def plot_case(case: ReferenceCase, rows: list[dict[str, Any]], out_dir: Path) -> Path | None:
    """Bland–Altman plot of the case: strides per side (separate clocks) or steps (shared clock)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    good = [r for r in rows if "error" not in r]
    if not good:
        return None
    what = "strides" if case.clock == "per_side" else "steps"
    fig, axes = plt.subplots(1, len(good), figsize=(4.2 * len(good), 3.8), squeeze=False, sharey=True)
    for ax, r in zip(axes[0], good, strict=True):
        for sd, colour in (("left", "tab:blue"), ("right", "tab:red")):
            e, ref = r["_pairs"][what][sd]
            ok = np.isfinite(e) & np.isfinite(ref)
            ax.scatter((e[ok] + ref[ok]) / 2, 100 * (e[ok] - ref[ok]), s=8, c=colour, alpha=0.6, label=sd)
        e = np.concatenate([r["_pairs"][what][sd][0] for sd in SIDES])
        ref = np.concatenate([r["_pairs"][what][sd][1] for sd in SIDES])
        a = agreement(e, ref)
        if a["n"]:
            for y, style in ((a["bias_m"], "-"), (a["loa_low_m"], "--"), (a["loa_high_m"], "--")):
                ax.axhline(100 * y, color="k", linestyle=style, linewidth=0.8)
        ax.set_title(f"{r['configuration']} sensors, {r['method']}: bias {_cm(a['bias_m'])} cm", fontsize=9)
        ax.set_xlabel(f"mean of IMU and reference {what[:-1]} length, m")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel(f"IMU − reference {what[:-1]} length, cm")
    axes[0][0].legend(fontsize=8)
    fig.suptitle(f"{case.name} — Bland–Altman ({what}; dashed: 95 % limits of agreement)", fontsize=10)
    fig.tight_layout()
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / f"real_{case.name}_bland_altman.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _jsonable(x: Any) -> Any:
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items() if k != "_pairs"}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.float64) and not math.isfinite(x):
        return None
    if isinstance(x, np.generic):
        return _jsonable(x.item())
    return x


def print_summary(rows: list[dict[str, Any]]) -> None:
    """One line per case × configuration × method with the figures the targets are about."""
    print("\n## Summary")
    print(
        "HS: heel strikes within ±40 ms after the case's alignment (raw: on the recording's own clock, shared-clock "
        "cases only, where a common detector latency is not absorbed by the offset); strides per foot; steps both "
        "sides; tilt: the worst segment's RMSE / max"
    )
    print(
        f"{'case':<25} {'cfg':>3} {'method':<6} | {'offset L/R s':<15} | {'HS L/R %':<11} | {'HS raw L/R %':<12} | "
        f"{'stride MAPE L/R %':<17} | {'stride bias L/R %':<17} | {'step MAE % bias %':<17} | {'tilt °':<11} | "
        "split known | clock reported"
    )
    for r in rows:
        head = f"{r['case']:<25} {r['configuration']:>3} {r['method']:<6}"
        if "error" in r:
            print(f"{head} | failed: {r['error'][:100]}")
            continue
        st, hs, o = r["strides"], r["heel_strikes"], r["offset_s"]
        raw = (
            f"{_pct(hs['left']['raw']['recall_pct'])}/{_pct(hs['right']['raw']['recall_pct'])}"
            if "raw" in hs["left"]
            else "—"
        )
        tilt = max(r["tilt"].values(), key=lambda x: x["rmse_deg"], default=None)
        tilt_txt = "—" if tilt is None else f"{tilt['rmse_deg']:.1f} / {tilt['max_deg']:.0f}"
        sp = r["steps"]["both"]
        print(
            f"{head} | {o['left']:+7.3f}/{o['right']:+7.3f} | "
            f"{_pct(hs['left']['aligned']['recall_pct'])}/{_pct(hs['right']['aligned']['recall_pct'])} | {raw:<12} | "
            f"{_pct(st['left']['mape_pct'])} / {_pct(st['right']['mape_pct'])}     | "
            f"{_pct(st['left']['bias_pct'])} / {_pct(st['right']['bias_pct'])}     | "
            f"{_pct(sp['mape_pct'])} / {_pct(sp['bias_pct'])}     | {tilt_txt:<11} | "
            f"{'yes' if r['split']['known'] else 'no':<11} | {r['clock_reported']}"
        )


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--data", type=Path, default=DEFAULT_DATA, help="the shared data folder (../shared/data)")
    p.add_argument("--out", type=Path, default=DEFAULT_OUT, help="folder for the Bland–Altman PNGs")
    p.add_argument("--json", type=Path, help="write every figure as JSON here")
    p.add_argument("--cases", nargs="*", help="only cases whose name contains one of these")
    p.add_argument("--methods", nargs="*", default=list(DEFAULT_METHODS))
    p.add_argument("--no-plots", action="store_true")
    p.add_argument(
        "--set", nargs="*", default=[], metavar="FIELD=VALUE",
        help="AnalysisConfig fields for every analysis, e.g. thigh_axes=true (bool or number)",
    )  # fmt: skip
    args = p.parse_args(argv)
    OPTIONS.update(dict(map(_option, args.set)))
    cases, notes = collect_cases(args.data.resolve())
    for n in notes:
        print(f"note: {n}")
    if args.cases:
        cases = [c for c in cases if any(k in c.name for k in args.cases)]
    if not cases:
        print("no reference cases found")
        return 0
    all_rows: list[dict[str, Any]] = []
    for case in cases:
        rows = run_case(case, args.methods)
        print_case(case, rows)
        if not args.no_plots:
            path = plot_case(case, rows, args.out)
            if path is not None:
                print(f"   plot: {path}")
        all_rows.extend(rows)
    print_summary(all_rows)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(_jsonable(all_rows), indent=1))
        print(f"\nJSON: {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
