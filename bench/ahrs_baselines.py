"""Bench-only baselines from third-party attitude filters (imufusion, ahrs), behind the TiltEstimator interface.

imufusion and ahrs are dev/bench dependencies, never imported by ``gaitcore``; they are imported lazily here.
Each adapter feeds the 3-D sagittal-frame signals (specific force, rad/s) to a 6-axis filter (no magnetometer)
and reads the sagittal tilt from the filter's direction of "up" in the sensor frame ``u_s``:
``φ = atan2(u_x, u_y)`` — at rest the specific force is ``G·u_s = G (sin φ, cos φ, 0)`` (docs/conventions.md).

Register them next to the core's methods with :func:`register_ahrs_baselines` (names ``"imufusion"``,
``"madgwick"``, ``"mahony"``).
"""

from __future__ import annotations

import importlib
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gaitcore.conventions import G_MPS2
from gaitcore.estimators.base import mounting_angle_from_standing, register_estimator
from gaitcore.types import SegmentSignals, TiltEstimate

FloatArray = NDArray[np.float64]


def _package(signals: SegmentSignals, up_sensor: FloatArray) -> TiltEstimate:
    """Build a TiltEstimate from the (n, 3) up-direction in the sensor frame."""
    n = signals.n_samples
    phi = np.arctan2(up_sensor[:, 0], up_sensor[:, 1])
    # Keep φ continuous (no ±π jumps) so downstream differences behave.
    phi = np.unwrap(phi)
    residual = np.column_stack(
        (signals.acc_x_mps2 - G_MPS2 * np.sin(phi), signals.acc_y_mps2 - G_MPS2 * np.cos(phi))
    )
    psi, from_standing = mounting_angle_from_standing(phi, signals)
    return TiltEstimate(
        phi_rad=np.asarray(phi, dtype=np.float64),
        bias_acc_mps2=np.full((n, 2), np.nan),
        bias_gyr_z_radps=np.full(n, np.nan),
        region=np.full(n, -1, dtype=np.int8),
        residual_mps2=residual,
        mounting_angle_rad=psi,
        mounting_from_standing=from_standing,
    )


