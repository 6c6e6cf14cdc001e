"""Variants of the 2-sensor ankle-lever fit, scored on every bench (issue 20; docs/observer.md, "The 2-sensor
strides on real walking: the shank's still point"). None of them is the default; this script replaces
:func:`gaitcore.steplength.integration.fit_ankle_lever_m` in-process to measure them.

    .venv/bin/python bench/lever_variants.py run P bench/real.py --methods best --no-plots
    .venv/bin/python bench/lever_variants.py run P bench/accuracy.py --methods best
    .venv/bin/python bench/lever_variants.py run P --levers bench/real.py --cases tripod   # each fitted ρ too
    .venv/bin/python bench/lever_variants.py mechanism     # why the vertical mean acceleration costs the simulator
    .venv/bin/python bench/lever_variants.py pd            # 2-sensor strides against the PD trials' foot sensors

Variants (``linear trend`` = a per-interval linear trend of the velocity removed besides the constant, on the
forward X / vertical Y axis; without it that axis' mean acceleration in the window informs ρ):

- ``base``: the shipped fit (trend on both axes);
- ``A``: no trend on Y (the vertical mean kept), trend on X;
- ``P``: no trend on X (the forward mean kept), trend on Y;
- ``C``: no trend on either (tried before, docs/observer.md);
- ``B``: ``P`` with each axis' rows weighted by the inverse of its own residual mean square (reweighted);
- ``D``: ``P`` on the forward axis alone;
- ``V``: ``base`` plus one row per stride: level walking puts the ankle at the same height in consecutive
  foot-flat phases; the stride's vertical velocity is integrated through the swing with its own starting
  velocity, constant acceleration error and heel-strike jump (prior as the stride's, ``strike_jump_prior``)
  eliminated, weighted by the fit's velocity residual over ``SIGMA_Z_M`` (a level floor);
- ``PV``: ``P`` plus those rows.
"""

from __future__ import annotations

import argparse
import functools
import math
import runpy
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

import gaitcore.steplength.integration as si
from fog_data import foot_signals
from gaitcore.integrate import cumulative_integral

DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data"
SIGMA_Z_M = 0.01
"""Variant V: the ankle's height difference between consecutive foot-flat phases on a level floor, m (a physical
allowance, not fitted to any recording)."""
MAX_STRIDE_S = 5.0
"""Variant V: longer gaps between consecutive foot-flat intervals are not strides (as :func:`foot_flat_intervals`)."""
ORIGINAL = si.fit_ankle_lever_m
VARIANTS = ("base", "A", "P", "C", "B", "D", "V", "PV")


def _rows(
    acc: np.ndarray,
    omega: np.ndarray,
    iv: np.ndarray,
    fs: float,
    trend: tuple[bool, bool],
    axes: tuple[int, ...],
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, int]:
    """The lever fit's rows (as :func:`fit_ankle_lever_m` builds them) with a per-axis choice of the trend."""
    vel = cumulative_integral(acc, 1.0 / fs)
    lens = iv[:, 1] - iv[:, 0] + 1
    group = np.repeat(np.arange(iv.shape[0]), lens)
    idx = np.repeat(iv[:, 0], lens) + (np.arange(int(lens.sum())) - np.repeat(np.cumsum(lens) - lens, lens))
    k = iv.shape[0]
    t = idx.astype(np.float64)
    cnt = np.bincount(group, minlength=k).astype(np.float64)
    tc = t - (np.bincount(group, t, k) / cnt)[group]
    tt = np.bincount(group, tc * tc, k)

    def detrend(x: np.ndarray, linear: bool) -> np.ndarray:
        xc = x - (np.bincount(group, x, k) / cnt)[group]
        return xc - (np.bincount(group, tc * xc, k) / np.maximum(tt, 1e-12))[group] * tc if linear else xc

    cols = np.stack(
        [np.concatenate([detrend(omega[idx, c, j], trend[c]) for c in axes]) for j in (0, 1)], axis=1
    )
    rhs = np.concatenate([detrend(vel[idx, c], trend[c]) for c in axes])
    groups = np.concatenate([group for _ in axes])
    axis = np.repeat(np.arange(len(axes)), group.shape[0])
    return cols, rhs, groups, axis, k


