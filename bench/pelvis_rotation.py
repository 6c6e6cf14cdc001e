"""The pelvis' rotation about the vertical in the 4- and 3-sensor step geometry: what the sensors see of it.

    .venv/bin/python bench/pelvis_rotation.py          # needs ../shared/data/neura-vicon (skips without it)
    .venv/bin/python bench/pelvis_rotation.py --real   # real thigh IMUs: HuGaDB, pd-fog-apdm (lumbar reference)

The leg geometry (paper eq. 33) puts both hip joints at one sagittal position; a pelvis turned by χ about the
vertical (from the walking direction, counter-clockwise from above) puts the right hip ``w sin χ`` ahead of the
left (``w``: the hip joints' distance). For each Vicon-driven draw of ``bench/cases_neura_vicon.py`` this prints,
per scored step (straight walking, the analysis' counted steps):

- the markers' truth: the leading hip's lead at the strike (HJC difference along the walking direction) and the
  pelvis' χ (ASIS/PSIS heading minus the walking direction);
- χ̂ from the thigh sensors as the analysis computes it (:func:`gaitcore.steplength.pelvis_yaw_rad`: the mean
  of their yaw rates integrated, minus its centred one-stride moving average); each thigh alone (what the
  3-sensor configuration has); the shanks' for comparison;
- the step error of the analysis *without* the correction (``AnalysisConfig(pelvis_rotation=False)``) against
  the truth, and its correlation with the markers' hip lead and with each ``w sin χ̂``;
- the step MAE / bias with each lead added: ``w`` the markers' hip joint centres' distance, and for the
  thighs' mean also ``w`` as the analysis takes it from height (``SegmentLengths.hip_width_m``) — the
  analysis' own figure up to its fusion and flags.

With 4 sensors it also prints the ablation "true standing tilts": each segment's estimated tilt shifted by its
mean difference from the markers' tilt over the standing start (the estimators take every segment's standing
tilt as 0; bench-only, the product has no such truth), the geometry recomputed without and with χ̂ — what the
pelvis' part leaves once the tilt offsets are out of the way.

``--real``: the analysis' own correction (``AnalysisConfig(pelvis_rotation=True)`` against ``False``) on the
real 4-sensor walks, no step truth: HuGaDB (the lead per side at the counted steps) and pd-fog-apdm, whose lumbar
IMU's yaw about its mean gravity stands in for the pelvis' χ (correlation with the thighs' χ̂ over walking and
at the strikes, the mean lead ``± sin χ`` at the strikes in % of ``w``).

Caveat printed with the figures: the synthesiser turns every segment frame about its own axis with the pelvis
(``MocapImuConfig.lateral_axis="pelvis"``): its thighs have no hip rotation of their own, so their yaw *is* the
pelvis'. ``--lateral-axis wand`` takes the thigh/tibia wands' axial rotation instead (real hip and knee
rotation, with the wands' soft-tissue wobble).
"""

from __future__ import annotations

import argparse
import dataclasses
import glob
import gzip
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from cases_neura_vicon import DRAWS, FILE, MARKER_RATE_HZ, case_of, read_markers
from gaitcore.anthropometry import segment_lengths_from_height
from gaitcore.events import yaw_rate_radps
from gaitcore.metrics import GEOMETRY_EXCLUDED_FLAGS
from gaitcore.pipeline import AnalysisConfig
from gaitcore.simulate.mocap import MocapImuConfig, _checked_markers, _Markers, _Walk, synthesize_imus
from gaitcore.steplength import FootModel, geometry_step_lengths, typical_stride_s
from gaitcore.steplength import pelvis_yaw_rad as product_pelvis_yaw_rad
from gaitlab.analyses.runner import BodySize, analyze_recording
from gaitlab.importers import load_recording
from real import config_for, counted, in_windows

DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data"


def _counted(steps: object) -> list:  # type: ignore[type-arg]
    return [st for st in steps if not set(st.flags) & GEOMETRY_EXCLUDED_FLAGS and math.isfinite(st.length_m)]  # type: ignore[attr-defined]


