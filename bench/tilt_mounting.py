"""Why the segment tilts on real walking are off by a constant: the mounting angle, and what stops walking from giving it.

    .venv/bin/python bench/tilt_mounting.py          # needs ../shared/data/neura-vicon (skips without it)

On the IMU sets synthesised from the Neura Vicon walk (``bench/cases_neura_vicon.py``) each segment's tilt
error is nearly a constant: the mounting angle ψ is taken from standing with θ = 0 for every segment. The
knee constraint (:mod:`gaitcore.knee`, ``gaitcore.pipeline._mounting_from_posture``) would replace it from
the standing posture; this prints, for the six draws of ``bench/real.py`` and one ideal draw (sensors on the
segment line, no mounting rotation, bias, noise or impact):

1. per leg, the knee fit's usable samples after each of its masks (moving, not standing, yaw rate), the fit
   and its plausibility as shipped, with ``KNEE_FIT_MIN_S`` = 1 s (and the standing knee flexion it would
   give), and with the yaw limit lifted;
2. per segment, the mounting error of ψ from standing with θ = 0, of ψ with the opt-in ``AnalysisConfig.thigh_axes`` (the analysis runs with it), of the knee-fit segment
   direction (knee → sensor, yaw limit lifted), the ``atan(anterior offset / distance)`` that direction assumes
   away, of a functional joint-to-joint direction (hip / ankle as the thigh's / shank's point of least inertial
   acceleration over walking / foot flat, with the knee from the fit; rejected), and for the thighs of the
   hip − knee line (:func:`gaitcore.knee.thigh_axes_rad`: the hip as the two thighs' common point, the
   knee from the knee fit with only the turns left out, gates not applied); the walking error's SD once the
   constant is removed (what a perfect ψ would leave);
3. how far the markers' joint centres are from rigid: the HJC–KJC and KJC–AJC distances while walking and
   the RMS of their second derivative (the synthesised thigh carries its knee at a fixed distance from the hip).

A diagnostic, not a target: it sets ``gaitcore.knee``'s module constants in-process to lift the limits.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
from scipy.signal import butter, sosfiltfilt

sys.path.insert(0, str(Path(__file__).resolve().parent))

import gaitcore.knee as knee
import real
from cases_neura_vicon import DRAWS, FILE, MARKER_RATE_HZ, case_of, read_markers
from gaitcore.conventions import G_MPS2, SIDES, location
from gaitcore.pipeline import SegmentResult, SessionAnalysis
from gaitcore.simulate.mocap import MocapImuConfig, MocapImus, synthesize_imus
from gaitcore.types import SegmentSignals, TiltEstimate
from gaitlab.analyses.runner import BodySize, analyze_recording

DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data"
IDEAL = {
    "offset_m": (0.0, 0.0), "impacts": False, "acc_bias_max_mps2": 0.0, "gyr_bias_max_radps": 0.0,
    "acc_noise_density_mps2_rthz": 0.0, "gyr_noise_density_radps_rthz": 0.0, "mounting_max_deg": 0.0,
    "mounting_min_offplane_deg": 0.0,
}  # fmt: skip
FOOT_FLAT = (0.12, 0.40)
"""Fractions of the stride after each heel strike taken as foot flat for the ankle's point fit."""


@contextmanager
def knee_constants(**values: float) -> Iterator[None]:
    """Set ``gaitcore.knee`` module constants (read at call time) for the duration of the block."""
    old = {k: getattr(knee, k) for k in values}
    for k, v in values.items():
        setattr(knee, k, v)
    try:
        yield
    finally:
        for k, v in old.items():
            setattr(knee, k, v)


def _circmean(x: np.ndarray) -> float:
    return math.atan2(float(np.mean(np.sin(x))), float(np.mean(np.cos(x))))


def _parts(res: SegmentResult) -> tuple[SegmentSignals, TiltEstimate]:
    """A measured segment's signals and estimate (both present for the 4-sensor analysis)."""
    if res.signals is None or res.estimate is None:
        raise ValueError(f"{res.location}: no signals or estimate")
    return res.signals, res.estimate


def sample_accounting(shank: SegmentResult, thigh: SegmentResult) -> tuple[float, float, float]:
    """Seconds of the knee fit's samples left after its masks: moving, not standing, yaw (as the fit)."""
    (s, es), (t, et) = _parts(shank), _parts(thigh)
    fs = s.sample_rate_hz
    use = (np.abs(knee._rate(s, es)) + np.abs(knee._rate(t, et))) > knee.KNEE_FIT_MIN_RATE_RADPS
    moving = use.sum() / fs
    for sig in (s, t):
        if sig.standing is not None:
            use &= ~np.asarray(sig.standing, dtype=bool)
    not_standing = use.sum() / fs
    for sig, est in ((s, es), (t, et)):
        use &= np.abs(knee._yaw_rate(sig, est.phi_rad)) < knee.KNEE_FIT_YAW_MAX_RADPS
    return moving, not_standing, use.sum() / fs


