"""Freezing of gait (FoG) from the leg sensors: a per-sample freezing probability and the episodes.

Pure: the raw shank streams in the sensors' own axes in, arrays and frozen dataclasses out (thighs are
accepted and not used: only 4 of the 15 labelled trials have them, too few to train or judge a thigh model). Orientation-free on purpose (the detector runs before and independently of the sagittal calibration): the
"vertical" acceleration is the projection on the slowly varying gravity direction, the gyroscope's signal its
projection on the axis of largest variance over the recording (the sagittal axis of a walking leg).

Two scores, computed on overlapping windows (``FogConfig.window_s`` every ``hop_s``):

- the published baseline, the *freeze index* of Moore et al. 2008 (J Neurosci Methods 167:340): power of the
  vertical acceleration in the freeze band (3–8 Hz) over the locomotor band (0.5–3 Hz), here the mean of the
  two shanks' log indices (:func:`freeze_index_score`);
- a trained model (:class:`FogModel`, trained by ``bench/train_fog.py``) on features of both shanks
  (:data:`FEATURE_NAMES`): each shank's freeze index, gyroscope energy and trembling (freeze-band) power,
  locomotor power against the recording's own walking (the loss of stepping), the legs' agreement, each over
  the window and over a wider context; the spectral entropy and dominant frequency of the angular rate; the
  freeze index over 1, 2 and 4 s against the recording's own moving windows. The model is a logistic part
  plus boosted trees (:class:`FogTrees`) in log-odds, evaluated here with numpy, so the analysis imports no
  machine-learning library.

Both shanks are decimated to ≥ 25 Hz first (:func:`resampled`). Window scores are interpolated to the
samples (:func:`window_to_samples`); quiet standing and the margin beside it are never freezing
(:func:`quiet_mask`); episodes are the runs of samples at or above ``FogModel.threshold``, runs closer than
``merge_gap_s`` merged and runs shorter than ``min_duration_s`` dropped (:func:`episodes_from_mask`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Final

import numpy as np

from gaitcore.errors import ConfigurationError, SignalError
from gaitcore.parallel import map_concurrently
from gaitcore.types import BoolArray, FloatArray, IntArray

_EPS: Final = 1e-12
_CHUNK_WINDOWS: Final = 1024
FEATURE_DECIMALS: Final = 6
"""Every feature is rounded to this many decimals of its own unit (log ratio, Hz, entropy, correlation) before
the model, in training and in the analysis alike: 1e-6 is far above float rounding (another CPU, numpy
build or BLAS moves a feature by ~1e-13) and far below any physical meaning (a power 1e-4 % apart, a
frequency 1 µHz apart). Values that are equal in exact arithmetic then are equal in floats too (the dominant
frequencies' differences against the recording's median came in twins 1e-16 apart, and a tree split between
them)."""


@dataclass(frozen=True)
class FogConfig:
    """Windowing, bands and episode rules of the detector.

    Parameters
    ----------
    window_s, hop_s : float
        Analysis window and its step, s (4 s windows resolve 0.25 Hz; FoG episodes last ≥ 1 s).
    locomotor_band_hz, freeze_band_hz : (float, float)
        Moore 2008's bands of the freeze index, Hz.
    context_s : float
        Width of the wider context each feature is also averaged over (centred), s.
    gravity_lowpass_s : float
        Moving-average width that gives the gravity direction of the vertical acceleration, s.
    analysis_rate_hz : float
        Each sensor is decimated by an integer factor to at least this rate (anti-aliased) before the
        windows: the bands end at 8 Hz, and an hour's windows at 128 Hz cost a fifth of their price.
    min_duration_s : float
        Detected runs shorter than this are not episodes, s.
    merge_gap_s : float
        Runs separated by less than this are one episode, s.
    still_gyr_rms_radps, still_window_s : float
        Samples where both shanks' angular rate varies by less than this RMS over this centred window are
        quiet standing, never freezing (rad/s, s): the shanks alone cannot tell an akinetic freeze from
        standing, and every clinical recording stands at its start. 0.2 rad/s is half the least RMS of any
        expert-labelled freezing window in ``pd-fog-apdm`` (0.41 rad/s).
    still_margin_s : float
        Nor are the samples this close to quiet standing, s: the windows there mix standing with walking, and
        the drop of stepping power at a start or a stop is not a freeze (a start hesitation right after standing
        is missed: the shanks alone cannot tell it from the start of walking).
    """

    window_s: float = 4.0
    hop_s: float = 0.5
    locomotor_band_hz: tuple[float, float] = (0.5, 3.0)
    freeze_band_hz: tuple[float, float] = (3.0, 8.0)
    context_s: float = 4.0
    gravity_lowpass_s: float = 1.0
    analysis_rate_hz: float = 25.0
    min_duration_s: float = 1.0
    merge_gap_s: float = 1.0
    still_gyr_rms_radps: float = 0.2
    still_window_s: float = 1.0
    still_margin_s: float = 1.5

    def __post_init__(self) -> None:
        """Validate the fields."""
        for name in ("window_s", "hop_s", "context_s", "gravity_lowpass_s", "analysis_rate_hz"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ConfigurationError(f"FogConfig.{name}: expected a positive number of seconds, got {v}")
        for name in (
            "min_duration_s",
            "merge_gap_s",
            "still_gyr_rms_radps",
            "still_window_s",
            "still_margin_s",
        ):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ConfigurationError(f"FogConfig.{name}: expected ≥ 0 s, got {v}")
        for name in ("locomotor_band_hz", "freeze_band_hz"):
            lo, hi = getattr(self, name)
            if not (0 <= lo < hi):
                raise ConfigurationError(f"FogConfig.{name}: expected 0 ≤ low < high, got {(lo, hi)}")
        if not self.analysis_rate_hz > 2.0 * self.freeze_band_hz[1]:
            raise ConfigurationError(
                f"FogConfig.analysis_rate_hz: {self.analysis_rate_hz} Hz does not resolve the freeze band"
            )


FEATURE_NAMES: Final[tuple[str, ...]] = (
    "log_fi_acc_mean",
    "log_fi_acc_min",
    "log_fi_gyr_mean",
    "log_fi_gyr_min",
    "log_power_acc_mean",
    "log_power_gyr_mean",
    "log_tremble_gyr_rel_max",
    "log_loco_gyr_rel_mean",
    "log_loco_gyr_rel_max",
    "log_tremble_acc_rel_max",
    "legs_gyr_corr",
    "log_fi_acc_rel_mean",
    "log_fi_gyr_rel_mean",
    "ctx_log_fi_acc_mean",
    "ctx_log_fi_gyr_mean",
    "ctx_log_loco_gyr_rel_mean",
    "ctx_log_power_gyr_mean",
    "gyr_entropy_mean",
    "gyr_entropy_min",
    "gyr_entropy_max",
    "gyr_entropy_rel_mean",
    "gyr_peak_hz_mean",
    "gyr_peak_hz_min",
    "gyr_peak_hz_max",
    "gyr_peak_hz_rel_mean",
    "log_fi_acc_1s_rel_mean",
    "log_fi_gyr_1s_rel_mean",
    "log_fi_acc_2s_rel_mean",
    "log_fi_gyr_2s_rel_mean",
    "log_fi_acc_4s_rel_mean",
    "log_fi_gyr_4s_rel_mean",
)
"""The model's inputs, in order (``_rel``: against the recording's own walking — the 90th percentile of the
windows for powers, the median for the others; ``mean``/``min``/``max`` across the two shanks; ``ctx_``: averaged
over ``FogConfig.context_s``; ``gyr_entropy``: the normalised spectral entropy of the angular rate, 0.3–8 Hz;
``gyr_peak_hz``: its dominant frequency; ``_1s``/``_2s``/``_4s``: over a window of that width centred on the
analysis window, against the median of the recording's windows that are not quiet standing). Each is
rounded to :data:`FEATURE_DECIMALS` decimals of its unit."""


@dataclass(frozen=True, eq=False)
class FogTrees:
    """Boosted regression trees, evaluated with numpy: the sum of one leaf value per tree.

    Tree ``t``'s node ``j`` is a leaf when ``feature[t, j] < 0`` (its output ``value[t, j]``); otherwise a
    window goes to ``left[t, j]`` when its feature ``feature[t, j]`` is ≤ ``threshold[t, j]``, else to
    ``right[t, j]``. Node 0 is the root; trees with fewer nodes are padded with leaves.

    Parameters
    ----------
    feature, left, right : (n_trees, n_nodes) int64
    threshold, value : (n_trees, n_nodes) float64
    """

    feature: IntArray
    threshold: FloatArray
    left: IntArray
    right: IntArray
    value: FloatArray

    def __post_init__(self) -> None:
        """Validate the fields."""
        ints = [np.asarray(getattr(self, n), dtype=np.int64) for n in ("feature", "left", "right")]
        floats = [np.asarray(getattr(self, n), dtype=np.float64) for n in ("threshold", "value")]
        shape = ints[0].shape
        if len(shape) != 2 or shape[1] == 0 or any(a.shape != shape for a in (*ints, *floats)):
            raise ConfigurationError("FoG trees: expected five (n_trees, n_nodes) arrays of one shape")
        feature, left, right = ints
        inner = feature >= 0
        if not (np.all(np.isfinite(floats[0][inner])) and np.all(np.isfinite(floats[1]))):
            raise ConfigurationError("FoG trees: thresholds and values must be finite")
        nodes = np.arange(shape[1])
        # children point forward (no cycles) and inside the tree
        for child in (left, right):
            if np.any(inner & ((child <= nodes) | (child >= shape[1]))):
                raise ConfigurationError("FoG trees: a child index is out of its tree")
        for name, arr in zip(
            ("feature", "left", "right", "threshold", "value"), (*ints, *floats), strict=True
        ):
            object.__setattr__(self, name, arr)

    @property
    def n_features_used(self) -> int:
        """One more than the largest feature index a split reads."""
        return int(self.feature.max()) + 1

    def raw(self, features: FloatArray) -> FloatArray:
        """Sum of the trees' outputs for each window, (n_windows,), from ``features`` (n_windows, n_features)."""
        n = features.shape[0]
        by_feature = np.ascontiguousarray(features.T)  # one feature's windows contiguous
        out = np.zeros(n)
        leaf = np.empty(n)
        every = np.arange(n)
        for t in range(self.feature.shape[0]):
            feature, threshold, value = self.feature[t], self.threshold[t], self.value[t]
            # each node splits the windows that reached it (each level reads every window once)
            todo = [(0, every)]
            while todo:
                j, at = todo.pop()
                if feature[j] < 0:
                    leaf[at] = value[j]
                    continue
                left = by_feature[feature[j], at] <= threshold[j]
                todo.append((int(self.left[t, j]), at[left]))
                todo.append((int(self.right[t, j]), at[~left]))
            out += leaf
        return out


