"""The pelvis' rotation about the vertical in the 4- and 3-sensor step geometry: what the sensors see of it.

    .venv/bin/python bench/pelvis_rotation.py          # needs ../shared/data/neura-vicon (skips without it)

The leg geometry (paper eq. 33) puts both hip joints at one sagittal position; a pelvis turned by ψ about the
vertical (from the walking direction, counter-clockwise from above) puts the right hip ``w sin ψ`` ahead of the
left (``w``: the hip joints' distance). For each Vicon-driven draw of ``bench/cases_neura_vicon.py`` this prints,
per scored step (straight walking, the analysis' counted steps):

- the markers' truth: the leading hip's lead at the strike (HJC difference along the walking direction) and the
  pelvis' ψ (ASIS/PSIS heading minus the walking direction);
- ψ̂ from the thigh sensors as the analysis computes it (:func:`gaitcore.steplength.pelvis_yaw_rad`: the mean
  of their yaw rates integrated, minus its centred one-stride moving average); each thigh alone (what the
  3-sensor configuration has); the shanks' for comparison;
- the step error of the analysis *without* the correction (``AnalysisConfig(pelvis_rotation=False)``) against
  the truth, and its correlation with the markers' hip lead and with each ``w sin ψ̂``;
- the step MAE / bias with each lead added: ``w`` the markers' hip joint centres' distance, and for the
  thighs' mean also ``w`` as the analysis takes it from height (``SegmentLengths.hip_width_m``) — the
  analysis' own figure up to its fusion and flags.

Caveat printed with the figures: the synthesiser turns every segment frame about its own axis with the pelvis
(``MocapImuConfig.lateral_axis="pelvis"``): its thighs have no hip rotation of their own, so their yaw *is* the
pelvis'. ``--lateral-axis wand`` takes the thigh/tibia wands' axial rotation instead (real hip and knee
rotation, with the wands' soft-tissue wobble).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from cases_neura_vicon import DRAWS, FILE, MARKER_RATE_HZ, case_of, read_markers
from gaitcore.anthropometry import segment_lengths_from_height
from gaitcore.events import yaw_rate_radps
from gaitcore.simulate.mocap import MocapImuConfig, _checked_markers, _Markers, _Walk, synthesize_imus
from gaitcore.steplength import pelvis_yaw_rad as product_pelvis_yaw_rad
from gaitcore.steplength import typical_stride_s
from gaitlab.analyses.runner import BodySize, analyze_recording
from real import config_for, counted, in_windows

DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--lateral-axis", default="pelvis", choices=("pelvis", "wand"))
    ap.add_argument("--configuration", default="4")
    args = ap.parse_args()
    path = DATA / FILE
    if not path.is_file():
        print(f"skipped: {path} not found")
        return
    markers = read_markers(path)
    mcfg = MocapImuConfig()
    mk = _Markers(_checked_markers(markers, "mm"), MARKER_RATE_HZ, mcfg.smoothing_cutoff_hz)
    walk = _Walk(mk, MARKER_RATE_HZ, mcfg)
    hip_w = float(np.median(np.linalg.norm(mk.at("LHJC", mk.t_s) - mk.at("RHJC", mk.t_s), axis=1)))
    print(f"hip joint centres' distance (markers, median): {100 * hip_w:.1f} cm")
    all_rows = []
    for seed, rate in DRAWS:
        imus = synthesize_imus(
            markers,
            MARKER_RATE_HZ,
            "mm",
            MocapImuConfig(seed=seed, sample_rate_hz=rate, lateral_axis=args.lateral_axis),
        )
        case = case_of(imus, f"seed{seed}-{rate:g}hz")
        cfg = dataclasses.replace(config_for(args.configuration, "best"), pelvis_rotation=False)
        an = analyze_recording(case.recording, BodySize(height_m=case.height_m), cfg)
        w_product = segment_lengths_from_height(case.height_m).hip_width_m
        fs = an.sample_rate_hz
        stride_s = typical_stride_s({s: ev.heel_strike_idx for s, ev in an.shank_events.items()}, fs)
        yaw = {
            loc: yaw_rate_radps(seg.signals.gyr_radps, seg.estimate.phi_rad)
            for loc, seg in an.segments.items()
            if seg.signals is not None and seg.estimate is not None
        }
        psi_hat = {loc: product_pelvis_yaw_rad([y], fs, stride_s) for loc, y in yaw.items()}
        thighs = [loc for loc in ("left_thigh", "right_thigh") if loc in psi_hat]
        psi_thighs = product_pelvis_yaw_rad([yaw[loc] for loc in thighs], fs, stride_s)
        psi_shanks = product_pelvis_yaw_rad([yaw["left_shank"], yaw["right_shank"]], fs, stride_s)
        rows = []
        for st in an.steps:
            if not counted(st) or not math.isfinite(st.length_m):
                continue
            ref = case.left if st.side == "left" else case.right
            r_t = np.asarray(ref.heel_strikes_s)
            j = int(np.argmin(np.abs(r_t - st.heel_strike_s)))
            if abs(r_t[j] - st.heel_strike_s) > 0.2 or in_windows(r_t[j : j + 1], case.exclude_s)[0]:
                continue
            true_step = float(ref.step_lengths_m[j])
            if not math.isfinite(true_step):
                continue
            t = np.array([r_t[j]])
            f = walk.forward(t)[0]
            lead, trail = ("L", "R") if st.side == "left" else ("R", "L")
            hip_lead = float(np.dot(mk.at(lead + "HJC", t)[0] - mk.at(trail + "HJC", t)[0], f))
            psi_true = float(
                np.interp(r_t[j], imus.time_s, imus.truth.pelvis_heading_rad - imus.truth.walking_heading_rad)
            )
            sgn = 1.0 if st.side == "right" else -1.0  # the right hip leads by w sin ψ
            k = st.heel_strike_idx
            rows.append(
                dict(
                    side=st.side,
                    t=st.heel_strike_s,
                    err=st.length_m - true_step,
                    true=true_step,
                    est=st.length_m,
                    hip_lead=hip_lead,
                    lead_psi_true=sgn * hip_w * math.sin(psi_true),
                    lead_thighs=sgn * hip_w * math.sin(psi_thighs[k]),
                    lead_thighs_product_w=sgn * w_product * math.sin(psi_thighs[k]),
                    lead_shanks=sgn * hip_w * math.sin(psi_shanks[k]),
                    **{f"lead_{loc}": sgn * hip_w * math.sin(psi_hat[loc][k]) for loc in thighs},
                    psi_true_deg=math.degrees(psi_true),
                    psi_thighs_deg=math.degrees(psi_thighs[k]),
                )
            )
        all_rows.append((case.name, rows))
        e = np.array([r["err"] for r in rows])
        tr = np.array([r["true"] for r in rows])
        hl = np.array([r["hip_lead"] for r in rows])

        def corr(a: np.ndarray, b: np.ndarray) -> float:
            return float(np.corrcoef(a, b)[0, 1]) if a.size > 2 else math.nan

        print(
            f"\n## {case.name} ({args.configuration} sensors, lateral axis {args.lateral_axis}): {len(rows)} steps"
        )
        print(" side    t s   err cm  hip lead cm  w·sinψ cm (true ψ)  w·sinψ̂ thighs  shanks   ψ deg  ψ̂ deg")
        for r in rows:
            print(
                f" {r['side']:<5} {r['t']:6.2f} {100 * r['err']:+7.1f} {100 * r['hip_lead']:+10.1f} "
                f"{100 * r['lead_psi_true']:+14.1f} {100 * r['lead_thighs']:+14.1f} {100 * r['lead_shanks']:+8.1f} "
                f"{r['psi_true_deg']:+7.1f} {r['psi_thighs_deg']:+6.1f}"
            )
        print(f" w: markers {100 * hip_w:.1f} cm, from height (the analysis) {100 * w_product:.1f} cm")
        keys = (
            "lead_psi_true",
            "lead_thighs",
            "lead_thighs_product_w",
            "lead_shanks",
            *(f"lead_{loc}" for loc in thighs),
        )
        for key in keys:
            x = np.array([r[key] for r in rows])
            c = e + x
            print(
                f" {key:<21} corr(err, ·) {corr(e, x):+.2f}  corr(hip lead, ·) {corr(hl, x):+.2f}  mean {100 * x.mean():+.1f} cm"
                f" | step MAE {100 * np.mean(np.abs(c) / tr):.1f} % bias {100 * np.mean(c / tr):+.1f} %"
            )
        print(
            f" {'none':<21} corr(err, hip lead) {corr(e, hl):+.2f}  hip lead mean {100 * hl.mean():+.1f} cm"
            f" | step MAE {100 * np.mean(np.abs(e) / tr):.1f} % bias {100 * np.mean(e / tr):+.1f} %"
            f" | with the markers' hip lead: MAE {100 * np.mean(np.abs(e + hl) / tr):.1f} % bias {100 * np.mean((e + hl) / tr):+.1f} %"
        )


if __name__ == "__main__":
    main()
