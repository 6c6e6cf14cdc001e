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
import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from gaitcore.conventions import Side
from gaitcore.errors import SignalError
from gaitcore.jit import njit
from gaitcore.types import BoolArray, FloatArray

IntArray = NDArray[np.int64]


@dataclass(frozen=True)
class EventConfig:
    """Parameters of the event detector (defaults suit 50–200 Hz shank sensors, normal to PD gait)."""

    gyro_lowpass_hz: float = 6.0
    """Cut-off of the zero-phase low-pass applied to the sagittal rate before finding swings."""
    lobe_threshold_radps: float = 0.35
    """A lobe is a run of samples whose rate exceeds this magnitude (one sign)."""
    min_swing_deg: float = 8.0
    """Minimum angle swept during one lobe for it to count as a swing. 8°: low enough for a PD shuffler's
    short swings, which sweep only about ten degrees."""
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
    """An impact must exceed this multiple of the recording's median impact signal (sensor noise) ... When the
    shank's typical (median) end-of-swing peak stays below it, the sensor does not see the heel-strike impact
    (a soft strap, a soft landing): the few windows that pass hold the noise's tail or a later event, and
    only the windows above ``hs_no_impact_raise`` times the floor take an impact."""
    hs_no_impact_raise: float = 2.0
    """On a shank that does not see its impacts, a window takes an impact only above this multiple of the
    noise floor: the misplaced transients stand just over the floor (1.1 ×), a real impact far above it."""
    hs_no_impact_min_windows: int = 10
    """... and that rule applies only from this many windows: a median of fewer is no evidence."""
    hs_impact_typical_ratio: float = 0.2
    """... and this fraction of the recording's typical (median) end-of-swing impact peak."""
    hs_onset_fraction: float = 0.12
    """Impact onset: walking back from the impact's peak, the earliest sample of the contiguous run that stays
    above this fraction of the peak (and above the noise) ..."""
    hs_onset_back_s: float = 0.08
    """... at most this long before the peak ..."""
    hs_onset_rise_fraction: float = 0.3
    """... and not past the foot of the impact's rising edge: walking back, the run stops where the signal
    rises again while below this fraction of the peak. At 50 Hz the swing's deceleration just before contact
    leaves a jerk above the floor, and the run used to walk over it, 40–60 ms early."""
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


def drop_simultaneous_heel_strikes(events: Mapping[Side, ShankEvents]) -> dict[Side, ShankEvents]:
    """Both feet cannot strike on the same sample: of such a pair keep the one that alternates.

    A noisy rate (the paper's observer's gyro bias) can put a spurious heel strike of one foot on the very
    sample of the other's. Of each coincident pair the heel strike of the foot that did *not* strike last
    before it is kept (gait alternates: after a left comes a right); with no earlier heel strike, the one of
    the foot that does not strike next. Every per-heel-strike array of the dropped one goes with it.

    Parameters
    ----------
    events : mapping side → ShankEvents
        Both shanks' events on one time base.

    Returns
    -------
    dict side → ShankEvents
        The same objects where nothing coincides.
    """
    left, right = events["left"], events["right"]
    pairs: tuple[tuple[Side, IntArray], ...] = (
        ("left", left.heel_strike_idx),
        ("right", right.heel_strike_idx),
    )
    common = np.intersect1d(left.heel_strike_idx, right.heel_strike_idx)
    if common.size == 0:
        return dict(events)
    drop: dict[Side, set[int]] = {"left": set(), "right": set()}
    for k in common.tolist():
        before = [(int(h[h < k][-1]), side) for side, h in pairs if np.any(h < k)]
        if before:
            last_side = max(before)[1]
            drop[last_side].add(k)  # the foot that struck last does not strike again now
            continue
        after = [(int(h[h > k][0]), side) for side, h in pairs if np.any(h > k)]
        fallback: Side = "right"
        drop[min(after)[1] if after else fallback].add(k)
    out: dict[Side, ShankEvents] = {}
    sides: tuple[tuple[Side, ShankEvents], ...] = (("left", left), ("right", right))
    for side, ev in sides:
        keep = ~np.isin(ev.heel_strike_idx, np.array(sorted(drop[side]), dtype=np.int64))
        out[side] = (
            ev
            if keep.all()
            else ShankEvents(
                ev.heel_strike_idx[keep], ev.toe_off_idx[keep], ev.swing_peak_idx[keep], ev.swing_sign[keep]
            )
        )
    return out


