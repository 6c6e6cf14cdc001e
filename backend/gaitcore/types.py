"""Array containers shared by the core's kernels (frozen; shapes and units in the field names).

Conventions: ``docs/conventions.md``. ``n`` is the number of samples of one sensor stream.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from gaitcore.errors import SignalError

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
IntArray = NDArray[np.int64]
Segment = Literal["shank", "thigh"]


def _check_1d(name: str, values: FloatArray, n: int) -> None:
    if values.shape != (n,):
        raise SignalError(f"{name}: expected shape ({n},), got {values.shape}")
    if not np.all(np.isfinite(values)):
        raise SignalError(f"{name}: contains NaN or infinite values")


@dataclass(frozen=True)
class SegmentSignals:
    """One sensor's signals, already rotated into its *sagittal sensor frame*.

    x, y in the sagittal plane, z the lateral axis pointing to the subject's right, as produced by
    :mod:`gaitcore.calibration`.

    Parameters
    ----------
    time_s : (n,) float64
        Sample times, strictly increasing, uniformly spaced at ``sample_rate_hz``.
    acc_mps2 : (n, 3) float64
        Specific force in the sagittal sensor frame, m/s² (at rest an axis pointing up reads +G).
    gyr_radps : (n, 3) float64
        Angular rate in the sagittal sensor frame, rad/s; column 2 is the sagittal rate φ̇ (+ bias).
    sample_rate_hz : float
        Uniform sample rate.
    segment : {"shank", "thigh"}
        Which limb segment carries the sensor.
    standing : (n,) bool, optional
        Samples known (or detected) to be quiet standing; used for calibration and bias start values.
    """

    time_s: FloatArray
    acc_mps2: FloatArray
    gyr_radps: FloatArray
    sample_rate_hz: float
    segment: Segment
    standing: BoolArray | None = field(default=None)

    def __post_init__(self) -> None:
        """Validate the fields."""
        n = self.time_s.shape[0]
        _check_1d("time_s", self.time_s, n)
        for name in ("acc_mps2", "gyr_radps"):
            arr = getattr(self, name)
            if arr.shape != (n, 3):
                raise SignalError(f"{name}: expected shape ({n}, 3), got {arr.shape}")
            if not np.all(np.isfinite(arr)):
                raise SignalError(f"{name}: contains NaN or infinite values")
        if not self.sample_rate_hz > 0:
            raise SignalError(f"sample_rate_hz: expected > 0, got {self.sample_rate_hz}")
        if self.standing is not None and self.standing.shape != (n,):
            raise SignalError(f"standing: expected shape ({n},), got {self.standing.shape}")

    @property
    def n_samples(self) -> int:
        """Number of samples ``n``."""
        return int(self.time_s.shape[0])

    def head(self, k: int) -> SegmentSignals:
        """The first ``k`` samples (all of them when there are not more), standing mask included."""
        if k >= self.n_samples:
            return self
        standing = None if self.standing is None else self.standing[:k]
        return SegmentSignals(
            self.time_s[:k],
            self.acc_mps2[:k],
            self.gyr_radps[:k],
            self.sample_rate_hz,
            self.segment,
            standing,
        )

    @property
    def acc_x_mps2(self) -> FloatArray:
        """Sagittal-plane x specific force, (n,) m/s²."""
        return self.acc_mps2[:, 0]

    @property
    def acc_y_mps2(self) -> FloatArray:
        """Sagittal-plane y specific force, (n,) m/s²."""
        return self.acc_mps2[:, 1]

    @property
    def gyr_z_radps(self) -> FloatArray:
        """Sagittal angular rate (+ bias), (n,) rad/s."""
        return self.gyr_radps[:, 2]


@dataclass(frozen=True)
class TiltEstimate:
    """Per-sample output of a tilt/bias estimator for one sensor.

    Parameters
    ----------
    phi_rad : (n,) float64
        Estimated sensor orientation φ = θ + ψ in the sagittal plane, rad.
    bias_acc_mps2 : (n, 2) float64
        Estimated accelerometer biases (b_ax, b_ay) in the sagittal sensor frame, m/s² (NaN where the
        method does not estimate that bias).
    bias_gyr_z_radps : (n,) float64
        Estimated sagittal gyro bias b_gz, rad/s.
    region : (n,) int8
        Active gain region (0, 1, 2 for R1, R2, R3) for switched-gain methods; -1 where not applicable.
    residual_mps2 : (n, 2) float64
        Output residual y − ŷ used by the correction, m/s².
    mounting_angle_rad : float
        Mounting angle ψ used to report θ = φ − ψ (NaN when no standing period gave one; then θ = φ).
    mounting_from_standing : bool
        True when ψ was estimated from a standing period; False when it was assumed 0.
    """

    phi_rad: FloatArray
    bias_acc_mps2: FloatArray
    bias_gyr_z_radps: FloatArray
    region: NDArray[np.int8]
    residual_mps2: FloatArray
    mounting_angle_rad: float
    mounting_from_standing: bool

    @property
    def tilt_rad(self) -> FloatArray:
        """Segment tilt θ = φ − ψ, (n,) rad (ψ = 0 when unknown)."""
        psi = 0.0 if np.isnan(self.mounting_angle_rad) else self.mounting_angle_rad
        return self.phi_rad - psi
