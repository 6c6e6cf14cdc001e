"""Bridge from an :class:`~gaitlab.importers.ImportedRecording` to :func:`gaitcore.pipeline.analyze_session`."""

from __future__ import annotations

import ctypes
import sys
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from gaitcore.anthropometry import SegmentLengths, segment_lengths_from_height
from gaitcore.conventions import LEG_LOCATIONS, PELVIS_LOCATIONS
from gaitcore.errors import ConfigurationError
from gaitcore.pipeline import AnalysisConfig, SensorInput, SessionAnalysis, analyze_session
from gaitlab.analyses.fog_model import with_fog_model
from gaitlab.importers import ImportedRecording
from gaitlab.importers.model import CLOCKS_NOT_SYNCHRONISED

DEFAULT_HEIGHT_M = 1.70

_M_TRIM_THRESHOLD = -1  # glibc <malloc.h>
_M_MMAP_THRESHOLD = -3
_M_ARENA_MAX = -8
_MMAP_THRESHOLD_BYTES = 32 << 20
_TRIM_THRESHOLD_BYTES = 32 << 20
_allocator_tuned = False


def tune_allocator() -> None:
    """glibc: a fixed mmap threshold of 32 MiB, a trim threshold of 32 MiB and one arena (once per process).

    The analysis allocates and frees many per-sample arrays of a few MiB: glibc's defaults mmap them anew and
    give freed heap tops back to the OS, so their pages fault in again each time; one arena keeps the worker
    threads from holding 32 MiB of free memory each. The measurements behind the three settings are in
    docs/operations.md ("Memory allocator"). No-op where the C library is not glibc.
    """
    global _allocator_tuned
    if _allocator_tuned or not sys.platform.startswith("linux"):
        return
    _allocator_tuned = True
    try:
        libc = ctypes.CDLL(None)
        libc.mallopt(_M_MMAP_THRESHOLD, _MMAP_THRESHOLD_BYTES)
        libc.mallopt(_M_TRIM_THRESHOLD, _TRIM_THRESHOLD_BYTES)
        libc.mallopt(_M_ARENA_MAX, 1)
        libc.malloc_trim(0)
    except (OSError, AttributeError):  # not glibc
        return


@dataclass(frozen=True)
class BodySize:
    """What the clinic knows of the patient's size: height, or measured segment lengths (both sides alike)."""

    height_m: float | None = None
    shank_m: float | None = None
    thigh_m: float | None = None

    def segment_lengths(self) -> tuple[SegmentLengths, str | None]:
        """Segment lengths, and a warning when they had to be assumed."""
        if (self.shank_m is None) != (self.thigh_m is None):
            raise ConfigurationError("give both the shank and the thigh length, or the body height")
        height = self.height_m if self.height_m is not None else DEFAULT_HEIGHT_M
        base = segment_lengths_from_height(height)
        warning = None
        if self.height_m is None and self.shank_m is None:
            warning = f"no body size given: segment lengths assumed from a height of {DEFAULT_HEIGHT_M:.2f} m"
        if self.shank_m is not None and self.thigh_m is not None:
            base = SegmentLengths(
                left_shank_m=self.shank_m,
                right_shank_m=self.shank_m,
                left_thigh_m=self.thigh_m,
                right_thigh_m=self.thigh_m,
                heel_behind_ankle_m=base.heel_behind_ankle_m,
                ankle_height_m=base.ankle_height_m,
                ankle_to_mtp_m=base.ankle_to_mtp_m,
                source="measured",
            )
        return base, warning


def body_size_of(doc: Mapping[str, Any] | None) -> BodySize:
    """The body size an analysis runs with, from its ``parameters["body"]`` (missing or null: nothing known,
    so the segment lengths are assumed from :data:`DEFAULT_HEIGHT_M`). The worker and the trends' "measured
    alike" check both read it through here."""
    body = doc or {}
    return BodySize(height_m=body.get("height_m"), shank_m=body.get("shank_m"), thigh_m=body.get("thigh_m"))


def analyze_recording(
    recording: ImportedRecording, body: BodySize, config: AnalysisConfig
) -> SessionAnalysis:
    """Analyse the leg sensors of ``recording``, with its pelvis-worn sensor (a location of
    :data:`gaitcore.conventions.PELVIS_LOCATIONS`, for the pelvis' rotation in the 3-/4-sensor geometry) when it
    has one; other locations are ignored. A recording whose sensors do not share a clock
    (``ImportedRecording.shared_clock`` False) is analysed with ``shank_clocks="separate"``, which also keeps its
    pelvis sensor out."""
    tune_allocator()
    lengths, warning = body.segment_lengths()
    legs = {loc: s for loc, s in recording.sensors.items() if loc in LEG_LOCATIONS}
    if not legs:
        raise ConfigurationError(
            f"no leg sensors in the recording (found: {sorted(recording.sensors)}; "
            f"expected some of {list(LEG_LOCATIONS)})"
        )
    first = next(iter(legs.values()))
    time_s = np.asarray(first.time_s, dtype=np.float64)
    pelvis = {loc: recording.sensors[loc] for loc in PELVIS_LOCATIONS if loc in recording.sensors}
    inputs: dict[str, SensorInput] = {
        loc: SensorInput(s.acc_mps2, s.gyr_radps, s.clipped, gyro_clipped=s.gyr_clipped)
        for loc, s in (legs | pelvis).items()
    }
    # The pipeline runs its per-sensor work on threads of its own; a multi-threaded BLAS under them only
    # oversubscribes the cores (docs/operations.md, "Measurements behind the code's constants").
    config = with_fog_model(config)  # freezing of gait: the shipped model
    if not recording.shared_clock and config.shank_clocks == "check":
        config = replace(config, shank_clocks="separate")  # the file format says so; the check still runs
    with threadpool_limits(limits=1, user_api="blas"):
        analysis = analyze_session(time_s - time_s[0], recording.sample_rate_hz, inputs, lengths, config)
    imported = tuple(recording.all_warnings)
    if config.shank_clocks == "separate":
        # the analysis says it once, with what it reports and what not: the importer's sentence repeated it
        imported = tuple(w for w in imported if not w.startswith(CLOCKS_NOT_SYNCHRONISED))
    extra = tuple(w for w in (warning,) if w) + imported
    if extra:
        analysis = replace(analysis, warnings=analysis.warnings + extra)
    return analysis
