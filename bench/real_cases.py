"""The shared interface of reference recordings scored by ``bench/real.py``.

A provider is a function ``cases(data_dir: Path) -> list[ReferenceCase]`` that returns ``[]`` when its data is
absent (``bench/cases_tripod.py``: the Physilog treadmill recording; ``bench/cases_neura_vicon.py``: the
mocap-driven synthesised IMUs). Every case is scored the same way by ``bench/real.py``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal

import numpy as np

if TYPE_CHECKING:
    import gaitlab.importers


@dataclass(frozen=True)
class SideReference:
    """One foot's reference events, in the reference system's clock."""

    heel_strikes_s: np.ndarray  # (n,) heel-strike (initial contact) times of this foot, reference clock, s
    stride_lengths_m: np.ndarray  # (n,) stride ending at each heel strike (NaN where unknown)
    step_lengths_m: (
        np.ndarray
    )  # (n,) step ending at each heel strike (this foot ahead of the other; NaN if unknown)
    toe_offs_s: np.ndarray | None = None


@dataclass(frozen=True)
class ReferenceCase:
    """A recording with a reference system's truth, as ``bench/real.py`` scores it."""

    name: str
    # what the importer gives (or built from synthesised arrays)
    recording: gaitlab.importers.ImportedRecording
    height_m: float
    configurations: tuple[str, ...]  # which of "4", "3", "2" the sensors allow (3 = both shanks + one thigh)
    left: SideReference
    right: SideReference
    # shared: one clock for IMUs and reference (offset estimated once, reported);
    # per_side: each side's sensors align to the reference on their own
    clock: Literal["shared", "per_side"]
    # location ("left_shank", ...) -> (time_s in the recording's clock, sagittal tilt in the project's convention)
    tilt_deg: Mapping[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    exclude_s: tuple[
        tuple[float, float], ...
    ] = ()  # windows (turns, start/stop) kept out of the step/tilt scores
    source: str = ""  # where the data and its reference come from