def butter2_lowpass_sos(wn: float) -> FloatArray:
    """Second-order Butterworth low-pass biquad, (1, 6) ``[b0, b1, b2, 1, a1, a2]``.

    ``scipy.signal.butter(2, wn, output="sos")`` computed the same way (analogue prototype poles, pre-warped
    bilinear transform at fs = 2, poles and gain in complex arithmetic), without importing ``scipy.signal``.

    Parameters
    ----------
    wn : float
        Cut-off as a fraction of the Nyquist frequency, 0 < wn < 1.
    """
    warped = 4.0 * math.tan(math.pi * wn / 2.0)  # 2·fs·tan(π wn / fs), fs = 2
    poles = warped * -np.exp(1j * math.pi * np.array([-1.0, 1.0]) / 4.0)  # lp2lp of buttap(2)
    k = warped**2 * float(np.real(1.0 / np.prod(4.0 - poles)))
    pz = (4.0 + poles) / (4.0 - poles)
    a = np.real(np.poly(pz))
    return np.array([[k, 2.0 * k, k, 1.0, a[1], a[2]]])


def _biquad_zi(sos: FloatArray) -> FloatArray:
    """Steady-state initial state of one biquad for a unit step (``scipy.signal.sosfilt_zi``), (2,)."""
    b0, b1, b2, _, a1, a2 = (float(v) for v in sos[0])
    i_minus_a = np.array([[1.0 + a1, -1.0], [a2, 1.0]])
    return np.asarray(np.linalg.solve(i_minus_a, np.array([b1 - a1 * b0, b2 - a2 * b0])), dtype=np.float64)


@njit(cache=True, nogil=True)
def _biquad_filtfilt_kernel(
    x: FloatArray, pad: int, sos: FloatArray, zi: FloatArray, out: FloatArray
) -> None:  # pragma: no cover - compiled
    """Forward-backward biquad with odd extension by ``pad`` samples (``scipy.signal.sosfiltfilt``)."""
    n = x.shape[0]
    m = n + 2 * pad
    b0, b1, b2, a1, a2 = sos[0, 0], sos[0, 1], sos[0, 2], sos[0, 4], sos[0, 5]
    ext = np.empty(m)
    for i in range(pad):
        ext[i] = 2.0 * x[0] - x[pad - i]
        ext[n + pad + i] = 2.0 * x[n - 1] - x[n - 2 - i]
    for i in range(n):
        ext[pad + i] = x[i]
    z0 = zi[0] * ext[0]
    z1 = zi[1] * ext[0]
    for i in range(m):
        xc = ext[i]
        y = b0 * xc + z0
        z0 = b1 * xc - a1 * y + z1
        z1 = b2 * xc - a2 * y
        ext[i] = y
    z0 = zi[0] * ext[m - 1]
    z1 = zi[1] * ext[m - 1]
    for i in range(m - 1, -1, -1):
        xc = ext[i]
        y = b0 * xc + z0
        z0 = b1 * xc - a1 * y + z1
        z1 = b2 * xc - a2 * y
        ext[i] = y
    for i in range(n):
        out[i] = ext[pad + i]


def lowpass(x: FloatArray, cutoff_hz: float, sample_rate_hz: float) -> FloatArray:
    """Zero-phase 2nd-order Butterworth low-pass (``sosfiltfilt(butter(2, ...))``, odd padding of 9 samples).

    Parameters
    ----------
    x : (n,) float64
        Signal, any unit.
    cutoff_hz : float
        Cut-off, Hz (at most 0.95 of the Nyquist frequency is used).
    sample_rate_hz : float

    Returns
    -------
    (n,) float64
        Filtered, in ``x``'s unit; a copy of ``x`` when it has 18 samples or fewer.
    """
    nyquist = 0.5 * sample_rate_hz
    wn = min(cutoff_hz / nyquist, 0.95)
    if x.shape[0] <= 3 * 6:
        return x.copy()
    sos = butter2_lowpass_sos(wn)
    out = np.empty(x.shape[0])
    _biquad_filtfilt_kernel(np.ascontiguousarray(x, dtype=np.float64), 9, sos, _biquad_zi(sos), out)
    return out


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
    rate = lowpass(np.asarray(gyr_z_radps, dtype=np.float64), config.gyro_lowpass_hz, sample_rate_hz)
    return _swings_of_lowpassed_rate(rate, sample_rate_hz, config)


