"""Gait events from the shank sensors: heel strikes, toe-offs, swings, turning.

Heel strikes are the peaks of each shank's acceleration RMS (paper Fig. 4), searched only right after a
detected swing of that shank, so that standing, freezing tremor and shuffling in place produce no steps.
A *swing* is a lobe of the low-passed sagittal rate whose swept angle exceeds ``min_swing_deg``: tremor
sweeps a few degrees, a swing tens of degrees. The swing direction (sign of the lobe) is chosen per walking
bout from the larger of the positive and negative rate peaks, so backward walking (the foot swings
backwards) is handled too. Toe-off is the extreme of the opposite-signed rate just before the swing.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import signal

from gaitcore.conventions import G_MPS2
from gaitcore.errors import SignalError
from gaitcore.types import BoolArray, FloatArray

IntArray = NDArray[np.int64]


@dataclass(frozen=True)
class EventConfig:
    """Parameters of the event detector (defaults suit 50–200 Hz shank sensors, normal to PD gait)."""

    gyro_lowpass_hz: float = 6.0
    """Cut-off of the zero-phase low-pass applied to the sagittal rate before finding swings."""
    lobe_threshold_radps: float = 0.35
    """A lobe is a run of samples whose rate exceeds this magnitude (one sign)."""
    min_swing_deg: float = 12.0
    """Minimum angle swept during one lobe for it to count as a swing."""
    min_swing_peak_radps: float = 1.0
    """Minimum peak rate of a swing lobe (about 57 °/s)."""
    min_swing_s: float = 0.12
    """Minimum duration of a swing lobe."""
    hs_search_s: float = 0.35
    """Heel strike: searched up to this long after the end of the swing lobe."""
    hs_gyro_lowpass_hz: float = 15.0
    """Zero-phase low-pass of the rate used to find the end of the swing."""
    hs_decel_fraction: float = 0.25
    """The swing's deceleration ends when the rate falls below this fraction of the swing's peak rate; the
    kinematic contact estimate is the first rate minimum after that."""
    hs_impact_after_s: float = 0.03
    """The impact is searched from the end of the deceleration to this long after the kinematic estimate:
    contact stops the swing, so a transient well after the rate minimum is a later event (foot flat)."""
    hs_impact_noise_ratio: float = 8.0
    """An impact must exceed this multiple of the recording's median impact signal (sensor noise) ..."""
    hs_impact_typical_ratio: float = 0.2
    """... and this fraction of the recording's typical (median) end-of-swing impact peak."""
    hs_onset_fraction: float = 0.12
    """Impact onset: walking back from the impact's peak, the earliest sample of the contiguous run that stays
    above this fraction of the peak (and above the noise) ..."""
    hs_onset_back_s: float = 0.08
    """... at most this long before the peak."""
    to_search_s: float = 0.5
    """Toe-off: searched this far before the swing lobe starts."""
    min_stride_s: float = 0.45
    """Two swings of one shank closer than this are merged (the stronger kept)."""
    turn_rate_radps: float = 0.6
    """Yaw rate above which (low-passed, about vertical) a sample counts as turning."""
    turn_lowpass_hz: float = 1.0


@dataclass(frozen=True)
class ShankEvents:
    """Events of one shank (sample indices into its signals, sorted)."""

    heel_strike_idx: IntArray
    toe_off_idx: IntArray
    """One per heel strike: the toe-off that started that swing (−1 when not found)."""
    swing_peak_idx: IntArray
    swing_sign: NDArray[np.int8]
    """+1 for a forward swing (θ̇ > 0), −1 for a backward swing."""


def _lowpass(x: FloatArray, cutoff_hz: float, sample_rate_hz: float) -> FloatArray:
    nyquist = 0.5 * sample_rate_hz
    wn = min(cutoff_hz / nyquist, 0.95)
    sos = signal.butter(2, wn, output="sos")
    if x.shape[0] <= 3 * 6:
        return x.copy()
    return np.asarray(signal.sosfiltfilt(sos, x), dtype=np.float64)


