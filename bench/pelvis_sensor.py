"""χ from a pelvis-worn sensor (``AnalysisConfig.pelvis_sensor``): the lead it gives and how far the steps move.

    .venv/bin/python bench/pelvis_sensor.py            # needs ../shared/data (each part skips without its data)

- **Vicon-driven draws** (``bench/cases_neura_vicon.py``, the synthesised sacrum sensor): per draw, the leading
  hip's lead ``± w sin χ̂`` at the counted strikes (``w`` the markers' HJC distance) against (a) the markers'
  HJC line turned through the analysis' own walking direction (:func:`gaitcore.steplength.pelvis_yaw_rad` of
  its rate: the sensor chain alone) and (b) the truth's lead (HJCs along its low-passed ASIS/PSIS heading);
  χ̂'s RMS error against the HJC line's for a few cut-offs of the vertical's low-pass (:data:`CUTOFFS_HZ`).
- **Vicon-driven draws, two sacrum frames** (:func:`vicon_frames`): the 4p / 3p rows of ``bench/real.py``
  (step MAPE and bias, strides per foot against the markers' truth) with the sacrum sensor rigid in
  Plug-in-Gait's pelvis frame (the default synthesis: the best case) and following the PSIS → ASIS midline
  (``MocapImuConfig.pelvis_frame="psis_midline"``: it turns 1.24× as much with the PSIS markers' skin
  motion; a pessimistic bound for a skin-mounted sensor).
- **pd-fog-apdm** (real APDM sensors, Parkinson's, no step reference): the 11-sensor trials with thighs and a
  lumbar sensor, 4 and 3 sensors with and without the lumbar: χ's amplitude over walking, the lead at the
  counted strikes per side (the step's change, which is the lead with the analysis' ``w``), and how far the
  mean step moves.
- **TRIPOD** (Physilog, treadmill, sacrum sensor ``SA``; shanks only, so no geometry): whether the recording
  says the sensors share a clock, and χ's amplitude from the sacrum alone (its strikes are on another clock).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from cases_neura_vicon import DRAWS, FILE, MARKER_RATE_HZ, case_of, read_markers
from gaitcore.metrics import GEOMETRY_EXCLUDED_FLAGS
from gaitcore.pipeline import AnalysisConfig, SessionAnalysis
from gaitcore.simulate.mocap import MocapImuConfig, synthesize_imus
from gaitcore.steplength import (
    PelvisSensorConfig,
    pelvis_sensor_yaw_rate_radps,
    pelvis_yaw_rad,
    typical_stride_s,
)
from gaitlab.analyses.runner import BodySize, analyze_recording
from gaitlab.importers import load_recording

DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data"
CUTOFFS_HZ = (0.15, 0.3, 0.6, 1.0)
"""The vertical's low-pass cut-offs swept on the Vicon draws (the analysis' is 0.3 Hz, chosen a priori)."""


def _counted(an: SessionAnalysis) -> list:  # type: ignore[type-arg]
    return [
        st for st in an.steps if not set(st.flags) & GEOMETRY_EXCLUDED_FLAGS and math.isfinite(st.length_m)
    ]


def _amplitude_deg(chi: np.ndarray, walking: np.ndarray) -> tuple[float, float]:
    """(half the 5–95 % range, SD) of χ over ``walking``, deg."""
    p = chi[walking]
    return 0.5 * math.degrees(float(np.subtract(*np.percentile(p, [95, 5])))), math.degrees(float(p.std()))


def vicon() -> None:
    path = DATA / FILE
    if not path.is_file():
        print(f"vicon: skipped, {path} not found")
        return
    markers = read_markers(path)
    t_mk = np.arange(markers["LHJC"].shape[0]) / MARKER_RATE_HZ
    d = (markers["RHJC"] - markers["LHJC"]) / 1000.0
    w = float(np.median(np.linalg.norm(d, axis=1)))
    hjc_heading = np.unwrap(np.arctan2(d[:, 1], d[:, 0]))
    print(f"## Vicon-driven draws (sacrum sensor), w = {100 * w:.1f} cm (markers' HJCs)")
    for seed, rate in DRAWS:
        imus = synthesize_imus(
            markers, MARKER_RATE_HZ, "mm", MocapImuConfig(seed=seed, sample_rate_hz=rate, pelvis_sensor=True)
        )
        case = case_of(imus, f"seed{seed}-{rate:g}hz")
        an = analyze_recording(case.recording, BodySize(height_m=case.height_m), AnalysisConfig(sensors=4))
        assert an.pelvis_yaw_rad is not None
        fs = an.sample_rate_hz
        stride_s = typical_stride_s({s: ev.heel_strike_idx for s, ev in an.shank_events.items()}, fs)
        heading = np.interp(imus.time_s, t_mk, hjc_heading)
        chi_m = pelvis_yaw_rad([np.gradient(heading, 1.0 / fs)], fs, stride_s)
        rows = []
        for st in _counted(an):
            t_ref = imus.truth.heel_strikes_s[st.side]
            j = int(np.argmin(np.abs(t_ref - st.heel_strike_s)))
            if abs(t_ref[j] - st.heel_strike_s) > 0.1:
                continue
            sign = 1.0 if st.side == "right" else -1.0
            k = st.heel_strike_idx
            rows.append(
                (
                    sign * w * math.sin(float(an.pelvis_yaw_rad[k])),
                    sign * w * math.sin(float(chi_m[k])),
                    float(imus.truth.hip_leads_m[st.side][j]),
                )
            )
        sacrum = imus.sensors["sacrum"]
        sweep = ", ".join(
            f"{fc:g} Hz {math.degrees(float(np.sqrt(np.mean((chi_fc - chi_m)[~an.turning] ** 2)))):.2f}°"
            for fc in CUTOFFS_HZ
            for chi_fc in [
                pelvis_yaw_rad(
                    [
                        pelvis_sensor_yaw_rate_radps(
                            sacrum.acc_mps2, sacrum.gyr_radps, fs, PelvisSensorConfig(fc)
                        )
                    ],
                    fs,
                    stride_s,
                )
            ]
        )
        e, m, r = (np.array(c) for c in zip(*rows, strict=True))
        amp, _sd = _amplitude_deg(an.pelvis_yaw_rad, ~an.turning)
        amp_m, _ = _amplitude_deg(chi_m, ~an.turning)
        print(
            f"{case.name:<14} n {e.size:2d} | χ̂ ±{amp:.1f}° (markers' HJC line ±{amp_m:.1f}°) | lead mean "
            f"{100 * e.mean():+.2f} cm; vs the HJC line's: mean {100 * m.mean():+.2f}, RMS diff "
            f"{100 * np.sqrt(np.mean((e - m) ** 2)):.2f} cm, r {np.corrcoef(e, m)[0, 1]:+.3f}; vs the truth's: "
            f"mean {100 * r.mean():+.2f}, RMS diff {100 * np.sqrt(np.mean((e - r) ** 2)):.2f} cm, "
            f"r {np.corrcoef(e, r)[0, 1]:+.2f} (HJC line vs truth r {np.corrcoef(m, r)[0, 1]:+.2f})"
        )
        print(f"{'':14} χ̂ RMS error against the HJC line's over walking, by the vertical's cut-off: {sweep}")


def vicon_frames() -> None:
    from dataclasses import replace

    from real import run_case

    path = DATA / FILE
    if not path.is_file():
        print(f"vicon frames: skipped, {path} not found")
        return
    markers = read_markers(path)
    print("\n## Vicon-driven draws: the sacrum rigid in Plug-in-Gait's frame vs following the PSIS midline")
    print("draw           cfg | step MAPE % (bias %): Plug-in-Gait → PSIS midline | strides L / R MAPE %")
    for seed, rate in DRAWS:
        rows = {}
        for frame in ("plug_in_gait", "psis_midline"):
            cfg = MocapImuConfig(seed=seed, sample_rate_hz=rate, pelvis_sensor=True, pelvis_frame=frame)  # type: ignore[arg-type]
            case = case_of(synthesize_imus(markers, MARKER_RATE_HZ, "mm", cfg), f"seed{seed}-{rate:g}hz")
            for r in run_case(replace(case, configurations=("4p", "3p")), ("best",)):
                rows[(frame, r["configuration"])] = r
        for c in ("4p", "3p"):
            a, b = rows[("plug_in_gait", c)], rows[("psis_midline", c)]
            if "error" in a or "error" in b:
                print(f"seed{seed}-{rate:g}hz {c}: failed {a.get('error') or b.get('error')}")
                continue
            sa, sb = a["steps"]["both"], b["steps"]["both"]
            ta, tb = a["strides"], b["strides"]
            print(
                f"seed{seed}-{rate:g}hz".ljust(14)
                + f" {c:>3} | {sa['mape_pct']:.1f} ({sa['bias_pct']:+.1f}) → {sb['mape_pct']:.1f} ({sb['bias_pct']:+.1f})"
                + f" | {ta['left']['mape_pct']:.1f} / {ta['right']['mape_pct']:.1f} → "
                + f"{tb['left']['mape_pct']:.1f} / {tb['right']['mape_pct']:.1f}"
            )


def pd_fog() -> None:
    files = sorted((DATA / "pd-fog-apdm").glob("*.csv.gz"))
    print("\n## pd-fog-apdm: 11-sensor trials with thighs and a lumbar sensor (height 1.70 m assumed)")
    for f in files:
        rec = load_recording(f)
        if not {"left_thigh", "right_thigh", "lumbar"} <= set(rec.sensors):
            continue
        print(f"{f.name} (shared clock: {rec.shared_clock})")
        for n in (4, 3):
            try:
                on = analyze_recording(rec, BodySize(height_m=1.70), AnalysisConfig(sensors=n))
                off = analyze_recording(
                    rec, BodySize(height_m=1.70), AnalysisConfig(sensors=n, pelvis_sensor=False)
                )
            except Exception as e:  # a walk the analysis refuses is reported, not a crash
                print(f"  {n} sensors: {type(e).__name__}: {e}"[:140])
                continue
            assert on.pelvis_yaw_source == "lumbar"
            assert on.pelvis_yaw_rad is not None
            amp, sd = _amplitude_deg(on.pelvis_yaw_rad, ~on.turning)
            counted_on = {(st.side, st.heel_strike_idx): st for st in _counted(on)}
            moved = {"left": [], "right": []}
            for st in _counted(off):
                key = (st.side, st.heel_strike_idx)
                if key in counted_on:
                    moved[st.side].append(counted_on[key].length_m - st.length_m)
            cells = [
                f"{sd_} {100 * np.mean(v):+.2f} cm (SD {100 * np.std(v):.2f}, n {len(v)})"
                if v
                else f"{sd_} —"
                for sd_, v in moved.items()
            ]
            allv = np.array(moved["left"] + moved["right"])
            mean_off = np.mean([st.length_m for st in _counted(off)]) if _counted(off) else math.nan
            print(
                f"  {n} sensors: χ ±{amp:.1f}° (SD {sd:.1f}°) | step change at the counted strikes "
                f"(= the lead{' × the geometry weight' if n == 3 else ''}): "
                + ", ".join(cells)
                + (
                    f" | mean step {mean_off:.3f} → {mean_off + allv.mean():.3f} m, max |change| "
                    f"{100 * np.max(np.abs(allv)):.1f} cm"
                    if allv.size
                    else ""
                )
            )


def tripod() -> None:
    imu = DATA / "tripod-treadmill" / "Sub_FZ" / "PWS" / "IMU"
    if not imu.is_dir():
        print(f"\ntripod: skipped, {imu} not found")
        return
    rec = load_recording([imu / "LS.csv.gz", imu / "RS.csv.gz", imu / "SA.csv.gz"])
    print(f"\n## TRIPOD Sub_FZ PWS: sensors {sorted(rec.sensors)}, shared clock: {rec.shared_clock}")
    an = analyze_recording(rec, BodySize(height_m=1.70), AnalysisConfig())
    print(f"  analysis: {an.sensors} sensors, χ source {an.pelvis_yaw_source}")
    sa = rec.sensors["sacrum"]
    fs = rec.sample_rate_hz
    yaw = pelvis_sensor_yaw_rate_radps(sa.acc_mps2, sa.gyr_radps, fs)
    stride_s = typical_stride_s({s: ev.heel_strike_idx for s, ev in an.shank_events.items()}, fs)
    chi = pelvis_yaw_rad([yaw], fs, stride_s)
    walking = np.zeros(chi.shape[0], dtype=bool)
    hs = np.sort(np.concatenate([ev.heel_strike_idx for ev in an.shank_events.values()]))
    walking[hs[0] : hs[-1]] = True
    amp, sd = _amplitude_deg(chi, walking)
    print(
        f"  sacrum alone: χ ±{amp:.1f}° (SD {sd:.1f}°) over the walking (stride {stride_s:.2f} s from the "
        "shanks' own clock); no lead at the strikes: the sacrum's clock is not the shanks'"
    )


if __name__ == "__main__":
    vicon()
    vicon_frames()
    pd_fog()
    tripod()
