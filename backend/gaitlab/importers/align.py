"""Timestamp alignment: run the checks on each stream and resample all onto one uniform grid."""

from __future__ import annotations

from collections.abc import Sequence
from datetime import UTC, datetime

import numpy as np

from gaitcore.parallel import map_concurrently
from gaitlab.importers.checks import (
    RawStream,
    check_duplicates,
    check_nan,
    check_range,
    check_time,
    check_units,
    detect_clipping,
)
from gaitlab.importers.errors import RecordingImportError
from gaitlab.importers.model import BoolArray, FloatArray, ImportedRecording, SensorStream


def _mask_on_grid(mask: BoolArray | None, grid: FloatArray, time_s: FloatArray, k0: int | None) -> BoolArray:
    """A per-sample mask on the common grid: sliced when the samples already lie on it (``k0``), else True
    wherever the interpolation touches a masked sample."""
    n = grid.shape[0]
    if mask is None or not mask.any():
        return np.zeros(n, bool)
    if k0 is not None:
        return mask[k0 : k0 + n].copy()
    return np.interp(grid, time_s, mask.astype(np.float64)) > 0.0


RATE_TOLERANCE = 0.01
"""Rates this close (relative) count as the same: snapped to an integer, and resampled without a warning."""


def common_rate_hz(rates_hz: Sequence[float]) -> float:
    """The common output rate: the highest stream rate, snapped to an integer when within 1 %."""
    r = max(rates_hz)
    return float(round(r)) if abs(r - round(r)) < RATE_TOLERANCE * r else round(r, 3)


ON_GRID_TOLERANCE = 1e-6
"""A stream is on the grid when every timestamp is within this fraction of a sample interval of it."""


def _on_grid(time_s: FloatArray, grid: FloatArray, rate_hz: float) -> int | None:
    """Index of the stream sample at ``grid[0]`` when the stream's timestamps *are* the grid, else None."""
    n = grid.shape[0]
    tol = ON_GRID_TOLERANCE / rate_hz
    k0 = int(np.searchsorted(time_s, grid[0] - tol))
    if k0 + n > time_s.shape[0]:
        return None
    seg = time_s[k0 : k0 + n]
    if abs(float(seg[0]) - float(grid[0])) > tol or abs(float(seg[-1]) - float(grid[-1])) > tol:
        return None
    return k0 if float(np.max(np.abs(seg - grid))) <= tol else None


EPOCH_FROM_S = 1e9
"""Times from this value on (2001-09-09) are read as Unix epoch seconds (MetaBase's clock), not as seconds
from the start of a recording (a recording is never 31 years long) ..."""
EPOCH_UNTIL_S = 4e9
"""... up to this one (2096): a larger time is not an epoch in seconds (milliseconds, say) and is shown as
the number it is."""


def time_label(t_s: float) -> str:
    """A stream's time as a user reads it: the date and time (UTC, to the millisecond) for an epoch clock
    (MetaBase), else seconds from the start of the file."""
    if EPOCH_FROM_S <= t_s < EPOCH_UNTIL_S:
        return datetime.fromtimestamp(float(t_s), UTC).strftime("%Y-%m-%d %H:%M:%S.%f")[:-3] + " UTC"
    return f"{float(t_s):.2f} s"