def standing_flexion_deg(fit: knee.KneeFit, shank: SegmentResult, thigh: SegmentResult) -> float:
    """The standing knee flexion the fit implies (:func:`gaitcore.knee.standing_posture` before its range check)."""
    (s, _), (t, _) = _parts(shank), _parts(thigh)
    standing = knee.standing_of_leg(s, t)
    if standing is None:
        return math.nan
    f_s = s.acc_mps2[standing, :2].mean(axis=0) - fit.bias_shank_mps2
    f_t = t.acc_mps2[standing, :2].mean(axis=0) - fit.bias_thigh_mps2
    th_s = math.atan2(float(f_s[0]), float(f_s[1])) - fit.shank_direction_rad
    th_t = math.atan2(float(f_t[0]), float(f_t[1])) - fit.thigh_direction_rad
    return math.degrees(math.remainder(th_t - th_s, 2 * math.pi))


def least_acceleration_point(res: SegmentResult, idx: np.ndarray) -> np.ndarray:
    """The point (sagittal sensor frame, relative to the sensor, m) whose inertial acceleration over ``idx`` is
    least, with the accelerometer bias: the knee fit's smoothed planar terms, ``g*R(φ)f − M₀b + M₂p = (0, G)``
    solved by Cauchy-weighted least squares for ``(p, b)``."""
    sig, est = _parts(res)
    g, g2 = knee.gaussian_kernels(knee.KNEE_FIT_SMOOTH_S, 1.0 / sig.sample_rate_hz)
    terms = np.empty((idx.size, 6))
    phi = np.ascontiguousarray(est.phi_rad, dtype=np.float64)
    acc = np.ascontiguousarray(sig.acc_mps2[:, :2], dtype=np.float64)
    knee._smoothed_terms_kernel(np.cos(phi), np.sin(phi), acc, idx.astype(np.int64), g, g2, terms)
    f, c0, s0, c2, s2 = terms[:, :2], terms[:, 2], terms[:, 3], terms[:, 4], terms[:, 5]
    jac = np.concatenate([np.stack([c2, -s2, -c0, s0], 1), np.stack([s2, c2, -s0, -c0], 1)])
    y = np.concatenate([-f[:, 0], G_MPS2 - f[:, 1]])
    w = np.ones(2 * idx.size)
    for _ in range(8):
        x = np.linalg.lstsq(jac * w[:, None], y * w, rcond=None)[0]
        r = y - jac @ x
        rn = np.hypot(r[: idx.size], r[idx.size :])
        wn = 1.0 / (1.0 + (rn / (2.0 * 1.4826 * float(np.median(rn)) + 1e-9)) ** 2)
        w = np.sqrt(np.concatenate([wn, wn]))
    return np.asarray(x[:2])


def _direction_deg(u: np.ndarray) -> float:
    """ψ of a proximally pointing segment vector in the sagittal sensor frame (:attr:`KneeFit.thigh_direction_rad`)."""
    return math.degrees(math.atan2(float(u[0]), float(u[1])))


