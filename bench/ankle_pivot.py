"""Where the 2-sensor strides lose their distance on real kinematics: the shank's still point in foot flat.

    .venv/bin/python bench/ankle_pivot.py            # needs ../shared/data/neura-vicon (skips without it)

The ``"ankle"`` window integrates each shank sensor between two foot-flat intervals with the boundary condition
"the point ρ below the sensor is still" (ρ from :func:`gaitcore.steplength.fit_ankle_lever_m`). A point that
really moves at ``u`` there makes the stride short by about ``u·T``; 1 cm of ρ along the shank is ≈ 1 cm/s at
the shank's ≈ −1 rad/s in foot flat, ≈ 1 % of the stride. This prints, from the Neura Vicon markers:

1. the shank's still point (instantaneous centre relative to the ground) in each foot-flat window of the
   default fractions, relative to the Plug-in-Gait ankle joint centre (AJC), and the AJC's forward speed;
2. the 2-sensor strides of an *ideal* synthesis (sensors on the segment line, no mounting rotation, bias,
   noise or impact) with ρ fitted (the default), ρ = the AJC, and ρ = that still point;
3. the fitted ρ on our own simulator (rigid foot, still ankle) against the sensor's true distance.

A diagnostic, not a target: it replaces the lever fit in-process to compare levers (no option exists for it).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import accuracy
import gaitcore.steplength.integration as steplength  # the module whose fit_ankle_lever_m the 2-sensor path calls
import real
from cases_neura_vicon import FILE, case_of, read_markers
from gaitcore.simulate.mocap import MocapImuConfig, _checked_markers, _Markers, _Walk, synthesize_imus

DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data"
FRACTIONS = steplength.IntegrationConfig().flat_fractions


def still_points(markers: dict[str, np.ndarray]) -> dict[str, tuple[float, float]]:
    """Per foot: the shank-fixed point (cm up the shank, cm forward of the AJC) least moving over all foot-flat
    windows of straight strides; prints each window's."""
    cfg = MocapImuConfig()
    mk = _Markers(_checked_markers(markers, "mm"), 100.0, cfg.smoothing_cutoff_hz)
    walk = _Walk(mk, 100.0, cfg)
    t, f = mk.t_s, walk.forward(mk.t_s)
    out = {}
    for side in ("left", "right"):
        p = side[0].upper()
        hs, _ = walk.events(side)

        def sag(name: str, nu: int = 0, p: str = p) -> np.ndarray:
            x = mk.at(p + name, t, nu)
            return np.stack([np.sum(x * f, axis=1), x[:, 2]], axis=1)

        u = sag("KJC") - sag("AJC")
        e_up = u / np.linalg.norm(u, axis=1)[:, None]
        e_fw = np.stack([e_up[:, 1], -e_up[:, 0]], axis=1)
        w = np.gradient(np.unwrap(np.arctan2(u[:, 1], u[:, 0])), t)
        v_a = sag("AJC", 1)
        heel, toe = sag("HEE", 1)[:, 0], sag("TOE", 1)[:, 0]
        rows, rhs = [], []
        for k in range(hs.size - 1):
            T = hs[k + 1] - hs[k]
            sel = (t >= hs[k] + FRACTIONS[0] * T) & (t <= hs[k] + FRACTIONS[1] * T)
            if T > 2.0 or walk.turning[(t >= hs[k]) & (t <= hs[k + 1])].any():
                continue
            # v_point = v_AJC + ω k×r with r = a e_up + b e_fw; k×(x, z) = (−z, x)
            cols = [w[sel, None] * np.stack([-e[sel, 1], e[sel, 0]], axis=1) for e in (e_up, e_fw)]
            a = np.stack([np.concatenate([c[:, 0], c[:, 1]]) for c in cols], axis=1)
            b = -np.concatenate([v_a[sel, 0], v_a[sel, 1]])
            r, *_ = np.linalg.lstsq(a, b, rcond=None)
            rows.append(a)
            rhs.append(b)
            print(
                f"  {side} stride {k}: AJC {np.mean(v_a[sel, 0]):+.3f} m/s forward (heel {np.mean(heel[sel]):+.3f}, "
                f"toe {np.mean(toe[sel]):+.3f}); still point {100 * r[0]:+.1f} cm up, {100 * r[1]:+.1f} cm forward"
            )
        r, *_ = np.linalg.lstsq(np.concatenate(rows), np.concatenate(rhs), rcond=None)
        out[side] = (float(r[0]), float(r[1]))
        print(
            f"  {side}: all windows: {100 * r[0]:+.1f} cm up the shank, {100 * r[1]:+.1f} cm forward of the AJC"
        )
    return out


