"""GaitLab's shipped tilt/bias estimator, ``method="best"``: 3-D gravity propagation + a smoothed planar EKF.

Everything of a recording is available after upload, so the estimator is a *batch* (offline) one:

1. **Standing start values** (:func:`~gaitcore.estimators.base.standing_calibration`): 3-axis gyro bias = mean
   rate while standing; accelerometer z offset = mean lateral specific force while standing (in the sagittal
   frame gravity has no z component at upright standing, by construction of the frame).
2. **Gravity direction, three axes** (:func:`~gaitcore.estimators._best_kernels.gravity_direction_kernel`):
   ``du/dt = −ω × u`` with all three gyro axes, u = "up" in the sagittal sensor frame. Only u's out-of-plane
   part is pulled (gently, on quasi-static samples) toward the measured specific-force direction, with an
   integral term for the residual x/y gyro biases. The kernel returns the gyro-only increment of the sagittal
   tilt ``atan2(u_x, u_y)`` per sample: ``φ̇ = ω_z − u_z (u_x ω_x + u_y ω_y) / (u_x² + u_y²)``. During a turn the
   limb rotates about the vertical; when gravity is not exactly in the sensor's sagittal plane that rotation
   changes the sagittal tilt, which a planar model (``φ̇ = ω_z``) gets wrong and this gets right.
3. **Smoothed planar EKF** (:func:`~gaitcore.estimators._best_kernels.tilt_smoother_kernel`) on
   ``x = (φ, δb_gz, b_ax, b_ay)``: forward EKF + Rauch–Tung–Striebel backward pass, measurement
   ``y = f_xy − â_dyn = (G sin φ + b_ax, G cos φ + b_ay) + v`` with a per-sample noise std
   ``σ_k = σ₀ + k_norm |‖f − â_dyn‖ − G| + k_rate |φ̇| + k_accel |φ̈|``: the accelerometer corrects the tilt
   essentially only in quasi-static phases (standing, mid-stance) and is ignored in swing and at impacts.
4. **The segment's own acceleration** ``â_dyn`` (second pass): a rigid segment rotating about a pivot at
   signed distance r along the limb has, in the sagittal sensor frame, ``a = c₁ φ̈ + c₂ φ̇²`` (tangential
   and centripetal) with ``c₁ = r (cos ψ, −sin ψ)`` and ``c₂ = r (sin ψ, cos ψ)``. The pivot differs by
   phase (the shank turns about the ankle in stance, about the knee in swing), so ``(c₁, c₂)`` are fitted
   by least squares to the first pass's residual separately for ``φ̇ ≥ 0`` and ``φ̇ < 0`` — no segment
   length or sensor position is needed.
5. **Stride-mean gravity** (:func:`stride_gravity_correction_rad`): over a stride of steady walking a limb
   point's mean acceleration is zero, so the stride-mean of ``R(φ̂)(f − b̂)`` points along gravity only if φ̂ is
   right; its direction gives the slow tilt error while walking (the thigh is never quasi-static, so the
   smoother alone lets it drift with the gyro bias between standing periods).

With the shank and thigh of one leg, :func:`gaitcore.pipeline.analyze_session` fits the knee-joint constraint
(:mod:`gaitcore.knee`) and passes its accelerometer bias — both components, which standing cannot separate —
to :meth:`BestEstimator.estimate` (``acc_bias_mps2``), and replaces ψ by one from the measured standing
posture (``BestEstimatorConfig.knee_constraint``).

Biases and when they are observable
-----------------------------------
``b_gz``
    Observable with a standing period (its mean rate) and, slowly, through the tilt's drift against the
    quasi-static accelerometer. Reported as the standing mean plus the smoothed residual δb_gz.
``b_ax``, ``b_ay``
    One gravity direction fixes only the bias component *along* gravity (through ``‖f − b‖ = G``); the
    component across gravity is indistinguishable from a tilt offset. They separate only when the limb is
    quasi-static at clearly different orientations (the data's rotation), which level walking barely
    provides (mid-stance always recurs at about the same tilt). The rule used here: a bias is reported as
    **observable** when its smoothed posterior standard deviation is at most
    ``observable_std_fraction`` × its prior standard deviation (default 0.5: the data halved the
    uncertainty). :meth:`BestEstimator.estimate_detailed` returns those flags and the standard deviations;
    the plain :class:`~gaitcore.types.TiltEstimate` always carries the estimates (never NaN).
    The unobservable across-gravity part does not hurt θ: it shifts φ during standing and walking alike, and
    θ = φ − ψ with ψ from the same standing φ.

Mounting angle ψ (single sensor): :func:`~gaitcore.estimators.base.mounting_angle_from_standing` (θ ≈ 0
while standing; the pipeline refines it with the knee constraint, see above);
without a standing period :func:`mounting_angle_from_walking` (the mean walking tilt is the segment's normative
mean, ``gaitcore.calibration.MEAN_GAIT_TILT_DEG``).

Propagation check: the 3-D propagation needs accurate x/y gyro axes. On real sensors that wobble on the limb,
or with large x/y gyro biases and no standing period to remove them (e.g. HuGaDB, 58 Hz), it can drift out
of the sagittal plane and slip whole cycles of φ. Pass 1 is therefore also run with the planar increments,
and the planar ones are used when they agree clearly better with gravity on the quasi-static samples, or
when the 3-D tilt sweeps an implausible range (``BestEstimatorConfig.planar_fallback_ratio``).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from gaitcore.calibration import MEAN_GAIT_TILT_DEG, detect_walking
from gaitcore.conventions import G_MPS2, RAD_PER_DEG
from gaitcore.errors import ConfigurationError
from gaitcore.estimators._best_kernels import (
    gravity_direction_kernel,
    measurement_kernel,
    quasi_static_kernel,
    stride_sums_kernel,
    tilt_smoother_kernel,
)
from gaitcore.estimators.base import (
    MIN_STANDING_SAMPLES,
    check_not_empty,
    initial_tilt_rad,
    initial_window_samples,
    leading_motion_samples,
    mounting_angle_from_standing,
    register_estimator,
    standing_calibration,
    standing_mask,
)
from gaitcore.integrate import add_trapezoid_correction
from gaitcore.types import BoolArray, FloatArray, SegmentSignals, TiltEstimate

_NO_CORRECTION_SIGMA_MPS2 = 1e9
"""σ used for samples that must not correct (the kernel skips σ ≥ 1e6)."""


@dataclass(frozen=True)
class BestEstimatorConfig:
    """Frozen configuration of :class:`BestEstimator` (defaults tuned on the simulated suite; see bench).

    Parameters
    ----------
    init_window_s : float
        Leading window for the start tilt (:func:`~gaitcore.estimators.base.initial_tilt_rad`), s.
    three_axis : bool
        Propagate gravity with all three gyro axes (True) or use the planar ``φ̇ = ω_z`` (False; comparison).
    planar_fallback_ratio : float
        With ``three_axis``, the planar increments are also smoothed (pass 1) and used instead when their
        quasi-static misfit (:func:`quasi_static_misfit`) is below this fraction of the 3-D one, or when the
        3-D tilt spans more than ``MAX_TILT_SPAN_RAD`` (1st–99th percentile) and the planar one does not: the 3-D
        propagation needs accurate x/y gyro axes (bias, scale, a sensor that does not wobble on the limb);
        when they are not, the accelerometer says so. 0 disables the check.
    gravity_gain_per_s : float
        Pull of gravity's out-of-plane component toward the quasi-static specific force, 1/s.
    gravity_bias_gain_per_s2 : float
        Integral gain of the residual x/y gyro biases in the 3-D stage, 1/s².
    vertical_rate_scale_radps : float
        The 3-D stage does not correct while the rate about the vertical ``ω·u`` is large compared with this
        (turns: their centripetal acceleration is lateral), rad/s; 0 disables that gate.
    quasi_static_acc_mps2 : float
        Scale of ``|‖f‖ − G|`` in the 3-D stage's quasi-static weight ``exp(−½((|‖f‖−G|/a₀)² + (‖ω‖/ω₀)²))``.
    quasi_static_rate_radps : float
        Scale ω₀ of the angular rate in that weight, rad/s.
    sigma0_mps2 : float
        Measurement-noise floor σ₀ of the smoother (sensor noise + model error at rest), m/s².
    k_norm : float
        Noise added per m/s² of ``|‖f − â_dyn‖ − G|`` (dimensionless).
    k_rate_mps2_per_radps : float
        Noise added per rad/s of sagittal rate, m/s² per rad/s.
    k_accel_mps2_per_radps2 : float
        Noise added per rad/s² of sagittal angular acceleration, m/s² per rad/s².
    gate_sigma_mps2 : float
        Samples whose σ exceeds this do not correct at all, m/s².
    dynamic_model : bool
        Fit and subtract the segment's own tangential + centripetal acceleration (second pass).
    tilt_rw_rad_rthz : float
        Tilt random walk (gyro noise + model error), rad/√s.
    gyr_bias_rw_radps_rthz : float
        Gyro-bias random walk (drift), rad/s/√s.
    acc_bias_rw_mps2_rthz : float
        Accelerometer-bias random walk (drift), m/s²/√s.
    tilt_prior_rad : float
        Prior std of the start tilt, rad.
    gyr_bias_prior_radps : float
        Prior std of the residual gyro bias without a standing period, rad/s.
    gyr_bias_prior_standing_radps : float
        Prior std of the residual gyro bias after the standing mean was removed, rad/s.
    acc_bias_prior_mps2 : float
        Prior std of each accelerometer bias, m/s² (±40 mg uniform ≈ 0.23 m/s²).
    observable_std_fraction : float
        A bias counts as observable when posterior std ≤ this × prior std.
    knee_constraint : bool
        With the shank and thigh of one leg, :func:`gaitcore.pipeline.analyze_session` replaces the
        standing mounting angles (θ = 0 assumed for each segment) by ones with the standing knee flexion
        measured through the knee-joint constraint (:mod:`gaitcore.knee`); see ``uses_knee_constraint``.
    cubic_increments : bool
        Integrate the gyro to tilt increments by the four-point (cubic) rule of :mod:`gaitcore.integrate`
        instead of the trapezoid, whose error at 50 Hz biases the tilt and the knee constraint's biases even
        with ideal sensors (figures: :mod:`gaitcore.integrate`'s entry in ``docs/observer.md``).
    known_acc_bias_prior_mps2 : float
        Prior std of the accelerometer biases when a known bias is passed to :meth:`BestEstimator.estimate`
        (the knee constraint's, good to a few hundredths of m/s² on the simulated suite), m/s².
    stride_gravity : bool
        Correct the slow tilt error while walking from the stride-mean specific force
        (:func:`stride_gravity_correction_rad`).
    stride_gravity_yaw_max_radps : float
        Stride windows whose mean rate about the vertical exceeds this are not used (turns), rad/s.
    stride_gravity_median_strides : int
        Running-median length over the per-stride tilt errors (odd), strides.
    stride_gravity_max_rad : float
        Per-stride errors larger than this are discarded (not steady walking), rad. 30°: the error the
        correction must catch grows with the time since the last standing period (a shank's sagittal gyro
        bias is hardly observable while walking), so a tighter gate drops the long walks that need it most.
    stride_gravity_short_bout_spread_rad : float
        A walking bout of only three usable strides is used only if their per-stride errors agree within
        this, rad: with one of them disturbed (a trip in a short walk) the median of three is a wrong value
        as often as not, and a short walk between two standing periods has not drifted far (the smoother's
        standing anchors hold it). Longer bouts are median-filtered.
    stride_gravity_ramp_s : float
        The correction ramps to 0 over this long beyond a bout's first and last stride where the bout meets
        standing (across a turn it is carried over instead), s.
    model_window_motion_s : float
        > 0: pass 1 — the propagation check and the dynamic-model fit — runs on the recording's leading part
        that holds this much limb motion (:func:`~gaitcore.estimators.base.leading_motion_samples`), and the
        whole recording is then smoothed once with what it chose: a sensor's mounting, lever arm and gyro
        axes do not change within a recording, and an hour costs one smoother pass instead of three. In
        simulated continuous walks of 5–16 minutes the window and the whole recording give the same θ to
        0.02°. ≤ 0: pass 1 on the whole recording. Recordings shorter than the window are not affected.
    """

    init_window_s: float = 0.1
    three_axis: bool = True
    planar_fallback_ratio: float = 0.85
    gravity_gain_per_s: float = 0.5
    gravity_bias_gain_per_s2: float = 0.01
    vertical_rate_scale_radps: float = 0.3
    quasi_static_acc_mps2: float = 0.5
    quasi_static_rate_radps: float = 0.5
    sigma0_mps2: float = 0.05
    k_norm: float = 2.0
    k_rate_mps2_per_radps: float = 20.0
    k_accel_mps2_per_radps2: float = 0.5
    gate_sigma_mps2: float = 50.0
    dynamic_model: bool = True
    tilt_rw_rad_rthz: float = 0.1 * RAD_PER_DEG
    gyr_bias_rw_radps_rthz: float = 0.005 * RAD_PER_DEG
    acc_bias_rw_mps2_rthz: float = 1e-3
    tilt_prior_rad: float = 0.2
    gyr_bias_prior_radps: float = 3.0 * RAD_PER_DEG
    gyr_bias_prior_standing_radps: float = 0.05 * RAD_PER_DEG
    acc_bias_prior_mps2: float = 0.25
    observable_std_fraction: float = 0.5
    knee_constraint: bool = True
    cubic_increments: bool = True
    known_acc_bias_prior_mps2: float = 0.05
    stride_gravity: bool = True
    stride_gravity_yaw_max_radps: float = 0.2
    stride_gravity_median_strides: int = 7
    stride_gravity_max_rad: float = 30.0 * RAD_PER_DEG
    stride_gravity_short_bout_spread_rad: float = 3.0 * RAD_PER_DEG
    stride_gravity_ramp_s: float = 1.0
    model_window_motion_s: float = 120.0

    def __post_init__(self) -> None:
        """Validate the fields."""
        positive = {
            "init_window_s": self.init_window_s,
            "quasi_static_acc_mps2": self.quasi_static_acc_mps2,
            "quasi_static_rate_radps": self.quasi_static_rate_radps,
            "sigma0_mps2": self.sigma0_mps2,
            "gate_sigma_mps2": self.gate_sigma_mps2,
            "tilt_rw_rad_rthz": self.tilt_rw_rad_rthz,
            "tilt_prior_rad": self.tilt_prior_rad,
            "gyr_bias_prior_radps": self.gyr_bias_prior_radps,
            "gyr_bias_prior_standing_radps": self.gyr_bias_prior_standing_radps,
            "acc_bias_prior_mps2": self.acc_bias_prior_mps2,
            "known_acc_bias_prior_mps2": self.known_acc_bias_prior_mps2,
            "stride_gravity_yaw_max_radps": self.stride_gravity_yaw_max_radps,
            "stride_gravity_max_rad": self.stride_gravity_max_rad,
            "stride_gravity_short_bout_spread_rad": self.stride_gravity_short_bout_spread_rad,
            "stride_gravity_ramp_s": self.stride_gravity_ramp_s,
            "observable_std_fraction": self.observable_std_fraction,
        }
        for name, value in positive.items():
            if not (math.isfinite(value) and value > 0.0):
                raise ConfigurationError(
                    f"BestEstimatorConfig.{name}: expected a finite value > 0, got {value}"
                )
        nonneg = {
            "gravity_gain_per_s": self.gravity_gain_per_s,
            "gravity_bias_gain_per_s2": self.gravity_bias_gain_per_s2,
            "k_norm": self.k_norm,
            "model_window_motion_s": self.model_window_motion_s,
            "planar_fallback_ratio": self.planar_fallback_ratio,
            "k_rate_mps2_per_radps": self.k_rate_mps2_per_radps,
            "k_accel_mps2_per_radps2": self.k_accel_mps2_per_radps2,
            "gyr_bias_rw_radps_rthz": self.gyr_bias_rw_radps_rthz,
            "acc_bias_rw_mps2_rthz": self.acc_bias_rw_mps2_rthz,
        }
        for name, value in nonneg.items():
            if not (math.isfinite(value) and value >= 0.0):
                raise ConfigurationError(
                    f"BestEstimatorConfig.{name}: expected a finite value >= 0, got {value}"
                )
        if self.stride_gravity_median_strides < 1 or self.stride_gravity_median_strides % 2 == 0:
            raise ConfigurationError(
                "BestEstimatorConfig.stride_gravity_median_strides: expected an odd number >= 1, "
                f"got {self.stride_gravity_median_strides}"
            )


@dataclass(frozen=True)
class BestEstimate:
    """The :class:`~gaitcore.types.TiltEstimate` plus what only ``"best"`` knows.

    Parameters
    ----------
    tilt : TiltEstimate
        The per-sample estimate (φ, biases, residual, ψ).
    bias_acc_std_mps2 : (n, 2) float64
        Smoothed posterior std of (b_ax, b_ay), m/s².
    bias_gyr_z_std_radps : (n,) float64
        Smoothed posterior std of b_gz, rad/s.
    phi_std_rad : (n,) float64
        Smoothed posterior std of φ, rad.
    bias_acc_observable : (2,) bool
        Whether b_ax, b_ay were observable (rule in the module docstring; judged at the last sample).
    bias_gyr_z_observable : bool
        Whether b_gz was observable.
    dynamic_coefficients_m : (2, 2, 2) float64
        Fitted ``[phase, (c₁, c₂), (x, y)]`` of ``â_dyn = c₁ φ̈ + c₂ φ̇²`` (phase 0: φ̇ ≥ 0, 1: φ̇ < 0), m
        (zeros without the dynamic model).
    quasi_static_weight : (n,) float64
        3-D stage weight in [0, 1].
    planar_propagation : bool
        The planar increments ``φ̇ = ω_z`` were used (``three_axis=False``, or the 3-D propagation was less
        consistent with gravity; see ``BestEstimatorConfig.planar_fallback_ratio``).
    propagation_misfit : (float, float)
        :func:`quasi_static_misfit` of pass 1 with the 3-D and the planar increments (NaN when not compared).
    """

    tilt: TiltEstimate
    bias_acc_std_mps2: FloatArray
    bias_gyr_z_std_radps: FloatArray
    phi_std_rad: FloatArray
    bias_acc_observable: BoolArray
    bias_gyr_z_observable: bool
    dynamic_coefficients_m: FloatArray
    quasi_static_weight: FloatArray
    planar_propagation: bool = False
    propagation_misfit: tuple[float, float] = (math.nan, math.nan)


def _rate_and_accel(dphi_rad: FloatArray, dt_s: float) -> tuple[FloatArray, FloatArray]:
    """Sagittal rate (n,) rad/s and angular acceleration (n,) rad/s² from per-sample increments."""
    rate = dphi_rad / dt_s
    accel = np.gradient(rate, dt_s) if rate.shape[0] > 1 else np.zeros_like(rate)
    return rate, np.asarray(accel, dtype=np.float64)


MAX_TILT_SPAN_RAD = math.pi
"""A shank or thigh does not sweep more than 180° (1st–99th percentile of φ) in any gait or transfer; a wider
unwrapped φ means the propagation slipped (cycle slips, drift)."""


def _tilt_span_rad(phi_rad: FloatArray) -> float:
    """1st–99th percentile span of an unwrapped tilt (n,), rad."""
    lo, hi = np.percentile(phi_rad, [1.0, 99.0])
    return float(hi - lo)


def mounting_angle_from_walking(phi_rad: FloatArray, signals: SegmentSignals) -> float:
    """Mounting angle ψ without a standing period: the mean walking tilt is the segment's normative θ̄.

    ``ψ = circmean(φ̂ over walking) − θ̄`` with θ̄ = ``MEAN_GAIT_TILT_DEG[segment]`` (shank −15°, thigh +8°,
    see :mod:`gaitcore.calibration`). The calibration already rotates the frame so that the *mean specific
    force* reads θ̄; this makes the *estimated* tilt's mean θ̄ as well (the two differ where the smoother's
    accelerometer biases, clipping or the gait's own mean acceleration shift the mean specific force).

    Parameters
    ----------
    phi_rad : (n,) float64
        Estimated φ = θ + ψ, rad.
    signals : SegmentSignals

    Returns
    -------
    float
        ψ, rad; NaN with fewer than ``MIN_STANDING_SAMPLES`` walking samples.
    """
    walking = detect_walking(signals.gyr_radps, signals.sample_rate_hz)
    if int(np.count_nonzero(walking)) < MIN_STANDING_SAMPLES:
        return math.nan
    phi = phi_rad[walking]
    mean = math.atan2(float(np.sin(phi).mean()), float(np.cos(phi).mean()))
    return mean - math.radians(MEAN_GAIT_TILT_DEG[signals.segment])


def quasi_static_misfit(residual_mps2: FloatArray, sigma_mps2: FloatArray) -> float:
    """RMS of the normalised smoother residual ``‖res‖ / σ`` over the samples that corrected (σ < 1e6).

    Parameters
    ----------
    residual_mps2 : (n, 2) float64
        ``y − h(x̂)`` of a smoothed pass, m/s².
    sigma_mps2 : (n,) float64
        The per-sample measurement noise std used in that pass, m/s².

    Returns
    -------
    float
        Dimensionless; ≈ 1 when the gyro-propagated tilt agrees with gravity as well as the noise model
        says it can; ``inf`` when no sample corrected.
    """
    use = sigma_mps2 < 1e6
    if not use.any():
        return math.inf
    z = (residual_mps2[use, 0] ** 2 + residual_mps2[use, 1] ** 2) / sigma_mps2[use] ** 2
    return float(np.sqrt(np.mean(z)))


def fit_dynamic_coefficients(
    residual_mps2: FloatArray, rate_radps: FloatArray, accel_radps2: FloatArray, use: BoolArray
) -> FloatArray:
    """Least-squares ``residual ≈ c₁ φ̈ + c₂ φ̇² + c₀`` per rate sign; returns (2, 2, 2) ``[phase, (c₁, c₂), xy]``.

    Parameters
    ----------
    residual_mps2 : (n, 2) float64
        ``f_xy − G (sin φ̂, cos φ̂) − b̂`` of a first pass, m/s².
    rate_radps, accel_radps2 : (n,) float64
        φ̇ and φ̈.
    use : (n,) bool
        Samples to fit (moving, not saturated, …).

    Returns
    -------
    (2, 2, 2) float64
        Zeros for a phase with fewer than 20 samples.
    """
    out = np.zeros((2, 2, 2))
    for phase in range(2):
        sel = use & ((rate_radps >= 0.0) if phase == 0 else (rate_radps < 0.0))
        if int(np.count_nonzero(sel)) < 20:
            continue
        A = np.column_stack((accel_radps2[sel], rate_radps[sel] ** 2, np.ones(int(np.count_nonzero(sel)))))
        coef, *_ = np.linalg.lstsq(A, residual_mps2[sel], rcond=None)
        out[phase] = coef[:2]
    return out


def predict_dynamic_mps2(
    coefficients_m: FloatArray, rate_radps: FloatArray, accel_radps2: FloatArray
) -> FloatArray:
    """Predict the dynamic acceleration ``â_dyn = c₁ φ̈ + c₂ φ̇²`` from fitted coefficients.

    Parameters
    ----------
    coefficients_m : (2, 2, 2) float64
        ``[phase (φ̇ ≥ 0, φ̇ < 0), (c₁, c₂), xy]`` from :func:`fit_dynamic_coefficients`, m.
    rate_radps : (n,) float64
        φ̇, rad/s.
    accel_radps2 : (n,) float64
        φ̈, rad/s².

    Returns
    -------
    (n, 2) float64
        ``â_dyn`` in the sagittal sensor frame, m/s².
    """
    pos = rate_radps >= 0.0
    rate2 = rate_radps**2
    out = np.empty((rate_radps.shape[0], 2))
    for j in range(2):  # per axis, without (n, 2, 2) temporaries
        c1 = np.where(pos, coefficients_m[0, 0, j], coefficients_m[1, 0, j])
        c2 = np.where(pos, coefficients_m[0, 1, j], coefficients_m[1, 1, j])
        out[:, j] = c1 * accel_radps2 + c2 * rate2
    return out


STRIDE_SWING_MIN_DEG = 12.0
"""A lobe of the segment's rate sweeping less than this does not start a stride window, deg."""


def stride_gravity_correction_rad(
    signals: SegmentSignals,
    phi_rad: FloatArray,
    bias_acc_mps2: FloatArray,
    bias_gyr_z_radps: FloatArray,
    bias_gyr_xy_radps: FloatArray,
    config: BestEstimatorConfig,
) -> FloatArray:
    """Slow tilt error of an estimate from the stride-mean specific force (the limb's mean acceleration is 0).

    Over a whole stride of steady walking every point of a limb comes back to the same velocity, so its mean
    acceleration vanishes and the mean of the specific force turned into the inertial frame with the *true*
    tilt, ``R(φ)(f − b)``, is gravity's reaction ``(0, G)``. With an estimate off by a slowly varying ε it is
    ``R(ε)(0, G)``: ``ε = atan2(−F̄_x, F̄_y)``. This observes the tilt while walking even for a segment that is
    never quasi-static (the thigh), where the smoother's gravity corrections do not reach, so gyro-bias drift
    over a long walk is corrected.

    Windows run from mid-stance to mid-stance (the midpoints between successive swing peaks of the segment's
    own rate, :func:`gaitcore.events.detect_swings`; there the sensor's velocity is small and repeats from
    stride to stride, so a change of speed biases ε least), 0.6–2.5 s long, whose mean rate about the vertical
    (the stride's heading change over its duration; a limb's own rotations about the vertical average out over
    a stride) is at most ``stride_gravity_yaw_max_radps``: a turn's centripetal acceleration does not average
    out. The per-stride ε
    are median-filtered over ``stride_gravity_median_strides`` (a bout of only three strides is used when they
    agree, ``stride_gravity_short_bout_spread_rad``), interpolated between the window centres within
    a walking bout and carried across a gap without standing (a turn: held at each side's edge value and
    interpolated between them), and ramped to 0 over ``stride_gravity_ramp_s`` towards standing (the
    smoother's own anchor) or the ends of the recording.

    Parameters
    ----------
    signals : SegmentSignals
    phi_rad : (n,) float64
        The estimate φ̂, rad.
    bias_acc_mps2 : (n, 2) or (n, 4) float64
        Its accelerometer biases (b_x, b_y), m/s²; or the smoother's states (φ, δb_gz, b_x, b_y).
    bias_gyr_z_radps : (n,) float64
        Its sagittal gyro bias, rad/s.
    bias_gyr_xy_radps : (2,) float64
        The x/y gyro bias removed (standing mean), rad/s.
    config : BestEstimatorConfig

    Returns
    -------
    (n,) float64
        ε(t) to subtract from φ̂, rad (0 outside walking bouts and with fewer than 3 usable strides).
    """
    from gaitcore.events import EventConfig, detect_swings  # local: events does not depend on the estimators

    n = signals.n_samples
    fs = signals.sample_rate_hz
    out = np.zeros(n)
    rate = signals.gyr_z_radps - bias_gyr_z_radps
    # the stride windows' own swing test (not the event detector's, which is tuned for a PD shuffler's heel
    # strikes): a thigh's small lobes are not strides
    _, _, peaks, _ = detect_swings(rate, fs, EventConfig(min_swing_deg=STRIDE_SWING_MIN_DEG))
    if peaks.shape[0] < 3:
        return out
    mid = (peaks[:-1] + peaks[1:]) // 2
    a, b = mid[:-1].astype(np.int64), mid[1:].astype(np.int64)
    length = b - a
    ok = (length >= 0.6 * fs) & (length <= 2.5 * fs)
    if int(np.count_nonzero(ok)) < 3:
        return out
    a, b = np.ascontiguousarray(a[ok]), np.ascontiguousarray(b[ok])
    sums = np.empty((a.shape[0], 3))
    stride_sums_kernel(
        np.ascontiguousarray(phi_rad, dtype=np.float64),
        np.ascontiguousarray(signals.acc_mps2, dtype=np.float64),
        np.ascontiguousarray(bias_acc_mps2, dtype=np.float64),
        0 if bias_acc_mps2.shape[1] == 2 else 2,
        np.ascontiguousarray(signals.gyr_radps, dtype=np.float64),
        np.ascontiguousarray(bias_gyr_xy_radps, dtype=np.float64),
        a, b, sums,
    )  # fmt: skip
    calm = np.abs(sums[:, 2]) <= config.stride_gravity_yaw_max_radps * (b - a)  # net heading change
    a, b, sums = a[calm], b[calm], sums[calm]
    if a.shape[0] < 3:
        return out
    eps = np.arctan2(-sums[:, 0], sums[:, 1])
    keep = np.abs(eps) <= config.stride_gravity_max_rad
    a, b, eps = a[keep], b[keep], eps[keep]
    if eps.shape[0] < 3:
        return out
    # bouts: windows that follow each other without a gap
    breaks = np.flatnonzero(a[1:] > b[:-1] + round(0.5 * fs)) + 1
    ramp = config.stride_gravity_ramp_s * fs
    h = config.stride_gravity_median_strides // 2
    bouts = [
        (lo, hi)
        for lo, hi in itertools.pairwise([0, *breaks.tolist(), eps.shape[0]])
        if hi - lo > 3
        or (hi - lo == 3 and float(np.ptp(eps[lo:hi])) <= config.stride_gravity_short_bout_spread_rad)
    ]
    standing = signals.standing
    # A gap between two bouts without standing in it (a turn, whose windows were skipped, or an irregular
    # stretch): the correction is carried across it — held at each bout's edge value and interpolated
    # between them — instead of ramping to 0 on both sides (which left the strides next to a turn with the
    # uncorrected error, the largest of the suite). Towards standing it still ramps to 0 (the smoother's own
    # gravity anchor).
    segments: list[tuple[list[float], list[float]]] = []  # (knot times, knot values) of joined bouts
    for j, (lo, hi) in enumerate(bouts):
        e = eps[lo:hi]
        padded = np.concatenate((np.full(h, np.nan), e, np.full(h, np.nan)))
        smooth = np.nanmedian(np.lib.stride_tricks.sliding_window_view(padded, 2 * h + 1), axis=1)
        centres = 0.5 * (a[lo:hi] + b[lo:hi])
        joined_before = j > 0 and _walking_gap(standing, int(b[bouts[j - 1][1] - 1]), int(a[lo]))
        joined_after = j + 1 < len(bouts) and _walking_gap(standing, int(b[hi - 1]), int(a[bouts[j + 1][0]]))
        if joined_before:
            knots_t, knots_v = segments[-1]
            knots_t.append(float(a[lo]))
            knots_v.append(float(smooth[0]))
        else:
            knots_t, knots_v = [max(0.0, float(a[lo]) - ramp)], [0.0]
            segments.append((knots_t, knots_v))
        knots_t.extend(centres.tolist())
        knots_v.extend(smooth.tolist())
        if joined_after:
            knots_t.append(float(b[hi - 1]))
            knots_v.append(float(smooth[-1]))
        else:
            knots_t.append(min(float(n - 1), float(b[hi - 1]) + ramp))
            knots_v.append(0.0)
    for knots_t, knots_v in segments:
        k = np.arange(math.ceil(knots_t[0]), math.floor(knots_t[-1]) + 1)
        out[k] = np.interp(k, np.asarray(knots_t), np.asarray(knots_v))
    return out


def _walking_gap(standing: BoolArray | None, start: int, stop: int) -> bool:
    """True when the samples between two stride-window bouts hold no standing (a turn, not a pause)."""
    if standing is None:
        return False
    return not bool(np.any(standing[start : stop + 1]))


class BestEstimator:
    """3-D gravity propagation + forward–backward EKF with quasi-static weighting (``method="best"``).

    Parameters
    ----------
    config : BestEstimatorConfig, optional
    """

    name = "best"
    thread_safe = True
    """No state beyond the frozen config: several sensors may be estimated concurrently (the kernels are nogil)."""

    def __init__(self, config: BestEstimatorConfig | None = None) -> None:
        self.config = config if config is not None else BestEstimatorConfig()

    @property
    def uses_knee_constraint(self) -> bool:
        """Whether the estimator takes the knee constraint's accelerometer biases (``config.knee_constraint``).

        The pipeline fits the knee constraint (:mod:`gaitcore.knee`) of legs with both sensors, passes its
        bias to ``estimate(signals, acc_bias_mps2=…)`` and refines ψ from the standing posture (the contract of
        an estimator that says True here).
        """
        return self.config.knee_constraint

    def estimate(
        self,
        signals: SegmentSignals,
        *,
        acc_bias_mps2: FloatArray | None = None,
        stride_gravity: bool | None = None,
    ) -> TiltEstimate:
        """Estimate φ and the biases for every sample (see the module docstring).

        Parameters
        ----------
        signals : SegmentSignals
        acc_bias_mps2 : (2,) float64, optional
            A known accelerometer bias (b_x, b_y), both components — e.g. from the knee-joint constraint
            (:func:`gaitcore.knee.fit_knee_constraint`), which separates the component across gravity that
            standing cannot. It starts the bias states (prior std ``known_acc_bias_prior_mps2``) and the 3-D
            stage; without it they start from standing (along gravity only).
        stride_gravity : bool, optional
            Overrides ``config.stride_gravity`` for this call.
        """
        tilt, _ = self._run(
            signals, detailed=False, known_acc_bias=acc_bias_mps2, stride_gravity=stride_gravity
        )
        return tilt

    # ----------------------------------------------------------------------------------------- stages
    def estimate_detailed(
        self, signals: SegmentSignals, *, acc_bias_mps2: FloatArray | None = None
    ) -> BestEstimate:
        """Like :meth:`estimate`, plus posterior stds, observability flags and the dynamic-model fit."""
        _, detailed = self._run(signals, detailed=True, known_acc_bias=acc_bias_mps2)
        assert detailed is not None
        return detailed

    def _run(
        self,
        signals: SegmentSignals,
        *,
        detailed: bool,
        known_acc_bias: FloatArray | None = None,
        stride_gravity: bool | None = None,
    ) -> tuple[TiltEstimate, BestEstimate | None]:
        """The estimate, and with ``detailed`` the :class:`BestEstimate` extras.

        The smoothed covariance is only computed with ``detailed``: the smoothed states do not depend on it.
        """
        check_not_empty(signals)
        cfg = self.config
        n = signals.n_samples
        dt = 1.0 / signals.sample_rate_hz
        acc = np.ascontiguousarray(signals.acc_mps2, dtype=np.float64)
        gyr = np.ascontiguousarray(signals.gyr_radps, dtype=np.float64)
        mask = standing_mask(signals)
        cal = standing_calibration(signals)
        gyr_bias0 = np.zeros(3) if mask is None else gyr[mask].mean(axis=0)
        acc_bias0 = np.zeros(3)
        if cal is not None and mask is not None:
            acc_bias0[:2] = cal.bias_acc_mps2
            acc_bias0[2] = float(acc[mask, 2].mean())
        known = None if known_acc_bias is None else np.asarray(known_acc_bias, dtype=np.float64).reshape(2)
        if known is not None:
            acc_bias0[:2] = known
            if mask is not None:  # plus what standing says along gravity (‖f̄ − b‖ = G), a small remainder
                f = acc[mask, :2].mean(axis=0) - known
                norm = float(np.hypot(f[0], f[1]))
                if norm > 0.0:
                    acc_bias0[:2] += (1.0 - G_MPS2 / norm) * f
        # ---- 3-D gravity direction → gyro-only sagittal increments
        n0 = initial_window_samples(signals.sample_rate_hz, cfg.init_window_s, n)
        head_acc, head_gyr = acc[:n0] - acc_bias0, gyr[:n0] - gyr_bias0
        phi0 = initial_tilt_rad(head_acc[:, 0], head_acc[:, 1], head_gyr[:, 2], dt, 0.0)
        weight = np.empty(n)
        dphi_planar = np.empty(n)
        quasi_static_kernel(
            acc, gyr, acc_bias0, gyr_bias0, dt, float(cfg.quasi_static_acc_mps2),
            float(cfg.quasi_static_rate_radps), weight, dphi_planar,
        )  # fmt: skip
        dphi = np.empty(n)
        if cfg.three_axis:
            u0 = np.array([math.sin(phi0), math.cos(phi0), 0.0])
            u_out = np.empty((0, 3))  # u and the x/y biases are not needed: not stored
            bxy = np.empty((0, 2))
            gravity_direction_kernel(
                gyr,
                acc,
                gyr_bias0,
                acc_bias0,
                weight,
                dt,
                u0,
                float(cfg.gravity_gain_per_s),
                float(cfg.gravity_bias_gain_per_s2),
                float(cfg.vertical_rate_scale_radps),
                dphi,
                u_out,
                bxy,
            )
        else:  # planar: trapezoid of ω_z
            dphi[:] = dphi_planar
        if cfg.cubic_increments:
            # the kernels integrate by the trapezoid: add the four-point rule's correction (gaitcore.integrate;
            # bias-free: both rules integrate a constant alike)
            add_trapezoid_correction(gyr[:, 2], dt, dphi, dphi_planar)
        if not detailed:  # only the detailed result reports it
            weight = weight[:0]
        rate, accel = _rate_and_accel(dphi, dt)

        # ---- smoother, pass 1 (no dynamic model), pass 2 (with it)
        x0 = np.array([phi0, 0.0, 0.0, 0.0])
        gb_prior = cfg.gyr_bias_prior_standing_radps if mask is not None else cfg.gyr_bias_prior_radps
        ab_prior = cfg.acc_bias_prior_mps2
        if known is not None:
            x0[2:4] = acc_bias0[:2]
            ab_prior = min(ab_prior, cfg.known_acc_bias_prior_mps2)
        prior_std = np.array([cfg.tilt_prior_rad, gb_prior, ab_prior, ab_prior])
        P0 = np.diag(prior_std**2)
        q = (
            np.array(
                [
                    cfg.tilt_rw_rad_rthz,
                    cfg.gyr_bias_rw_radps_rthz,
                    cfg.acc_bias_rw_mps2_rthz,
                    cfg.acc_bias_rw_mps2_rthz,
                ]
            )
            ** 2
        )
        second = cfg.dynamic_model and n > 50
        # Pass 1 (the propagation check, the dynamic-model fit) on the leading window of k samples.
        k = leading_motion_samples(dphi_planar / dt, signals.sample_rate_hz, cfg.model_window_motion_s)
        # Without a second pass, pass 1 on the whole recording is the result (its std only when detailed).
        final_in_pass1 = not second and k == n
        no_dynamics = np.zeros((2, 2, 2))

        def measurements(
            rows: int, rate_: FloatArray, accel_: FloatArray, coefficients_: FloatArray
        ) -> tuple[FloatArray, FloatArray]:
            y_, sigma_ = np.empty((rows, 2)), np.empty(rows)
            measurement_kernel(
                acc[:rows], rate_[:rows], accel_[:rows], coefficients_, cfg.sigma0_mps2, cfg.k_norm,
                cfg.k_rate_mps2_per_radps, cfg.k_accel_mps2_per_radps2, cfg.gate_sigma_mps2,
                _NO_CORRECTION_SIGMA_MPS2, y_, sigma_,
            )  # fmt: skip
            return y_, sigma_

        def smooth(
            increments: FloatArray, y: FloatArray, sig: FloatArray, with_std: bool
        ) -> tuple[FloatArray, FloatArray, FloatArray]:
            m = increments.shape[0]
            x_out, r_out = np.empty((m, 4)), np.empty((m, 2))
            s_out = np.empty((m, 4)) if with_std else np.empty((0, 4))
            tilt_smoother_kernel(increments, y, sig, dt, x0, P0, q, with_std, x_out, s_out, r_out)
            return x_out, s_out, r_out

        f_win, sigma = measurements(k, rate, accel, no_dynamics)
        x_s, std_s, res = smooth(dphi[:k], f_win, sigma, detailed and final_in_pass1)
        planar = not cfg.three_axis
        misfits = (math.nan, math.nan)
        if cfg.three_axis and cfg.planar_fallback_ratio > 0.0:
            # Is the 3-D propagation consistent with gravity? Compare with the planar model (pass 1 each).
            misfit_3d = quasi_static_misfit(res, sigma)
            span_3d = _tilt_span_rad(x_s[:, 0])
            del sigma
            if not final_in_pass1:  # only pass 1's residual is needed below: free its states (peak memory)
                x_s, std_s = x_s[:0], std_s[:0]
            rate_p, accel_p = _rate_and_accel(dphi_planar[:k], dt)
            _, sigma_p = measurements(k, rate_p, accel_p, no_dynamics)
            x_p, std_p, res_p = smooth(dphi_planar[:k], f_win, sigma_p, detailed and final_in_pass1)
            misfit_planar = quasi_static_misfit(res_p, sigma_p)
            misfits = (misfit_3d, misfit_planar)
            implausible_3d = span_3d > MAX_TILT_SPAN_RAD >= _tilt_span_rad(x_p[:, 0])
            if implausible_3d or misfit_planar < cfg.planar_fallback_ratio * misfit_3d:
                dphi = dphi_planar
                rate, accel = (rate_p, accel_p) if k == n else _rate_and_accel(dphi_planar, dt)
                x_s, std_s, res = (x_p, std_p, res_p) if final_in_pass1 else (x_p[:0], std_p[:0], res_p)
                planar = True
            del x_p, std_p, res_p, rate_p, accel_p, sigma_p
        else:
            del sigma
        del f_win
        coefficients = no_dynamics
        if second:
            use = np.ones(k, dtype=np.bool_) if mask is None else ~mask[:k]
            coefficients = fit_dynamic_coefficients(res, rate[:k], accel[:k], use)
            del x_s, std_s, res, use
            y, sigma2 = measurements(n, rate, accel, coefficients)
            del rate, accel, dphi_planar  # the smoother needs only these three below (peak memory)
            x_s, std_s, res = smooth(dphi, y, sigma2, detailed)
            del y, sigma2
        elif not final_in_pass1:  # no dynamic model: pass 1 once more, on the whole recording
            y, sigma2 = measurements(n, rate, accel, no_dynamics)
            del rate, accel, dphi_planar
            x_s, std_s, res = smooth(dphi, y, sigma2, detailed)
            del y, sigma2
        else:
            del rate, accel, dphi_planar
        del dphi  # not needed below: freed before the last stage

        phi = np.ascontiguousarray(x_s[:, 0])
        bias_gz = np.ascontiguousarray(x_s[:, 1] + gyr_bias0[2])
        if cfg.stride_gravity if stride_gravity is None else stride_gravity:
            phi -= stride_gravity_correction_rad(signals, phi, x_s, bias_gz, gyr_bias0[:2], cfg)
        psi, from_standing = mounting_angle_from_standing(phi, signals)
        if not from_standing:
            psi = mounting_angle_from_walking(phi, signals)
        tilt = TiltEstimate(
            phi_rad=phi,
            bias_acc_mps2=np.ascontiguousarray(x_s[:, 2:4]),
            bias_gyr_z_radps=bias_gz,
            region=np.full(n, -1, dtype=np.int8),
            residual_mps2=res,
            mounting_angle_rad=psi,
            mounting_from_standing=from_standing,
        )
        if not detailed:
            return tilt, None
        frac = cfg.observable_std_fraction
        return tilt, BestEstimate(
            tilt=tilt,
            bias_acc_std_mps2=np.ascontiguousarray(std_s[:, 2:4]),
            bias_gyr_z_std_radps=np.ascontiguousarray(std_s[:, 1]),
            phi_std_rad=np.ascontiguousarray(std_s[:, 0]),
            bias_acc_observable=std_s[-1, 2:4] <= frac * prior_std[2:4],
            bias_gyr_z_observable=bool(mask is not None or std_s[-1, 1] <= frac * prior_std[1]),
            dynamic_coefficients_m=coefficients,
            quasi_static_weight=weight,
            planar_propagation=planar,
            propagation_misfit=misfits,
        )


def _factory(**config: object) -> BestEstimator:
    return BestEstimator(BestEstimatorConfig(**config))  # type: ignore[arg-type]


register_estimator("best", _factory)
