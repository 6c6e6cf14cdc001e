"""Sensor-to-segment calibration: find a sensor's sagittal frame from its own 3-D signals (pure math).

Conventions: ``docs/conventions.md``. The *sagittal sensor frame* (x, y, z) has z along the limb's
sagittal rotation axis pointing to the subject's right, y = gravity's component ⟂ z ("up the limb" when
standing) and x = y × z (anterior), right-handed.

Method
------
1. **Standing** (quiet) samples: ``|‖a‖ − G|`` and ``‖ω‖`` small (0.25 s moving average), sustained ≥ 1 s.
2. **Gravity** ("up" in sensor axes): mean specific force over upright standing bouts (or, with no
   standing, over all moving samples — flagged). Quiet bouts more than 35° away from the moving mean
   (sitting) are ignored.
3. **Walking** samples: 1 s moving RMS of the gyro with its vertical component removed (turns rotate the
   limb about the vertical) above 0.3 rad/s.
4. **Sagittal axis**: principal axis (SVD) of those horizontal gyro samples while walking. A leg segment
   swings about one horizontal axis. That axis is perpendicular to the measured "up", which is gravity plus
   the accelerometer bias; it is then refined to the principal axis of the full rates over walking without
   turns, the axis the limb actually swings about, when the two are within ``AXIS_REFINE_MAX_DEG``
   (:func:`_refined_axis`).
   The sensor is *not walking-like* (:class:`CalibrationError`) when there are < 3 s of such motion, when
   the main axis carries < 70 % of the energy, when the swing is weak (< 0.5 rad/s RMS shank, < 0.3 thigh)
   or when it is not periodic at stride lags (head nods,
   sit-to-stand).
5. **Sign of z** (forward swing positive): shank and thigh both swing forward quickly (swing phase,
   ≈ 40 % of the cycle, large positive θ̇ peak) and rotate backward slowly (stance, ≈ 60 %, smaller
   negative θ̇). So with the right sign θ̇ is *positively skewed*: z is chosen so that the skewness of
   ω·z while walking is positive. ``sign_confidence`` is the fraction of 4 s walking windows whose own
   skewness agrees. Left and right sensors need no special case: each is a mirror image of the other,
   and the skewness rule is mirror-invariant because it only uses the sign of the rate.
6. **Mounting angle** ψ: the angle of gravity in the x–y plane during standing, assuming θ ≈ 0 upright.
   Because y is built from the same gravity direction, ψ ≈ 0 by construction (the frame absorbs the
   mounting); NaN when there is no standing.
7. **No standing period**: the mean specific force over walking points along the *mean gait tilt* θ̄ of the
   segment, not along the upright limb (over a stride the shank leans back by ≈ 15° on average, the thigh
   forward by ≈ 8°, ``MEAN_GAIT_TILT_DEG``). The frame is rotated about z so that the mean walking specific
   force lies at θ̄: θ = φ then holds on average without a standing period too (flagged in the warnings).
   With the shank and thigh of one leg (:func:`resolve_leg_sign`), a standing period found by only one of
   them is used for both: the knee is extended while standing, so both segments are upright at the same time
   (PD tremor or a loose strap can keep one sensor from looking quiet).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from gaitcore.conventions import G_MPS2
from gaitcore.errors import CalibrationError, SignalError
from gaitcore.jit import njit
from gaitcore.types import Segment, SegmentSignals

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

STANDING_ACC_TOL_MPS2 = 0.5
"""Quiet test: the specific force's standard deviation over the window below this, m/s²."""
STANDING_ACC_LEVEL_TOL_MPS2 = 1.0
"""Quiet test: ``|‖a‖ − G|`` below this, m/s². Wider than the variance's tolerance: a still sensor reads
‖G + b‖, and ±40 mg offsets per axis (a BMI160's; the simulator's) reach 40 · √3 ≈ 69 mg = 0.68 m/s² on
the magnitude, and a tighter level cost such a sensor its standing periods (and the 2-sensor step split its
standing anchor). Only a sustained acceleration along gravity changes ‖a‖ this much; any other motion is
caught by the variance and gyro tests."""
STANDING_GYR_TOL_RADPS = 0.25
STANDING_MIN_S = 1.0
STANDING_WINDOW_S = 0.25
"""Length of the moving averages of the quiet test, s."""
WALKING_RMS_RADPS = 0.3
MIN_WALKING_S = 3.0
MIN_AXIS_DOMINANCE = 0.7
SIGN_WINDOW_S = 4.0
MIN_SWING_RMS_RADPS = {"shank": 0.5, "thigh": 0.3}
MIN_STRIDE_PERIODICITY = 0.1
STRIDE_PERIOD_RANGE_S = (0.7, 2.5)
UPRIGHT_MAX_DEG = 35.0
"""Quiet bouts whose gravity is further than this from the walking mean are not standing (sitting, lying)."""
AXIS_REFINE_TURN_RADPS = 0.2
"""Walking samples whose 1 s mean rate about the vertical stays below this (no turn) refine the sagittal axis
from the full gyro, rad/s (see :func:`calibrate_sensor`, step 4)."""
AXIS_REFINE_MAX_DEG = 4.0
"""The refined axis is used when it is at most this far from the horizontal one, deg: an accelerometer bias
``b_z`` across the limb tilts the horizontal axis by ``atan(b_z / G)`` — with ±40 mg on each of the sensor's
own axes, ``b_z`` reaches 40·√3 ≈ 69 mg when all three line up: 4.0°. Farther points at a limb whose
rotation is not one sagittal swing — yaw and roll coupled into it — and there the horizontal axis is kept."""
AXIS_REFINE_MAX_SAMPLES = 30000
"""At most this many (evenly spread) samples enter the refined axis."""
MEAN_GAIT_TILT_DEG: dict[Segment, float] = {"shank": -15.0, "thigh": 8.0}
"""Mean segment tilt θ̄ over a stride of level walking (normative gait data, e.g. Winter, *Biomechanics and
Motor Control of Human Movement*: the thigh swings between about +25° and −10°, the shank between about +20°
and −50°; their difference, the mean knee flexion over a stride, is ≈ 20–25°). Used without a standing period:
the mean walking specific force then points at θ̄, not at the limb's upright direction."""