def impact_signal(acc_mps2: FloatArray) -> FloatArray:
    """Axial jerk of the specific force: the heel-strike impact detector.

    The heel-strike shock travels up the limb (tibial shock), so it shows on the shank's long axis, which
    is the mean direction of the specific force (gravity, the limb being near vertical on average). Swing
    decelerations are mostly tangential and smooth, and at 50 Hz the end of a fast swing is as sharp as a
    soft impact on the tangential axis; on the long axis it stays small. The backward second difference
    ``u·(f[k] − 2 f[k−1] + f[k−2])`` (a high-pass) answers first at the first sample after the contact.

    Parameters
    ----------
    acc_mps2 : (n, 3) float64
        Specific force in any sensor frame, m/s².

    Returns
    -------
    (n,) float64
        Absolute axial second difference, m/s² per sample².
    """
    if acc_mps2.ndim != 2 or acc_mps2.shape[1] != 3:
        raise SignalError(f"acc_mps2: expected shape (n, 3), got {acc_mps2.shape}")
    out = np.zeros(acc_mps2.shape[0])
    if acc_mps2.shape[0] < 3:
        return out
    mean = acc_mps2.mean(axis=0)
    norm = float(np.linalg.norm(mean))
    axis = mean / norm if norm > 0 else np.array([0.0, 1.0, 0.0])
    axial = acc_mps2 @ axis
    out[2:] = np.abs(axial[2:] - 2.0 * axial[1:-1] + axial[:-2])
    return out


def acceleration_rms(acc_mps2: FloatArray, sample_rate_hz: float, window_s: float) -> FloatArray:
    """Moving RMS of the specific-force deviation from gravity, ``|‖f‖ − G|`` (the paper's Fig. 4 signal).

    Parameters
    ----------
    acc_mps2 : (n, 3) float64
        Specific force in any sensor frame, m/s² (the norm is frame-independent).
    sample_rate_hz : float
    window_s : float
        Window length of the centred moving RMS.

    Returns
    -------
    (n,) float64
        RMS of the deviation, m/s².
    """
    if acc_mps2.ndim != 2 or acc_mps2.shape[1] != 3:
        raise SignalError(f"acc_mps2: expected shape (n, 3), got {acc_mps2.shape}")
    dev = np.linalg.norm(acc_mps2, axis=1) - G_MPS2
    width = max(1, round(window_s * sample_rate_hz))
    kernel = np.ones(width) / width
    return np.sqrt(np.convolve(dev * dev, kernel, mode="same"))


def _lobes(rate: FloatArray, threshold: float) -> list[tuple[int, int, int]]:
    """Runs where ``|rate| > threshold`` with one sign: (start, stop, sign), stop exclusive."""
    sign = np.where(rate > threshold, 1, np.where(rate < -threshold, -1, 0)).astype(np.int8)
    change = np.flatnonzero(np.diff(sign)) + 1
    bounds = np.concatenate(([0], change, [sign.shape[0]]))
    return [(int(a), int(b), int(sign[a])) for a, b in itertools.pairwise(bounds) if sign[a] != 0]