def _periodicity_rows(
    acc_y: np.ndarray, omega: np.ndarray, rot: np.ndarray, iv: np.ndarray, fs: float
) -> tuple[np.ndarray, np.ndarray]:
    """Variant V: per stride (consecutive foot-flat intervals of one foot) a row ``r·ρ = z`` for "the ankle's mean
    height over the second interval equals that over the first"."""
    dt = 1.0 / fs
    vel = cumulative_integral(acc_y, dt)
    pos = cumulative_integral(vel, dt)
    a_frac, b_frac = si.IntegrationConfig().flat_fractions
    prior = si.IntegrationConfig().strike_jump_prior
    rows, rhs = [], []
    for j in range(iv.shape[0] - 1):
        (a0, a1), (b0, b1) = iv[j], iv[j + 1]
        if min(a0, b0) < 0 or b0 <= a1 or b0 - a0 > MAX_STRIDE_S * fs or min(a1 - a0, b1 - b0) < 3:
            continue
        hs = b0 - (b1 - b0) * a_frac / (b_frac - a_frac)  # the heel strike before the second interval
        ks = np.concatenate([np.arange(a0, a1 + 1), np.arange(b0, b1 + 1)])
        tau = (ks - a0) * dt
        # Velocity equations v0 + c·τ + J·[t ≥ hs] − (Ωρ)_Y + (V − V(a0)) = 0 over both intervals.
        a_mat = np.column_stack([np.ones_like(tau), tau, (ks >= hs).astype(np.float64)])
        b_mat = -omega[ks, 1, :]
        y = -(vel[ks] - vel[a0])
        m = np.linalg.inv(a_mat.T @ a_mat + np.diag([0.0, 0.0, prior * prior]))
        first, second = ks <= a1, ks >= b0
        feat = np.column_stack([tau, 0.5 * tau * tau, np.clip((ks - hs) * dt, 0.0, None)])
        a_vec = feat[second].mean(axis=0) - feat[first].mean(axis=0)
        b_vec = -(rot[ks[second], 1, :].mean(axis=0) - rot[ks[first], 1, :].mean(axis=0))
        free = pos[ks] - pos[a0] - vel[a0] * tau
        z = -(free[second].mean() - free[first].mean())
        rows.append(b_vec - a_vec @ m @ a_mat.T @ b_mat)
        rhs.append(z - a_vec @ m @ a_mat.T @ y)
    return np.asarray(rows).reshape(-1, 2), np.asarray(rhs)