@dataclass(frozen=True)
class SensorCalibration:
    """Rotation of one sensor into its sagittal sensor frame, and what the calibration found.

    Parameters
    ----------
    sensor_to_sagittal : (3, 3) float64
        Rotation matrix R with ``v_sagittal = R @ v_sensor``; rows are the x, y, z axes in sensor coordinates.
    mounting_angle_rad : float
        Mounting angle ψ from standing, rad (≈ 0 by construction, see module docs); NaN without standing.
    has_standing : bool
        A standing period of ≥ 1 s was found and gave gravity's direction.
    walking_fraction : float
        Fraction of samples classified as walking, 0–1.
    sign_confidence : float
        Fraction of 4 s walking windows whose swing asymmetry agrees with the chosen sign of z, 0–1.
    axis_dominance : float
        Share of the walking gyro energy (vertical component removed) about the sagittal axis, 0–1.
    stride_periodicity : float
        Autocorrelation of the sagittal rate at stride-like lags (see :func:`stride_periodicity`).
    warnings : tuple of str
        Findings worth showing (no standing, tilted axis, weak sign, ...).
    assumed_mean_tilt_rad : float
        Without a standing period: the mean walking tilt θ̄ that the frame was rotated to (the mean walking
        specific force lies at angle θ̄ from y in the x–y plane; see ``MEAN_GAIT_TILT_DEG``), rad; 0 with standing.
    """

    sensor_to_sagittal: FloatArray
    mounting_angle_rad: float
    has_standing: bool
    walking_fraction: float
    sign_confidence: float
    axis_dominance: float = 1.0
    stride_periodicity: float = 1.0
    warnings: tuple[str, ...] = field(default=())
    assumed_mean_tilt_rad: float = 0.0


@dataclass(frozen=True)
class SensorMasks:
    """Sample masks :func:`calibrate_sensor` found on one sensor's own signals, reusable downstream.

    Parameters
    ----------
    standing : (n,) bool
        :func:`detect_standing` of the sensor's signals (any quiet bout).
    moving : (n,) bool
        :func:`detect_walking` of the sensor's own gyro.
    upright : (n,) bool
        :func:`upright_standing_mask` of the sensor's signals (quiet bouts with the limb upright).
    """

    standing: BoolArray
    moving: BoolArray
    upright: BoolArray


@njit(cache=True, nogil=True)
def _uniform_filter_kernel(
    x: FloatArray, size: int, reflect: bool, out: FloatArray
) -> None:  # pragma: no cover
    """``scipy.ndimage.uniform_filter1d(x, size, mode="reflect" | "nearest")``, the same running sum."""
    n = x.shape[0]
    s1 = size // 2
    m = n + size - 1
    ext = np.empty(m)
    p = 2 * n
    for i in range(m):
        j = i - s1
        if reflect:  # half-sample symmetric: d c b a | a b c d | d c b a
            j = j % p
            if j >= n:
                j = p - 1 - j
        elif j < 0:
            j = 0
        elif j >= n:
            j = n - 1
        ext[i] = x[j]
    acc = 0.0
    for i in range(size):
        acc += ext[i]
    out[0] = acc / size
    for i in range(1, n):
        acc += ext[i + size - 1] - ext[i - 1]
        out[i] = acc / size


@njit(cache=True, nogil=True)
def _quiet_kernel(
    acc: FloatArray,
    gyr: FloatArray,
    w: int,
    g: float,
    acc_level_tol: float,
    gyr_tol: float,
    acc_var_tol: float,
    out: BoolArray,
) -> None:  # pragma: no cover - compiled
    """The quiet test of :func:`detect_standing` per sample, with numpy's exact operation order."""
    n = acc.shape[0]
    tmp = np.empty(n)
    avg = np.empty(n)
    for i in range(n):
        tmp[i] = abs(math.sqrt((acc[i, 0] * acc[i, 0] + acc[i, 1] * acc[i, 1]) + acc[i, 2] * acc[i, 2]) - g)
    _uniform_filter_kernel(tmp, w, False, avg)
    for i in range(n):
        out[i] = avg[i] < acc_level_tol
    for i in range(n):
        tmp[i] = math.sqrt((gyr[i, 0] * gyr[i, 0] + gyr[i, 1] * gyr[i, 1]) + gyr[i, 2] * gyr[i, 2])
    _uniform_filter_kernel(tmp, w, False, avg)
    for i in range(n):
        out[i] = out[i] and avg[i] < gyr_tol
    means = np.empty((3, n))
    for j in range(3):
        for i in range(n):
            tmp[i] = acc[i, j]
        _uniform_filter_kernel(tmp, w, True, means[j])
    for i in range(n):
        d0 = acc[i, 0] - means[0, i]
        d1 = acc[i, 1] - means[1, i]
        d2 = acc[i, 2] - means[2, i]
        tmp[i] = (d0 * d0 + d1 * d1) + d2 * d2
    _uniform_filter_kernel(tmp, w, True, avg)
    for i in range(n):
        out[i] = out[i] and avg[i] < acc_var_tol


@njit(cache=True, nogil=True)
def _walking_kernel(
    gyr: FloatArray, centre: FloatArray, w: int, min_rms: float, out: BoolArray
) -> None:  # pragma: no cover - compiled
    """:func:`detect_walking`'s test per sample (moving mean square of ``ω − centre``), numpy's order."""
    n = gyr.shape[0]
    tmp = np.empty(n)
    avg = np.empty(n)
    for i in range(n):
        d0 = gyr[i, 0] - centre[0]
        d1 = gyr[i, 1] - centre[1]
        d2 = gyr[i, 2] - centre[2]
        tmp[i] = (d0 * d0 + d1 * d1) + d2 * d2
    _uniform_filter_kernel(tmp, w, False, avg)
    for i in range(n):
        out[i] = math.sqrt(avg[i]) > min_rms