def _lumbar(path: str) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """pd-fog-apdm: time, lumbar specific force and rate (n, 3) — None without thighs or a lumbar sensor."""
    with gzip.open(path, "rt") as fh:
        header = fh.readline().strip().split(",")
    cols = ["time"] + [f"imu_lumbar_{q}{c}" for q in "ag" for c in "xyz"]
    if "imu_thigh_l_gx" not in header or any(c not in header for c in cols):
        return None
    data = np.genfromtxt(path, delimiter=",", skip_header=1, usecols=[header.index(c) for c in cols])
    return data[:, 0], data[:, 1:4], data[:, 4:7]


def real_walks() -> None:
    """The correction on real thigh IMUs (module docstring, ``--real``)."""
    for f in sorted(glob.glob(str(DATA / "hugadb" / "HuGaDB_v1_walking_*.txt"))):
        rec = load_recording(Path(f))
        if not {"left_thigh", "right_thigh"} <= set(rec.sensors):
            continue
        try:
            out = {
                on: analyze_recording(
                    rec, BodySize(height_m=1.70), AnalysisConfig(sensors=4, pelvis_rotation=on)
                )
                for on in (True, False)
            }
        except Exception as e:  # a walk the analysis refuses is reported, not a crash
            print(f"{Path(f).name}: {type(e).__name__}: {e}"[:120])
            continue
        lead = {"left": [], "right": []}
        for a, b in zip(out[True].steps, out[False].steps, strict=True):
            if a in _counted([a]):
                lead[a.side].append(a.length_m - b.length_m)
        cells = [
            f"{sd} {100 * np.mean(v):+.1f} cm (SD {100 * np.std(v):.1f}, n {len(v)})" if v else f"{sd} —"
            for sd, v in lead.items()
        ]
        print(f"{Path(f).name:<36} hip lead from the thighs at the counted steps: " + ", ".join(cells))
    for f in sorted(glob.glob(str(DATA / "pd-fog-apdm" / "*.csv.gz"))):
        lumbar = _lumbar(f)
        if lumbar is None:
            continue
        t, acc, gyr = lumbar
        rec = load_recording(Path(f))
        try:
            an = analyze_recording(rec, BodySize(height_m=1.70), AnalysisConfig(sensors=4))
        except Exception as e:
            print(f"{Path(f).name}: {type(e).__name__}: {e}"[:120])
            continue
        t0 = float(next(iter(rec.sensors.values())).time_s[0])
        up = acc.mean(axis=0) / np.linalg.norm(acc.mean(axis=0))
        fs = an.sample_rate_hz
        stride_s = typical_stride_s({s: ev.heel_strike_idx for s, ev in an.shank_events.items()}, fs)
        chi_lumbar = product_pelvis_yaw_rad([np.interp(an.time_s + t0, t, gyr @ up)], fs, stride_s)
        yaw = {
            loc: yaw_rate_radps(seg.signals.gyr_radps, seg.estimate.phi_rad)
            for loc, seg in an.segments.items()
            if seg.signals is not None and seg.estimate is not None
        }
        chi = {
            "thighs": product_pelvis_yaw_rad([yaw["left_thigh"], yaw["right_thigh"]], fs, stride_s),
            "L": product_pelvis_yaw_rad([yaw["left_thigh"]], fs, stride_s),
            "R": product_pelvis_yaw_rad([yaw["right_thigh"]], fs, stride_s),
        }
        walking = ~an.turning
        steps = _counted(an.steps)
        k = np.array([st.heel_strike_idx for st in steps], dtype=np.int64)
        sign = np.array([1.0 if st.side == "right" else -1.0 for st in steps])
        walk_corr = " ".join(
            f"{name} {np.corrcoef(p[walking], chi_lumbar[walking])[0, 1]:+.2f}" for name, p in chi.items()
        )
        line = (
            f"{Path(f).name:<44} χ SD lumbar {np.degrees(chi_lumbar[walking].std()):.1f}°, thighs "
            f"{np.degrees(chi['thighs'][walking].std()):.1f}° | corr with the lumbar's, walking: {walk_corr}"
        )
        if k.size > 3:
            lead_l, lead_t = sign * np.sin(chi_lumbar[k]), sign * np.sin(chi["thighs"][k])
            line += (
                f" | strikes (n {k.size}): corr {np.corrcoef(lead_l, lead_t)[0, 1]:+.2f}, mean lead/w lumbar "
                f"{100 * lead_l.mean():+.1f} %, thighs {100 * lead_t.mean():+.1f} %"
            )
        print(line)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--lateral-axis", default="pelvis", choices=("pelvis", "wand"))
    ap.add_argument("--configuration", default="4")
    ap.add_argument("--real", action="store_true", help="the real thigh IMUs instead of the Vicon draws")
    args = ap.parse_args()
    if args.real:
        real_walks()
        return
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
        chi_hat = {loc: product_pelvis_yaw_rad([y], fs, stride_s) for loc, y in yaw.items()}
        thighs = [loc for loc in ("left_thigh", "right_thigh") if loc in chi_hat]
        chi_thighs = product_pelvis_yaw_rad([yaw[loc] for loc in thighs], fs, stride_s)
        chi_shanks = product_pelvis_yaw_rad([yaw["left_shank"], yaw["right_shank"]], fs, stride_s)
        ablation: dict[object, dict[int, float]] = {}
        if len(thighs) == 2:
            hs_idx = {s: ev.heel_strike_idx for s, ev in an.shank_events.items()}
            t0 = float(next(iter(case.recording.sensors.values())).time_s[0])
            first_to = min(
                float(np.min(r.toe_offs_s)) for r in (case.left, case.right) if r.toe_offs_s is not None
            )
            tilts, true_tilts = {}, {}
            for loc, seg in an.segments.items():
                t_ref, th_ref = case.tilt_deg[loc]
                true = np.interp(an.time_s + t0, t_ref, np.radians(th_ref))
                still = an.time_s + t0 < first_to - 0.5
                tilts[loc] = seg.tilt_rad + float(np.mean(true[still] - seg.tilt_rad[still]))
                true_tilts[loc] = true
            lengths = segment_lengths_from_height(case.height_m)
            seg_len = imus.segment_lengths_m
            marker_lengths = dataclasses.replace(
                lengths,
                left_shank_m=seg_len["left_shank"],
                right_shank_m=seg_len["right_shank"],
                left_thigh_m=seg_len["left_thigh"],
                right_thigh_m=seg_len["right_thigh"],
            )
            for on in (False, True):
                chi_on = chi_thighs if on else None
                table = geometry_step_lengths(
                    tilts, hs_idx, fs, lengths, foot=FootModel(), pelvis_yaw_rad=chi_on
                )
                ablation[on] = {s.heel_strike_idx: s.length_m for s in table}
                # the markers' tilts and segment lengths throughout: the geometry's model error alone
                table = geometry_step_lengths(
                    true_tilts, hs_idx, fs, marker_lengths, foot=FootModel(), pelvis_yaw_rad=chi_on
                )
                ablation[("true", on)] = {s.heel_strike_idx: s.length_m for s in table}
                ablation[("true_ankle", on)] = {s.heel_strike_idx: s.ankle_length_m for s in table}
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
            chi_true = float(
                np.interp(r_t[j], imus.time_s, imus.truth.pelvis_heading_rad - imus.truth.walking_heading_rad)
            )
            sgn = 1.0 if st.side == "right" else -1.0  # the right hip leads by w sin χ
            k = st.heel_strike_idx
            rows.append(
                dict(
                    side=st.side,
                    t=st.heel_strike_s,
                    err=st.length_m - true_step,
                    true=true_step,
                    est=st.length_m,
                    hip_lead=hip_lead,
                    lead_chi_true=sgn * hip_w * math.sin(chi_true),
                    lead_thighs=sgn * hip_w * math.sin(chi_thighs[k]),
                    lead_thighs_product_w=sgn * w_product * math.sin(chi_thighs[k]),
                    lead_shanks=sgn * hip_w * math.sin(chi_shanks[k]),
                    **{f"lead_{loc}": sgn * hip_w * math.sin(chi_hat[loc][k]) for loc in thighs},
                    err_tilt0=ablation[False][k] - true_step if ablation else math.nan,
                    err_tilt0_chi=ablation[True][k] - true_step if ablation else math.nan,
                    err_true=ablation[("true", False)][k] - true_step if ablation else math.nan,
                    err_true_chi=ablation[("true", True)][k] - true_step if ablation else math.nan,
                    # the foot model's heel correction (heel-to-heel − ankle-to-ankle) and the truth's (prints − AJCs)
                    heel_model=(
                        ablation[("true", False)][k] - ablation[("true_ankle", False)][k]
                        if ablation
                        else math.nan
                    ),
                    heel_truth=true_step
                    - float(np.dot(mk.at(lead + "AJC", t)[0] - mk.at(trail + "AJC", t)[0], f)),
                    # the geometry's ankle-to-ankle (markers' tilts and lengths, no χ) against the AJC markers'
                    err_ankle=(
                        ablation[("true_ankle", False)][k]
                        - float(np.dot(mk.at(lead + "AJC", t)[0] - mk.at(trail + "AJC", t)[0], f))
                        if ablation
                        else math.nan
                    ),
                    chi_true_deg=math.degrees(chi_true),
                    chi_thighs_deg=math.degrees(chi_thighs[k]),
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
        print(" side    t s   err cm  hip lead cm  w·sinχ cm (true χ)  w·sinχ̂ thighs  shanks   χ deg  χ̂ deg")
        for r in rows:
            print(
                f" {r['side']:<5} {r['t']:6.2f} {100 * r['err']:+7.1f} {100 * r['hip_lead']:+10.1f} "
                f"{100 * r['lead_chi_true']:+14.1f} {100 * r['lead_thighs']:+14.1f} {100 * r['lead_shanks']:+8.1f} "
                f"{r['chi_true_deg']:+7.1f} {r['chi_thighs_deg']:+6.1f}"
            )
        print(f" w: markers {100 * hip_w:.1f} cm, from height (the analysis) {100 * w_product:.1f} cm")
        keys = (
            "lead_chi_true",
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
        if ablation:
            e0 = np.array([r["err_tilt0"] for r in rows])
            e1 = np.array([r["err_tilt0_chi"] for r in rows])
            print(
                f" {'true standing tilts':<21} without χ̂: MAE {100 * np.mean(np.abs(e0) / tr):.1f} % bias {100 * np.mean(e0 / tr):+.1f} %"
                f" | with χ̂ (the analysis' w): MAE {100 * np.mean(np.abs(e1) / tr):.1f} % bias {100 * np.mean(e1 / tr):+.1f} %"
                f" | with the markers' hip lead: MAE {100 * np.mean(np.abs(e0 + hl) / tr):.1f} % bias {100 * np.mean((e0 + hl) / tr):+.1f} %"
            )
            e0 = np.array([r["err_true"] for r in rows])
            e1 = np.array([r["err_true_chi"] for r in rows])
            ea = np.array([r["err_ankle"] for r in rows])
            hm = np.array([r["heel_model"] for r in rows])
            ht = np.array([r["heel_truth"] for r in rows])
            print(
                f" {'heel correction':<21} the foot model's (markers' tilts): mean {100 * hm.mean():+.1f} cm;"
                f" the truth's (prints − AJCs along the walk at the strike): mean {100 * ht.mean():+.1f} cm"
            )
            print(
                f" {'markers tilts+lengths':<21} ankle-to-ankle − the AJC markers' (no χ̂): mean {100 * ea.mean():+.1f} cm,"
                f" corr with the hip lead {corr(ea, hl):+.2f}, + the hip lead: mean {100 * (ea + hl).mean():+.1f} cm"
                f" sd {100 * (ea + hl).std():.1f} cm; heel-to-heel error corr with the hip lead {corr(e0, hl):+.2f}"
            )
            print(
                f" {'markers tilts+lengths':<21} without χ̂: MAE {100 * np.mean(np.abs(e0) / tr):.1f} % bias {100 * np.mean(e0 / tr):+.1f} %"
                f" | with χ̂ (the analysis' w): MAE {100 * np.mean(np.abs(e1) / tr):.1f} % bias {100 * np.mean(e1 / tr):+.1f} %"
                f" | with the markers' hip lead: MAE {100 * np.mean(np.abs(e0 + hl) / tr):.1f} % bias {100 * np.mean((e0 + hl) / tr):+.1f} %"
            )


if __name__ == "__main__":
    main()