def build_recording(
    fmt: str,
    source_files: Sequence[str],
    streams: Sequence[RawStream],
    warnings: Sequence[str] = (),
    *,
    rate_hz: float | None = None,
    shared_clock: bool = True,
) -> ImportedRecording:
    """Check every stream, align them on their timestamps and resample onto one uniform grid.

    Streams are aligned on time (never by row number) by linear interpolation onto
    ``t0 + k / rate_hz`` over the interval where all streams overlap. ``shared_clock=False``: the streams'
    times are each on their own clock (kept as :attr:`ImportedRecording.shared_clock`).
    """
    if not streams:
        raise RecordingImportError(f"{', '.join(source_files)}: no sensor data found")
    seen: dict[str, RawStream] = {}
    for s in streams:
        if s.location in seen:
            raise RecordingImportError(
                f"location {s.location!r} appears twice ({seen[s.location].acc_file} and {s.acc_file}); "
                "each location can carry one sensor"
            )
        seen[s.location] = s

    def check(s: RawStream) -> float:
        check_nan(s)
        rate = check_time(s)
        check_units(s)
        check_range(s)
        detect_clipping(s)
        return rate

    # The streams are independent: checked (and below resampled) on threads — numpy releases the GIL on
    # the long arrays. The first failing stream in order raises, as in a plain loop.
    rates = map_concurrently(check, streams)
    fs = rate_hz if rate_hz is not None else common_rate_hz(rates)
    for s, r in zip(streams, rates, strict=True):
        if abs(r - fs) > RATE_TOLERANCE * fs:  # said, not done silently: its samples are interpolated
            s.warnings.append(
                f"recorded at {r:.4g} Hz, resampled to {fs:.4g} Hz by linear interpolation (the sensors' "
                "rates differ)"
            )
    t0 = max(float(s.time_s[0]) for s in streams)
    t1 = min(float(s.time_s[-1]) for s in streams)
    if t1 - t0 < 2.0:
        spans = "; ".join(
            f"{s.location}: {time_label(s.time_s[0])} to {time_label(s.time_s[-1])}" for s in streams
        )
        raise RecordingImportError(
            f"the sensors' time ranges overlap by {max(t1 - t0, 0.0):.2f} s; at least 2 s of common data are "
            f"needed ({spans}) — are these files from the same recording?"
        )
    rec_warn = list(warnings)
    longest = max(float(s.time_s[-1] - s.time_s[0]) for s in streams)
    if t1 - t0 < 0.8 * longest:
        rec_warn.append(f"sensors overlap for {t1 - t0:.1f} s of {longest:.1f} s; only the overlap is kept")
    rec_warn.extend(check_duplicates(list(streams)))
    n = int(np.floor((t1 - t0) * fs + 1e-9)) + 1
    grid = t0 + np.arange(n, dtype=np.float64) / fs
    grid.flags.writeable = False

    def on_grid(s: RawStream) -> SensorStream:
        k0 = _on_grid(s.time_s, grid, fs)
        if k0 is not None:
            # The samples already lie on the grid (to float rounding): interpolation would return them.
            # Taken as they are (no copy when contiguous: the parsed blocks are; 70 MB for an hour of 4 sensors).
            acc = np.ascontiguousarray(s.acc_mps2[k0 : k0 + n], dtype=np.float64)
            gyr = np.ascontiguousarray(s.gyr_radps[k0 : k0 + n], dtype=np.float64)
        else:
            acc = np.empty((n, 3))
            gyr = np.empty((n, 3))
            for j in range(3):
                acc[:, j] = np.interp(grid, s.time_s, s.acc_mps2[:, j])
                gyr[:, j] = np.interp(grid, s.time_s, s.gyr_radps[:, j])
        return SensorStream(
            location=s.location,
            time_s=grid,
            acc_mps2=acc,
            gyr_radps=gyr,
            sample_rate_hz=fs,
            clipped=_mask_on_grid(s.clipped, grid, s.time_s, k0),
            gyr_clipped=_mask_on_grid(s.gyr_clipped, grid, s.time_s, k0),
            warnings=tuple(s.warnings),
        )

    out = {s.location: g for s, g in zip(streams, map_concurrently(on_grid, streams), strict=True)}
    ids = {s.location: s.device_id for s in streams if s.device_id}
    return ImportedRecording(
        format=fmt,
        source_files=tuple(source_files),
        sample_rate_hz=fs,
        sensors=out,
        warnings=tuple(rec_warn),
        device_ids=ids,
        shared_clock=shared_clock,
    )
