"""GaitLab's canonical CSV: one row per sample per sensor (see ``docs/formats.md``).

``location,time_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_dps,gyr_y_dps,gyr_z_dps`` — accelerometer columns
in ``_mps2`` or ``_g``, gyroscope columns in ``_dps`` or ``_radps``; columns in any order; each sensor has
its own timestamps. Parsed with the compiled reader of :mod:`gaitlab.importers.tables`, numpy's C reader
where that declines.
"""

from __future__ import annotations

import io
import re
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from gaitlab.importers.checks import ACC_UNITS, AXES, GYR_UNITS, RawStream
from gaitlab.importers.errors import RecordingImportError
from gaitlab.importers.sources import Source
from gaitlab.importers.tables import header_lines, read_table, read_table_fast

if TYPE_CHECKING:  # the simulator is not imported at run time (it pulls in scipy.integrate)
    from gaitcore.simulate import SimulatedRecording

CANONICAL_HEADER = "location,time_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_dps,gyr_y_dps,gyr_z_dps"
_COL = re.compile(r"^(acc|gyr)_([xyz])_(mps2|g|dps|radps)$")
_LOCATION = re.compile(rb"^[a-z][a-z0-9_]{0,30}$")
FloatArray = NDArray[np.float64]


def looks_canonical(first_line: str) -> bool:
    """True when the header names a ``location`` and a ``time_s`` column."""
    cols = [c.strip().lower() for c in first_line.split(",")]
    return "location" in cols and "time_s" in cols


def parse_canonical(source: Source) -> list[RawStream]:
    """Parse one canonical CSV into raw per-location streams (no checks yet)."""
    header = header_lines(source, 1)[0]
    cols = [c.strip().lower() for c in header.split(",")]
    where: dict[str, int] = {}
    units: dict[str, str] = {}
    for i, c in enumerate(cols):
        if c in ("location", "time_s"):
            where[c] = i
            continue
        m = _COL.match(c)
        if m is None:
            continue
        q, ax, unit = m.groups()
        if (q == "acc") != (unit in ACC_UNITS):
            raise RecordingImportError(
                f"{source.name}: header column {c!r}: unit {unit!r} is not a unit for "
                f"{'acceleration (_mps2 or _g)' if q == 'acc' else 'angular rate (_dps or _radps)'}"
            )
        key = f"{q}_{ax}"
        if key in where:
            raise RecordingImportError(f"{source.name}: header has two {key} columns")
        where[key] = i
        units[key] = unit
    needed = ["location", "time_s"] + [f"{q}_{a}" for q in ("acc", "gyr") for a in AXES]
    missing = [n for n in needed if n not in where]
    if missing:
        raise RecordingImportError(
            f"{source.name}: line 1: header is missing column(s) {', '.join(missing)}; expected "
            f"{CANONICAL_HEADER!r} (units _mps2|_g and _dps|_radps)"
        )
    for q in ("acc", "gyr"):
        us = {units[f"{q}_{a}"] for a in AXES}
        if len(us) > 1:
            raise RecordingImportError(
                f"{source.name}: {q} columns mix units {sorted(us)}; use one unit per sensor"
            )
    num = ["time_s", *needed[2:]]
    table_columns = [(where[n], cols[where[n]]) for n in num]
    acc_scale = ACC_UNITS[units["acc_x"]]
    gyr_scale = GYR_UNITS[units["gyr_x"]]
    channel_names = tuple(cols[where[n]] for n in needed[2:])

    def stream(
        name: bytes, rows: np.ndarray[Any, Any], time_s: FloatArray, acc: FloatArray, gyr: FloatArray
    ) -> RawStream:
        nm = name.strip()
        if not _LOCATION.match(nm):
            raise RecordingImportError(
                f"{source.name}: line {int(rows[0]) + 2}, column 'location': {nm.decode(errors='replace')[:40]!r} "
                "is not a location name (lower-case letters, digits and _, e.g. left_shank)"
            )
        return RawStream(
            location=nm.decode(),
            time_s=time_s,
            acc_mps2=acc,
            gyr_radps=gyr,
            acc_unit=units["acc_x"],
            gyr_unit=units["gyr_x"],
            acc_file=source.name,
            gyr_file=source.name,
            line_numbers=rows + 2,
            channel_names=channel_names,
        )

    fast = read_table_fast(
        source,
        skip_lines=1,
        delimiter=",",
        columns=table_columns,
        n_fields=len(cols),
        string_column=where["location"],
        scales=[1.0, acc_scale, acc_scale, acc_scale, gyr_scale, gyr_scale, gyr_scale],
        widths=[1, 3, 3],
    )
    if fast is not None:
        # Rows come grouped by location (file order within each): the streams are contiguous views.
        (time_s, acc, gyr), row_of, spans = fast
        return [stream(raw_name, row_of[a:b], time_s[a:b, 0], acc[a:b], gyr[a:b]) for raw_name, a, b in spans]

    values, strings = read_table(
        source,
        skip_lines=1,
        delimiter=",",
        columns=table_columns,
        n_fields=len(cols),
        string_column=where["location"],
    )
    assert strings is not None
    # Group rows by location by peeling off one distinct name at a time (few locations, many rows).
    codes_slow = np.full(strings.shape[0], -1, np.int16)
    groups: list[tuple[bytes, np.ndarray[Any, Any]]] = []
    assigned = 0
    while assigned < strings.shape[0]:
        if len(groups) >= 64:
            raise RecordingImportError(
                f"{source.name}: more than 64 distinct locations in the location column"
            )
        name = strings[int(np.argmax(codes_slow < 0))]
        hit = strings == name
        codes_slow[hit] = len(groups)
        rows = np.flatnonzero(hit)
        assigned += rows.size
        groups.append((bytes(name), rows))
    return [
        stream(
            raw_name,
            rows,
            np.ascontiguousarray(values[rows, 0]),
            values[rows, 1:4] * acc_scale,
            values[rows, 4:7] * gyr_scale,
        )
        for raw_name, rows in groups
    ]


def write_canonical_csv(streams: Mapping[str, tuple[FloatArray, FloatArray, FloatArray]]) -> bytes:
    """Serialise sensor streams as a canonical CSV (``docs/formats.md``), sensor by sensor.

    Parameters
    ----------
    streams : mapping location → (time_s (n,), acc_mps2 (n, 3), gyr_radps (n, 3))
        Each sensor's own timestamps and its signals in its own axes.

    Returns
    -------
    bytes
        UTF-8 CSV with the canonical header; gyro written in °/s.
    """
    out = io.StringIO()
    out.write(CANONICAL_HEADER + "\n")
    for loc, (time_s, acc_mps2, gyr_radps) in streams.items():
        block = np.column_stack([time_s, acc_mps2, np.degrees(gyr_radps)])
        body = io.StringIO()
        np.savetxt(body, block, fmt=["%.5f", "%.5f", "%.5f", "%.5f", "%.4f", "%.4f", "%.4f"], delimiter=",")
        out.write("".join(f"{loc},{line}\n" for line in body.getvalue().splitlines()))
    return out.getvalue().encode()


def simulated_canonical_csv(rec: SimulatedRecording) -> bytes:
    """A simulated recording's sensors as a canonical CSV (:func:`write_canonical_csv`): demo data, the
    worker's warm-up, tests and benchmarks."""
    return write_canonical_csv({loc: (rec.time_s, s.acc_mps2, s.gyr_radps) for loc, s in rec.sensors.items()})
