"""APDM Opal HDF5 (.h5): ``Sensors/<id>/Accelerometer`` (n, 3) m/s², ``Gyroscope`` (n, 3) rad/s, ``Time``
(n,) µs, location in the ``Label 0`` attribute of ``Sensors/<id>/Configuration``.

No real Opal file was available: this reader follows APDM's documented layout and is tested on files
built with h5py from it.
"""

from __future__ import annotations

import io
import math
import re
from typing import Any

import numpy as np

from gaitlab.importers.checks import RawStream
from gaitlab.importers.errors import RecordingImportError
from gaitlab.importers.sources import Source

_SEGMENTS = {
    "lower leg": "shank",
    "shank": "shank",
    "shin": "shank",
    "ankle": "shank",
    "upper leg": "thigh",
    "thigh": "thigh",
    "foot": "foot",
    "wrist": "wrist",
}


def label_to_location(label: str) -> str:
    """``"Left Lower Leg"`` → ``left_shank``, ``"Right Upper Leg"`` → ``right_thigh``, ``"Lumbar"`` → ``lumbar``."""
    low = " ".join(label.lower().replace("_", " ").split())
    side = ""
    for s in ("left", "right"):
        if low.startswith(s + " "):
            side, low = s, low[len(s) + 1 :]
    seg = _SEGMENTS.get(low, re.sub(r"[^a-z0-9]+", "_", low).strip("_") or "unknown")
    return f"{side}_{seg}" if side else seg


def _attr(obj: Any, key: str) -> str | None:
    if key not in obj.attrs:
        return None
    v = obj.attrs[key]
    if isinstance(v, bytes):
        return v.decode(errors="replace")
    if isinstance(v, np.ndarray) and v.size == 1:
        v = v.reshape(()).item()
        return v.decode(errors="replace") if isinstance(v, bytes) else str(v)
    return str(v)


_READ = ("Accelerometer", "Gyroscope", "Time")
_FLOAT64_BYTES = 8
_MAX_CHUNK_BYTES = 4 * 1024 * 1024
"""A chunk may be larger than its dataset (h5py allocates the whole chunk to read it) only up to this."""


def _check_declared(source: Source, sensors: Any) -> None:
    """Refuse, before reading anything, datasets whose declared shape or type the import cannot afford.

    An HDF5 file declares each dataset's shape and type in its header; chunks never written read as zeros,
    so an 11 kB file can declare terabytes. Each dataset that would be read must be a plain numeric dataset
    (a hard link; its data in this file, not external or virtual) of shape (n, 3) — Time (n,) — with n
    within the sample limit and chunks no larger than it needs, and all of them together, as the 64-bit
    floats they are read into, within the decompression limit.
    """
    import h5py

    limits = source.limits
    total = 0
    for sid in sensors:
        if not isinstance(sensors.get(sid, getlink=True), h5py.HardLink):
            raise RecordingImportError(
                f"{source.name}: Sensors/{sid} is a link; expected a group in the file"
            )
        g = sensors[sid]
        if not isinstance(g, h5py.Group):
            continue
        for key in _READ:
            if key not in g:
                continue  # reported as missing by the reader
            where = f"{source.name}: Sensors/{sid}/{key}"
            if not isinstance(g.get(key, getlink=True), h5py.HardLink) or not isinstance(
                g[key], h5py.Dataset
            ):
                raise RecordingImportError(f"{where} is not a dataset in the file (a link or a group)")
            ds = g[key]
            shape = tuple(ds.shape or ())
            if ds.external or ds.is_virtual:
                # its data would be read from another file on the server, not from the upload
                raise RecordingImportError(f"{where} keeps its data outside the file (external or virtual)")
            if ds.dtype.kind not in "iuf":
                raise RecordingImportError(f"{where} holds {ds.dtype} values, expected numbers")
            if ds.chunks is not None:
                # h5py reads a whole chunk at a time: a chunk larger than the dataset is allocated in full
                chunk_bytes = math.prod(ds.chunks) * ds.dtype.itemsize
                if chunk_bytes > max(math.prod(shape) * ds.dtype.itemsize, _MAX_CHUNK_BYTES):
                    raise RecordingImportError(
                        f"{where} declares chunks of {ds.chunks} ({chunk_bytes} bytes), larger than the "
                        f"dataset itself and than {_MAX_CHUNK_BYTES} bytes"
                    )
            columns = ((), (1,)) if key == "Time" else ((3,),)
            if not shape or shape[1:] not in columns:
                expected = "(n,)" if key == "Time" else "(n, 3)"
                raise RecordingImportError(f"{where} has shape {shape}, expected {expected}")
            if shape[0] > limits.max_samples:
                raise RecordingImportError(
                    f"{where} declares {shape[0]} samples, over the limit of {limits.max_samples} per sensor"
                )
            total += math.prod(shape) * max(ds.dtype.itemsize, _FLOAT64_BYTES)
            if total > limits.max_decompressed_bytes:
                raise RecordingImportError(
                    f"{where} declares shape {shape} ({ds.dtype}): the file's datasets need more than the "
                    f"limit of {limits.max_decompressed_bytes} bytes"
                )