def _swings_of_lowpassed_rate(
    rate: FloatArray, sample_rate_hz: float, config: EventConfig
) -> tuple[IntArray, IntArray, IntArray, NDArray[np.int8]]:
    """:func:`detect_swings` on the rate already low-passed at ``config.gyro_lowpass_hz``."""
    dt = 1.0 / sample_rate_hz
    # The lobes: runs of one sign beyond ±lobe_threshold, with their peak (first index of the largest
    # |rate|), long and fast enough to be a swing (compiled: one pass, no per-sample temporaries).
    rate = np.ascontiguousarray(rate, dtype=np.float64)
    starts, stops, run_peak, run_max, lobe_sign = _lobes_kernel(
        rate, config.lobe_threshold_radps, config.min_swing_peak_radps, config.min_swing_s, dt
    )
    # Swept angle of each lobe: numpy's sums over exactly these samples (reduceat over start, stop pairs;
    # the odd entries are the gaps between lobes), the same figures as a per-run ``reduceat`` gave.
    bounds = np.stack((starts, stops), axis=1).ravel()
    if bounds.shape[0] and bounds[-1] == rate.shape[0]:
        bounds = bounds[:-1]
    sums = np.add.reduceat(rate, bounds)[::2] if bounds.shape[0] else np.zeros(0)
    swept_deg = np.degrees(sums * lobe_sign * dt)
    sel = np.flatnonzero(swept_deg >= config.min_swing_deg)
    cs, ce, cp, sg, pv = starts[sel], stops[sel], run_peak[sel], lobe_sign[sel], run_max[sel]
    # Per bout, the swing direction is the sign whose lobes peak higher: forward swings are fast,
    # the stance roll-over (opposite sign) is slow. Bouts split at gaps longer than 2 s.
    keep = np.zeros(sel.shape[0], dtype=np.bool_)
    breaks = np.flatnonzero((cs[1:] - ce[:-1]) * dt > 2.0) + 1
    for lo, hi in itertools.pairwise([0, *breaks.tolist(), sel.shape[0]]):
        bout_sign, bout_peak = sg[lo:hi], pv[lo:hi]
        pos, neg = bout_peak[bout_sign > 0], bout_peak[bout_sign < 0]
        sign = 1 if (np.median(pos) if pos.size else 0.0) >= (np.median(neg) if neg.size else 0.0) else -1
        keep[lo:hi] = bout_sign == sign
    # Merge swings closer than a minimal stride (keep the stronger): in order, against the last one kept.
    kept = np.flatnonzero(keep)
    peak_idx, peak_value = cp[kept].tolist(), pv[kept].tolist()
    merged: list[int] = []
    for j, (p, v) in enumerate(zip(peak_idx, peak_value, strict=True)):
        if merged and (p - peak_idx[merged[-1]]) * dt < config.min_stride_s:
            if v > peak_value[merged[-1]]:
                merged[-1] = j
            continue
        merged.append(j)
    out = kept[np.asarray(merged, dtype=np.int64)]
    return cs[out], ce[out], cp[out], sg[out]


@njit(cache=True, nogil=True)
def _lobes_kernel(
    rate: FloatArray, threshold: float, min_peak: float, min_duration_s: float, dt_s: float
) -> tuple[IntArray, IntArray, IntArray, FloatArray, NDArray[np.int8]]:  # pragma: no cover - compiled
    """The runs of ``sign(rate)`` (+1 above ``threshold``, −1 below ``−threshold``, else 0) that could be
    swings: a sign of ±1, a peak ``|rate| ≥ min_peak`` and a duration ``(stop − start)·dt ≥ min_duration_s``.

    Returns ``(start, stop, peak, peak_value, sign)`` per such run, in order (stop exclusive; ``peak`` the
    first index of the run's largest ``sign · rate``).
    """  # noqa: D205 (a kernel's docstring is part of its digest)
    n = rate.shape[0]
    # such a run holds at least ⌊min_duration / dt⌋ − 1 samples (one less: the product's rounding)
    cap = n // max(1, int(min_duration_s / dt_s) - 1) + 1
    starts = np.empty(cap, dtype=np.int64)
    stops = np.empty(cap, dtype=np.int64)
    peaks = np.empty(cap, dtype=np.int64)
    values = np.empty(cap)
    signs = np.empty(cap, dtype=np.int8)
    m = 0
    i = 0
    while i < n:
        x = rate[i]
        s = 1 if x > threshold else (-1 if x < -threshold else 0)
        j = i + 1
        best = x * s
        at = i
        while j < n:
            y = rate[j]
            t = 1 if y > threshold else (-1 if y < -threshold else 0)
            if t != s:
                break
            v = y * s
            if v > best:
                best = v
                at = j
            j += 1
        if s != 0 and best >= min_peak and (j - i) * dt_s >= min_duration_s:
            starts[m] = i
            stops[m] = j
            peaks[m] = at
            values[m] = best
            signs[m] = s
            m += 1
        i = j
    return starts[:m], stops[:m], peaks[:m], values[:m], signs[:m]


