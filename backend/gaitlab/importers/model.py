"""In-memory model of an imported recording (frozen; units in every name).

Conventions: ``docs/conventions.md``. Accelerations are specific force in m/s², angular rates in rad/s, both
in the *sensor's own axes* (no calibration applied); ``time_s`` is uniform at the recording's sample rate.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

CLOCKS_NOT_SYNCHRONISED = "sensor clocks not synchronised"
"""How the recording-level warning of a recording with ``shared_clock=False`` begins."""


@dataclass(frozen=True)
class SensorStream:
    """One sensor, resampled onto the recording's uniform time grid.

    Parameters
    ----------
    location : str
        ``left_shank``, ``right_shank``, ``left_thigh``, ``right_thigh`` or any other location name
        (``pelvis``, ``left_foot``, an unmapped ``device_<MAC>``...).
    time_s : (n,) float64
        Uniform sample times, s, in the source's own clock (see ``docs/formats.md``).
    acc_mps2 : (n, 3) float64
        Specific force in the sensor's own axes, m/s².
    gyr_radps : (n, 3) float64
        Angular rate in the sensor's own axes, rad/s.
    sample_rate_hz : float
        Uniform sample rate of ``time_s``, Hz.
    clipped : (n,) bool
        Samples next to a saturation plateau of any channel (do not trust them).
    gyr_clipped : (n,) bool or None
        The part of ``clipped`` where a gyroscope channel saturated (the tilt integrates a wrong rate there);
        None when not known (treated as no gyroscope clipping).
    warnings : tuple of str
        Per-sensor findings (gaps, jitter, duplicated timestamps, clipping, ...).
    """

    location: str
    time_s: FloatArray
    acc_mps2: FloatArray
    gyr_radps: FloatArray
    sample_rate_hz: float
    clipped: BoolArray
    warnings: tuple[str, ...] = ()
    gyr_clipped: BoolArray | None = None

    @property
    def n_samples(self) -> int:
        """Number of samples ``n``."""
        return int(self.time_s.shape[0])


@dataclass(frozen=True)
class ImportedRecording:
    """An imported recording: all sensors on one uniform time grid.

    Parameters
    ----------
    format : str
        ``"canonical"``, ``"metabase"``, ``"apdm_h5"``, ``"wide_csv"``, ``"hugadb"`` or ``"physilog"``.
    source_files : tuple of str
        File names the recording was read from (zip members as ``archive.zip!member``).
    sample_rate_hz : float
        Common uniform sample rate, Hz.
    sensors : Mapping[str, SensorStream]
        Streams by location.
    warnings : tuple of str
        Recording-level findings (assumed sample rate, ignored files, unmapped devices, ...).
    device_ids : Mapping[str, str]
        Location → device MAC / serial, when the format carries one.
    shared_clock : bool
        True when all sensors' timestamps come from one clock. False when each sensor kept its own clock and
        the offsets between them are unknown (Physilog exports of several sensors): per-sensor quantities
        (each foot's strides and heel strikes) hold, timing *between* sensors (left/right step split, double
        support) does not. Such a recording also carries a warning starting :data:`CLOCKS_NOT_SYNCHRONISED`.
    """

    format: str
    source_files: tuple[str, ...]
    sample_rate_hz: float
    sensors: Mapping[str, SensorStream]
    warnings: tuple[str, ...] = ()
    device_ids: Mapping[str, str] = field(default_factory=dict)
    shared_clock: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "sensors", MappingProxyType(dict(self.sensors)))
        object.__setattr__(self, "device_ids", MappingProxyType(dict(self.device_ids)))

    @property
    def all_warnings(self) -> tuple[str, ...]:
        """Recording warnings followed by every sensor's warnings (prefixed with its location)."""
        out = list(self.warnings)
        for loc, s in self.sensors.items():
            out.extend(f"{loc}: {w}" for w in s.warnings)
        return tuple(out)