@dataclass(frozen=True, eq=False)
class FogModel:
    """A trained model: ``p = 1 / (1 + exp(-z))``, ``z = ((x - mean) / scale) · coef + intercept (+ trees(x))``.

    A logistic model has no ``trees``; the shipped model adds to its logistic part the sum of a boosted
    ensemble's trees (:class:`FogTrees`), both scaled into one log-odds. Compared and hashed by identity (its arrays have no truth value), so an
    ``AnalysisConfig`` holding one stays comparable and hashable.

    Parameters
    ----------
    version : str
        Enters the algorithm version of every analysis that uses it.
    feature_names : tuple of str
        Must equal :data:`FEATURE_NAMES` (a model trained on other features is refused).
    mean, scale, coef : (n_features,) float64
        Standardisation and weights.
    intercept : float
    threshold : float
        Probability at or above which a sample counts as frozen.
    trees : FogTrees, optional
    """

    version: str
    feature_names: tuple[str, ...]
    mean: FloatArray
    scale: FloatArray
    coef: FloatArray
    intercept: float
    threshold: float = 0.5
    trees: FogTrees | None = None

    def __post_init__(self) -> None:
        """Validate the fields."""
        if tuple(self.feature_names) != FEATURE_NAMES:
            raise ConfigurationError(
                f"FoG model {self.version!r}: its features {list(self.feature_names)} are not this detector's "
                f"{list(FEATURE_NAMES)}"
            )
        k = len(FEATURE_NAMES)
        for name in ("mean", "scale", "coef"):
            arr = np.asarray(getattr(self, name), dtype=np.float64)
            if arr.shape != (k,) or not np.all(np.isfinite(arr)):
                raise ConfigurationError(f"FoG model {self.version!r}: {name} must be {k} finite numbers")
            object.__setattr__(self, name, arr)
        if not np.all(self.scale > 0):
            raise ConfigurationError(f"FoG model {self.version!r}: scale must be positive")
        if not (math.isfinite(self.intercept) and 0.0 < self.threshold < 1.0):
            raise ConfigurationError(f"FoG model {self.version!r}: bad intercept or threshold")
        if self.trees is not None and self.trees.n_features_used > k:
            raise ConfigurationError(
                f"FoG model {self.version!r}: a tree splits on a feature it does not have"
            )

    def probability(self, features: FloatArray) -> FloatArray:
        """Window probabilities of freezing, (n_windows,), from ``features`` (n_windows, n_features)."""
        z = ((features - self.mean) / self.scale) @ self.coef + self.intercept
        if self.trees is not None:
            z = z + self.trees.raw(features)
        return np.asarray(0.5 * (1.0 + np.tanh(0.5 * z)), dtype=np.float64)  # the logistic, overflow-free