def detect_swings(
    gyr_z_radps: FloatArray, sample_rate_hz: float, config: EventConfig = EventConfig()
) -> tuple[IntArray, IntArray, IntArray, NDArray[np.int8]]:
    """Find the swings of one shank.

    Parameters
    ----------
    gyr_z_radps : (n,) float64
        Sagittal angular rate of the shank (θ̇ + bias), rad/s, sign per ``docs/conventions.md``.
    sample_rate_hz : float
    config : EventConfig

    Returns
    -------
    start_idx, stop_idx, peak_idx : (k,) int64
        Lobe bounds (stop exclusive) and the index of the peak rate, per swing.
    sign : (k,) int8
        +1 forward swing, −1 backward swing.
    """
    rate = _lowpass(np.asarray(gyr_z_radps, dtype=np.float64), config.gyro_lowpass_hz, sample_rate_hz)
    dt = 1.0 / sample_rate_hz
    candidates = []
    for a, b, s in _lobes(rate, config.lobe_threshold_radps):
        seg = rate[a:b] * s
        swept_deg = float(np.degrees(seg.sum() * dt))
        peak = int(a + np.argmax(seg))
        if (
            swept_deg >= config.min_swing_deg
            and seg.max() >= config.min_swing_peak_radps
            and (b - a) * dt >= config.min_swing_s
        ):
            candidates.append((a, b, peak, s, float(seg.max())))
    if not candidates:
        empty = np.zeros(0, dtype=np.int64)
        return empty, empty.copy(), empty.copy(), np.zeros(0, dtype=np.int8)
    # Per bout, the swing direction is the sign whose lobes peak higher: forward swings are fast,
    # the stance roll-over (opposite sign) is slow. Bouts split at gaps longer than 2 s.
    keep: list[tuple[int, int, int, int, float]] = []
    bout: list[tuple[int, int, int, int, float]] = []

    def _flush() -> None:
        if not bout:
            return
        pos = [c[4] for c in bout if c[3] > 0]
        neg = [c[4] for c in bout if c[3] < 0]
        sign = 1 if (np.median(pos) if pos else 0.0) >= (np.median(neg) if neg else 0.0) else -1
        keep.extend(c for c in bout if c[3] == sign)
        bout.clear()

    for c in candidates:
        if bout and (c[0] - bout[-1][1]) * dt > 2.0:
            _flush()
        bout.append(c)
    _flush()
    # Merge swings closer than a minimal stride (keep the stronger).
    merged: list[tuple[int, int, int, int, float]] = []
    for c in keep:
        if merged and (c[2] - merged[-1][2]) * dt < config.min_stride_s:
            if c[4] > merged[-1][4]:
                merged[-1] = c
            continue
        merged.append(c)
    arr = np.array([(c[0], c[1], c[2]) for c in merged], dtype=np.int64)
    return arr[:, 0], arr[:, 1], arr[:, 2], np.array([c[3] for c in merged], dtype=np.int8)