def ideal_strides(markers: dict[str, np.ndarray], still: dict[str, tuple[float, float]]) -> None:
    cfg = MocapImuConfig(
        seed=1, mounting_max_deg=0.0, mounting_min_offplane_deg=0.0, offset_m=(0.0, 0.0),
        acc_bias_max_mps2=0.0, gyr_bias_max_radps=0.0, acc_noise_density_mps2_rthz=0.0,
        gyr_noise_density_radps_rthz=0.0, impacts=False,
    )  # fmt: skip
    imus = synthesize_imus(markers, 100.0, "mm", cfg)
    case = case_of(imus, "ideal")
    fitted = steplength.fit_ankle_lever_m

    def lever(s: str, up_m: float, forward_m: float) -> np.ndarray:
        """Ankle → sensor in the sensor frame (= the segment frame here) for a still point that far from the AJC."""
        above_ajc = imus.segment_lengths_m[f"{s}_shank"] - imus.sensors[f"{s}_shank"].distance_from_joint_m
        return np.array([-forward_m, above_ajc - up_m])

    levers: dict[str, dict[str, np.ndarray] | None] = {
        "fitted (default)": None,
        "AJC": {s: lever(s, 0.0, 0.0) for s in ("left", "right")},
        "still point": {s: lever(s, *still[s]) for s in ("left", "right")},
    }
    for label, given in levers.items():
        used: list[np.ndarray | None] = []
        order = iter(("left", "right"))

        def fit(*a, given=given, used=used, order=order, **k):  # type: ignore[no-untyped-def]
            side = next(order)
            got = fitted(*a, **k) if given is None else steplength.AnkleLeverFit(given[side], 0.0, 10)
            used.append(None if got is None else np.round(got.rho_m, 3))
            return got

        steplength.fit_ankle_lever_m = fit
        try:
            an = real.analyze_recording(
                case.recording, real.BodySize(height_m=case.height_m), real.config_for("2", "best")
            )
        finally:
            steplength.fit_ankle_lever_m = fitted
        st = real.score_analysis(case, an)["strides"]
        print(
            f"  ρ {label:17}: left {st['left']['bias_pct']:+6.1f} %, right {st['right']['bias_pct']:+6.1f} %"
            f"  (ρ left {used[0]}, right {used[1]} m)"
        )


def simulator_levers() -> None:
    fitted = steplength.fit_ankle_lever_m
    suite = accuracy.standard_suite()
    for k in (0, 5, 10):
        rec = accuracy.simulate(suite[k], seed=accuracy.SEED + k)
        used: list[float] = []

        def fit(*a, used=used, **kw):  # type: ignore[no-untyped-def]
            got = fitted(*a, **kw)
            used.append(math.nan if got is None else got.distance_m)
            return got

        steplength.fit_ankle_lever_m = fit
        try:
            accuracy.analyse(rec, "best", 2)
        finally:
            steplength.fit_ankle_lever_m = fitted
        shank = rec.scenario.shank_m
        truth = [
            shank[i] - rec.sensors[f"{s}_shank"].distance_from_joint_m
            for i, s in enumerate(("left", "right"))
        ]
        print(
            f"  {suite[k].name}: fitted |ρ| {np.round(used, 3)} m, sensor above the ankle {np.round(truth, 3)} m"
        )


def main() -> int:
    path = DATA.resolve() / FILE
    if not path.is_file():
        print(f"no {path}: skipped")
        return 0
    markers = read_markers(path)
    print(f"1. The shank's still point in the foot-flat windows {FRACTIONS} of the stride (Vicon markers):")
    still = still_points(markers)
    print("2. 2-sensor stride bias, ideal sensors synthesised from the same walk:")
    ideal_strides(markers, still)
    print("3. Our simulator (the ankle is the still point there): fitted lever against the truth")
    simulator_levers()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