@njit(cache=True, nogil=True)
def _contact_windows_kernel(
    fine: FloatArray,
    impact: FloatArray,
    starts: IntArray,
    stops: IntArray,
    peaks: IntArray,
    signs: FloatArray,
    search: int,
    after: int,
    decel_fraction: float,
    kinematic: IntArray,
    win_a: IntArray,
    win_b: IntArray,
    window_peaks: FloatArray,
) -> None:  # pragma: no cover - compiled
    """Per swing: the kinematic contact estimate and the impact search window [a, b) with its peak impact.

    Initial contact ends the swing: once the swing has decelerated (rate below ``decel_fraction`` of its
    peak), the first rate minimum (the shank stops swinging); plateaus and wiggles on the way down are
    skipped. A slow swing may end (contact) before decelerating that far: the window then starts at its
    first rate minimum.
    """
    n = fine.shape[0]
    m = peaks.shape[0]
    for k in range(m):
        peak = peaks[k]
        hi = min(n, stops[k] + search)
        if k + 1 < m:
            hi = min(hi, starts[k + 1])
        length = hi - peak
        sg = signs[k]
        if length < 3:
            kin = min(peak, n - 1)
            kinematic[k] = kin
            win_a[k] = kin
            win_b[k] = kin + 1
        else:
            limit = decel_fraction * (fine[peak] * sg)
            dec = -1
            for j in range(length):
                if fine[peak + j] * sg < limit:
                    dec = j
                    break
            if dec < 0:  # argmin
                dec = 0
                best = fine[peak] * sg
                for j in range(1, length):
                    v = fine[peak + j] * sg
                    if v < best:
                        best = v
                        dec = j
            first = -1
            later = -1
            for j in range(1, length - 1):
                v = fine[peak + j] * sg
                if v <= fine[peak + j - 1] * sg and v <= fine[peak + j + 1] * sg:
                    if first < 0:
                        first = j
                    if j >= dec:
                        later = j
                        break
            if later < 0:  # dec + argmin(seg[dec:])
                later = dec
                best = fine[peak + dec] * sg
                for j in range(dec + 1, length):
                    v = fine[peak + j] * sg
                    if v < best:
                        best = v
                        later = j
            kin = peak + later
            kinematic[k] = kin
            if first < 0:
                first = dec
            win_a[k] = peak + min(dec, first)
            win_b[k] = min(hi, kin + after + 1)
        a = win_a[k]
        b = win_b[k]
        if b > a:
            top = impact[a]
            for j in range(a + 1, b):
                if impact[j] > top:
                    top = impact[j]
            window_peaks[k] = top
        else:
            window_peaks[k] = 0.0