def analyse_draw(imus: MocapImus, label: str) -> list[tuple[float, ...]]:
    """Print parts 1 and 2 for one draw; return its per-segment (today, knee, atan, joint, SD) errors, deg."""
    case = case_of(imus, label)
    a: SessionAnalysis = analyze_recording(
        case.recording,
        BodySize(height_m=case.height_m),
        dataclasses.replace(real.config_for("4", "best"), thigh_axes=True),
    )
    t, fs = a.time_s, a.sample_rate_hz
    turning = np.interp(t, imus.time_s, imus.truth.turning.astype(np.float64)) > 0.5
    out: list[tuple[float, ...]] = []
    print(f"\n## {label}: {case.source}")
    pair = [_parts(a.segments[location(side, "thigh")]) for side in SIDES]
    hips = knee.fit_knee_constraint(*pair[0], *pair[1], yaw_window_s=knee.THIGH_AXIS_YAW_WINDOW_S)
    assert hips is not None
    print(f"hips (the two thighs' common point): residual {hips.residual_scale_mps2:.2f} m/s²")
    for side in SIDES:
        sh, th = a.segments[location(side, "shank")], a.segments[location(side, "thigh")]
        (s_sig, s_est), (t_sig, t_est) = _parts(sh), _parts(th)
        moving, not_standing, after_yaw = sample_accounting(sh, th)
        shipped = knee.fit_knee_constraint(s_sig, s_est, t_sig, t_est)
        with knee_constants(KNEE_FIT_MIN_S=1.0):
            short = knee.fit_knee_constraint(s_sig, s_est, t_sig, t_est)
        with knee_constants(KNEE_FIT_YAW_MAX_RADPS=math.inf):
            free = knee.fit_knee_constraint(s_sig, s_est, t_sig, t_est)
        turns_only = knee.fit_knee_constraint(
            s_sig, s_est, t_sig, t_est, yaw_window_s=knee.THIGH_AXIS_YAW_WINDOW_S
        )
        assert free is not None
        assert turns_only is not None
        print(
            f"  yaw averaged over {knee.THIGH_AXIS_YAW_WINDOW_S:g} s (turns out): residual {turns_only.residual_scale_mps2:.2f} m/s²"
        )
        print(
            f"{side} leg: moving {moving:.1f} s, not standing {not_standing:.1f} s, yaw < "
            f"{knee.KNEE_FIT_YAW_MAX_RADPS} rad/s {after_yaw:.1f} s (KNEE_FIT_MIN_S {knee.KNEE_FIT_MIN_S:g}): "
            f"shipped fit {'none' if shipped is None else 'plausible' if shipped.plausible else 'implausible'}"
        )
        if short is not None:
            print(
                f"  KNEE_FIT_MIN_S 1 s: residual {short.residual_scale_mps2:.2f} m/s², biases shank "
                f"{np.round(short.bias_shank_mps2, 2)} thigh {np.round(short.bias_thigh_mps2, 2)} m/s², "
                f"plausible {short.plausible}, standing knee flexion {standing_flexion_deg(short, sh, th):+.1f}°"
            )
        print(
            f"  yaw limit lifted: residual {free.residual_scale_mps2:.2f} m/s², biases shank "
            f"{np.round(free.bias_shank_mps2, 2)} thigh {np.round(free.bias_thigh_mps2, 2)} m/s² (true shank "
            f"{np.round(imus.sensors[f'{side}_shank'].acc_bias_mps2[0], 2)}, thigh "
            f"{np.round(imus.sensors[f'{side}_thigh'].acc_bias_mps2[0], 2)} in the sensors' own axes)"
        )
        standing = np.asarray(s_sig.standing, dtype=bool) | np.asarray(t_sig.standing, dtype=bool)
        walk = ~standing & ~turning
        walk[:30] = walk[-30:] = False
        flat = np.zeros(t.size, dtype=bool)
        hs = a.shank_events[side].heel_strike_idx
        for i0, i1 in itertools.pairwise(hs):
            if i1 - i0 <= 2 * fs:
                flat[i0 + int(FOOT_FLAT[0] * (i1 - i0)) : i0 + int(FOOT_FLAT[1] * (i1 - i0))] = True
        yaw = [np.abs(knee._yaw_rate(sg, e.phi_rad))[walk] for sg, e in ((s_sig, s_est), (t_sig, t_est))]
        print(
            f"  straight walking (not standing, not turning) {walk.sum() / fs:.1f} s: |yaw rate| median / 90th "
            + ", ".join(
                f"{seg} {np.median(y):.2f} / {np.percentile(y, 90):.2f} rad/s"
                for seg, y in zip(("shank", "thigh"), yaw, strict=True)
            )
            + f"; either above the limit on {100 * np.mean((yaw[0] >= knee.KNEE_FIT_YAW_MAX_RADPS) | (yaw[1] >= knee.KNEE_FIT_YAW_MAX_RADPS)):.0f} %"
        )
        hip = least_acceleration_point(th, np.flatnonzero(walk))
        ankle = least_acceleration_point(sh, np.flatnonzero(walk & flat))
        knee_s, knee_t = -free.r_shank_m, -free.r_thigh_m
        two_joints = (-hips.r_shank_m if side == "left" else -hips.r_thigh_m) + turns_only.r_thigh_m
        for seg, res in (("shank", sh), ("thigh", th)):
            loc = f"{side}_{seg}"
            est = _parts(res)[1]
            err = est.phi_rad - np.interp(t, imus.time_s, imus.truth.tilt_rad[loc])
            psi_true = _circmean(err[walk])
            sd = math.degrees(float(np.std(np.angle(np.exp(1j * (err[walk] - psi_true))))))
            sensor = imus.sensors[loc]
            anterior = imus.offsets_m[loc][1]
            dist = (
                sensor.distance_from_joint_m
                if seg == "shank"
                else imus.segment_lengths_m[loc] - sensor.distance_from_joint_m
            )
            assumed = math.degrees(math.atan(anterior / dist)) * (-1.0 if seg == "shank" else 1.0)
            fit_dir = math.degrees(free.shank_direction_rad if seg == "shank" else free.thigh_direction_rad)
            joint = _direction_deg(knee_s - ankle) if seg == "shank" else _direction_deg(hip - knee_t)
            ref = math.degrees(psi_true)
            seg_standing = (
                np.asarray(res.signals.standing, dtype=bool) if res.signals is not None else standing
            )
            upright = math.degrees(_circmean(est.phi_rad[seg_standing]))
            axis = _direction_deg(two_joints) - ref if seg == "thigh" else math.nan
            row = (
                upright - ref,
                math.degrees(est.mounting_angle_rad) - ref,
                fit_dir - ref,
                assumed,
                joint - ref,
                axis,
                sd,
            )
            out.append(row)
            print(
                f"  {loc:12s} ψ error: θ = 0 standing {row[0]:+6.2f}°, with thigh_axes {row[1]:+6.2f}°, knee→sensor "
                f"{row[2]:+6.2f}° (atan(offset/distance) {row[3]:+5.2f}°: {100 * anterior:.1f} cm at "
                f"{100 * dist:.1f} cm), least-acceleration joint-to-joint {row[4]:+6.2f}°"
                + (f", hip (thighs' common point) − knee {row[5]:+6.2f}°" if seg == "thigh" else "")
                + f"; walking SD without the constant {row[6]:.2f}°"
            )
    return out