@dataclass(frozen=True)
class Episode:
    """One freezing episode: first and last sample (inclusive) and its times, s."""

    start_idx: int
    end_idx: int
    start_s: float
    end_s: float

    @property
    def duration_s(self) -> float:
        """Its duration, s."""
        return self.end_s - self.start_s


@dataclass(frozen=True)
class FreezingResult:
    """What the detector found in one recording.

    ``probability`` is per sample; ``frozen`` the samples inside ``episodes``; ``model_version`` the model's.
    """

    probability: FloatArray
    frozen: BoolArray
    episodes: tuple[Episode, ...]
    sample_rate_hz: float
    model_version: str

    @property
    def percent_time_frozen(self) -> float:
        """Share of the recording inside an episode, %."""
        n = self.frozen.shape[0]
        return 100.0 * float(np.count_nonzero(self.frozen)) / n if n else 0.0

    @property
    def mean_duration_s(self) -> float | None:
        """Mean episode duration, s (None without episodes)."""
        return float(np.mean([e.duration_s for e in self.episodes])) if self.episodes else None

    @property
    def longest_duration_s(self) -> float | None:
        """Longest episode, s (None without episodes)."""
        return max(e.duration_s for e in self.episodes) if self.episodes else None


# ------------------------------------------------------------------------------------------------ signals


def _moving_mean(x: FloatArray, width: int) -> FloatArray:
    """Centred moving mean along axis 0 (edges: the mean of the samples available)."""
    width = max(1, int(width))
    n = x.shape[0]
    c = np.empty((n + 1, *x.shape[1:]))
    c[0] = 0.0
    np.cumsum(x, axis=0, out=c[1:])
    # sample i sums c[hi] - c[lo], hi = min(i + ahead, n), lo = max(i - behind, 0): taken by slices (the
    # same values as indexing c with hi and lo, without the gathers)
    ahead, behind = width - width // 2, width // 2
    upper = np.empty_like(c[1:])
    k = max(0, min(n, n + 1 - ahead))  # rows i < k have i + ahead ≤ n
    upper[:k] = c[ahead : ahead + k]
    upper[k:] = c[n]
    lower = np.empty_like(upper)
    m = min(behind, n)
    lower[:m] = c[0]
    lower[m:] = c[: n - m]
    idx = np.arange(n)
    count = np.minimum(idx + ahead, n) - np.maximum(idx - behind, 0)
    shape = (n,) + (1,) * (x.ndim - 1)
    return np.asarray((upper - lower) / count.reshape(shape), dtype=np.float64)


