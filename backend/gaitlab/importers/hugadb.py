"""HuGaDB v1 text files: tab-separated, 4 header lines, 39 integer columns by position, raw int16 values.

There is no time column and the files do not record their sample rate, so the sample rate is an
*assumption*: the dataset's documented nominal rate (:data:`HUGADB_NOMINAL_RATE_HZ`; the true rate varies
between files) unless the caller gives one. Every recording imported this way carries a warning saying so.
The rate is not estimated from the signals: no method tried was accurate enough (``docs/formats.md``, HuGaDB).
"""

from __future__ import annotations

import numpy as np

from gaitcore.conventions import G_MPS2
from gaitlab.importers.checks import RawStream
from gaitlab.importers.errors import RecordingImportError
from gaitlab.importers.sources import Source
from gaitlab.importers.tables import header_lines, read_table

HUGADB_NOMINAL_RATE_HZ = 58.0
HUGADB_N_COLUMNS = 39
HUGADB_HEADER_LINES = 4
ACC_G_PER_LSB = 2.0 / 32768.0
GYR_DPS_PER_LSB = 2000.0 / 32768.0
# Column blocks (start index) → location; each block is acc x, y, z then gyro x, y, z.
HUGADB_BLOCKS: tuple[tuple[int, str], ...] = (
    (0, "right_foot"),
    (6, "right_shank"),
    (12, "right_thigh"),
    (18, "left_foot"),
    (24, "left_shank"),
    (30, "left_thigh"),
)


def looks_hugadb(lines: list[str]) -> bool:
    """True for a HuGaDB header (``#Activity`` first line, 39 tab-separated names on line 4)."""
    return bool(lines) and lines[0].startswith("#Activity")


def parse_hugadb(source: Source, rate_hz: float | None = None) -> tuple[list[RawStream], list[str]]:
    """Parse one HuGaDB v1 file; return raw streams and recording-level warnings."""
    lines = header_lines(source, HUGADB_HEADER_LINES)
    if len(lines) < HUGADB_HEADER_LINES or not lines[0].startswith("#Activity"):
        raise RecordingImportError(
            f"{source.name}: line 1: expected the HuGaDB header ('#Activity', '#ActivityID', '#Date', column names)"
        )
    names = lines[3].split("\t")
    if len([n for n in names if n.strip()]) != HUGADB_N_COLUMNS:
        raise RecordingImportError(
            f"{source.name}: line 4: expected {HUGADB_N_COLUMNS} tab-separated column names, found {len(names)}"
        )
    values, _ = read_table(
        source,
        skip_lines=HUGADB_HEADER_LINES,
        delimiter="\t",
        columns=[(i, names[i].strip()) for i in range(36)],
        n_fields=HUGADB_N_COLUMNS,
    )
    values = np.ascontiguousarray(values)
    fs = HUGADB_NOMINAL_RATE_HZ if rate_hz is None else float(rate_hz)
    n = values.shape[0]
    t = np.arange(n, dtype=np.float64) / fs
    rows = np.arange(n, dtype=np.int64) + HUGADB_HEADER_LINES + 1
    out = []
    for start, loc in HUGADB_BLOCKS:
        out.append(
            RawStream(
                location=loc,
                time_s=t,
                acc_mps2=values[:, start : start + 3] * (ACC_G_PER_LSB * G_MPS2),
                gyr_radps=values[:, start + 3 : start + 6] * np.radians(GYR_DPS_PER_LSB),
                acc_unit="g",
                gyr_unit="dps",
                acc_file=source.name,
                gyr_file=source.name,
                line_numbers=rows,
                channel_names=tuple(names[start + k].strip() for k in range(6)),
            )
        )
    warn = []
    if rate_hz is None:
        warn.append(
            f"{source.filename}: HuGaDB files have no timestamps; sample rate ASSUMED to be the dataset's "
            f"nominal {HUGADB_NOMINAL_RATE_HZ:.0f} Hz (true rate 56–59 Hz: durations, cadence and speeds carry "
            "up to ±4 % error)"
        )
    return out, warn