def detect_shank_events(
    acc_mps2: FloatArray,
    gyr_z_radps: FloatArray,
    sample_rate_hz: float,
    config: EventConfig = EventConfig(),
) -> ShankEvents:
    """Heel strikes (acceleration-RMS peak after each swing) and toe-offs of one shank.

    Parameters
    ----------
    acc_mps2 : (n, 3) float64
        Specific force of the shank sensor, any frame, m/s².
    gyr_z_radps : (n,) float64
        Sagittal rate of the shank, rad/s.
    sample_rate_hz : float
    config : EventConfig

    Returns
    -------
    ShankEvents
    """
    n = gyr_z_radps.shape[0]
    if acc_mps2.shape != (n, 3):
        raise SignalError(f"acc_mps2: expected shape ({n}, 3), got {acc_mps2.shape}")
    starts, stops, peaks, signs = detect_swings(gyr_z_radps, sample_rate_hz, config)
    impact = impact_signal(acc_mps2)
    rate = _lowpass(np.asarray(gyr_z_radps, dtype=np.float64), config.gyro_lowpass_hz, sample_rate_hz)
    fine = _lowpass(np.asarray(gyr_z_radps, dtype=np.float64), config.hs_gyro_lowpass_hz, sample_rate_hz)
    n_swings = peaks.shape[0]
    search = round(config.hs_search_s * sample_rate_hz)
    after = round(config.hs_impact_after_s * sample_rate_hz)
    back_max = max(1, round(config.hs_onset_back_s * sample_rate_hz))
    noise = float(np.median(impact)) if impact.size else 0.0
    # Pass 1: per swing, the kinematic contact estimate and the impact search window.
    kinematic = np.empty(n_swings, dtype=np.int64)
    windows: list[tuple[int, int]] = []
    for k in range(n_swings):
        # Initial contact ends the swing: once the swing has decelerated (rate below a fraction of its peak),
        # the first rate minimum (the shank stops swinging). Plateaus and wiggles on the way down are skipped.
        peak = int(peaks[k])
        hi = min(n, int(stops[k]) + search)
        if k + 1 < n_swings:
            hi = min(hi, int(starts[k + 1]))
        seg = fine[peak:hi] * signs[k]
        if seg.size < 3:
            kinematic[k] = min(peak, n - 1)
            windows.append((kinematic[k], kinematic[k] + 1))
            continue
        minima = np.flatnonzero((seg[1:-1] <= seg[:-2]) & (seg[1:-1] <= seg[2:])) + 1
        below = np.flatnonzero(seg < config.hs_decel_fraction * seg[0])
        dec = int(below[0]) if below.size else int(np.argmin(seg))
        later = minima[minima >= dec]
        kinematic[k] = peak + int(later[0] if later.size else dec + np.argmin(seg[dec:]))
        # A slow swing may end (contact) before decelerating that far: start at its first rate minimum then.
        first = int(minima[0]) if minima.size else dec
        windows.append((peak + min(dec, first), min(hi, int(kinematic[k]) + after + 1)))
    # The paper's principle (acceleration peaks at heel strike), with a per-recording adaptive threshold:
    # an impact must stand out of the sensor noise and reach a fraction of this recording's typical impact
    # (PD shuffling gives weak impacts, normal heel strikes several g).
    window_peaks = np.array([impact[a:b].max() if b > a else 0.0 for a, b in windows])
    typical = float(np.median(window_peaks)) if window_peaks.size else 0.0
    threshold = max(config.hs_impact_noise_ratio * noise, config.hs_impact_typical_ratio * typical, 1e-9)
    hs = kinematic.copy()
    for k, (a, b) in enumerate(windows):
        if b - a < 1 or window_peaks[k] < threshold:
            continue
        top = a + int(np.argmax(impact[a:b]))
        floor = max(config.hs_onset_fraction * impact[top], 2.0 * noise)
        onset = top
        while onset - 1 >= max(a, top - back_max) and impact[onset - 1] >= floor:
            onset -= 1
        hs[k] = onset
    to = np.empty(n_swings, dtype=np.int64)
    back = round(config.to_search_s * sample_rate_hz)
    for k in range(n_swings):
        t_lo = max(0, int(starts[k]) - back)
        if k > 0:
            t_lo = max(t_lo, int(hs[k - 1]) + 1)
        t_hi = int(peaks[k])
        to[k] = t_lo + int(np.argmin(rate[t_lo:t_hi] * signs[k])) if t_hi > t_lo else -1
    return ShankEvents(heel_strike_idx=hs, toe_off_idx=to, swing_peak_idx=peaks, swing_sign=signs)


def yaw_rate_radps(gyr_radps: FloatArray, phi_rad: FloatArray) -> FloatArray:
    """Angular rate about the vertical, from a sensor's sagittal-frame gyro and its estimated φ.

    In the sagittal sensor frame the upward vertical is ``(sin φ, cos φ, 0)``; the yaw rate is the gyro's
    projection on it.

    Parameters
    ----------
    gyr_radps : (n, 3) float64
    phi_rad : (n,) float64

    Returns
    -------
    (n,) float64, rad/s
    """
    return gyr_radps[:, 0] * np.sin(phi_rad) + gyr_radps[:, 1] * np.cos(phi_rad)


def detect_turning(
    yaw_rates_radps: list[FloatArray], sample_rate_hz: float, config: EventConfig = EventConfig()
) -> BoolArray:
    """Samples during which the body turns: the low-passed mean yaw rate exceeds ``turn_rate_radps``.

    Parameters
    ----------
    yaw_rates_radps : list of (n,) float64
        Yaw rates of the available leg sensors (averaged: legs turn with the body).
    sample_rate_hz : float
    config : EventConfig

    Returns
    -------
    (n,) bool
    """
    mean = np.mean(np.vstack(yaw_rates_radps), axis=0)
    smooth = _lowpass(mean, config.turn_lowpass_hz, sample_rate_hz)
    turning = np.abs(smooth) > config.turn_rate_radps
    # Grow by 0.3 s each side so that the steps entering and leaving the turn are marked too.
    grow = max(1, round(0.3 * sample_rate_hz))
    kernel = np.ones(2 * grow + 1)
    return np.convolve(turning.astype(np.float64), kernel, mode="same") > 0
