"""Gait Up Physilog CSV exports: one file per sensor (plain or ``.csv.gz``), several files = one recording.

The export as Physilog's software writes it (``docs/formats.md``, section 6)::

    Gait Up - Physilog data export              <- title line
    Created on: YYYY-MM-DD hh:mm:ss             <- "key: value" lines (optional)
    Total data points: 20693
                                                <- blank lines (optional)
    Time [128 hz],Gyro [128 hz],,,Accel [128 hz],,,...   <- sensor groups with their rates (optional)
    Time,Gyro X,Gyro Y,Gyro Z,Accel X,Accel Y,Accel Z,...  <- column names (any order, extra columns ignored)
    [s],[deg/s],[deg/s],[deg/s],[g],[g],[g],...            <- units (or "Gyro X [deg/s]" in the names)

Units come from the header; an unknown unit is refused naming the file and the column. Each file's ``Time``
is that sensor's own clock (each file starts near 0): nothing in the export says the sensors were
synchronised, so a recording of several files is flagged ``ImportedRecording.shared_clock = False`` with the
:data:`~gaitlab.importers.model.CLOCKS_NOT_SYNCHRONISED` warning. Locations come from the file name by the
rule of :func:`location_from_filename`; other files are kept as ``physilog_<name>`` for the user to map.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from gaitlab.importers.checks import ACC_UNITS, GYR_UNITS, RawStream
from gaitlab.importers.errors import RecordingImportError
from gaitlab.importers.model import CLOCKS_NOT_SYNCHRONISED
from gaitlab.importers.sources import Source
from gaitlab.importers.tables import header_lines, read_table

MAX_HEADER_LINES = 40
"""The column names must appear within this many lines of the start of the file."""

# File-name codes (whole tokens of the name, upper case as Physilog/TRIPOD name them) -> location.
FILENAME_CODES: dict[str, str] = {
    "LS": "left_shank",
    "RS": "right_shank",
    "LT": "left_thigh",
    "RT": "right_thigh",
    "LF": "left_foot",
    "RF": "right_foot",
    "SA": "sacrum",
}
# Full location names accepted in a file name (any case, as whole tokens joined by "_" or "-").
FILENAME_LOCATIONS = (
    "left_shank",
    "right_shank",
    "left_thigh",
    "right_thigh",
    "left_foot",
    "right_foot",
    "sacrum",
    "pelvis",
)

_TIME_UNITS = {"s": 1.0, "ms": 1e-3}
_ACC_UNIT_NAMES = {"g": "g", "m/s^2": "mps2", "m/s2": "mps2", "m/s²": "mps2", "m/s/s": "mps2"}
_GYR_UNIT_NAMES = {
    "deg/s": "dps",
    "dps": "dps",
    "°/s": "dps",
    "degree/s": "dps",
    "degrees/s": "dps",
    "rad/s": "radps",
}
_CHANNELS = {
    "time": ("time", ""),
    **{f"{p} {a}": ("gyr", a) for p in ("gyro", "gyroscope") for a in "xyz"},
    **{f"{p} {a}": ("acc", a) for p in ("accel", "acc", "accelerometer") for a in "xyz"},
}
_BRACKET = re.compile(r"\[([^\]]*)\]")
_RATE = re.compile(r"\[\s*(\d+(?:\.\d+)?)\s*hz\s*\]", re.IGNORECASE)
_NAME_SANITISE = re.compile(r"[^a-z0-9]+")


def looks_physilog(lines: list[str]) -> bool:
    """True for a Physilog export: its title line, or (title removed) its group line ``Time [..],Gyro [..]``."""
    first = lines[0].strip().lower() if lines else ""
    if "physilog" in first and "export" in first:
        return True
    return first.startswith("time [") and "gyro [" in first


def location_from_filename(filename: str) -> str | None:
    """The sensor location the file name states, or None.

    The rule (documented in ``docs/formats.md``): the name without ``.csv``/``.csv.gz`` is split into tokens
    at ``_``, ``-``, ``.`` and spaces. A location is stated when exactly one location matches: a token equal
    to one of the upper-case codes of :data:`FILENAME_CODES` (TRIPOD's ``LS.csv`` = left shank), or a run
    of tokens spelling one of :data:`FILENAME_LOCATIONS` in any case (``S01_left_shank.csv``). Anything
    else (``LH.csv``, ``sensor3.csv``, ``LS_RS.csv``) states nothing.
    """
    stem = _stem(filename)
    tokens = [t for t in re.split(r"[_\-. ]+", stem) if t]
    found = {FILENAME_CODES[t] for t in tokens if t in FILENAME_CODES}
    joined = "_" + "_".join(t.lower() for t in tokens) + "_"
    found |= {loc for loc in FILENAME_LOCATIONS if f"_{loc}_" in joined}
    return found.pop() if len(found) == 1 else None


def _stem(filename: str) -> str:
    name = filename
    for suffix in (".gz", ".csv", ".txt"):
        if name.lower().endswith(suffix):
            name = name[: -len(suffix)]
    return name


def fallback_location(filename: str) -> str:
    """``physilog_<file name>`` (lower case, letters, digits and ``_``, at most 31 characters)."""
    tail = _NAME_SANITISE.sub("_", _stem(filename).lower()).strip("_") or "sensor"
    return ("physilog_" + tail)[:31].rstrip("_")


@dataclass(frozen=True)
class _Header:
    data_line: int  # 0-based index of the first data row
    time_col: int
    acc_cols: tuple[int, int, int]
    gyr_cols: tuple[int, int, int]
    time_scale: float
    acc_unit: str
    gyr_unit: str
    names: tuple[str, ...]
    declared_rows: int | None
    declared_rate_hz: float | None


def _unit_of(source: Source, lineno: int, column: str, raw: str, table: dict[str, str], what: str) -> str:
    u = raw.strip().strip("[]").strip().lower().replace(" ", "")
    if u not in table:
        expected = ", ".join(sorted(set(table)))
        raise RecordingImportError(
            f"{source.name}: line {lineno}, column {column!r}: unit {raw.strip()!r} is not a known {what} unit "
            f"(expected one of {expected})"
        )
    return table[u]


def _parse_header(source: Source) -> _Header:
    lines = header_lines(source, MAX_HEADER_LINES + 2)
    col_line = None
    for i, line in enumerate(lines[:MAX_HEADER_LINES]):
        fields = [f.strip().lower() for f in line.split(",")]
        bare = [_BRACKET.sub("", f).strip() for f in fields]
        if "time" in bare and ("gyro x" in bare or "accel x" in bare):
            col_line = i
            break
    if col_line is None:
        raise RecordingImportError(
            f"{source.name}: no Physilog column header ('Time,Gyro X,Gyro Y,Gyro Z,Accel X,Accel Y,Accel Z,…') "
            f"in the first {MAX_HEADER_LINES} lines"
        )
    declared_rows = None
    declared_rate = None
    for line in lines[:col_line]:
        key, sep, value = line.partition(":")
        if sep and key.strip().lower() == "total data points":
            try:
                declared_rows = int(value.strip())
            except ValueError:
                declared_rows = None
        m = _RATE.search(line.split(",")[0]) if line.lower().startswith("time [") else None
        if m:
            declared_rate = float(m.group(1))
    raw_names = [f.strip() for f in lines[col_line].split(",")]
    units_row: list[str] | None = None
    data_line = col_line + 1
    if col_line + 1 < len(lines):
        cand = [f.strip() for f in lines[col_line + 1].split(",")]
        if cand and all(not f or (f.startswith("[") and f.endswith("]")) for f in cand) and any(cand):
            units_row = cand
            data_line = col_line + 2
    cols: dict[tuple[str, str], int] = {}
    units: dict[tuple[str, str], str] = {}
    for j, raw in enumerate(raw_names):
        m = _BRACKET.search(raw)
        channel = _CHANNELS.get(re.sub(r"\s+", " ", _BRACKET.sub("", raw).strip().lower()))
        if channel is None:
            continue
        if channel in cols:
            raise RecordingImportError(
                f"{source.name}: line {col_line + 1}: column {raw!r} appears twice (columns {cols[channel] + 1} "
                f"and {j + 1})"
            )
        cols[channel] = j
        unit = units_row[j] if units_row is not None and j < len(units_row) and units_row[j] else None
        if unit is None and m is not None:
            unit = m.group(1)
        if unit is None:
            raise RecordingImportError(
                f"{source.name}: line {col_line + 1}, column {raw!r}: no unit in the header (expected a units "
                "row such as '[s],[deg/s],…,[g],…' under the column names)"
            )
        units[channel] = unit
    wanted = [("time", ""), *[("gyr", a) for a in "xyz"], *[("acc", a) for a in "xyz"]]
    missing = [k for k in wanted if k not in cols]
    if missing:
        label = {"time": "Time", "gyr": "Gyro", "acc": "Accel"}
        names = ", ".join(f"{label[q]} {a.upper()}".strip() for q, a in missing)
        raise RecordingImportError(
            f"{source.name}: line {col_line + 1}: missing column(s) {names}; expected "
            "'Time,Gyro X,Gyro Y,Gyro Z,Accel X,Accel Y,Accel Z,…'"
        )
    unit_line = col_line + 2 if units_row is not None else col_line + 1
    t_unit = units[("time", "")].strip().strip("[]").strip().lower()
    if t_unit not in _TIME_UNITS:
        raise RecordingImportError(
            f"{source.name}: line {unit_line}, column {raw_names[cols[('time', '')]]!r}: unit "
            f"{units[('time', '')]!r} is not a known time unit (expected s or ms)"
        )
    found_units = {}
    for q, table, what in (
        ("acc", _ACC_UNIT_NAMES, "acceleration"),
        ("gyr", _GYR_UNIT_NAMES, "angular-rate"),
    ):
        per_axis = {
            a: _unit_of(source, unit_line, raw_names[cols[(q, a)]], units[(q, a)], table, what) for a in "xyz"
        }
        if len(set(per_axis.values())) > 1:
            listing = ", ".join(f"{raw_names[cols[(q, a)]]} [{units[(q, a)]}]" for a in "xyz")
            raise RecordingImportError(
                f"{source.name}: line {unit_line}: the {what} columns mix units ({listing}); expected one unit"
            )
        found_units[q] = per_axis["x"]
    return _Header(
        data_line=data_line,
        time_col=cols[("time", "")],
        acc_cols=(cols[("acc", "x")], cols[("acc", "y")], cols[("acc", "z")]),
        gyr_cols=(cols[("gyr", "x")], cols[("gyr", "y")], cols[("gyr", "z")]),
        time_scale=_TIME_UNITS[t_unit],
        acc_unit=found_units["acc"],
        gyr_unit=found_units["gyr"],
        names=tuple(raw_names),
        declared_rows=declared_rows,
        declared_rate_hz=declared_rate,
    )


def _parse_one(source: Source, location: str) -> tuple[RawStream, list[str]]:
    h = _parse_header(source)
    order = [h.time_col, *h.acc_cols, *h.gyr_cols]
    values, _ = read_table(
        source,
        skip_lines=h.data_line,
        delimiter=",",
        columns=[(c, h.names[c]) for c in order],
        n_fields=max(order) + 1,
    )
    values = np.ascontiguousarray(values)
    n = values.shape[0]
    notes = []
    if h.declared_rows is not None and h.declared_rows != n:
        notes.append(
            f"{source.filename}: {n} data rows but the header declares {h.declared_rows} "
            "('Total data points'); the export may be truncated"
        )
    stream = RawStream(
        location=location,
        time_s=values[:, 0] * h.time_scale,
        acc_mps2=values[:, 1:4] * ACC_UNITS[h.acc_unit],
        gyr_radps=values[:, 4:7] * GYR_UNITS[h.gyr_unit],
        acc_unit=h.acc_unit,
        gyr_unit=h.gyr_unit,
        acc_file=source.name,
        gyr_file=source.name,
        line_numbers=np.arange(n, dtype=np.int64) + h.data_line + 1,
        channel_names=tuple(h.names[c] for c in order[1:]),
    )
    if h.declared_rate_hz is not None and n > 1:
        dt = np.diff(stream.time_s)
        rate = 1.0 / float(np.median(dt[dt > 0])) if np.any(dt > 0) else 0.0
        if rate > 0 and abs(rate - h.declared_rate_hz) > 0.01 * h.declared_rate_hz:
            notes.append(
                f"{source.filename}: the header declares {h.declared_rate_hz:g} Hz but the time column gives "
                f"{rate:.1f} Hz; the time column is used"
            )
    return stream, notes


def parse_physilog(sources: list[Source]) -> tuple[list[RawStream], list[str], bool]:
    """Parse Physilog exports (one sensor per file).

    Returns the raw streams, recording-level warnings and whether the sensors share a clock (False as soon
    as there are two files: the export carries no evidence that the sensors were synchronised).
    """
    notes: list[str] = []
    streams: list[RawStream] = []
    for s in sources:
        loc = location_from_filename(s.filename)
        if loc is None:
            loc = fallback_location(s.filename)
            notes.append(
                f"{s.filename}: the file name does not say where the sensor was worn (name each file by "
                "its location, e.g. LS.csv or left_shank.csv for the left shank: LS, RS, LT, RT, LF, RF, SA); "
                f"kept as {loc} — choose its location"
            )
        stream, more = _parse_one(s, loc)
        streams.append(stream)
        notes.extend(more)
    shared = len(streams) < 2
    if not shared:
        spans = {st.acc_file.split("!")[-1]: float(st.time_s[-1] - st.time_s[0]) for st in streams}
        notes.append(
            f"{CLOCKS_NOT_SYNCHRONISED}: each Physilog file is timed by its own sensor's clock (every file's "
            "Time starts near 0); the offsets between the sensors are unknown, so timing between sensors "
            "(left/right step split, double support) cannot be trusted"
        )
        longest, shortest = max(spans.values()), min(spans.values())
        if longest - shortest > 1.5 / max(1.0, min(_rate(st) for st in streams)):
            listing = ", ".join(f"{k} {v:.2f} s" for k, v in spans.items())
            notes.append(
                f"the Physilog files have unequal lengths ({listing}); the recording keeps the first "
                f"{shortest:.2f} s of each file's own clock"
            )
    return streams, notes, shared


def _rate(s: RawStream) -> float:
    dt = np.diff(s.time_s)
    dt = dt[dt > 0]
    return 1.0 / float(np.median(dt)) if dt.size else 1.0