def parse_apdm(source: Source) -> list[RawStream]:
    """Read every sensor of an APDM Opal .h5 file."""
    import h5py  # here: reading any other format need not pay for its import

    try:
        fh = h5py.File(source.path if source.path is not None else io.BytesIO(source.data()), "r")
    except (OSError, ValueError) as e:
        raise RecordingImportError(f"{source.name}: not a readable HDF5 file ({e})") from None
    out = []
    try:
        with fh:
            if "Sensors" not in fh or not isinstance(fh["Sensors"], h5py.Group):
                raise RecordingImportError(
                    f"{source.name}: no 'Sensors' group; expected the APDM layout Sensors/<id>/Accelerometer, "
                    "Gyroscope, Time"
                )
            _check_declared(source, fh["Sensors"])
            for sid in fh["Sensors"]:
                g = fh["Sensors"][sid]
                if not isinstance(g, h5py.Group):
                    continue
                missing = [k for k in ("Accelerometer", "Gyroscope", "Time") if k not in g]
                if missing:
                    raise RecordingImportError(f"{source.name}: Sensors/{sid} lacks {', '.join(missing)}")
                acc = np.asarray(g["Accelerometer"][()], dtype=np.float64)
                gyr = np.asarray(g["Gyroscope"][()], dtype=np.float64)
                t_us = np.asarray(g["Time"][()], dtype=np.float64).reshape(-1)
                n = t_us.shape[0]
                for nm, arr in (("Accelerometer", acc), ("Gyroscope", gyr)):
                    if arr.shape != (n, 3):
                        raise RecordingImportError(
                            f"{source.name}: Sensors/{sid}/{nm} has shape {arr.shape}, expected ({n}, 3) to match Time"
                        )
                label = None
                if "Configuration" in g:
                    label = _attr(g["Configuration"], "Label 0")
                label = label or _attr(g, "Label 0")
                loc = label_to_location(label) if label else f"sensor_{sid}"
                out.append(
                    RawStream(
                        location=loc,
                        time_s=t_us * 1e-6,
                        acc_mps2=acc,
                        gyr_radps=gyr,
                        acc_unit="mps2",
                        gyr_unit="radps",
                        acc_file=f"{source.name}:Sensors/{sid}",
                        gyr_file=f"{source.name}:Sensors/{sid}",
                        device_id=str(sid),
                        warnings=[] if label else [f"sensor {sid} has no 'Label 0'; location unknown"],
                    )
                )
    except (KeyError, OSError, TypeError) as e:
        raise RecordingImportError(f"{source.name}: malformed APDM file ({e})") from None
    if not out:
        raise RecordingImportError(f"{source.name}: no sensors under 'Sensors'")
    return out