def vertical_acceleration_mps2(
    acc_mps2: FloatArray, sample_rate_hz: float, lowpass_s: float = 1.0
) -> FloatArray:
    """Specific force along the slowly varying gravity direction (orientation-free).

    Parameters
    ----------
    acc_mps2 : (n, 3) float64
        Specific force in the sensor's axes, m/s².
    sample_rate_hz : float
        Its rate, Hz.
    lowpass_s : float
        Length of the moving mean that gives the gravity direction, s.

    Returns
    -------
    (n,) float64
        The specific force projected on that direction, m/s².
    """
    g = _moving_mean(acc_mps2, round(lowpass_s * sample_rate_hz))
    g /= np.maximum(np.linalg.norm(g, axis=1, keepdims=True), _EPS)
    return np.asarray(np.einsum("ij,ij->i", acc_mps2, g), dtype=np.float64)


def principal_rate_radps(gyr_radps: FloatArray) -> FloatArray:
    """Angular rate about the axis of largest variance over the recording.

    Parameters
    ----------
    gyr_radps : (n, 3) float64
        Angular rate in the sensor's axes, rad/s.

    Returns
    -------
    (n,) float64
        The rate projected on the principal axis of its covariance, rad/s (the axis' sign is arbitrary).
    """
    mean = gyr_radps.mean(axis=0)
    _, vecs = np.linalg.eigh(gyr_radps.T @ gyr_radps - gyr_radps.shape[0] * np.outer(mean, mean))
    return np.asarray(gyr_radps @ vecs[:, -1], dtype=np.float64)


def _decimation(sample_rate_hz: float, config: FogConfig) -> tuple[int, float]:
    """(integer factor, resulting rate) of the decimation to at least ``analysis_rate_hz``."""
    q = max(1, math.floor(sample_rate_hz / config.analysis_rate_hz))
    return q, sample_rate_hz / q


def _lowpass_taps(q: int) -> FloatArray:
    """Anti-alias FIR for decimation by ``q``.

    A Hamming-windowed sinc, cut at 0.84 of the new Nyquist (10.5 Hz at 25 Hz: the 8 Hz band edge passes,
    12.5 Hz and above are stopped), unit DC gain.
    """
    half = 10 * q
    k = np.arange(-half, half + 1, dtype=np.float64)
    cutoff = 0.84 * 0.5 / q  # cycles per input sample
    h = 2 * cutoff * np.sinc(2 * cutoff * k) * np.hamming(2 * half + 1)
    return np.asarray(h / h.sum(), dtype=np.float64)