def fit_variant(
    variant: str,
    acc_inertial_mps2: np.ndarray,
    phi_rad: np.ndarray,
    rate_radps: np.ndarray,
    intervals_idx: np.ndarray,
    sample_rate_hz: float,
    *,
    iterations: int = 4,
) -> si.AnkleLeverFit | None:
    """The lever fit of ``variant`` (see the module docstring), same arguments as :func:`fit_ankle_lever_m`."""
    if variant == "base":
        return ORIGINAL(
            acc_inertial_mps2, phi_rad, rate_radps, intervals_idx, sample_rate_hz, iterations=iterations
        )
    iv = np.asarray(intervals_idx, dtype=np.int64).reshape(-1, 2)
    ok = iv[(iv[:, 0] >= 0) & (iv[:, 1] - iv[:, 0] >= 3)]
    if ok.shape[0] < 4:
        return None
    acc = np.asarray(acc_inertial_mps2, dtype=np.float64)
    omega, rot = si._rotation_terms(np.asarray(phi_rad, np.float64), np.asarray(rate_radps, np.float64))
    trend = {"A": (True, False), "C": (False, False), "V": (True, True)}.get(variant, (False, True))
    axes = (0,) if variant == "D" else (0, 1)
    cols, rhs, groups, axis, k = _rows(acc, omega, ok, sample_rate_hz, trend, axes)
    per_stride = (np.zeros((0, 2)), np.zeros(0))
    if variant in ("V", "PV"):
        per_stride = _periodicity_rows(acc[:, 1], omega, rot, iv, sample_rate_hz)
    rz, yz = per_stride
    w, wz, w_axis = np.ones(k), np.ones(yz.shape[0]), np.ones(len(axes))
    rho, res, velocity_rms = np.zeros(2), rhs, math.nan
    for it in range(max(1, iterations)):
        sw = np.sqrt(w[groups] * w_axis[axis])
        rows, right = [cols * sw[:, None]], [rhs * sw]
        if yz.size and it > 0:  # the velocity residual scales the height rows: known after one pass
            scale_z = np.sqrt(wz) * velocity_rms / SIGMA_Z_M
            rows.append(rz * scale_z[:, None])
            right.append(yz * scale_z)
        rho, *_ = np.linalg.lstsq(np.vstack(rows), np.concatenate(right), rcond=None)
        res = rhs - cols @ rho
        per = np.sqrt(np.bincount(groups, res * res, k) / np.bincount(groups, minlength=k))
        w = 1.0 / (1.0 + (per / max(2.0 * float(np.median(per)), 1e-6)) ** 2)
        velocity_rms = float(np.sqrt(np.sum(w[groups] * res * res) / np.sum(w[groups])))
        if yz.size:
            miss = np.abs(yz - rz @ rho)
            wz = 1.0 / (1.0 + (miss / max(2.0 * float(np.median(miss)), 1e-6)) ** 2)
        if variant == "B":
            ms = np.bincount(axis, w[groups] * res * res) / np.bincount(axis, w[groups])
            w_axis = np.min(ms) / np.maximum(ms, 1e-18)
    if yz.size and iterations <= 1:
        scale_z = velocity_rms / SIGMA_Z_M
        rho, *_ = np.linalg.lstsq(
            np.vstack([cols, rz * scale_z]), np.concatenate([rhs, yz * scale_z]), rcond=None
        )
    return si.AnkleLeverFit(np.asarray(rho, dtype=np.float64), velocity_rms, int(np.sum(w > 0.5)))


def install(variant: str, report: Callable[[str], None] | None = None) -> None:
    """Make the 2-sensor path use ``variant``'s fit (``report`` gets one line per fit)."""

    def fit(*args: Any, **kwargs: Any) -> si.AnkleLeverFit | None:
        got = fit_variant(variant, *args, **kwargs)
        if report is not None:
            rate, iv = args[2], args[3]
            iv = np.asarray(iv)[np.asarray(iv)[:, 0] >= 0]
            w2 = (
                np.mean(np.concatenate([np.asarray(rate)[a : b + 1] ** 2 for a, b in iv]))
                if iv.size
                else math.nan
            )
            rho = "none" if got is None else f"({100 * got.rho_m[0]:+.1f}, {100 * got.rho_m[1]:+.1f}) cm"
            report(
                f"  lever {variant}: ρ {rho}, mean φ̇² in foot flat {w2:.2f} rad²/s², {iv.shape[0]} intervals"
            )
        return got

    si.fit_ankle_lever_m = fit