@njit(cache=True, nogil=True)
def _onset_and_toe_off_kernel(
    impact: FloatArray,
    rate: FloatArray,
    starts: IntArray,
    peaks: IntArray,
    signs: FloatArray,
    win_a: IntArray,
    win_b: IntArray,
    window_peaks: FloatArray,
    threshold: float,
    onset_fraction: float,
    noise: float,
    back_max: int,
    back: int,
    rise_fraction: float,
    hs: IntArray,
    to: IntArray,
) -> None:  # pragma: no cover - compiled
    """Heel strike at the impact's onset (``hs`` holds the kinematic estimates on entry), then the toe-offs.

    The onset walks back from the window's largest impact while the signal stays above ``floor``, at most
    ``back_max`` samples, stopping where it rises again below ``rise_fraction`` of the peak.
    """
    m = peaks.shape[0]
    for k in range(m):
        a = win_a[k]
        b = win_b[k]
        if b - a < 1 or window_peaks[k] < threshold:
            continue
        top = a
        for j in range(a + 1, b):
            if impact[j] > impact[top]:
                top = j
        floor = onset_fraction * impact[top]
        if 2.0 * noise > floor:
            floor = 2.0 * noise
        onset = top
        lo = max(a, top - back_max)
        rise = rise_fraction * impact[top]
        while onset - 1 >= lo and impact[onset - 1] >= floor:
            if impact[onset - 1] > impact[onset] and impact[onset - 1] < rise:
                break  # the foot of the rising edge: what comes before is another transient
            onset -= 1
        hs[k] = onset
    for k in range(m):
        t_lo = max(0, starts[k] - back)
        if k > 0:
            t_lo = max(t_lo, hs[k - 1] + 1)
        t_hi = peaks[k]
        if t_hi > t_lo:
            sg = signs[k]
            best = rate[t_lo] * sg
            arg = 0
            for j in range(1, t_hi - t_lo):
                v = rate[t_lo + j] * sg
                if v < best:
                    best = v
                    arg = j
            to[k] = t_lo + arg
        else:
            to[k] = -1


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
    rate = lowpass(np.asarray(gyr_z_radps, dtype=np.float64), config.gyro_lowpass_hz, sample_rate_hz)
    starts, stops, peaks, signs = _swings_of_lowpassed_rate(rate, sample_rate_hz, config)
    impact = impact_signal(acc_mps2)
    fine = lowpass(np.asarray(gyr_z_radps, dtype=np.float64), config.hs_gyro_lowpass_hz, sample_rate_hz)
    n_swings = peaks.shape[0]
    search = round(config.hs_search_s * sample_rate_hz)
    after = round(config.hs_impact_after_s * sample_rate_hz)
    back_max = max(1, round(config.hs_onset_back_s * sample_rate_hz))
    noise = float(np.median(impact)) if impact.size else 0.0
    # Pass 1: per swing, the kinematic contact estimate and the impact search window (compiled loop; see
    # _contact_windows_kernel for the rule).
    kinematic = np.empty(n_swings, dtype=np.int64)
    win_a = np.empty(n_swings, dtype=np.int64)
    win_b = np.empty(n_swings, dtype=np.int64)
    window_peaks = np.empty(n_swings)
    _contact_windows_kernel(
        fine, impact, starts, stops, peaks, signs.astype(np.float64), int(search), int(after),
        float(config.hs_decel_fraction), kinematic, win_a, win_b, window_peaks,
    )  # fmt: skip
    # The paper's principle (acceleration peaks at heel strike), with a per-recording adaptive threshold:
    # an impact must stand out of the sensor noise and reach a fraction of this recording's typical impact
    # (PD shuffling gives weak impacts, normal heel strikes several g).
    typical = float(np.median(window_peaks)) if window_peaks.size else 0.0
    noise_floor = config.hs_impact_noise_ratio * noise
    threshold = max(noise_floor, config.hs_impact_typical_ratio * typical, 1e-9)
    if typical < noise_floor and n_swings >= config.hs_no_impact_min_windows:
        # This shank does not see most of its impacts (most windows are noise): a transient just over the
        # floor is the noise's tail or a later event, not the contact, so only clear impacts are taken and
        # the other heel strikes stay the kinematic estimate.
        threshold = max(threshold, config.hs_no_impact_raise * noise_floor)
    hs = kinematic.copy()
    to = np.empty(n_swings, dtype=np.int64)
    back = round(config.to_search_s * sample_rate_hz)
    _onset_and_toe_off_kernel(
        impact, rate, starts, peaks, signs.astype(np.float64), win_a, win_b, window_peaks, float(threshold),
        float(config.hs_onset_fraction), float(noise), int(back_max), int(back),
        float(config.hs_onset_rise_fraction), hs, to,
    )  # fmt: skip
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
    smooth = lowpass(mean, config.turn_lowpass_hz, sample_rate_hz)
    turning = np.abs(smooth) > config.turn_rate_radps
    # Grow by 0.3 s each side so that the steps entering and leaving the turn are marked too: sample i is
    # turning when any of i − grow … i + grow is (a count over the window, from cumulative sums).
    grow = max(1, round(0.3 * sample_rate_hz))
    n = turning.shape[0]
    counts = np.concatenate(([0], np.cumsum(turning, dtype=np.int64)))
    i = np.arange(n)
    return counts[np.minimum(n, i + grow + 1)] > counts[np.maximum(0, i - grow)]
