"""Foot-mounted stride lengths by zero-velocity updates: an independent reference (pure math).

GaitLab's configurations measure shanks and thighs. Some recordings also carry foot sensors (the PD
freezing-of-gait recordings of ``../shared/data``); a foot is still on the floor in every stance phase, so
its stride — the distance it travels from one stance to the next — follows from strapdown integration
between two stances with the velocity known to be zero at both ends (ZUPT; Foxlin 2005, Skog et al. 2010,
the stance-to-stance form of gaitmap's ``ForwardBackwardIntegration``). Nothing in it uses the leg model,
the tilt estimators or the events of the rest of the core, so it checks the step lengths of a real
recording against something that does not share their errors. It does not split a stride into the two
feet's steps (that needs the feet's positions relative to each other), and a foot that shuffles without
ever standing still gives no stride.

Method, per foot (any sensor frame; only gravity's direction is used):

1. **Stance**: ``‖ω‖`` and ``|‖f‖ − G|`` below thresholds over a short moving window — the standing test of
   :func:`gaitcore.calibration.detect_standing`, with the foot's window and thresholds.
2. **One stride** from the last sample of one stance to the first of the next: the orientation starts from
   the mean specific force of the stance (up = world z; the heading is arbitrary and does not matter for a
   length), the gyro bias is the stance's mean rate; rates are integrated (first order, rotation matrices),
   the specific force turned into the world frame minus gravity is integrated to a velocity whose end value
   (which must be 0) is removed linearly, and that to a displacement.
3. **Length**: the horizontal norm of the displacement. Its vertical component is a quality measure: on a
   level floor it is 0, so strides with ``|Δz|`` above ``max_vertical_m`` are not trusted.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gaitcore.calibration import detect_standing
from gaitcore.conventions import G_MPS2
from gaitcore.errors import ConfigurationError, SignalError
from gaitcore.jit import njit
from gaitcore.types import BoolArray, FloatArray, IntArray


@dataclass(frozen=True)
class FootPathConfig:
    """Settings of :func:`foot_strides`.

    Parameters
    ----------
    stance_gyr_radps : float
        Stance: the moving mean of ``‖ω‖`` below this, rad/s. Strict, so that a stride starts and ends with
        the foot flat and still: at 0.8 rad/s (a rolling foot counted as stance) the PD recordings' strides
        ended 6–8 cm above or below their start (median), at 0.2 rad/s 1–2 cm.
    stance_acc_mps2 : float
        … and the moving mean of ``|‖f‖ − G|`` below this, m/s².
    window_s : float
        Length of those moving means, s.
    min_stance_s : float
        Shorter quiet runs are not stances, s.
    bias_window_s : float
        The stance's last this-long samples give the start orientation and the gyro bias, s.
    max_stride_s : float
        Longer gaps between two stances are not one stride (a freeze, a pause), s.
    max_vertical_m : float
        A stride ending this far above or below its start is not trusted (level floor), m.
    """

    stance_gyr_radps: float = 0.2
    stance_acc_mps2: float = 1.5
    window_s: float = 0.06
    min_stance_s: float = 0.04
    bias_window_s: float = 0.2
    max_stride_s: float = 3.0
    max_vertical_m: float = 0.05

    def __post_init__(self) -> None:
        """Validate the fields."""
        for name in (
            "stance_gyr_radps",
            "stance_acc_mps2",
            "window_s",
            "min_stance_s",
            "bias_window_s",
            "max_stride_s",
            "max_vertical_m",
        ):
            value = float(getattr(self, name))
            if not (math.isfinite(value) and value > 0.0):
                raise ConfigurationError(f"FootPathConfig.{name}: expected a finite value > 0, got {value!r}")


@dataclass(frozen=True)
class FootStrides:
    """Strides of one foot from :func:`foot_strides` (k strides).

    Parameters
    ----------
    start_idx, end_idx : (k,) int64
        Last sample of the stance a stride leaves, first sample of the stance it reaches.
    length_m : (k,) float64
        Horizontal distance travelled, m.
    vertical_m : (k,) float64
        Vertical displacement (0 on a level floor), m.
    heading_change_rad : (k,) float64
        Rotation about the vertical from one stance to the next (a turn), rad.
    trusted : (k,) bool
        ``|vertical_m| ≤ max_vertical_m``.
    """

    start_idx: IntArray
    end_idx: IntArray
    length_m: FloatArray
    vertical_m: FloatArray
    heading_change_rad: FloatArray
    trusted: BoolArray


@njit(cache=True, nogil=True, error_model="numpy")
def _stride_displacement_kernel(
    acc_mps2: FloatArray,
    gyr_radps: FloatArray,
    a: int,
    b: int,
    rot0: FloatArray,
    bias_radps: FloatArray,
    dt_s: float,
    g_mps2: float,
    out: FloatArray,
    rot_out: FloatArray,
) -> None:  # pragma: no cover - compiled
    """Displacement (3,) from sample ``a`` (at rest) to ``b`` (at rest): strapdown with a linear de-drift of v;
    ``rot_out`` the orientation (body → world) at ``b``."""  # noqa: D205, D209 (a kernel's docstring is part of its digest)
    n = b - a
    R = rot0.copy()
    vel = np.zeros((n + 1, 3))
    aw_prev = R @ acc_mps2[a]
    aw_prev[2] -= g_mps2
    for i in range(n):
        w = (gyr_radps[a + i] - bias_radps) * dt_s
        angle = math.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
        if angle > 0.0:  # R ← R · exp([w]×) (Rodrigues)
            k = w / angle
            c, s = math.cos(angle), math.sin(angle)
            K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
            R = R @ (np.eye(3) + s * K + (1.0 - c) * (K @ K))
        aw = R @ acc_mps2[a + i + 1]
        aw[2] -= g_mps2
        vel[i + 1] = vel[i] + 0.5 * (aw + aw_prev) * dt_s
        aw_prev = aw
    end = vel[n].copy()
    rot_out[:, :] = R
    for j in range(3):
        out[j] = 0.0
    for i in range(1, n + 1):
        f0 = (i - 1) / n
        f1 = i / n
        for j in range(3):
            out[j] += 0.5 * ((vel[i - 1, j] - f0 * end[j]) + (vel[i, j] - f1 * end[j])) * dt_s


def _up_rotation(f: FloatArray) -> FloatArray:
    """A rotation taking the unit vector along ``f`` to world z (the smallest one)."""
    u = f / float(np.linalg.norm(f))
    z = np.array([0.0, 0.0, 1.0])
    v = np.cross(u, z)
    s, c = float(np.linalg.norm(v)), float(u @ z)
    if s < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    K = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]]) / s
    angle = math.atan2(s, c)
    return np.asarray(np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * (K @ K), dtype=np.float64)


def stance_runs(
    acc_mps2: FloatArray, gyr_radps: FloatArray, sample_rate_hz: float, config: FootPathConfig
) -> tuple[IntArray, IntArray]:
    """Start and stop (exclusive) of the foot's stance runs.

    The standing test of :func:`gaitcore.calibration.detect_standing` with the foot's short window and
    thresholds.

    Parameters
    ----------
    acc_mps2 : (n, 3) float64
        The foot sensor's specific force, m/s².
    gyr_radps : (n, 3) float64
        Its angular rate, rad/s.
    sample_rate_hz : float
        Their rate, Hz.
    config : FootPathConfig

    Returns
    -------
    starts, stops : (m,) int64
        Sample indices of each run's first sample and one past its last.
    """
    still = detect_standing(
        acc_mps2,
        gyr_radps,
        sample_rate_hz,
        acc_tol_mps2=config.stance_acc_mps2,
        acc_level_tol_mps2=config.stance_acc_mps2,
        gyr_tol_radps=config.stance_gyr_radps,
        min_duration_s=config.min_stance_s,
        window_s=config.window_s,
    )
    edges = np.diff(np.concatenate(([0], still.astype(np.int8), [0])))
    return np.flatnonzero(edges == 1).astype(np.int64), np.flatnonzero(edges == -1).astype(np.int64)


def foot_strides(
    acc_mps2: FloatArray,
    gyr_radps: FloatArray,
    sample_rate_hz: float,
    config: FootPathConfig = FootPathConfig(),
) -> FootStrides:
    """Strides of one foot sensor between its stance phases (see the module docstring).

    Parameters
    ----------
    acc_mps2 : (n, 3) float64
        Specific force in the sensor's frame (any orientation on the foot), m/s².
    gyr_radps : (n, 3) float64
        Angular rate in the same frame, rad/s.
    sample_rate_hz : float
    config : FootPathConfig

    Returns
    -------
    FootStrides
    """
    acc = np.ascontiguousarray(acc_mps2, dtype=np.float64)
    gyr = np.ascontiguousarray(gyr_radps, dtype=np.float64)
    if acc.ndim != 2 or acc.shape[1] != 3 or gyr.shape != acc.shape or acc.shape[0] == 0:
        raise SignalError(
            f"foot_strides: expected acc and gyr of shape (n, 3), got {acc.shape} and {gyr.shape}"
        )
    if not (math.isfinite(sample_rate_hz) and sample_rate_hz > 0.0):
        raise ConfigurationError(f"foot_strides: sample_rate_hz must be > 0, got {sample_rate_hz!r}")
    if not (np.all(np.isfinite(acc)) and np.all(np.isfinite(gyr))):
        raise SignalError("foot_strides: the signals contain NaN or infinite values")
    dt = 1.0 / sample_rate_hz
    starts, stops = stance_runs(acc, gyr, sample_rate_hz, config)
    back = max(1, round(config.bias_window_s * sample_rate_hz))
    rows: list[tuple[int, int, float, float, float]] = []
    out = np.empty(3)
    rot_end = np.empty((3, 3))
    for k in range(starts.shape[0] - 1):
        a, b = int(stops[k]) - 1, int(starts[k + 1])
        if b - a < 3 or (b - a) * dt > config.max_stride_s:
            continue
        rest = slice(max(int(starts[k]), int(stops[k]) - back), int(stops[k]))
        rot0 = _up_rotation(acc[rest].mean(axis=0))
        _stride_displacement_kernel(acc, gyr, a, b, rot0, gyr[rest].mean(axis=0), dt, G_MPS2, out, rot_end)
        turn = rot_end @ rot0.T  # world-frame rotation over the stride (about the vertical: both feet flat)
        heading = math.atan2(float(turn[1, 0]), float(turn[0, 0]))
        rows.append((a, b, math.hypot(float(out[0]), float(out[1])), float(out[2]), heading))
    arr = np.array(rows, dtype=np.float64).reshape(-1, 5)
    vertical = arr[:, 3].copy()
    return FootStrides(
        start_idx=arr[:, 0].astype(np.int64),
        end_idx=arr[:, 1].astype(np.int64),
        length_m=arr[:, 2].copy(),
        vertical_m=vertical,
        heading_change_rad=arr[:, 4].copy(),
        trusted=np.abs(vertical) <= config.max_vertical_m,
    )
