"""The paper's switched-gain nonlinear observer (Nouriani, McGovern & Rajamani, Section II), ``method="paper"``.

Observer (our conventions, :mod:`gaitcore.lmi`)::

    x̂ = (φ̂, b̂_ax, b̂_ay, b̂_gz),   x̂̇ = A x̂ + B u + L_r (y − C x̂ − h(φ̂)),   h(φ) = (G sin φ, G cos φ)

discretised with forward Euler at the recording's rate (the same discretisation whose error dynamics
:func:`gaitcore.lmi.design_gains` checks)::

    e_k     = y_k − (b̂_ax,k + G sin φ̂_k, b̂_ay,k + G cos φ̂_k)          (residual, reported)
    x̂_{k+1} = x̂_k + dt · (A x̂_k + B u_k + L_{r_k} e_k)

``y`` is the accelerometer's sagittal specific force, low-pass filtered first (the paper's remark: a causal
2nd-order Butterworth by default). ``r_k`` is the active region: the one containing φ̂_k, switched with a
hysteresis band around each threshold (the middle of the regions' overlap) and a minimum dwell time.
Reported per sample: φ̂_k, b̂_k, r_k (int8, 0 = R1) and the residual e_k (of the filtered y).

States the certified design does not estimate keep their start value: b̂_ay is never estimated (it is held
at the standing calibration, else 0, and reported as that constant), and in R2 b̂_ax is held at its last
value. Start values: biases from :func:`~gaitcore.estimators.base.standing_calibration` when a standing
period exists (else 0); φ̂_0 from the bias-corrected filtered specific force over the first ``init_window_s``
(:func:`~gaitcore.estimators.base.initial_tilt_rad`: each sample's tilt carried back to t₀ with the gyro).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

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
from gaitcore.lmi import LmiDesignConfig, SwitchedGains, design_gains
from gaitcore.types import FloatArray, SegmentSignals, TiltEstimate


@dataclass(frozen=True)
class PaperObserverConfig:
    """Frozen configuration of :class:`PaperObserver`.

    Parameters
    ----------
    lmi : LmiDesignConfig
        Gain design (regions, σ, formulation). ``formulation="printed"`` is infeasible and is refused.
    hysteresis_rad : float
        Half-width of the hysteresis band around each switching threshold, rad; must fit inside the overlap
        of the adjacent design regions (so the active gain is always used inside its certified sector).
    dwell_time_s : float
        Minimum time between two switches, s.
    lowpass_cutoff_hz : float or None
        Cutoff of the causal Butterworth low-pass applied to y (acc_x, acc_y) before the observer;
        None disables it.
    lowpass_order : int
        Order of that filter.
    init_window_s : float
        Leading window averaged for φ̂_0, s.
    """

    lmi: LmiDesignConfig = field(default_factory=LmiDesignConfig)
    hysteresis_rad: float = math.radians(2.0)
    dwell_time_s: float = 0.2
    lowpass_cutoff_hz: float | None = 1.5
    lowpass_order: int = 2
    init_window_s: float = 0.1

    def __post_init__(self) -> None:
        """Validate the fields."""
        if self.lmi.formulation != "feasible":
            raise ConfigurationError(
                "PaperObserver needs certified gains: the printed LMI (24) is infeasible (unobservable mode); "
                "use LmiDesignConfig(formulation='feasible') and inspect design_gains() for the printed one"
            )
        if not (self.hysteresis_rad >= 0.0 and math.isfinite(self.hysteresis_rad)):
            raise ConfigurationError("hysteresis_rad must be finite and >= 0")
        for half in self.lmi.overlap_half_widths_rad:
            if self.hysteresis_rad > half + 1e-12:
                raise ConfigurationError(
                    f"hysteresis_rad={self.hysteresis_rad:.4f} exceeds the half-overlap {half:.4f} rad of two "
                    "design regions: the active gain would run outside its certified sector"
                )
        if not (self.dwell_time_s >= 0.0 and math.isfinite(self.dwell_time_s)):
            raise ConfigurationError("dwell_time_s must be finite and >= 0")
        if self.lowpass_cutoff_hz is not None and not self.lowpass_cutoff_hz > 0.0:
            raise ConfigurationError("lowpass_cutoff_hz must be > 0 (or None to disable)")
        if self.lowpass_order < 1:
            raise ConfigurationError("lowpass_order must be >= 1")
        if not self.init_window_s > 0.0:
            raise ConfigurationError("init_window_s must be > 0")


@njit(cache=True, nogil=True)
def observer_kernel(
    u_radps: FloatArray,
    y1_mps2: FloatArray,
    y2_mps2: FloatArray,
    dt_s: float,
    gains: FloatArray,
    boundaries_rad: FloatArray,
    hysteresis_rad: float,
    dwell_samples: int,
    x0: FloatArray,
    region0: int,
    phi_out: FloatArray,
    bax_out: FloatArray,
    bay_out: FloatArray,
    bgz_out: FloatArray,
    region_out: NDArray[np.int8],
    res1_out: FloatArray,
    res2_out: FloatArray,
) -> None:
    """Run the forward-Euler switched-gain observer over n samples, writing into preallocated outputs.

    Parameters
    ----------
    u_radps : (n,) gyro rate gyr_z, rad/s.
    y1_mps2, y2_mps2 : (n,) (filtered) specific force along x and y, m/s².
    dt_s : sample interval, s.
    gains : (K, 4, 2) gains L of the K regions (rows φ, b_ax, b_ay, b_gz; columns y1, y2).
    boundaries_rad : (K − 1,) increasing switching thresholds, rad.
    hysteresis_rad : half-width of the band around each threshold, rad.
    dwell_samples : minimum number of samples between switches.
    x0 : (4,) initial (φ, b_ax, b_ay, b_gz).
    region0 : initial region index.
    phi_out, bax_out, bay_out, bgz_out, res1_out, res2_out : (n,) float64 outputs (state and residual at k).
    region_out : (n,) int8 output: region used from k to k + 1.
    """
    n = u_radps.shape[0]
    n_regions = gains.shape[0]
    phi = x0[0]
    bax = x0[1]
    bay = x0[2]
    bgz = x0[3]
    r = region0
    since = dwell_samples
    l00 = gains[r, 0, 0]
    l01 = gains[r, 0, 1]
    l10 = gains[r, 1, 0]
    l11 = gains[r, 1, 1]
    l20 = gains[r, 2, 0]
    l21 = gains[r, 2, 1]
    l30 = gains[r, 3, 0]
    l31 = gains[r, 3, 1]
    for k in range(n):
        if since >= dwell_samples:
            idx = 0
            for j in range(n_regions - 1):
                if phi > boundaries_rad[j]:
                    idx = j + 1
            new = r
            if idx > r:
                new = idx if phi > boundaries_rad[idx - 1] + hysteresis_rad else idx - 1
            elif idx < r:
                new = idx if phi < boundaries_rad[idx] - hysteresis_rad else idx + 1
            if new != r:
                r = new
                since = 0
                l00 = gains[r, 0, 0]
                l01 = gains[r, 0, 1]
                l10 = gains[r, 1, 0]
                l11 = gains[r, 1, 1]
                l20 = gains[r, 2, 0]
                l21 = gains[r, 2, 1]
                l30 = gains[r, 3, 0]
                l31 = gains[r, 3, 1]
        since += 1
        e1 = y1_mps2[k] - bax - G_MPS2 * math.sin(phi)
        e2 = y2_mps2[k] - bay - G_MPS2 * math.cos(phi)
        phi_out[k] = phi
        bax_out[k] = bax
        bay_out[k] = bay
        bgz_out[k] = bgz
        region_out[k] = r
        res1_out[k] = e1
        res2_out[k] = e2
        phi_next = phi + dt_s * (u_radps[k] - bgz + l00 * e1 + l01 * e2)
        bax = bax + dt_s * (l10 * e1 + l11 * e2)
        bay = bay + dt_s * (l20 * e1 + l21 * e2)
        bgz = bgz + dt_s * (l30 * e1 + l31 * e2)
        phi = phi_next


def lowpass_causal(
    values: FloatArray,
    sample_rate_hz: float,
    cutoff_hz: float,
    order: int,
    initial_value: FloatArray | None = None,
) -> FloatArray:
    """Causal Butterworth low-pass along axis 0, started in steady state at ``initial_value``.

    Parameters
    ----------
    values : (n,) or (n, c) float64
    sample_rate_hz, cutoff_hz : float
        Must satisfy ``cutoff_hz < sample_rate_hz / 2``.
    order : int
    initial_value : scalar or (c,) float64, optional
        Steady-state start value (default: the first sample; a short leading mean avoids starting on noise).

    Returns
    -------
    Same shape as ``values``.
    """
    from scipy import signal

    if not cutoff_hz < 0.5 * sample_rate_hz:
        raise ConfigurationError(
            f"lowpass_cutoff_hz={cutoff_hz} must be below the Nyquist frequency {0.5 * sample_rate_hz} Hz"
        )
    sos = signal.butter(order, cutoff_hz, btype="low", fs=sample_rate_hz, output="sos")
    zi = signal.sosfilt_zi(sos)
    x = np.asarray(values, dtype=np.float64)
    x0 = x[0] if initial_value is None else np.asarray(initial_value, dtype=np.float64)
    zi_full = zi[:, :, None] * x0 if x.ndim == 2 else zi * x0
    out, _ = signal.sosfilt(sos, x, axis=0, zi=zi_full)
    return np.asarray(out, dtype=np.float64)


def region_of(phi_rad: float, boundaries_rad: FloatArray) -> int:
    """Index of the region containing ``phi_rad`` for the given thresholds (no hysteresis).

    Parameters
    ----------
    phi_rad : float
        Orientation φ, rad.
    boundaries_rad : (m,) float64
        The regions' boundaries, ascending, rad.

    Returns
    -------
    int
        0 … m.
    """
    return int(np.searchsorted(boundaries_rad, phi_rad, side="left"))


class PaperObserver:
    """Switched-gain LMI observer of the paper, implementing :class:`~gaitcore.estimators.base.TiltEstimator`.

    Parameters
    ----------
    config : PaperObserverConfig, optional
    """

    name = "paper"

    def __init__(self, config: PaperObserverConfig | None = None) -> None:
        self.config = config if config is not None else PaperObserverConfig()

    def gains(self, sample_rate_hz: float) -> SwitchedGains:
        """The (cached) gain design at ``sample_rate_hz``; raises when a region is not certified."""
        gains = design_gains(self.config.lmi, sample_rate_hz)
        if not gains.success:
            raise ConfigurationError(f"observer gains not certified at {sample_rate_hz} Hz: {gains.reason}")
        return gains

    def prepare_outputs(self, signals: SegmentSignals) -> FloatArray:
        """The observer's y: (n, 2) sagittal specific force (x, y), low-passed if configured, m/s².

        The filter starts in steady state at the mean of the first ``init_window_s`` (not on one noisy sample).
        """
        y = np.ascontiguousarray(signals.acc_mps2[:, :2], dtype=np.float64)
        cutoff = self.config.lowpass_cutoff_hz
        if cutoff is None:
            return y
        n0 = initial_window_samples(signals.sample_rate_hz, self.config.init_window_s, signals.n_samples)
        start = y[:n0].mean(axis=0)
        return lowpass_causal(y, signals.sample_rate_hz, cutoff, self.config.lowpass_order, start)

    def initial_state(self, signals: SegmentSignals, y_mps2: FloatArray) -> FloatArray:
        """Start state (4,) = (φ̂_0 rad, b̂_ax m/s², b̂_ay m/s², b̂_gz rad/s); see the module docstring."""
        cal = standing_calibration(signals)
        b_acc = np.zeros(2) if cal is None else cal.bias_acc_mps2
        b_gz = 0.0 if cal is None else cal.bias_gyr_z_radps
        n0 = initial_window_samples(signals.sample_rate_hz, self.config.init_window_s, signals.n_samples)
        phi0 = initial_tilt_rad(
            y_mps2[:n0, 0] - b_acc[0],
            y_mps2[:n0, 1] - b_acc[1],
            signals.gyr_z_radps[:n0],
            1.0 / signals.sample_rate_hz,
            b_gz,
        )
        return np.array([phi0, b_acc[0], b_acc[1], b_gz])

    def estimate(self, signals: SegmentSignals) -> TiltEstimate:
        """Run the observer on ``signals`` (see the module docstring for what is reported)."""
        check_not_empty(signals)
        rate = signals.sample_rate_hz
        gains = self.gains(rate)
        boundaries = np.asarray(self.config.lmi.switch_boundaries_rad, dtype=np.float64)
        y = self.prepare_outputs(signals)
        x0 = self.initial_state(signals, y)
        n = signals.n_samples
        phi = np.empty(n)
        bias_acc = np.empty((n, 2))
        bax = np.empty(n)
        bay = np.empty(n)
        bgz = np.empty(n)
        region = np.empty(n, dtype=np.int8)
        res1 = np.empty(n)
        res2 = np.empty(n)
        observer_kernel(
            np.ascontiguousarray(signals.gyr_z_radps),
            np.ascontiguousarray(y[:, 0]),
            np.ascontiguousarray(y[:, 1]),
            1.0 / rate,
            gains.gain_stack(),
            boundaries,
            float(self.config.hysteresis_rad),
            round(self.config.dwell_time_s * rate),
            x0,
            region_of(float(x0[0]), boundaries),
            phi,
            bax,
            bay,
            bgz,
            region,
            res1,
            res2,
        )
        bias_acc[:, 0] = bax
        bias_acc[:, 1] = bay
        psi, from_standing = mounting_angle_from_standing(phi, signals)
        # φ is an angle: report it in (−π, π] (the output map h is 2π-periodic, so the observer can slip cycles).
        phi = np.mod(phi + np.pi, 2.0 * np.pi) - np.pi
        return TiltEstimate(
            phi_rad=phi,
            bias_acc_mps2=bias_acc,
            bias_gyr_z_radps=bgz,
            region=region,
            residual_mps2=np.column_stack((res1, res2)),
            mounting_angle_rad=psi,
            mounting_from_standing=from_standing,
        )


def _factory(**config: object) -> PaperObserver:
    return PaperObserver(PaperObserverConfig(**config))  # type: ignore[arg-type]


register_estimator("paper", _factory)