def mechanism() -> None:
    """The simulator's 800 m walk (error-free sensors, then the default errors): per axis, the estimated inertial
    acceleration's error in the foot-flat windows against the kinematic truth, how strongly each axis' window mean
    depends on ρ_y, and the fitted lever of every variant against the sensor's true height above the ankle."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import accuracy
    from gaitcore.simulate import GaitScenario
    from gaitcore.simulate.config import SensorErrorConfig

    distance, seed = accuracy.LONG_WALKS[1]
    for label, errors in (
        ("error-free sensors", SensorErrorConfig.ideal()),
        ("default sensors", SensorErrorConfig()),
    ):
        rec = accuracy.simulate(
            GaitScenario(
                name=f"continuous-{distance:.0f}m", walk_distance_m=distance, turns_deg=(), errors=errors
            ),
            seed=seed,
        )
        calls: list[tuple[Any, ...]] = []

        def spy(*args: Any, calls: list[tuple[Any, ...]] = calls, **kwargs: Any) -> si.AnkleLeverFit | None:
            calls.append(args)
            return ORIGINAL(*args, **kwargs)

        si.fit_ankle_lever_m = spy
        try:
            accuracy.analyse(rec, "best", 2)
        finally:
            si.fit_ankle_lever_m = ORIGINAL
        fs = rec.sample_rate_hz
        print(f"{rec.scenario.name}, {label} ({rec.duration_s / 60:.1f} min, {fs:.0f} Hz):")
        for side, (acc, phi, rate, iv, _) in zip(("left", "right"), calls, strict=True):
            sensor = rec.sensors[f"{side}_shank"]
            ankle, knee = (
                rec.joints_world_m[f"{side}_ankle"][:, :2],
                rec.joints_world_m[f"{side}_knee"][:, :2],
            )
            up = (knee - ankle) / np.linalg.norm(knee - ankle, axis=1)[:, None]
            forward = np.stack([up[:, 1], -up[:, 0]], axis=1)
            height = rec.segment_lengths_m[f"{side}_shank"] - sensor.distance_from_joint_m
            where = ankle + height * up + sensor.anterior_offset_m * forward
            truth = np.gradient(np.gradient(where, 1.0 / fs, axis=0), 1.0 / fs, axis=0)
            ankle_v = np.gradient(ankle, 1.0 / fs, axis=0)
            err = np.asarray(acc)[:, :2] - truth
            omega, _ = si._rotation_terms(np.asarray(phi), np.asarray(rate))
            ok = [(a, b) for a, b in iv if a >= 0]
            mean_err = np.array([err[a : b + 1].mean(axis=0) for a, b in ok])
            t = [np.arange(a, b + 1) / fs for a, b in ok]
            dep = np.array(
                [
                    [np.polyfit(tt, omega[a : b + 1, c, 1], 1)[0] for c in (0, 1)]
                    for (a, b), tt in zip(ok, t, strict=True)
                ]
            )
            w2 = np.mean(np.concatenate([np.asarray(rate)[a : b + 1] ** 2 for a, b in ok]))
            still = np.concatenate([np.arange(a, b + 1) for a, b in ok])
            print(
                f"  {side}: the simulated ankle in the windows: largest speed {np.abs(ankle_v[still]).max():.4f} m/s"
            )
            print(
                f"  {side}: window-mean acceleration error X {mean_err[:, 0].mean():+.3f} (SD {mean_err[:, 0].std():.3f}), "
                f"Y {mean_err[:, 1].mean():+.3f} (SD {mean_err[:, 1].std():.3f}) m/s²; whole walk X {err[:, 0].mean():+.3f}, "
                f"Y {err[:, 1].mean():+.3f} m/s²"
            )
            print(
                f"    window-mean acceleration per m of ρ_y: X {dep[:, 0].mean():+.2f}, Y {dep[:, 1].mean():+.2f} 1/s²; "
                f"mean φ̇² {w2:.2f} rad²/s²; sensor {100 * height:.1f} cm above the ankle"
            )
            fits = {v: fit_variant(v, *calls[("left", "right").index(side)]) for v in VARIANTS}
            print(
                "    ρ (cm): "
                + ", ".join(
                    f"{v} " + ("—" if f is None else f"({100 * f.rho_m[0]:+.1f}, {100 * f.rho_m[1]:.1f})")
                    for v, f in fits.items()
                )
            )


def pd_feet(variants: tuple[str, ...]) -> None:
    """Each pd-fog-apdm trial's 2-sensor stride median per foot against that foot's ZUPT stride median
    (``gaitcore.footpath``; straight, trusted strides; at least 3), every variant; no choice was made on these."""
    from gaitcore.footpath import foot_strides
    from gaitcore.pipeline import AnalysisConfig
    from gaitlab.analyses.runner import BodySize, analyze_recording
    from gaitlab.importers import load_recording

    files = sorted((DATA / "pd-fog-apdm").glob("*.csv.gz"))
    if not files:
        print(f"no {DATA / 'pd-fog-apdm'}: skipped")
        return
    errors: dict[str, list[float]] = {v: [] for v in variants}
    for path in files:
        feet, fs = foot_signals(path)
        ref = {}
        for side, (acc, gyr) in feet.items():
            s = foot_strides(acc, gyr, fs)
            ok = s.trusted & (np.abs(s.heading_change_rad) < math.radians(15.0)) & (s.length_m > 0.05)
            ref[side] = float(np.median(s.length_m[ok])) if ok.sum() >= 3 else math.nan
        rec = load_recording([path])
        cells = []
        for v in variants:
            levers: list[str] = []
            install(v, levers.append)
            try:
                an = analyze_recording(rec, BodySize(height_m=1.75), AnalysisConfig(sensors=2))
            finally:
                si.fit_ankle_lever_m = ORIGINAL
            excluded = set(an.metrics.excluded_flags)
            cell = []
            for side in ("left", "right"):
                got = [
                    s.stride_m
                    for s in an.steps
                    if s.side == side
                    and not set(s.flags) & excluded
                    and s.stride_m is not None
                    and math.isfinite(s.stride_m)
                ]
                med = float(np.median(got)) if got else math.nan
                e = 100.0 * (med / ref[side] - 1.0)
                if math.isfinite(e):
                    errors[v].append(e)
                cell.append(f"{med:.2f}" + (f" ({e:+.0f} %)" if math.isfinite(e) else ""))
            cells.append(f"{v} {' / '.join(cell)}")
            if len(variants) == 1 or v != variants[0]:
                print(
                    "\n".join(
                        f"  {path.name[:28]} {side}{line}"
                        for side, line in zip(("L", "R"), levers, strict=False)
                    )
                )
        feet_txt = " / ".join("—" if math.isnan(ref[s]) else f"{ref[s]:.2f}" for s in ("left", "right"))
        print(f"{path.name.removesuffix('.csv.gz')}: feet {feet_txt} m | " + " | ".join(cells), flush=True)
    base = errors[variants[0]]
    for v in variants:
        e = np.abs(errors[v])
        nearer = sum(abs(x) < abs(y) - 0.5 for x, y in zip(errors[v], base, strict=True))
        farther = sum(abs(x) > abs(y) + 0.5 for x, y in zip(errors[v], base, strict=True))
        print(
            f"{v}: {e.size} foot medians with a reference: mean |error| {e.mean():.1f} %, median {np.median(e):.1f} %"
            + (
                ""
                if v == variants[0]
                else f"; nearer than {variants[0]} {nearer}, farther {farther} (by > 0.5 points)"
            )
        )


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    run = sub.add_parser("run", help="run a bench script with a variant's lever fit")
    run.add_argument("variant", choices=VARIANTS)
    run.add_argument("--levers", action="store_true", help="print each fitted ρ (stderr)")
    run.add_argument("script", type=Path)
    run.add_argument("args", nargs=argparse.REMAINDER)
    sub.add_parser("mechanism", help="the window-mean acceleration errors on the simulator")
    pd = sub.add_parser("pd", help="2-sensor strides against the PD trials' foot sensors")
    pd.add_argument("--variants", nargs="*", default=list(VARIANTS))
    a = p.parse_args()
    if a.cmd == "mechanism":
        mechanism()
    elif a.cmd == "pd":
        pd_feet(tuple(dict.fromkeys(["base", *a.variants])))
    else:
        install(a.variant, functools.partial(print, file=sys.stderr) if a.levers else None)
        sys.path.insert(0, str(a.script.resolve().parent))
        sys.argv = [str(a.script), *a.args]
        runpy.run_path(str(a.script), run_name="__main__")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
