"""Data checks shared by all importers: raw stream container, timestamps, NaN runs, units, clipping.

Every check either returns findings as warnings or raises :class:`RecordingImportError` with a message that
names the file, the location and what was expected.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from gaitcore.conventions import G_MPS2
from gaitlab.importers.errors import RecordingImportError

MIN_SAMPLE_RATE_HZ = 40.0
MAX_NAN_RUN_SAMPLES = 5
ACC_UNITS = {"mps2": 1.0, "g": G_MPS2}
GYR_UNITS = {"radps": 1.0, "dps": float(np.pi / 180.0)}
CLIP_MIN_ACC_MPS2 = 1.5 * G_MPS2
CLIP_MIN_GYR_RADPS = 3.5
MAX_ABS_ACC_MPS2 = 250.0 * G_MPS2
"""No body-worn accelerometer measures more (high-g parts, e.g. APDM Opal's, end at ±200 g)."""
MAX_ABS_GYR_RADPS = float(np.radians(5000.0))
"""No body-worn gyroscope measures more (the widest parts end at ±4000 °/s; the shared recordings reach
±2000 °/s, HuGaDB's saturation, and 10.5 g)."""
AXES = ("x", "y", "z")

FloatArray = NDArray[np.float64]


@dataclass
class RawStream:
    """One sensor as parsed, before checks and resampling (internal).

    ``acc_mps2`` / ``gyr_radps`` are already converted with the *declared* units; ``acc_unit`` and
    ``gyr_unit`` keep the declaration so the unit check can name it. ``line_numbers`` (n,) maps samples to
    1-based lines of ``acc_file`` (or is None).
    """

    location: str
    time_s: FloatArray
    acc_mps2: FloatArray
    gyr_radps: FloatArray
    acc_unit: str
    gyr_unit: str
    acc_file: str
    gyr_file: str
    line_numbers: NDArray[np.int64] | None = None
    device_id: str | None = None
    channel_names: tuple[str, ...] = ()
    warnings: list[str] = field(default_factory=list)
    clipped: NDArray[np.bool_] | None = None
    gyr_clipped: NDArray[np.bool_] | None = None
    """Where a gyroscope channel saturated (a subset of ``clipped``)."""

    def line_of(self, i: int) -> str:
        """Human-readable position of sample ``i``."""
        if self.line_numbers is not None and 0 <= i < self.line_numbers.shape[0]:
            return f"line {int(self.line_numbers[i])}"
        return f"sample {i}"

    def channel(self, j: int) -> str:
        """Name of value channel ``j`` (0-2 acc, 3-5 gyro)."""
        if len(self.channel_names) == 6:
            return self.channel_names[j]
        return ("acc_" if j < 3 else "gyr_") + AXES[j % 3]


def _runs(mask: NDArray[np.bool_]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Start indices and lengths of the runs of True in ``mask``."""
    if mask.size == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    d = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    starts = np.flatnonzero(d == 1)
    ends = np.flatnonzero(d == -1)
    return starts.astype(np.int64), (ends - starts).astype(np.int64)


def _keep(s: RawStream, keep: NDArray[np.bool_]) -> None:
    s.time_s = s.time_s[keep]
    s.acc_mps2 = s.acc_mps2[keep]
    s.gyr_radps = s.gyr_radps[keep]
    if s.line_numbers is not None:
        s.line_numbers = s.line_numbers[keep]


def check_nan(s: RawStream, max_run: int = MAX_NAN_RUN_SAMPLES) -> None:
    """Drop isolated missing samples (warning); a NaN run longer than ``max_run`` samples is an error."""
    if not np.all(np.isfinite(s.time_s)):
        i = int(np.flatnonzero(~np.isfinite(s.time_s))[0])
        raise RecordingImportError(
            f"{s.acc_file}: {s.location}: time is missing or not finite at {s.line_of(i)}"
        )
    if np.isfinite(s.acc_mps2).all() and np.isfinite(s.gyr_radps).all():
        return
    vals = np.concatenate([s.acc_mps2, s.gyr_radps], axis=1)
    infinite = np.isinf(vals)
    if infinite.any():  # an overflowed or corrupt field, not a missing sample: never bridged
        i, j = (int(k) for k in np.argwhere(infinite)[0])
        f = s.acc_file if j < 3 else s.gyr_file
        raise RecordingImportError(
            f"{f}: {s.location}: {s.line_of(i)}, column {s.channel(j)}: {vals[i, j]} is not a measurement "
            f"({int(infinite.sum())} infinite value(s)); expected finite numbers (a missing sample may be "
            "NaN)"
        )
    bad = np.isnan(vals)
    for j in range(6):
        starts, lengths = _runs(bad[:, j])
        if lengths.size and lengths.max() > max_run:
            k = int(np.argmax(lengths))
            i = int(starts[k])
            f = s.acc_file if j < 3 else s.gyr_file
            raise RecordingImportError(
                f"{f}: {s.location}: column {s.channel(j)} has a run of {int(lengths[k])} missing (NaN) "
                f"samples starting at {s.line_of(i)}; at most {max_run} consecutive missing samples are "
                "bridged by interpolation"
            )
    row_bad = bad.any(axis=1)
    n_bad = int(row_bad.sum())
    s.warnings.append(
        f"{n_bad} sample(s) with missing values dropped (first at {s.line_of(int(np.argmax(row_bad)))})"
    )
    _keep(s, ~row_bad)


def check_time(s: RawStream) -> float:
    """Check the timestamps of one stream; return its sample rate in Hz.

    Non-monotonic time is an error; exactly repeated timestamps are dropped (warning); gaps and jitter are
    reported as warnings; fewer than 2 s of data or a rate below 40 Hz is an error.
    """
    t = s.time_s
    if t.shape[0] < 2:
        raise RecordingImportError(f"{s.acc_file}: {s.location}: fewer than 2 samples")
    dt = np.diff(t)
    back = np.flatnonzero(dt < 0)
    if back.size:
        i = int(back[0]) + 1
        raise RecordingImportError(
            f"{s.acc_file}: {s.location}: time is not monotonic: {t[i]:.6g} s at {s.line_of(i)} comes after "
            f"{t[i - 1]:.6g} s at {s.line_of(i - 1)} ({back.size} backward step(s)); expected increasing time"
        )
    dup = np.flatnonzero(dt == 0)
    if dup.size:
        s.warnings.append(
            f"{dup.size} duplicated timestamp(s) dropped (first at {s.line_of(int(dup[0]) + 1)}, t={t[dup[0]]:.6g} s)"
        )
        keep = np.ones(t.shape[0], bool)
        keep[dup + 1] = False
        _keep(s, keep)
        t = s.time_s
        dt = np.diff(t)
    if t.shape[0] < 2:
        raise RecordingImportError(f"{s.acc_file}: {s.location}: fewer than 2 distinct timestamps")
    med = float(np.median(dt))
    regular = dt < 2.5 * med
    rate_hz = float(1.0 / np.mean(dt[regular]))
    if rate_hz < MIN_SAMPLE_RATE_HZ:
        # 1000 times a body-worn sensor's rate: the usual mistake, times in milliseconds
        hint = (
            f"; the times step by {med:g} — are they in milliseconds? The time column must be in seconds"
            if MIN_SAMPLE_RATE_HZ <= 1000 * rate_hz <= 2000
            else ""
        )
        raise RecordingImportError(
            f"{s.acc_file}: {s.location}: sample rate {rate_hz:.1f} Hz is below the minimum of "
            f"{MIN_SAMPLE_RATE_HZ:.0f} Hz{hint}"
        )
    gaps = np.flatnonzero(~regular)
    if gaps.size:
        k = int(gaps[np.argmax(dt[gaps])])
        s.warnings.append(
            f"{gaps.size} gap(s) in the timestamps (longest {dt[k]:.3f} s after t={t[k]:.6g} s at "
            f"{s.line_of(k)}); bridged by linear interpolation"
        )
    jitter = float(np.std(dt[regular]) / med)
    if jitter > 0.1:
        s.warnings.append(f"timestamp jitter {100 * jitter:.0f} % of the sample interval")
    if t[-1] - t[0] < 2.0:
        raise RecordingImportError(
            f"{s.acc_file}: {s.location}: only {t[-1] - t[0]:.2f} s of data; at least 2 s are needed"
        )
    return rate_hz


def check_units(s: RawStream) -> None:
    """Refuse declared units that contradict the data (gravity magnitude, gyro range)."""
    with np.errstate(over="ignore", invalid="ignore"):  # a corrupt 1e308 field: check_range names it next
        norm = np.linalg.norm(s.acc_mps2, axis=1)
        spread = float(np.std(norm))
    med = float(np.median(norm))
    unit_acc = "g" if s.acc_unit == "g" else "m/s²"
    if not 6.0 < med < 16.0:
        if s.acc_unit != "g" and 0.6 < med < 1.6:
            hint = "; the values look like g (≈ 1.0 at rest) — declare the unit as g"
        elif s.acc_unit == "g" and 6.0 < med / G_MPS2 < 16.0:
            hint = "; the values look like m/s² (≈ 9.81 at rest) — declare the unit as m/s²"
        else:
            hint = ""
        raise RecordingImportError(
            f"{s.acc_file}: {s.location}: accelerometer declared in {unit_acc} but the median magnitude is "
            f"{med / (G_MPS2 if s.acc_unit == 'g' else 1.0):.3g} {unit_acc} "
            f"(expected ≈ {'1.0 g' if s.acc_unit == 'g' else '9.81 m/s²'} from gravity){hint}"
        )
    w = np.abs(s.gyr_radps)
    p99 = float(np.percentile(w, 99))
    moving = spread > 1.5
    if s.gyr_unit == "radps" and p99 > 40.0:
        raise RecordingImportError(
            f"{s.gyr_file}: {s.location}: gyroscope declared in rad/s but 1 % of the values exceed "
            f"{p99:.0f} rad/s (≈ {np.degrees(p99):.0f} °/s, beyond any limb motion); the values look like °/s"
        )
    if s.gyr_unit == "dps" and p99 > 40.0:
        raise RecordingImportError(
            f"{s.gyr_file}: {s.location}: gyroscope values up to {np.degrees(p99):.0f} °/s are beyond the "
            "range of body-worn sensors (±2000 °/s)"
        )
    if s.gyr_unit == "dps" and moving and p99 < np.radians(8.0):
        raise RecordingImportError(
            f"{s.gyr_file}: {s.location}: gyroscope declared in °/s but stays below {np.degrees(p99):.2f} °/s "
            "while the accelerometer shows movement; the values look like rad/s — declare the unit as rad/s"
        )


def check_range(s: RawStream) -> None:
    """Refuse values no body-worn sensor can measure (beyond ``MAX_ABS_ACC_MPS2`` / ``MAX_ABS_GYR_RADPS``).

    Run after :func:`check_units`, which explains wrong units from the bulk of the data; what is left beyond
    the limits are corrupt fields, which would otherwise pass silently and change every step length.
    """
    for values, limit, unit, offset in (
        (s.acc_mps2, MAX_ABS_ACC_MPS2, "m/s²", 0),
        (s.gyr_radps, MAX_ABS_GYR_RADPS, "rad/s", 3),
    ):
        beyond = np.abs(values) > limit
        if not beyond.any():
            continue
        i, j = (int(k) for k in np.argwhere(beyond)[0])
        f = s.acc_file if offset == 0 else s.gyr_file
        raise RecordingImportError(
            f"{f}: {s.location}: {s.line_of(i)}, column {s.channel(j + offset)}: {values[i, j]:.6g} {unit} "
            f"is beyond the range of any body-worn sensor ({int(beyond.sum())} such value(s)); expected "
            f"|acceleration| ≤ {MAX_ABS_ACC_MPS2:.0f} m/s² (250 g) and |angular rate| ≤ "
            f"{MAX_ABS_GYR_RADPS:.1f} rad/s (5000 °/s)"
        )


def detect_clipping(s: RawStream, min_run: int = 2) -> None:
    """Flag saturation plateaus: runs of ≥ ``min_run`` identical samples at a channel's extreme value.

    Only extremes beyond 1.5 g (acc) or 3.5 rad/s (gyro) count, so quiet standing with a coarse
    quantisation is not taken for saturation.
    """
    n = s.acc_mps2.shape[0]
    clipped = np.zeros(n, bool)
    gyr_clipped = np.zeros(n, bool)
    for j in range(6):
        x = s.acc_mps2[:, j] if j < 3 else s.gyr_radps[:, j - 3]
        thr = CLIP_MIN_ACC_MPS2 if j < 3 else CLIP_MIN_GYR_RADPS
        ch = np.zeros(n, bool)
        for v in (float(x.max()), float(x.min())):
            if abs(v) < thr:
                continue
            at = x == v
            starts, lengths = _runs(at)
            for st, ln in zip(starts[lengths >= min_run], lengths[lengths >= min_run], strict=True):
                ch[st : st + ln] = True
        if ch.any():
            clipped |= ch
            if j >= 3:
                gyr_clipped |= ch
            consequence = (
                "flagged as clipped"
                if j < 3
                else "the tilt integrated from it is wrong there: its steps are flagged gyro_clipped and kept "
                "out of the means (check the sensor's gyroscope range setting)"
            )
            s.warnings.append(
                f"channel {s.channel(j)} saturates at ±{abs(float(x[ch][0])):.4g} "
                f"{'m/s²' if j < 3 else 'rad/s'} on {100 * ch.mean():.1f} % of the samples ({consequence})"
            )
    s.clipped = clipped
    s.gyr_clipped = gyr_clipped


def check_duplicates(streams: list[RawStream]) -> list[str]:
    """Warn about sensors that carry identical data (a duplicated column block in the export)."""
    out = []
    for i, a in enumerate(streams):
        for b in streams[i + 1 :]:
            if a.acc_mps2.shape == b.acc_mps2.shape and np.array_equal(a.acc_mps2, b.acc_mps2):
                out.append(
                    f"{a.location} and {b.location} carry identical accelerometer data (duplicated columns in "
                    "the export?); do not analyse both"
                )
    return out