def resampled(x: FloatArray, sample_rate_hz: float, config: FogConfig) -> tuple[FloatArray, float]:
    """Decimate a signal to the detector's analysis rate.

    The integer factor is the largest that keeps at least ``config.analysis_rate_hz`` (an anti-aliasing FIR
    evaluated at the kept samples only, edges held). numpy only: importing ``scipy.signal`` would cost a
    fresh analysis a good part of its time budget.

    Parameters
    ----------
    x : (n,) or (n, m) float64
        The signal, decimated along axis 0 (any unit).
    sample_rate_hz : float
        Its rate, Hz.
    config : FogConfig

    Returns
    -------
    x_decimated : (ceil(n / q),) or (ceil(n / q), m) float64
        The decimated signal, in the unit of ``x`` (``x`` itself when the factor q is 1).
    rate_hz : float
        Its rate, Hz.
    """
    q, rate = _decimation(sample_rate_hz, config)
    if q == 1:
        return x, rate
    h = _lowpass_taps(q)
    half = (h.shape[0] - 1) // 2
    n_out = -(-x.shape[0] // q)
    columns = x.reshape(x.shape[0], -1).T
    out = np.empty((columns.shape[0], n_out))
    padded = np.empty(x.shape[0] + 2 * half)
    for c, col in enumerate(columns):
        padded[:half], padded[half:-half], padded[-half:] = col[0], col, col[-1]
        # numpy's own loop on the strided windows, in the order of the taps (a BLAS or einsum sum differs by
        # ≤ 4e-13 relative: the features' rounding, FEATURE_DECIMALS, absorbs it)
        out[c] = np.lib.stride_tricks.sliding_window_view(padded, h.shape[0])[: n_out * q : q] @ h
    return np.asarray(out.T.reshape((n_out, *x.shape[1:])), dtype=np.float64), rate


def window_centres_s(n_samples: int, sample_rate_hz: float, config: FogConfig) -> FloatArray:
    """Centre times of the analysis windows of a recording (on the resampled signal, :func:`resampled`).

    Parameters
    ----------
    n_samples : int
        Samples in the recording.
    sample_rate_hz : float
        Its rate, Hz.
    config : FogConfig

    Returns
    -------
    (n_windows,) float64
        Each window's centre, s from the first sample; empty when the recording is shorter than a window.
    """
    q, rate = _decimation(sample_rate_hz, config)
    n = -(-n_samples // q)
    win, hop = _win_hop(rate, config)
    if n < win:
        return np.empty(0)
    starts = np.arange(0, n - win + 1, hop)
    return np.asarray((starts + (win - 1) / 2.0) / rate, dtype=np.float64)


def _win_hop(sample_rate_hz: float, config: FogConfig) -> tuple[int, int]:
    return max(8, round(config.window_s * sample_rate_hz)), max(1, round(config.hop_s * sample_rate_hz))


def _centred_windows(x: FloatArray, sample_rate_hz: float, width_s: float, config: FogConfig) -> FloatArray:
    """Views (n_windows, width) of ``x``, one per analysis window.

    Each is ``width_s`` long (at most ``config.window_s``), centred in its analysis window
    (:func:`window_centres_s`).
    """
    win, hop = _win_hop(sample_rate_hz, config)
    n_windows = (x.shape[0] - win) // hop + 1
    width = min(win, max(8, round(width_s * sample_rate_hz)))
    off = (win - width) // 2
    return np.lib.stride_tricks.sliding_window_view(x, width)[off::hop][:n_windows]


def _window_spectra(
    x: FloatArray,
    sample_rate_hz: float,
    bands_hz: Sequence[tuple[float, float]],
    config: FogConfig,
    width_s: float | None = None,
    shape_band_hz: tuple[float, float] | None = None,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Band powers on each analysis window, and the spectrum's entropy and dominant frequency.

    Band powers (n_windows, n_bands) on windows of ``width_s`` (default ``config.window_s``) centred in the
    analysis windows (mean removed, Hann window), and, over ``shape_band_hz``, each window's normalised spectral
    entropy (0: one line, 1: flat) and dominant frequency, Hz (both (n_windows,); empty without the band).
    """
    win, _ = _win_hop(sample_rate_hz, config)
    if x.shape[0] < win:
        return np.empty((0, len(bands_hz))), np.empty(0), np.empty(0)
    view = _centred_windows(x, sample_rate_hz, config.window_s if width_s is None else width_s, config)
    width = view.shape[1]
    freqs = np.fft.rfftfreq(width, 1.0 / sample_rate_hz)
    masks = np.stack([(freqs > lo) & (freqs <= hi) for lo, hi in bands_hz], axis=1).astype(np.float64)
    taper = np.hanning(width)
    n_windows = view.shape[0]
    out = np.empty((n_windows, len(bands_hz)))
    entropy = np.empty(n_windows if shape_band_hz else 0)
    peak_hz = np.empty(n_windows if shape_band_hz else 0)
    if shape_band_hz:
        in_band = (freqs > shape_band_hz[0]) & (freqs <= shape_band_hz[1])
        band_freqs = freqs[in_band]
        log_bins = math.log(max(int(np.count_nonzero(in_band)), 2))
    for k in range(0, n_windows, _CHUNK_WINDOWS):
        seg = view[k : k + _CHUNK_WINDOWS]
        seg = (seg - seg.mean(axis=1, keepdims=True)) * taper
        spec = np.fft.rfft(seg, axis=1)
        power = spec.real**2 + spec.imag**2
        out[k : k + _CHUNK_WINDOWS] = power @ masks
        if shape_band_hz:
            band = power[:, in_band]
            share = band / np.maximum(band.sum(axis=1, keepdims=True), _EPS)
            entropy[k : k + _CHUNK_WINDOWS] = -np.sum(share * np.log(share + _EPS), axis=1) / log_bins
            peak_hz[k : k + _CHUNK_WINDOWS] = band_freqs[np.argmax(band, axis=1)]
    return out * (2.0 / (width * float(np.sum(taper**2)))), entropy, peak_hz


def band_powers(
    x: FloatArray, sample_rate_hz: float, bands_hz: Sequence[tuple[float, float]], config: FogConfig
) -> FloatArray:
    """Power of a signal in each band on each analysis window (mean removed, Hann window).

    A band is ``low < f ≤ high`` (the shared edge 3 Hz belongs to the locomotor band).

    Parameters
    ----------
    x : (n,) float64
        The signal (any unit), at the analysis rate.
    sample_rate_hz : float
        Its rate, Hz.
    bands_hz : sequence of (low, high) float
        The bands' edges, Hz.
    config : FogConfig

    Returns
    -------
    (n_windows, n_bands) float64
        The power, in the unit of ``x`` squared: each band's share of the window's mean square.
    """
    return _window_spectra(x, sample_rate_hz, bands_hz, config)[0]


# ----------------------------------------------------------------------------------------------- features


def _leg_signals(
    acc_mps2: FloatArray, gyr_radps: FloatArray, sample_rate_hz: float, config: FogConfig
) -> tuple[FloatArray, FloatArray, float]:
    """One leg sensor's signals for the detector, decimated (:func:`resampled`).

    Returns (vertical acceleration m/s², angular rate about the main axis rad/s, their rate Hz).
    """
    acc, fs = resampled(acc_mps2, sample_rate_hz, config)
    vert = vertical_acceleration_mps2(acc, fs, config.gravity_lowpass_s)
    rate, _ = resampled(principal_rate_radps(gyr_radps), sample_rate_hz, config)
    return vert, rate, fs


def _windowed_corr(a: FloatArray, b: FloatArray, sample_rate_hz: float, config: FogConfig) -> FloatArray:
    """|Pearson correlation| of two signals per window (how much the legs move together)."""
    win, hop = _win_hop(sample_rate_hz, config)
    va = np.lib.stride_tricks.sliding_window_view(a, win)[::hop]
    vb = np.lib.stride_tricks.sliding_window_view(b, win)[::hop]
    out = np.empty(va.shape[0])
    for k in range(0, va.shape[0], _CHUNK_WINDOWS):
        x = va[k : k + _CHUNK_WINDOWS]
        y = vb[k : k + _CHUNK_WINDOWS]
        x = x - x.mean(axis=1, keepdims=True)
        y = y - y.mean(axis=1, keepdims=True)
        num = np.einsum("ij,ij->i", x, y)
        den = np.sqrt(np.einsum("ij,ij->i", x, x) * np.einsum("ij,ij->i", y, y))
        out[k : k + _CHUNK_WINDOWS] = np.abs(num) / np.maximum(den, _EPS)
    return out


def _log_ratio(num: FloatArray, den: FloatArray, floor: float) -> FloatArray:
    return np.asarray(np.log((num + floor) / (den + floor)), dtype=np.float64)


def fog_features(
    shanks: Sequence[tuple[FloatArray, FloatArray]], sample_rate_hz: float, config: FogConfig = FogConfig()
) -> FloatArray:
    """The model's features (:data:`FEATURE_NAMES`) per window, (n_windows, n_features).

    Parameters
    ----------
    shanks : two (acc (n, 3) m/s², gyr (n, 3) rad/s) pairs
        The left and right shank sensors in their own axes, on one time base.
    """
    return _features(shanks, sample_rate_hz, config)[0]


_MULTI_SCALE_S: Final = (1.0, 2.0, 4.0)
_SHAPE_BAND_HZ: Final = (0.3, 8.0)


@dataclass(frozen=True)
class _LegSpectra:
    """One shank's decimated signals and spectra (:func:`_features` computes the two legs side by side)."""

    rate_radps: FloatArray
    """Angular rate about the axis of largest variance, at ``sample_rate_hz``."""
    sample_rate_hz: float
    """The decimated rate."""
    acc_powers: FloatArray
    """Band powers of the vertical acceleration on the analysis windows, (n_windows, n_bands)."""
    gyr_spectra: tuple[FloatArray, FloatArray, FloatArray]
    """The rate's band powers, spectral entropy and dominant frequency on the analysis windows."""
    other_scales: dict[float, tuple[FloatArray, FloatArray]]
    """Band powers of the acceleration and of the rate on windows of the other multi-scale widths, by width."""


def _features(
    shanks: Sequence[tuple[FloatArray, FloatArray]], sample_rate_hz: float, config: FogConfig
) -> tuple[FloatArray, BoolArray]:
    """The features and the quiet standing at the decimated rate.

    The quiet standing is :func:`_quiet_decimated`'s; the detector maps it to the samples.
    """
    if len(shanks) != 2:
        raise ConfigurationError(f"freezing of gait: expected both shanks, got {len(shanks)} sensors")
    _check_rate(sample_rate_hz, config)
    bands = (config.locomotor_band_hz, config.freeze_band_hz)
    other_widths_s = [w for w in _MULTI_SCALE_S if w != config.window_s]

    def leg_part(shank: tuple[FloatArray, FloatArray]) -> _LegSpectra:
        # one shank's signals and spectra: the two legs are independent, so on two threads (the analysis
        # waits for this stage alone, and numpy releases the GIL in the long loops)
        vert, rate, fs = _leg_signals(shank[0], shank[1], sample_rate_hz, config)
        return _LegSpectra(
            rate_radps=rate,
            sample_rate_hz=fs,
            acc_powers=band_powers(vert, fs, bands, config),
            gyr_spectra=_window_spectra(rate, fs, bands, config, shape_band_hz=_SHAPE_BAND_HZ),
            other_scales={
                w: (
                    _window_spectra(vert, fs, bands, config, w)[0],
                    _window_spectra(rate, fs, bands, config, w)[0],
                )
                for w in other_widths_s
            },
        )

    parts = map_concurrently(leg_part, shanks)
    fs = parts[0].sample_rate_hz
    rates = [part.rate_radps for part in parts]
    acc_p = np.stack([part.acc_powers for part in parts])  # (2, w, 2): leg, window, band
    gyr_spectra = [part.gyr_spectra for part in parts]
    gyr_p = np.stack([g[0] for g in gyr_spectra])
    entropy = np.stack([g[1] for g in gyr_spectra])  # (2, w)
    peak_hz = np.stack([g[2] for g in gyr_spectra])
    # floors: a still sensor has ~zero power in both bands; its index is then 0, not noise over noise
    fi_acc = _log_ratio(acc_p[..., 1], acc_p[..., 0], 1e-3)
    fi_gyr = _log_ratio(gyr_p[..., 1], gyr_p[..., 0], 1e-4)
    pow_acc = np.log(acc_p.sum(axis=2) + 1e-3)
    pow_gyr = np.log(gyr_p.sum(axis=2) + 1e-4)
    # the recording's own walking: the 90th percentile of each leg's locomotor power
    loco_ref = np.percentile(gyr_p[..., 0], 90, axis=1, keepdims=True)
    acc_ref = np.percentile(acc_p[..., 0], 90, axis=1, keepdims=True)
    loco_rel = _log_ratio(gyr_p[..., 0], loco_ref, 1e-4)
    tremble_gyr = _log_ratio(gyr_p[..., 1], loco_ref, 1e-4)
    tremble_acc = _log_ratio(acc_p[..., 1], acc_ref, 1e-3)
    corr = _windowed_corr(rates[0], rates[1], fs, config)
    base = np.column_stack(
        [
            fi_acc.mean(axis=0),
            fi_acc.min(axis=0),
            fi_gyr.mean(axis=0),
            fi_gyr.min(axis=0),
            pow_acc.mean(axis=0),
            pow_gyr.mean(axis=0),
            tremble_gyr.max(axis=0),
            loco_rel.mean(axis=0),
            loco_rel.max(axis=0),
            tremble_acc.max(axis=0),
            corr,
            # each leg's index against its own median over the recording (sensor and patient baselines)
            (fi_acc - np.median(fi_acc, axis=1, keepdims=True)).mean(axis=0),
            (fi_gyr - np.median(fi_gyr, axis=1, keepdims=True)).mean(axis=0),
        ]
    )
    ctx = _moving_mean(base[:, [0, 2, 7, 5]], max(1, round(config.context_s / config.hop_s)))
    # against the recording's own moving windows (quiet standing has neither a stride nor a tremor)
    near_quiet = _quiet_decimated(rates, fs, config)
    moving = ~_quiet_windows(near_quiet, fs, config)
    if np.count_nonzero(moving) < 2:
        moving = np.ones_like(moving)

    def rel_mean(v: FloatArray) -> FloatArray:
        return np.asarray((v - np.median(v[:, moving], axis=1, keepdims=True)).mean(axis=0), dtype=np.float64)

    shape = [
        entropy.mean(axis=0),
        entropy.min(axis=0),
        entropy.max(axis=0),
        rel_mean(entropy),
        peak_hz.mean(axis=0),
        peak_hz.min(axis=0),
        peak_hz.max(axis=0),
        rel_mean(peak_hz),
    ]
    scales = []
    for width_s in _MULTI_SCALE_S:
        if width_s == config.window_s:  # the analysis windows' own spectra, computed above
            acc_w, gyr_w = acc_p, gyr_p
        else:
            acc_w = np.stack([part.other_scales[width_s][0] for part in parts])
            gyr_w = np.stack([part.other_scales[width_s][1] for part in parts])
        scales.append(rel_mean(_log_ratio(acc_w[..., 1], acc_w[..., 0], 1e-3)))
        scales.append(rel_mean(_log_ratio(gyr_w[..., 1], gyr_w[..., 0], 1e-4)))
    features = np.column_stack([base, ctx, *shape, *scales])
    return np.asarray(np.round(features, FEATURE_DECIMALS), dtype=np.float64), near_quiet


def freeze_index_score(
    shanks: Sequence[tuple[FloatArray, FloatArray]], sample_rate_hz: float, config: FogConfig = FogConfig()
) -> FloatArray:
    """Moore 2008's freeze index per analysis window (higher: more freezing-like).

    Parameters
    ----------
    shanks : sequence of ((n, 3) float64, (n, 3) float64)
        Each shank's raw specific force, m/s², and angular rate, rad/s, in its own axes.
    sample_rate_hz : float
        Their rate, Hz.
    config : FogConfig

    Returns
    -------
    (n_windows,) float64
        The mean over the shanks of log(P 3–8 Hz / P 0.5–3 Hz) of the vertical acceleration (dimensionless).
    """
    _check_rate(sample_rate_hz, config)
    bands = (config.locomotor_band_hz, config.freeze_band_hz)
    scores = []
    for acc, _ in shanks:
        low, fs = resampled(acc, sample_rate_hz, config)
        p = band_powers(vertical_acceleration_mps2(low, fs, config.gravity_lowpass_s), fs, bands, config)
        scores.append(_log_ratio(p[:, 1], p[:, 0], 1e-3))
    return np.asarray(np.mean(scores, axis=0), dtype=np.float64)


def _check_rate(sample_rate_hz: float, config: FogConfig) -> None:
    if not sample_rate_hz > 2.0 * config.freeze_band_hz[1]:
        raise SignalError(
            f"freezing of gait: the sample rate {sample_rate_hz:.1f} Hz does not resolve the freeze band up to "
            f"{config.freeze_band_hz[1]:.0f} Hz"
        )


# ----------------------------------------------------------------------------------------------- episodes


def window_to_samples(
    window_values: FloatArray, n_samples: int, sample_rate_hz: float, config: FogConfig
) -> FloatArray:
    """Interpolate per-window values, given at the windows' centres, to every sample (held at the ends).

    Parameters
    ----------
    window_values : (n_windows,) float64
        One value per analysis window (any unit).
    n_samples : int
        Samples in the recording.
    sample_rate_hz : float
        Its rate, Hz.
    config : FogConfig

    Returns
    -------
    (n_samples,) float64
        The values at every sample, in their unit; zeros when the recording is shorter than a window.
    """
    centres = window_centres_s(n_samples, sample_rate_hz, config)
    if centres.shape[0] == 0:
        return np.zeros(n_samples)
    t = np.arange(n_samples) / sample_rate_hz
    return np.asarray(np.interp(t, centres, window_values), dtype=np.float64)


def episodes_from_mask(
    mask: BoolArray, sample_rate_hz: float, min_duration_s: float, merge_gap_s: float
) -> tuple[Episode, ...]:
    """Turn the runs of True samples into episodes.

    Runs whose gap (samples between them) is shorter than ``merge_gap_s`` are merged first, then episodes
    shorter than ``min_duration_s`` dropped. An episode from sample i to j (inclusive) lasts
    (j + 1 − i) / rate seconds.

    Parameters
    ----------
    mask : (n,) bool
        The samples judged frozen.
    sample_rate_hz : float
        Their rate, Hz.
    min_duration_s : float
        Shortest episode kept, s.
    merge_gap_s : float
        Gaps shorter than this are merged, s.

    Returns
    -------
    tuple of Episode
        In time order.

    Raises
    ------
    SignalError
        ``mask`` is not one-dimensional.
    """
    m = np.asarray(mask, dtype=np.bool_)
    if m.ndim != 1:
        raise SignalError(f"freezing mask: expected one dimension, got shape {m.shape}")
    edges = np.diff(np.concatenate(([0], m.astype(np.int8), [0])))
    starts = np.flatnonzero(edges == 1)
    stops = np.flatnonzero(edges == -1)  # exclusive
    if starts.shape[0] == 0:
        return ()
    gap_max = merge_gap_s * sample_rate_hz
    keep_start = np.concatenate(([True], (starts[1:] - stops[:-1]) >= gap_max))
    keep_stop = np.concatenate((keep_start[1:], [True]))
    starts, stops = starts[keep_start], stops[keep_stop]
    long_enough = (stops - starts) >= min_duration_s * sample_rate_hz - 1e-9
    return tuple(
        Episode(int(a), int(b) - 1, float(a / sample_rate_hz), float(b / sample_rate_hz))
        for a, b in zip(starts[long_enough], stops[long_enough], strict=True)
    )


def quiet_mask(
    shanks: Sequence[tuple[FloatArray, FloatArray]], sample_rate_hz: float, config: FogConfig = FogConfig()
) -> BoolArray:
    """Samples the detector does not judge: quiet standing, with a margin.

    Quiet: every shank's angular rate (about its main axis) has a moving RMS about its moving mean below
    ``config.still_gyr_rms_radps`` over ``config.still_window_s``; ``config.still_margin_s`` on either side
    of it is left out too.

    Parameters
    ----------
    shanks : sequence of ((n, 3) float64, (n, 3) float64)
        Each shank's raw specific force, m/s², and angular rate, rad/s, in its own axes.
    sample_rate_hz : float
        Their rate, Hz.
    config : FogConfig

    Returns
    -------
    (n,) bool
        True where the detector does not judge.
    """
    rates = [resampled(principal_rate_radps(gyr), sample_rate_hz, config)[0] for _, gyr in shanks]
    fs = _decimation(sample_rate_hz, config)[1]
    return _quiet(_quiet_decimated(rates, fs, config), int(shanks[0][1].shape[0]), sample_rate_hz, config)


def _quiet_decimated(rates: Sequence[FloatArray], fs: float, config: FogConfig) -> BoolArray:
    """:func:`quiet_mask` at the shanks' decimated rate ``fs``, from their decimated angular rates."""
    m = int(rates[0].shape[0])
    width = max(1, round(config.still_window_s * fs))
    quiet = np.ones(m, dtype=np.bool_)
    for rate in rates:
        both = _moving_mean(np.column_stack([rate, rate * rate]), width)
        variance = np.maximum(both[:, 1] - both[:, 0] ** 2, 0.0)
        quiet &= variance < config.still_gyr_rms_radps**2
    reach = round(config.still_margin_s * fs)
    counts = np.concatenate(([0], np.cumsum(quiet, dtype=np.int64)))
    idx = np.arange(m)
    return np.asarray(
        (counts[np.minimum(idx + reach + 1, m)] - counts[np.maximum(idx - reach, 0)]) > 0, dtype=np.bool_
    )


def _quiet_windows(near: BoolArray, fs: float, config: FogConfig) -> BoolArray:
    """Whether each analysis window's centre sample is quiet, (n_windows,).

    ``near`` is :func:`_quiet_decimated`'s mask.
    """
    win, hop = _win_hop(fs, config)
    n_windows = (near.shape[0] - win) // hop + 1
    return np.asarray(near[np.arange(n_windows) * hop + (win - 1) // 2], dtype=np.bool_)


def _quiet(near: BoolArray, n: int, sample_rate_hz: float, config: FogConfig) -> BoolArray:
    """:func:`quiet_mask` from its decimated form ``near`` (:func:`_quiet_decimated`).

    Mapped to the ``n`` samples: decimated sample k is sample k·q.
    """
    q, _ = _decimation(sample_rate_hz, config)
    m = near.shape[0]
    return np.asarray(near[np.minimum((np.arange(n) + q // 2) // q, m - 1)], dtype=np.bool_)


def detect_freezing(
    sensors: Mapping[str, tuple[FloatArray, FloatArray]],
    sample_rate_hz: float,
    model: FogModel,
    config: FogConfig = FogConfig(),
) -> FreezingResult:
    """Freezing of gait in one recording.

    Parameters
    ----------
    sensors : mapping location → (acc (n, 3) m/s², gyr (n, 3) rad/s)
        Needs ``left_shank`` and ``right_shank``; other locations (thighs) are accepted and not used by the
        shanks-only model.
    sample_rate_hz : float
    model : FogModel
    config : FogConfig

    Returns
    -------
    FreezingResult
        Without episodes for a recording shorter than one window (nothing to judge).
    """
    try:
        shanks = [sensors["left_shank"], sensors["right_shank"]]
    except KeyError as exc:
        raise ConfigurationError(f"freezing of gait: sensor {exc.args[0]!r} is missing") from None
    n = int(shanks[0][0].shape[0])
    for acc, gyr in shanks:
        if acc.shape != (n, 3) or gyr.shape != (n, 3):
            raise SignalError(f"freezing of gait: expected shank streams of shape ({n}, 3)")
    if n < math.ceil((config.window_s + config.context_s) * sample_rate_hz):
        return FreezingResult(np.zeros(n), np.zeros(n, dtype=np.bool_), (), sample_rate_hz, model.version)
    features, near_quiet = _features(shanks, sample_rate_hz, config)
    probability = window_to_samples(model.probability(features), n, sample_rate_hz, config)
    probability[_quiet(near_quiet, n, sample_rate_hz, config)] = 0.0
    above = probability >= model.threshold
    episodes = episodes_from_mask(above, sample_rate_hz, config.min_duration_s, config.merge_gap_s)
    frozen = np.zeros(n, dtype=np.bool_)
    for e in episodes:
        frozen[e.start_idx : e.end_idx + 1] = True
    return FreezingResult(probability, frozen, episodes, sample_rate_hz, model.version)


__all__ = [
    "FEATURE_DECIMALS",
    "FEATURE_NAMES",
    "Episode",
    "FogConfig",
    "FogModel",
    "FogTrees",
    "FreezingResult",
    "band_powers",
    "detect_freezing",
    "episodes_from_mask",
    "fog_features",
    "freeze_index_score",
    "quiet_mask",
    "resampled",
    "window_centres_s",
    "window_to_samples",
]