def _quat_to_matrix(q_wxyz: FloatArray) -> FloatArray:
    """Rotation matrices (n, 3, 3) of unit quaternions (n, 4) [w, x, y, z] (sensor → earth)."""
    w, x, y, z = (q_wxyz[:, i] for i in range(4))
    R = np.empty((q_wxyz.shape[0], 3, 3))
    R[:, 0, 0] = 1 - 2 * (y * y + z * z)
    R[:, 0, 1] = 2 * (x * y - w * z)
    R[:, 0, 2] = 2 * (x * z + w * y)
    R[:, 1, 0] = 2 * (x * y + w * z)
    R[:, 1, 1] = 1 - 2 * (x * x + z * z)
    R[:, 1, 2] = 2 * (y * z - w * x)
    R[:, 2, 0] = 2 * (x * z - w * y)
    R[:, 2, 1] = 2 * (y * z + w * x)
    R[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return R


def _q_from_acc(acc_mps2: FloatArray) -> FloatArray:
    """Quaternion [w, x, y, z] rotating the sensor's measured 'up' (acc direction) onto earth +z."""
    a = acc_mps2 / np.linalg.norm(acc_mps2)
    axis = np.cross(a, np.array([0.0, 0.0, 1.0]))
    s = float(np.linalg.norm(axis))
    c = float(a[2])
    if s < 1e-12:
        return np.array([1.0, 0.0, 0.0, 0.0]) if c > 0 else np.array([0.0, 1.0, 0.0, 0.0])
    half = 0.5 * math.atan2(s, c)
    return np.concatenate(([math.cos(half)], math.sin(half) * axis / s))


@dataclass(frozen=True)
class ImufusionConfig:
    """imufusion (x-io Fusion) AHRS settings: ``gain`` (0.5 default), ``acceleration_rejection_deg``."""

    gain: float = 0.5
    acceleration_rejection_deg: float = 10.0


class ImufusionTilt:
    """Sagittal tilt from ``imufusion.Ahrs`` (6-axis, gravity direction in the sensor frame)."""

    name = "imufusion"

    def __init__(self, config: ImufusionConfig | None = None) -> None:
        self.config = config if config is not None else ImufusionConfig()

    def estimate(self, signals: SegmentSignals) -> TiltEstimate:
        """Run Fusion sample by sample (a Python loop: bench-only)."""
        imufusion: Any = importlib.import_module("imufusion")
        ahrs = imufusion.Ahrs()
        ahrs.set_settings(
            imufusion.AhrsSettings(
                sample_rate=float(signals.sample_rate_hz),
                convention=imufusion.CONVENTION_NWU,
                gain=self.config.gain,
                gyroscope_range=2000.0,
                acceleration_rejection=self.config.acceleration_rejection_deg,
                magnetic_rejection=0.0,
                rejection_timeout=round(5 * signals.sample_rate_hz),
            )
        )
        ahrs.set_sample_period(1.0 / signals.sample_rate_hz)
        gyr_dps = np.degrees(signals.gyr_radps)
        acc_g = signals.acc_mps2 / G_MPS2
        up = np.empty((signals.n_samples, 3))
        for k in range(signals.n_samples):
            ahrs.update_no_magnetometer(gyr_dps[k], acc_g[k])
            up[k] = ahrs.get_gravity()
        return _package(signals, up)


@dataclass(frozen=True)
class AhrsFilterConfig:
    """ahrs-package filter choice and its main gain: ``filter`` "madgwick" (``gain`` = β) or "mahony" (k_P)."""

    filter: str = "madgwick"
    gain: float = 0.033


class AhrsPackageTilt:
    """Sagittal tilt from ``ahrs.filters.Madgwick`` or ``ahrs.filters.Mahony`` (batch mode, 6-axis)."""

    def __init__(self, config: AhrsFilterConfig | None = None) -> None:
        self.config = config if config is not None else AhrsFilterConfig()
        self.name = self.config.filter

    def estimate(self, signals: SegmentSignals) -> TiltEstimate:
        """Run the ahrs filter on the whole recording; q is sensor → earth (earth z up at rest)."""
        filters: Any = importlib.import_module("ahrs.filters")
        q0 = _q_from_acc(signals.acc_mps2[: max(1, round(0.1 * signals.sample_rate_hz))].mean(axis=0))
        kwargs: dict[str, Any] = {
            "gyr": signals.gyr_radps,
            "acc": signals.acc_mps2,
            "frequency": float(signals.sample_rate_hz),
            "q0": q0,
        }
        if self.config.filter == "madgwick":
            f = filters.Madgwick(gain=self.config.gain, **kwargs)
        elif self.config.filter == "mahony":
            f = filters.Mahony(k_P=self.config.gain, **kwargs)
        else:
            raise ValueError(f"unknown ahrs filter {self.config.filter!r}")
        R = _quat_to_matrix(np.asarray(f.Q, dtype=np.float64))
        up = R[:, 2, :]  # Rᵀ·e_z: earth up expressed in the sensor frame
        # Guard the convention: 'up' must agree with the measured specific force on average.
        if float(np.mean(np.sum(up * signals.acc_mps2, axis=1))) < 0.0:
            up = -up
        return _package(signals, up)


def register_ahrs_baselines() -> None:
    """Add ``"imufusion"``, ``"madgwick"`` and ``"mahony"`` to the estimator registry (bench use)."""
    register_estimator("imufusion", lambda **c: ImufusionTilt(ImufusionConfig(**c)))
    register_estimator("madgwick", lambda **c: AhrsPackageTilt(AhrsFilterConfig(filter="madgwick", **c)))
    register_estimator(
        "mahony", lambda **c: AhrsPackageTilt(AhrsFilterConfig(filter="mahony", **{"gain": 1.0, **c}))
    )
