"""Simple baselines behind the same interface: raw gyro integration and a complementary filter.

``"gyro"`` (:class:`GyroIntegration`)
    φ_k = φ_0 + Σ dt · (u_j − b_gz), φ_0 = accelerometer tilt at the start (``initial_tilt_rad``) — the paper's
    Fig. 11 baseline. Raw by default (b_gz = 0); ``remove_standing_bias=True`` subtracts the standing mean.
``"complementary"`` (:class:`ComplementaryFilter`)
    φ̇ = (u − b_gz) + k · wrap(atan2(acc_x, acc_y) − φ) with k ≈ 0.1 /s, forward Euler; b_gz is the standing
    mean when available (``use_standing_bias``), else 0. No accelerometer-bias model.

Both report accelerometer biases as NaN (not estimated), region −1, and the residual of the specific force
against ``(G sin φ, G cos φ)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gaitcore.conventions import G_MPS2
from gaitcore.errors import ConfigurationError
from gaitcore.estimators.base import (
    check_not_empty,
    initial_tilt_rad,
    initial_window_samples,
    mounting_angle_from_standing,
    register_estimator,
    standing_calibration,
)
from gaitcore.jit import njit
from gaitcore.types import FloatArray, SegmentSignals, TiltEstimate


@njit(cache=True, nogil=True)
def gyro_integration_kernel(
    u_radps: FloatArray, dt_s: float, phi0_rad: float, bias_radps: float, phi_out: FloatArray
) -> None:
    """Forward-Euler integration: ``phi_out[k] = phi0 + dt Σ_{j<k} (u_j − bias)``; all (n,) float64."""
    phi = phi0_rad
    for k in range(u_radps.shape[0]):
        phi_out[k] = phi
        phi += dt_s * (u_radps[k] - bias_radps)


@njit(cache=True, nogil=True)
def complementary_kernel(
    u_radps: FloatArray,
    acc_x_mps2: FloatArray,
    acc_y_mps2: FloatArray,
    dt_s: float,
    gain_per_s: float,
    phi0_rad: float,
    bias_radps: float,
    phi_out: FloatArray,
) -> None:
    """Complementary filter ``φ_{k+1} = φ_k + dt (u_k − b + k · wrap(atan2(ax_k, ay_k) − φ_k))``; (n,) arrays."""
    phi = phi0_rad
    two_pi = 2.0 * math.pi
    for k in range(u_radps.shape[0]):
        phi_out[k] = phi
        d = math.atan2(acc_x_mps2[k], acc_y_mps2[k]) - phi
        d = d - two_pi * math.floor((d + math.pi) / two_pi)
        phi += dt_s * (u_radps[k] - bias_radps + gain_per_s * d)


def _initial_tilt(signals: SegmentSignals, window_s: float, bias_radps: float) -> float:
    n0 = initial_window_samples(signals.sample_rate_hz, window_s, signals.n_samples)
    return initial_tilt_rad(
        signals.acc_x_mps2[:n0],
        signals.acc_y_mps2[:n0],
        signals.gyr_z_radps[:n0],
        1.0 / signals.sample_rate_hz,
        bias_radps,
    )


def _package(signals: SegmentSignals, phi: FloatArray, bias_gz_radps: float) -> TiltEstimate:
    n = signals.n_samples
    residual = np.column_stack(
        (signals.acc_x_mps2 - G_MPS2 * np.sin(phi), signals.acc_y_mps2 - G_MPS2 * np.cos(phi))
    )
    psi, from_standing = mounting_angle_from_standing(phi, signals)
    return TiltEstimate(
        phi_rad=phi,
        bias_acc_mps2=np.full((n, 2), np.nan),
        bias_gyr_z_radps=np.full(n, bias_gz_radps),
        region=np.full(n, -1, dtype=np.int8),
        residual_mps2=residual,
        mounting_angle_rad=psi,
        mounting_from_standing=from_standing,
    )


@dataclass(frozen=True)
class GyroIntegrationConfig:
    """Configuration of the gyro-integration baseline.

    Parameters
    ----------
    init_window_s : float
        Leading window for the initial accelerometer tilt, s.
    remove_standing_bias : bool
        Subtract the standing-period gyro mean (False: raw integration, as in the paper's Fig. 11).
    """

    init_window_s: float = 0.1
    remove_standing_bias: bool = False

    def __post_init__(self) -> None:
        """Validate the fields."""
        if not self.init_window_s > 0.0:
            raise ConfigurationError("init_window_s must be > 0")


class GyroIntegration:
    """Raw gyro integration from the initial accelerometer tilt (``method="gyro"``)."""

    name = "gyro"

    def __init__(self, config: GyroIntegrationConfig | None = None) -> None:
        self.config = config if config is not None else GyroIntegrationConfig()

    def estimate(self, signals: SegmentSignals) -> TiltEstimate:
        """Integrate gyr_z from the initial accelerometer tilt; see the module docstring."""
        check_not_empty(signals)
        cal = standing_calibration(signals) if self.config.remove_standing_bias else None
        bias = 0.0 if cal is None else cal.bias_gyr_z_radps
        phi = np.empty(signals.n_samples)
        gyro_integration_kernel(
            np.ascontiguousarray(signals.gyr_z_radps),
            1.0 / signals.sample_rate_hz,
            _initial_tilt(signals, self.config.init_window_s, bias),
            bias,
            phi,
        )
        return _package(signals, phi, bias)


@dataclass(frozen=True)
class ComplementaryConfig:
    """Configuration of the complementary-filter baseline.

    Parameters
    ----------
    gain_per_s : float
        Pull toward the accelerometer tilt, 1/s (≈ 0.1).
    init_window_s : float
        Leading window for the initial accelerometer tilt, s.
    use_standing_bias : bool
        Subtract the standing-period gyro mean when a standing period exists.
    """

    gain_per_s: float = 0.1
    init_window_s: float = 0.1
    use_standing_bias: bool = True

    def __post_init__(self) -> None:
        """Validate the fields."""
        if not (self.gain_per_s >= 0.0 and math.isfinite(self.gain_per_s)):
            raise ConfigurationError("gain_per_s must be finite and >= 0")
        if not self.init_window_s > 0.0:
            raise ConfigurationError("init_window_s must be > 0")


class ComplementaryFilter:
    """Gyro integration pulled gently toward the accelerometer tilt (``method="complementary"``)."""

    name = "complementary"

    def __init__(self, config: ComplementaryConfig | None = None) -> None:
        self.config = config if config is not None else ComplementaryConfig()

    def estimate(self, signals: SegmentSignals) -> TiltEstimate:
        """Run the complementary filter; see the module docstring."""
        check_not_empty(signals)
        rate = signals.sample_rate_hz
        if self.config.gain_per_s * (1.0 / rate) >= 1.0:
            raise ConfigurationError("complementary gain_per_s · dt must be < 1 for a stable discrete filter")
        cal = standing_calibration(signals) if self.config.use_standing_bias else None
        bias = 0.0 if cal is None else cal.bias_gyr_z_radps
        phi = np.empty(signals.n_samples)
        complementary_kernel(
            np.ascontiguousarray(signals.gyr_z_radps),
            np.ascontiguousarray(signals.acc_x_mps2),
            np.ascontiguousarray(signals.acc_y_mps2),
            1.0 / rate,
            float(self.config.gain_per_s),
            _initial_tilt(signals, self.config.init_window_s, bias),
            bias,
            phi,
        )
        return _package(signals, phi, bias)


def _gyro_factory(**config: object) -> GyroIntegration:
    return GyroIntegration(GyroIntegrationConfig(**config))  # type: ignore[arg-type]


def _complementary_factory(**config: object) -> ComplementaryFilter:
    return ComplementaryFilter(ComplementaryConfig(**config))  # type: ignore[arg-type]


register_estimator("gyro", _gyro_factory)
register_estimator("complementary", _complementary_factory)