def _moving_average(x: FloatArray, size: int, mode: str = "reflect") -> FloatArray:
    """Centred moving average of a 1-D signal (``scipy.ndimage.uniform_filter1d``, bit for bit)."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    out = np.empty(x.shape[0])
    if x.shape[0]:
        _uniform_filter_kernel(x, int(size), mode == "reflect", out)
    return out


def _check(acc_mps2: FloatArray, gyr_radps: FloatArray, sample_rate_hz: float) -> int:
    n = int(acc_mps2.shape[0])
    if acc_mps2.shape != (n, 3) or gyr_radps.shape != (n, 3):
        raise SignalError(
            f"acc_mps2 and gyr_radps: expected shapes (n, 3), got {acc_mps2.shape}, {gyr_radps.shape}"
        )
    if not (np.all(np.isfinite(acc_mps2)) and np.all(np.isfinite(gyr_radps))):
        raise SignalError("acc_mps2 / gyr_radps: contain NaN or infinite values")
    if not sample_rate_hz > 0:
        raise SignalError(f"sample_rate_hz: expected > 0, got {sample_rate_hz}")
    return n


def _runs_at_least(mask: BoolArray, min_len: int) -> BoolArray:
    d = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
    out = np.zeros(mask.shape[0], bool)
    for s, e in zip(starts, ends, strict=True):
        if e - s >= min_len:
            out[s:e] = True
    return out


def detect_standing(
    acc_mps2: FloatArray,
    gyr_radps: FloatArray,
    sample_rate_hz: float,
    *,
    acc_tol_mps2: float = STANDING_ACC_TOL_MPS2,
    gyr_tol_radps: float = STANDING_GYR_TOL_RADPS,
    min_duration_s: float = STANDING_MIN_S,
    window_s: float = STANDING_WINDOW_S,
    acc_level_tol_mps2: float = STANDING_ACC_LEVEL_TOL_MPS2,
) -> BoolArray:
    """Quiet samples of one sensor.

    Quiet: ``|‖a‖ − G| < acc_level_tol`` and ``‖ω‖ < gyr_tol`` (``window_s`` averages; the specific force's
    variance over the window below ``acc_tol²``), for ≥ ``min_duration_s``.

    Parameters
    ----------
    acc_mps2, gyr_radps : (n, 3) float64
        Specific force (m/s²) and angular rate (rad/s), any frame.
    sample_rate_hz : float
    acc_tol_mps2 : float
        The specific force's standard deviation over the window must stay below this, m/s².
    gyr_tol_radps : float
        The window's mean ‖ω‖ must stay below this, rad/s.
    min_duration_s : float
        Shortest quiet run kept, s.
    window_s : float
        Length of the moving averages, s.
    acc_level_tol_mps2 : float
        The window's mean ``|‖a‖ − G|`` must stay below this, m/s² (wide enough for the sensor's offsets,
        :data:`STANDING_ACC_LEVEL_TOL_MPS2`).

    Returns
    -------
    (n,) bool
    """
    n = _check(acc_mps2, gyr_radps, sample_rate_hz)
    w = max(1, round(window_s * sample_rate_hz))
    quiet = np.zeros(n, dtype=np.bool_)
    if n:
        _quiet_kernel(
            np.ascontiguousarray(acc_mps2, dtype=np.float64), np.ascontiguousarray(gyr_radps, dtype=np.float64),
            w, float(G_MPS2), float(acc_level_tol_mps2), float(gyr_tol_radps), float(acc_tol_mps2**2), quiet,
        )  # fmt: skip
    return _runs_at_least(quiet, round(min_duration_s * sample_rate_hz))


def detect_walking(
    gyr_radps: FloatArray,
    sample_rate_hz: float,
    *,
    min_rms_radps: float = WALKING_RMS_RADPS,
    window_s: float = 1.0,
) -> BoolArray:
    """Samples in sustained limb motion: 1 s moving RMS of ``‖ω − median ω‖`` above ``min_rms_radps``.

    Parameters
    ----------
    gyr_radps : (n, 3) float64
        Angular rate, rad/s.
    sample_rate_hz : float

    Returns
    -------
    (n,) bool
    """
    w = max(1, round(window_s * sample_rate_hz))
    gyr = np.ascontiguousarray(gyr_radps, dtype=np.float64)
    out = np.zeros(gyr.shape[0], dtype=np.bool_)
    if gyr.shape[0]:
        centre = np.array([np.median(gyr[:, j]) for j in range(3)], dtype=np.float64)  # per column: faster
        _walking_kernel(gyr, centre, w, float(min_rms_radps), out)
    return out


def _skew(x: FloatArray) -> float:
    x = x - x.mean()
    sq = x * x
    s = float(np.sqrt(np.mean(sq)))
    return float(np.mean(sq * x) / s**3) if s > 0 else 0.0


def _autocorrelation(x: FloatArray, max_lag: int) -> FloatArray:
    """``Σ_i x[i] x[i + l]`` for lags l = 0 … ``max_lag`` (the full sums), (max_lag + 1,).

    Block-wise FFT correlation: each block of L samples is correlated with itself followed by the next
    ``max_lag`` samples; the spectra are summed over blocks, so only short FFTs are needed.
    """
    n = x.shape[0]
    m = 4096
    while m < 4 * (max_lag + 1):
        m *= 2
    block = m - max_lag
    if n <= 2 * block:  # short signal: one zero-padded FFT
        m1 = 1 << int(np.ceil(np.log2(2 * n)))
        spec = np.fft.rfft(x, m1)
        return np.asarray(np.fft.irfft(spec * np.conj(spec), m1)[: max_lag + 1], dtype=np.float64)
    n_blocks = -(-n // block)
    padded = np.zeros(n_blocks * block + max_lag)
    padded[:n] = x
    heads = np.zeros((n_blocks, m))
    heads[:, :block] = padded[: n_blocks * block].reshape(n_blocks, block)
    spans = np.lib.stride_tricks.as_strided(
        padded, shape=(n_blocks, block + max_lag), strides=(block * padded.strides[0], padded.strides[0])
    )
    cross = np.sum(np.conj(np.fft.rfft(heads, axis=1)) * np.fft.rfft(spans, m, axis=1), axis=0)
    return np.asarray(np.fft.irfft(cross, m)[: max_lag + 1], dtype=np.float64)


def _window_skew_votes(x: FloatArray, win: int, sign: float) -> list[bool]:
    """``[sign(_skew(x[k:k+win])) == sign for k in range(0, x.size − win // 2, win) if x[k:k+win].size > 10]``.

    The full windows at once (rows of a reshaped view, the same two-pass moments as :func:`_skew`).
    """
    ks = range(0, x.size - win // 2, win)
    n_full = sum(1 for k in ks if k + win <= x.size) if win > 10 else 0
    votes: list[bool] = []
    if n_full:
        rows = x[: n_full * win].reshape(n_full, win)
        rows = rows - rows.mean(axis=1)[:, None]
        sq = rows * rows
        sd = np.sqrt(np.mean(sq, axis=1))
        m3 = np.mean(sq * rows, axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            sk = np.where(sd > 0, m3 / sd**3, 0.0)
        votes = [bool(v) for v in np.sign(sk) == sign]
    votes += [bool(np.sign(_skew(x[k : k + win])) == sign) for k in ks[n_full:] if x[k : k + win].size > 10]
    return votes


def stride_periodicity(rate_radps: FloatArray, sample_rate_hz: float) -> float:
    """Largest normalised autocorrelation of a rate signal at stride-like lags (0.7–2.5 s), −1–1.

    Parameters
    ----------
    rate_radps : (n,) float64
        Angular rate about one axis, rad/s.
    sample_rate_hz : float
    """
    x = rate_radps - rate_radps.mean()
    n = x.shape[0]
    lo, hi = (round(v * sample_rate_hz) for v in STRIDE_PERIOD_RANGE_S)
    if n <= lo + 1:
        return 0.0
    ac = _autocorrelation(x, min(hi, n - 1))
    if ac[0] <= 0:
        return 0.0
    return float(np.max(ac[lo:] / ac[0]))


def _frame(up: FloatArray, z: FloatArray, mean_tilt_rad: float = 0.0) -> FloatArray:
    """Rows x, y, z of the sagittal frame: z given, ``up`` (3,) at angle ``mean_tilt_rad`` from y about z.

    With ``mean_tilt_rad = 0``, y is ``up``'s component ⟂ z. Otherwise the frame is rotated about z so that
    ``up`` has the direction ``(sin θ̄, cos θ̄)`` in the x–y plane, i.e. reads as φ = θ̄.
    """
    y0 = up - (up @ z) * z
    y0 = y0 / np.linalg.norm(y0)
    x0 = np.cross(y0, z)
    c, s = np.cos(mean_tilt_rad), np.sin(mean_tilt_rad)
    # up ∥ y0 = sin θ̄ · x + cos θ̄ · y  ⇒  x = c·x0 + s·y0, y = −s·x0 + c·y0.
    x = c * x0 + s * y0
    y = -s * x0 + c * y0
    return np.vstack([x, y, z])


def _principal_axis(w: FloatArray) -> tuple[FloatArray, float]:
    """Unit eigenvector of the largest eigenvalue of the centred scatter of ``w`` (m, 3), and its energy share."""
    mean_w = w.mean(axis=0)
    scatter = w.T @ w - w.shape[0] * np.outer(mean_w, mean_w)
    energy, vectors = np.linalg.eigh(scatter)
    energy = np.maximum(energy, 0.0)
    return vectors[:, -1] / np.linalg.norm(vectors[:, -1]), float(energy[-1] / max(energy.sum(), 1e-300))


def _refined_axis(
    gyr_radps: FloatArray, up: FloatArray, walking: BoolArray, axis: FloatArray, sample_rate_hz: float
) -> FloatArray:
    """The sagittal axis from the full gyro over straight walking (step 4), else ``axis``.

    ``axis`` is the principal axis of the rates with their component along the measured "up" removed, so it is
    perpendicular to "up" by construction — but "up" is gravity *plus the accelerometer bias*: a bias ``b_z``
    across the limb tilts it, and the axis with it, by ``atan(b_z / G)``.
    The planar models then see the limb swing about an axis that is not the one it turns about: the knee
    constraint's accelerometer biases came out up to 0.02 m/s² off, and the standing bias along gravity
    missed ``b_z² / 2G``. The full rates' principal axis over walking without turns (1 s mean rate about
    "up" below ``AXIS_REFINE_TURN_RADPS``) is the axis the limb swings about; it is used when it has
    ``MIN_WALKING_S`` of samples and lies within ``AXIS_REFINE_MAX_DEG`` of ``axis``.
    """
    yaw_mean = _moving_average(gyr_radps @ up, max(1, round(sample_rate_hz)))
    idx = np.flatnonzero(walking & (np.abs(yaw_mean) < AXIS_REFINE_TURN_RADPS))
    if idx.size < MIN_WALKING_S * sample_rate_hz:
        return axis
    if idx.size > AXIS_REFINE_MAX_SAMPLES:  # evenly spread: the axis of an hour needs no 360 000 samples
        idx = idx[:: math.ceil(idx.size / AXIS_REFINE_MAX_SAMPLES)]
    full, _ = _principal_axis(gyr_radps[idx])
    if float(full @ axis) < 0.0:
        full = -full
    if float(full @ axis) < math.cos(math.radians(AXIS_REFINE_MAX_DEG)):
        return axis
    return np.asarray(full, dtype=np.float64)


def calibrate_sensor(
    acc_mps2: FloatArray, gyr_radps: FloatArray, sample_rate_hz: float, segment: Segment
) -> SensorCalibration:
    """Find the rotation from a leg sensor's own axes into its sagittal sensor frame.

    Parameters
    ----------
    acc_mps2 : (n, 3) float64
        Specific force in the sensor's own axes, m/s².
    gyr_radps : (n, 3) float64
        Angular rate in the sensor's own axes, rad/s.
    sample_rate_hz : float
        Uniform sample rate, Hz.
    segment : {"shank", "thigh"}
        The segment carrying the sensor (used in messages; the method is the same for both).

    Returns
    -------
    SensorCalibration

    Raises
    ------
    CalibrationError
        Too little walking, or the motion is not walking-like (no dominant horizontal rotation axis) —
        e.g. a head- or trunk-mounted sensor.
    """
    return calibrate_sensor_with_masks(acc_mps2, gyr_radps, sample_rate_hz, segment)[0]


def calibrate_sensor_with_masks(
    acc_mps2: FloatArray, gyr_radps: FloatArray, sample_rate_hz: float, segment: Segment
) -> tuple[SensorCalibration, SensorMasks]:
    """:func:`calibrate_sensor`, plus the standing / walking masks it found (:class:`SensorMasks`).

    Pass the masks on to :func:`to_segment_signals` and :func:`resolve_leg_sign` so that they are not
    computed again from the same signals.

    Parameters
    ----------
    acc_mps2 : (n, 3) float64
        Specific force in the sensor's own axes, m/s².
    gyr_radps : (n, 3) float64
        Angular rate in the sensor's own axes, rad/s.
    sample_rate_hz : float
        Uniform sample rate, Hz.
    segment : {"shank", "thigh"}
        The segment carrying the sensor.

    Returns
    -------
    calibration : SensorCalibration
    masks : SensorMasks
        Each mask (n,) bool.

    Raises
    ------
    CalibrationError, SignalError
        As :func:`calibrate_sensor`.
    """
    n = _check(acc_mps2, gyr_radps, sample_rate_hz)
    if segment not in ("shank", "thigh"):
        raise SignalError(f"segment: expected 'shank' or 'thigh', got {segment!r}")
    warns: list[str] = []
    # Gravity first: turns rotate the limb about the vertical, so the vertical component of the gyro is
    # removed before looking for walking and for the sagittal axis.
    standing = detect_standing(acc_mps2, gyr_radps, sample_rate_hz)
    standing_raw = standing
    upright = np.zeros(n, dtype=np.bool_)
    moving = detect_walking(gyr_radps, sample_rate_hz)
    if not moving.any():
        raise CalibrationError(
            f"{segment} sensor: not walking-like: no limb motion above {WALKING_RMS_RADPS} rad/s RMS"
        )
    walk_up = moving.astype(np.float64) @ acc_mps2 / int(np.count_nonzero(moving))
    walk_up = walk_up / np.linalg.norm(walk_up)
    has_standing = False
    up = walk_up
    if standing.any():
        d = np.diff(np.concatenate(([0], standing.astype(np.int8), [0])))
        bouts = list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1), strict=True))
        sel = np.zeros(n, bool)
        for s, e in bouts:
            g = acc_mps2[s:e].mean(axis=0)
            if float(g @ walk_up) / float(np.linalg.norm(g)) > np.cos(np.radians(UPRIGHT_MAX_DEG)):
                sel[s:e] = True
        if sel.any():
            up = acc_mps2[sel].mean(axis=0)
            up = up / np.linalg.norm(up)
            has_standing = True
            if not sel[standing].all():
                warns.append("quiet period(s) with the limb far from upright ignored (sitting?)")
            standing = sel
        else:
            warns.append(
                "quiet periods found, but none with the limb upright (sitting?); gravity taken from walking"
            )
        upright = sel
    if not has_standing:
        warns.append("no standing period: gravity direction taken from the mean acceleration while walking")
    gyr_h = gyr_radps - np.outer(gyr_radps @ up, up)
    walking = detect_walking(gyr_h, sample_rate_hz)
    n_walk = int(walking.sum())
    if n_walk < MIN_WALKING_S * sample_rate_hz:
        raise CalibrationError(
            f"{segment} sensor: not walking-like: only {n_walk / sample_rate_hz:.1f} s of limb swing above "
            f"{WALKING_RMS_RADPS} rad/s RMS about horizontal axes (need {MIN_WALKING_S:.0f} s)"
        )
    # Principal axis of the walking rotation: the eigenvector of the largest eigenvalue of the 3 × 3
    # scatter matrix of the centred rates (= the first right singular vector of the centred samples).
    axis, dominance = _principal_axis(gyr_h[walking])
    if dominance < MIN_AXIS_DOMINANCE:
        raise CalibrationError(
            f"{segment} sensor: not walking-like: no dominant horizontal rotation axis ({100 * dominance:.0f} % "
            f"of the swing about the main axis, need {100 * MIN_AXIS_DOMINANCE:.0f} %); is it on the leg?"
        )
    axis = _refined_axis(gyr_radps, up, walking, axis, sample_rate_hz)
    rate = gyr_radps @ axis
    rate_walking = rate[walking]
    amp = float(np.sqrt(np.mean(rate_walking**2)))
    min_amp = MIN_SWING_RMS_RADPS[segment]
    if amp < min_amp:
        raise CalibrationError(
            f"{segment} sensor: not walking-like: swing rate {amp:.2f} rad/s RMS while moving, a {segment} swings "
            f"at ≥ {min_amp} rad/s RMS; is it on the leg?"
        )
    periodicity = stride_periodicity(rate, sample_rate_hz)
    if periodicity < MIN_STRIDE_PERIODICITY:
        raise CalibrationError(
            f"{segment} sensor: not walking-like: the swing is not periodic (autocorrelation {periodicity:.2f} at "
            f"stride lags {STRIDE_PERIOD_RANGE_S[0]}–{STRIDE_PERIOD_RANGE_S[1]} s, need ≥ {MIN_STRIDE_PERIODICITY}); "
            "is it on the leg?"
        )
    tilt_deg = float(np.degrees(np.arcsin(min(1.0, abs(float(axis @ up))))))
    if tilt_deg > 20.0:
        warns.append(f"sagittal rotation axis {tilt_deg:.0f}° from horizontal")
    # Sign of z from the swing asymmetry (forward swing: larger, shorter positive peak).
    sk = _skew(rate_walking)
    sign = 1.0 if sk >= 0 else -1.0
    z = sign * axis
    votes = _window_skew_votes(rate_walking, int(SIGN_WINDOW_S * sample_rate_hz), sign)
    sign_confidence = float(np.mean(votes)) if votes else 0.0
    if sign_confidence < 0.7:
        warns.append(
            f"forward/backward swing sign uncertain ({100 * sign_confidence:.0f} % of walking windows agree)"
        )
    mean_tilt_rad = 0.0 if has_standing else float(np.radians(MEAN_GAIT_TILT_DEG[segment]))
    R = _frame(up, z, mean_tilt_rad)
    psi = float("nan")
    if has_standing:
        a = acc_mps2[standing].mean(axis=0) @ R.T
        psi = float(np.arctan2(a[0], a[1]))
    cal = SensorCalibration(
        sensor_to_sagittal=R,
        mounting_angle_rad=psi,
        has_standing=has_standing,
        walking_fraction=n_walk / n,
        sign_confidence=sign_confidence,
        axis_dominance=dominance,
        stride_periodicity=periodicity,
        warnings=tuple(warns),
        assumed_mean_tilt_rad=mean_tilt_rad,
    )
    return cal, SensorMasks(standing=standing_raw, moving=moving, upright=upright)


def to_segment_signals(
    acc_mps2: FloatArray,
    gyr_radps: FloatArray,
    time_s: FloatArray,
    sample_rate_hz: float,
    segment: Segment,
    calibration: SensorCalibration,
    *,
    standing: BoolArray | None = None,
) -> SegmentSignals:
    """Rotate one sensor's signals into its sagittal sensor frame.

    Parameters
    ----------
    acc_mps2, gyr_radps : (n, 3) float64
        Specific force (m/s²) and angular rate (rad/s) in the sensor's own axes.
    time_s : (n,) float64
        Uniform sample times, s.
    sample_rate_hz : float
    segment : {"shank", "thigh"}
    calibration : SensorCalibration
        From :func:`calibrate_sensor` on the same sensor.
    standing : (n,) bool, optional
        :func:`detect_standing` of these signals when already known (``SensorMasks.standing``); computed
        when None.

    Returns
    -------
    SegmentSignals
        With the detected standing mask.
    """
    _check(acc_mps2, gyr_radps, sample_rate_hz)
    if standing is None:
        standing = detect_standing(acc_mps2, gyr_radps, sample_rate_hz)
    elif standing.shape != (acc_mps2.shape[0],):
        raise SignalError(f"standing: expected shape ({acc_mps2.shape[0]},), got {standing.shape}")
    R = calibration.sensor_to_sagittal
    return SegmentSignals(
        time_s=np.asarray(time_s, dtype=np.float64),
        acc_mps2=np.ascontiguousarray(acc_mps2 @ R.T),
        gyr_radps=np.ascontiguousarray(gyr_radps @ R.T),
        sample_rate_hz=float(sample_rate_hz),
        segment=segment,
        standing=standing,
    )


KNEE_SIGN_MIN_DEG = 5.0
"""Mean knee flexion while walking must be below −this for :func:`resolve_leg_sign` to flip a leg."""


def mirror_about_y(cal: SensorCalibration, note: str) -> SensorCalibration:
    """The same calibration rotated by 180° about its y axis (x → −x, z → −z), which negates φ and ψ.

    Parameters
    ----------
    cal : SensorCalibration
    note : str
        Why it was mirrored: added to the calibration's warnings.

    Returns
    -------
    SensorCalibration
    """
    flip = np.diag([-1.0, 1.0, -1.0])
    psi = cal.mounting_angle_rad
    R = flip @ cal.sensor_to_sagittal
    if cal.assumed_mean_tilt_rad != 0.0:
        # the frame was rotated so that the mean walking gravity reads θ̄; mirrored it reads −θ̄: rotate back.
        R = _rotate_about_z(R, 2.0 * cal.assumed_mean_tilt_rad)
    return SensorCalibration(
        sensor_to_sagittal=R,
        mounting_angle_rad=psi if np.isnan(psi) else -psi,
        has_standing=cal.has_standing,
        walking_fraction=cal.walking_fraction,
        sign_confidence=cal.sign_confidence,
        axis_dominance=cal.axis_dominance,
        stride_periodicity=cal.stride_periodicity,
        warnings=(*cal.warnings, note),
        assumed_mean_tilt_rad=cal.assumed_mean_tilt_rad,
    )


def _rotate_about_z(R: FloatArray, delta_rad: float) -> FloatArray:
    """Frame rows (3, 3) rotated about their z so that every sagittal angle φ reads ``φ + delta_rad``."""
    c, s = np.cos(delta_rad), np.sin(delta_rad)
    return np.vstack([c * R[0] + s * R[1], -s * R[0] + c * R[1], R[2]])


def upright_standing_mask(acc_mps2: FloatArray, gyr_radps: FloatArray, sample_rate_hz: float) -> BoolArray:
    """Quiet bouts (:func:`detect_standing`) with gravity within ``UPRIGHT_MAX_DEG`` of the walking mean, (n,) bool.

    Parameters
    ----------
    acc_mps2, gyr_radps : (n, 3) float64
        Specific force (m/s²) and angular rate (rad/s), any frame.
    sample_rate_hz : float
    """
    standing = detect_standing(acc_mps2, gyr_radps, sample_rate_hz)
    moving = detect_walking(gyr_radps, sample_rate_hz)
    out = np.zeros(standing.shape[0], dtype=np.bool_)
    if not standing.any() or not moving.any():
        return out
    walk_up = moving.astype(np.float64) @ acc_mps2 / int(np.count_nonzero(moving))
    walk_up = walk_up / np.linalg.norm(walk_up)
    d = np.diff(np.concatenate(([0], standing.astype(np.int8), [0])))
    for b, e in zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1), strict=True):
        g = acc_mps2[b:e].mean(axis=0)
        if float(g @ walk_up) / float(np.linalg.norm(g)) > np.cos(np.radians(UPRIGHT_MAX_DEG)):
            out[b:e] = True
    return out


def _standing_from_partner(
    cal: SensorCalibration,
    acc_mps2: FloatArray,
    gyr_radps: FloatArray,
    sample_rate_hz: float,
    standing: BoolArray,
    partner: str,
    moving: BoolArray | None = None,
) -> SensorCalibration:
    """``cal`` with y from this sensor's mean specific force over the partner sensor's standing samples.

    Unchanged when that direction is not upright for this sensor (more than ``UPRIGHT_MAX_DEG`` from its own
    walking mean) or when fewer than 1 s of samples are given.
    """
    if moving is None:
        moving = detect_walking(gyr_radps, sample_rate_hz)
    if not standing.any() or not moving.any():
        return cal
    up = acc_mps2[standing].mean(axis=0)
    up = up / np.linalg.norm(up)
    walk_up = moving.astype(np.float64) @ acc_mps2 / int(np.count_nonzero(moving))
    walk_up = walk_up / np.linalg.norm(walk_up)
    if float(up @ walk_up) <= np.cos(np.radians(UPRIGHT_MAX_DEG)):
        return cal
    z = cal.sensor_to_sagittal[2]
    if abs(float(up @ z)) > np.sin(np.radians(UPRIGHT_MAX_DEG)):
        return cal
    note = f"standing period taken from the {partner} sensor of the same leg (knee extended while standing)"
    warns = (*(w for w in cal.warnings if not w.startswith("no standing period")), note)
    return SensorCalibration(
        sensor_to_sagittal=_frame(up, z),
        mounting_angle_rad=0.0,
        has_standing=True,
        walking_fraction=cal.walking_fraction,
        sign_confidence=cal.sign_confidence,
        axis_dominance=cal.axis_dominance,
        stride_periodicity=cal.stride_periodicity,
        warnings=warns,
    )


def _mean_tilt_rad(cal: SensorCalibration, acc_mps2: FloatArray, mask: BoolArray) -> float:
    """Segment tilt θ̄ = φ̄ − ψ from the direction of the mean specific force over ``mask``."""
    mean = acc_mps2[mask].mean(axis=0) @ cal.sensor_to_sagittal.T
    psi = 0.0 if np.isnan(cal.mounting_angle_rad) else cal.mounting_angle_rad
    return float(np.arctan2(mean[0], mean[1])) - psi


def mean_knee_flexion_rad(
    cal_shank: SensorCalibration,
    cal_thigh: SensorCalibration,
    acc_shank_mps2: FloatArray,
    acc_thigh_mps2: FloatArray,
    gyr_shank_radps: FloatArray,
    gyr_thigh_radps: FloatArray,
    sample_rate_hz: float,
    walking: BoolArray | None = None,
) -> float:
    """Mean knee flexion ``θ̄_thigh − θ̄_shank`` while walking, from the mean gravity direction of each sensor.

    Over whole strides a limb segment's own acceleration averages out (its velocity is periodic), so the
    mean specific force in a sensor's sagittal frame points along ``(sin φ̄, cos φ̄)``, φ̄ a mean tilt.
    Walking keeps the knee flexed on average (≈ 20–35°, in either walking direction); mirrored frames
    (φ negated) make it negative.

    Parameters
    ----------
    cal_shank, cal_thigh : SensorCalibration
        Calibrations of the shank and thigh sensors of one leg.
    acc_shank_mps2, acc_thigh_mps2 : (n, 3) float64
        Their specific forces in the sensors' own axes, m/s².
    gyr_shank_radps, gyr_thigh_radps : (n, 3) float64
        Their angular rates in the sensors' own axes, rad/s (to find the walking samples).
    sample_rate_hz : float
    walking : (n,) bool, optional
        ``detect_walking`` of the shank gyro & of the thigh gyro, when already known; computed when None.

    Returns
    -------
    float
        Mean knee flexion, rad; NaN with less than ``MIN_WALKING_S`` of walking by both sensors.
    """
    _check(acc_shank_mps2, gyr_shank_radps, sample_rate_hz)
    _check(acc_thigh_mps2, gyr_thigh_radps, sample_rate_hz)
    if walking is None:
        walking = detect_walking(gyr_shank_radps, sample_rate_hz) & detect_walking(
            gyr_thigh_radps, sample_rate_hz
        )
    if walking.sum() < MIN_WALKING_S * sample_rate_hz:
        return float("nan")
    return _mean_tilt_rad(cal_thigh, acc_thigh_mps2, walking) - _mean_tilt_rad(
        cal_shank, acc_shank_mps2, walking
    )


SHANK_MIRROR_MIN_DEG = 5.0
"""Mean walking tilt both shanks must exceed (distal end forward) for :func:`resolve_shank_pair_sign` to
flip them, deg."""


def resolve_shank_pair_sign(
    cal_left: SensorCalibration,
    cal_right: SensorCalibration,
    acc_left_mps2: FloatArray,
    acc_right_mps2: FloatArray,
    walking: BoolArray,
    sample_rate_hz: float,
) -> tuple[SensorCalibration, SensorCalibration, bool]:
    """Fix the forward/backward sign of two shank sensors without thighs from their mean walking tilt.

    The swing-asymmetry sign (:func:`calibrate_sensor`) assumes forward walking, and walking backward
    mirrors it; without a thigh there is no knee to correct it (:func:`resolve_leg_sign`). The shank leans
    back on average over a stride (``MEAN_GAIT_TILT_DEG``), and backward walking's angles are close to
    forward walking's played backward (docs/observer.md, "Walking backward"), so it leans back walking
    backward too: mirrored frames (φ negated) show it leaning *forward*. When both shanks' mean tilt while
    walking (from the mean specific force, :func:`mean_knee_flexion_rad`'s argument) exceeds
    ``SHANK_MIRROR_MIN_DEG``, both are rotated by 180° about y (:func:`mirror_about_y`). Needs a standing
    period for both (without one the frame is built to read ``MEAN_GAIT_TILT_DEG`` on average, and the
    tilt tells nothing) and ``MIN_WALKING_S`` of walking; otherwise nothing is changed.

    Parameters
    ----------
    cal_left, cal_right : SensorCalibration
        The two shank sensors' calibrations.
    acc_left_mps2, acc_right_mps2 : (n, 3) float64
        Their specific forces in the sensors' own axes on a common time base, m/s².
    walking : (n,) bool
        Samples where both walk (``detect_walking`` of each gyro, and-ed).
    sample_rate_hz : float

    Returns
    -------
    cal_left, cal_right : SensorCalibration
        Unchanged, or both flipped (with a warning added).
    flipped : bool
    """
    if not (cal_left.has_standing and cal_right.has_standing):
        return cal_left, cal_right, False
    if walking.sum() < MIN_WALKING_S * sample_rate_hz:
        return cal_left, cal_right, False
    tilt = [
        _mean_tilt_rad(c, a, walking) for c, a in ((cal_left, acc_left_mps2), (cal_right, acc_right_mps2))
    ]
    if not min(tilt) > np.radians(SHANK_MIRROR_MIN_DEG):
        return cal_left, cal_right, False
    note = (
        f"forward/backward sign set from the shanks' mean walking tilt ({np.degrees(tilt[0]):+.0f}° / "
        f"{np.degrees(tilt[1]):+.0f}° with the swing-asymmetry sign: a shank leans back on average; walking "
        "backward?)"
    )
    return mirror_about_y(cal_left, note), mirror_about_y(cal_right, note), True


def resolve_leg_sign(
    cal_shank: SensorCalibration,
    cal_thigh: SensorCalibration,
    acc_shank_mps2: FloatArray,
    acc_thigh_mps2: FloatArray,
    gyr_shank_radps: FloatArray,
    gyr_thigh_radps: FloatArray,
    sample_rate_hz: float,
    masks: tuple[SensorMasks, SensorMasks] | None = None,
) -> tuple[SensorCalibration, SensorCalibration, bool]:
    """Fix the forward/backward sign of one leg's shank and thigh frames with the knee constraint.

    :func:`calibrate_sensor` chooses the sign of z from each sensor's own swing asymmetry, which assumes
    forward walking: walking backward the foot swings backward quickly, so both sensors of the leg come out
    mirrored (φ negated). The knee fixes it: knee flexion ``θ_thigh − θ_shank`` is positive (up to ~60° in
    swing) and essentially never strongly negative, so its mean while walking (see
    :func:`mean_knee_flexion_rad`) is clearly positive in either walking direction. When it is below
    ``−KNEE_SIGN_MIN_DEG`` both sensors are rotated by 180° about their y axis (x → −x, z → −z), which negates
    φ, θ̇ and ψ. Between ±``KNEE_SIGN_MIN_DEG`` (or with too little walking) nothing is changed.

    First, when only one of the two sensors found an upright standing period, the other one's y axis is
    rebuilt from its own mean specific force over those samples (the knee is extended while standing, so both
    segments are upright together; see the module docstring, step 7).

    The mean flexion is used rather than the shape of the high-passed ``∫(ω_thigh − ω_shank) dt``: the shape
    is odd under mirroring too, but backward walking's knee curve is nearly symmetric about its mean, so its
    skewness does not tell the sign reliably.

    With shanks only (the 2-sensor configuration) there is no such constraint: the swing asymmetry of a
    session walked purely backward looks like forward walking with mirrored sensors;
    :func:`resolve_shank_pair_sign` tells them apart by the shanks' mean tilt (needs a standing period).

    Parameters
    ----------
    cal_shank, cal_thigh : SensorCalibration
        From :func:`calibrate_sensor` on the shank and the thigh sensor of the same leg.
    acc_shank_mps2, acc_thigh_mps2 : (n, 3) float64
        Their specific forces in the sensors' own axes on a common time base, m/s².
    gyr_shank_radps, gyr_thigh_radps : (n, 3) float64
        Their angular rates in the sensors' own axes, rad/s.
    sample_rate_hz : float
    masks : (SensorMasks, SensorMasks), optional
        The shank's and the thigh's masks from :func:`calibrate_sensor_with_masks` on these same signals
        (saves recomputing them); computed when None.

    Returns
    -------
    cal_shank, cal_thigh : SensorCalibration
        Unchanged, or both flipped (with a warning added).
    flipped : bool
    """
    m_shank, m_thigh = masks if masks is not None else (None, None)

    def borrow_standing(
        cal: SensorCalibration,
        acc: FloatArray,
        gyr: FloatArray,
        own: SensorMasks | None,
        partner: SensorMasks | None,
        partner_acc: FloatArray,
        partner_gyr: FloatArray,
        partner_name: str,
    ) -> SensorCalibration:
        # The knee is extended while standing: a sensor without standing borrows its leg partner's.
        mask = (
            partner.upright
            if partner is not None
            else upright_standing_mask(partner_acc, partner_gyr, sample_rate_hz)
        )
        if mask.sum() < STANDING_MIN_S * sample_rate_hz:
            return cal
        return _standing_from_partner(
            cal, acc, gyr, sample_rate_hz, mask, partner_name, None if own is None else own.moving
        )

    if cal_thigh.has_standing and not cal_shank.has_standing:
        cal_shank = borrow_standing(
            cal_shank,
            acc_shank_mps2,
            gyr_shank_radps,
            m_shank,
            m_thigh,
            acc_thigh_mps2,
            gyr_thigh_radps,
            "thigh",
        )
    elif cal_shank.has_standing and not cal_thigh.has_standing:
        cal_thigh = borrow_standing(
            cal_thigh,
            acc_thigh_mps2,
            gyr_thigh_radps,
            m_thigh,
            m_shank,
            acc_shank_mps2,
            gyr_shank_radps,
            "shank",
        )
    walking = None if m_shank is None or m_thigh is None else m_shank.moving & m_thigh.moving
    knee_rad = mean_knee_flexion_rad(
        cal_shank, cal_thigh, acc_shank_mps2, acc_thigh_mps2, gyr_shank_radps, gyr_thigh_radps, sample_rate_hz,
        walking,
    )  # fmt: skip
    if not knee_rad < -np.radians(KNEE_SIGN_MIN_DEG):
        return cal_shank, cal_thigh, False
    note = (
        f"forward/backward sign set from the knee constraint (mean knee flexion {np.degrees(knee_rad):+.0f}° "
        "with the swing-asymmetry sign; walking backward?)"
    )
    return mirror_about_y(cal_shank, note), mirror_about_y(cal_thigh, note), True