def joint_centre_rigidity(markers: dict[str, np.ndarray]) -> None:
    """Part 3: the joint-centre distances while walking (the knee moving faster than 0.3 m/s)."""
    sos = butter(4, 12.0, fs=MARKER_RATE_HZ, output="sos")
    dt = 1.0 / MARKER_RATE_HZ
    print("\n## joint-centre distances while walking (Plug-in-Gait markers)")
    for p in "LR":
        moving = np.linalg.norm(np.gradient(markers[p + "KJC"], dt, axis=0), axis=1) / 1000.0 > 0.3
        for a, b in (("HJC", "KJC"), ("KJC", "AJC")):
            d = sosfiltfilt(sos, np.linalg.norm(markers[p + a] - markers[p + b], axis=1) / 1000.0)
            dd = np.gradient(np.gradient(d, dt), dt)
            lo, hi = np.percentile(d[moving], [5, 95]) * 1000.0
            print(
                f"  {p}{a}–{p}{b}: {lo:.1f}–{hi:.1f} mm (5–95 %), second derivative {np.sqrt(np.mean(dd[moving] ** 2)):.2f} m/s² RMS"
            )


def main() -> int:
    path = DATA / FILE
    if not path.is_file():
        print(f"no data at {path}: skipped")
        return 0
    markers = read_markers(path)
    rows = []
    for seed, rate in DRAWS:
        imus = synthesize_imus(markers, MARKER_RATE_HZ, "mm", MocapImuConfig(seed=seed, sample_rate_hz=rate))
        rows += analyse_draw(imus, f"vicon-s03-{rate:g}hz-seed{seed}")
    e = np.array(rows)

    def rms(x: np.ndarray) -> float:
        return float(np.sqrt(np.nanmean(x**2)))

    thighs = np.isfinite(e[:, 5])
    print(
        f"\nsix draws, 24 segments, ψ error RMS (shanks / thighs): θ = 0 standing {rms(e[~thighs, 0]):.2f} / "
        f"{rms(e[thighs, 0]):.2f}°, with thigh_axes {rms(e[~thighs, 1]):.2f} / {rms(e[thighs, 1]):.2f}°, knee→sensor "
        f"{rms(e[~thighs, 2]):.2f} / {rms(e[thighs, 2]):.2f}°, least-acceleration joint-to-joint "
        f"{rms(e[~thighs, 4]):.2f} / {rms(e[thighs, 4]):.2f}°, hip − knee — / {rms(e[thighs, 5]):.2f}° (max "
        f"{np.nanmax(np.abs(e[:, 5])):.2f}°); knee→sensor minus atan(offset/distance) {rms(e[:, 2] - e[:, 3]):.2f}°; "
        f"walking SD without the constant {e[:, 6].min():.2f}–{e[:, 6].max():.2f}° ({int(np.sum(e[:, 6] > 1.5))} above 1.5°)"
    )
    ideal = synthesize_imus(markers, MARKER_RATE_HZ, "mm", MocapImuConfig(seed=1, **IDEAL))  # type: ignore[arg-type]
    analyse_draw(ideal, "ideal-seed1")
    joint_centre_rigidity(markers)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
