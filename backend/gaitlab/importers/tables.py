"""Fast numeric table reading with a slow, precise diagnosis when it fails.

Two readers: :func:`read_table` (numpy's C parser, any layout it accepts) and :func:`read_table_fast`
(compiled kernels over the bytes for plain delimited layouts, a large file in chunks of whole lines on
several threads; faster per thread, with bit-identical values; it declines — returns None — on anything it
does not handle exactly, and the caller falls back to :func:`read_table`).
"""

from __future__ import annotations

import csv
import io
import itertools
import os
import warnings
from collections.abc import Sequence
from typing import IO, Any

import numpy as np
from numpy.lib.recfunctions import structured_to_unstructured

from gaitcore.jit import njit
from gaitcore.parallel import map_concurrently
from gaitlab.importers.errors import RecordingImportError
from gaitlab.importers.sources import Source


def decode(source: Source, data: bytes) -> str:
    """Decode ``data`` as UTF-8 (BOM allowed) or raise a clear error for binary content."""
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise RecordingImportError(
            f"{source.name}: not a text file (invalid UTF-8 at byte {e.start}); expected a CSV/text export"
        ) from None


def header_lines(source: Source, n: int) -> list[str]:
    """The first ``n`` lines of the (decompressed) file, without line endings."""
    head = source.head()
    text = decode(source, head[: head.rfind(b"\n") + 1] if b"\n" in head else head)
    lines = text.splitlines()
    if not lines or not any(line.strip() for line in lines):
        raise RecordingImportError(f"{source.name}: the file is empty")
    return lines[:n]


def read_table(
    source: Source,
    *,
    skip_lines: int,
    delimiter: str | None,
    columns: Sequence[tuple[int, str]],
    n_fields: int,
    string_column: int | None = None,
    string_width: int = 32,
) -> tuple[np.ndarray[Any, Any], np.ndarray[Any, Any] | None]:
    """Read numeric columns (and optionally one short string column) from a delimited text file.

    Parameters
    ----------
    source : Source
        The file.
    skip_lines : int
        Header lines before the first data row.
    delimiter : str or None
        Field separator (None: any whitespace).
    columns : sequence of (field index, column name)
        Numeric columns to read, in output order; names are used in error messages.
    n_fields : int
        Number of fields every data row must have.
    string_column : int, optional
        Index of a string field to return as well (bytes, at most ``string_width - 1`` long).

    Returns
    -------
    values : (n, len(columns)) float64
        May be a strided view on the parsed rows (index it to get a contiguous copy).
    strings : (n,) bytes array or None

    Raises
    ------
    RecordingImportError
        With the file, line number and column of the first bad value.
    """
    usecols = [c for c, _ in columns]
    fields: list[tuple[str, Any]] = []
    order = sorted(set(usecols) | ({string_column} if string_column is not None else set()))
    for c in order:
        fields.append((f"f{c}", f"S{string_width}" if c == string_column else "f8"))
    dtype = np.dtype(fields)
    fh: IO[bytes] | str
    fh = str(source.path) if source.path is not None and not source.is_gzip() else io.BytesIO(source.data())
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            arr = np.loadtxt(
                fh,
                dtype=dtype,
                delimiter=delimiter,
                skiprows=skip_lines,
                usecols=order,
                comments=None,
                ndmin=1,
                encoding="utf-8-sig" if string_column is None else "bytes",
            )
    except (ValueError, UnicodeDecodeError, OverflowError) as e:
        diagnose(source, skip_lines=skip_lines, delimiter=delimiter, columns=columns, n_fields=n_fields)
        raise RecordingImportError(f"{source.name}: cannot parse the data rows ({e})") from None
    if arr.shape[0] == 0:
        raise RecordingImportError(f"{source.name}: the file has a header but no data rows")
    # A zero-copy (n, k) float view on the structured array, columns in the requested order.
    values = structured_to_unstructured(arr[[f"f{c}" for c in usecols]])
    strings = arr[f"f{string_column}"] if string_column is not None else None
    return values, strings


def diagnose(
    source: Source,
    *,
    skip_lines: int,
    delimiter: str | None,
    columns: Sequence[tuple[int, str]],
    n_fields: int,
) -> None:
    """Walk the file row by row and raise a precise error for the first bad line (slow path)."""
    text = decode(source, source.data())
    lines = text.splitlines()
    rows = (
        csv.reader(lines[skip_lines:], delimiter=delimiter)
        if delimiter
        else (ln.split() for ln in lines[skip_lines:])
    )
    for k, row in enumerate(rows):
        lineno = skip_lines + k + 1
        if not row or all(not f.strip() for f in row):
            continue
        if len(row) < n_fields:
            raise RecordingImportError(
                f"{source.name}: line {lineno}: expected {n_fields} fields, found {len(row)}"
            )
        for c, name in columns:
            v = row[c].strip()
            if not v:
                raise RecordingImportError(f"{source.name}: line {lineno}, column {name!r}: empty value")
            try:
                float(v)
            except ValueError:
                raise RecordingImportError(
                    f"{source.name}: line {lineno}, column {name!r}: {v[:40]!r} is not a number"
                ) from None


# ------------------------------------------------------------------------------------ compiled fast path

MAX_STRING_GROUPS = 64
"""Distinct values of the string column the fast reader tracks (more: it declines)."""
_MAX_STRING_BYTES = 31
_POW10 = np.array([10.0**k for k in range(23)])  # exact doubles: 10^0 … 10^22
_MANTISSA_LIMIT = (1 << 53) // 10 - 1  # one more digit keeps the mantissa exactly representable


@njit(cache=True, nogil=True)
def _scan_groups_kernel(
    buf: Any,
    delimiter: int,
    string_field: int,
    codes: Any,
    names: Any,
    name_len: Any,
    counts: Any,
) -> tuple[int, int, int]:
    """Pass 1 of the fast reader over one chunk of whole lines: the string column → group codes.

    Reads the string column of every line into ``codes`` (distinct values in ``names`` in order of first
    appearance, ``name_len`` their lengths, ``counts`` the lines per value). Without a string column
    (``string_field < 0``) there is one group. Stops with status 1 on a line without enough fields, more
    than ``codes.shape[0]`` lines, more than ``names.shape[0]`` distinct values or one longer than
    ``names.shape[1]`` bytes. Returns (lines, groups, status).
    """
    n = buf.shape[0]
    max_rows = codes.shape[0]
    n_groups = 0
    row = 0
    pos = 0
    last = -1
    while pos < n:
        if row >= max_rows:
            return row, n_groups, 1
        g = 0
        if string_field >= 0:
            for _ in range(string_field):
                while pos < n and buf[pos] != delimiter and buf[pos] != 10:
                    pos += 1
                if pos >= n or buf[pos] != delimiter:
                    return row, n_groups, 1
                pos += 1
            start = pos
            while pos < n and buf[pos] != delimiter and buf[pos] != 10:
                pos += 1
            stop = pos
            if (pos >= n or buf[pos] == 10) and stop > start and buf[stop - 1] == 13:
                stop -= 1
            length = stop - start
            if length > names.shape[1]:
                return row, n_groups, 1
            g = -1
            for k in range(-1, n_groups):
                cand = last if k < 0 else k
                if cand < 0 or name_len[cand] != length:
                    continue
                same = True
                for j in range(length):
                    if names[cand, j] != buf[start + j]:
                        same = False
                        break
                if same:
                    g = cand
                    break
            if g < 0:
                if n_groups >= names.shape[0]:
                    return row, n_groups, 1
                g = n_groups
                n_groups += 1
                name_len[g] = length
                for j in range(length):
                    names[g, j] = buf[start + j]
            last = g
        else:
            n_groups = 1
        codes[row] = g
        counts[g] += 1
        while pos < n and buf[pos] != 10:
            pos += 1
        pos += 1
        row += 1
    return row, n_groups, 0


@njit(cache=True, nogil=True)
def _parse_numbers_kernel(
    buf: Any,
    delimiter: int,
    n_fields: int,
    out_col: Any,
    scale: Any,
    pow10: Any,
    flat: Any,
    col_base: Any,
    col_width: Any,
    rows_out: Any,
    codes: Any,
    n_rows: int,
    group_map: Any,
    fill: Any,
    row_offset: int,
) -> tuple[int, int]:
    """Pass 2 of the fast reader over one chunk of ``n_rows`` whole lines: the numbers.

    Line ``row`` of the chunk goes to ``dest = fill[group_map[codes[row]]]`` (then incremented):
    ``flat[col_base[col] + dest * col_width[col]] = x * scale[col]`` (row-major blocks of columns), and
    ``rows_out[dest] = row_offset + row`` (the 0-based data row in the file).

    Numbers: optional sign, digits with an optional fraction and exponent, blanks around them; converted as
    mantissa × or ÷ an exact power of ten when the mantissa is < 2^53 and the decimal exponent within ±22 —
    the correctly rounded double, as from any correct strtod. Anything else (NaN, inf, empty fields, long
    mantissas, blank lines, wrong field counts) stops with status 1 so that the caller falls back to the
    general reader and its precise error messages. Returns (lines, status).
    """
    n = buf.shape[0]
    pos = 0
    for row in range(n_rows):
        g = group_map[codes[row]]
        dest = fill[g]
        fill[g] += 1
        rows_out[dest] = row_offset + row
        field = 0
        while True:
            col = out_col[field]
            if col < 0:
                while pos < n and buf[pos] != delimiter and buf[pos] != 10:
                    pos += 1
            else:
                while pos < n and (buf[pos] == 32 or buf[pos] == 9):
                    pos += 1
                neg = False
                if pos < n and (buf[pos] == 45 or buf[pos] == 43):
                    neg = buf[pos] == 45
                    pos += 1
                mant = 0
                digits = 0
                frac = 0
                while pos < n and 48 <= buf[pos] <= 57:
                    if mant > _MANTISSA_LIMIT:
                        return row, 1
                    mant = mant * 10 + (buf[pos] - 48)
                    digits += 1
                    pos += 1
                if pos < n and buf[pos] == 46:
                    pos += 1
                    while pos < n and 48 <= buf[pos] <= 57:
                        if mant > _MANTISSA_LIMIT:
                            return row, 1
                        mant = mant * 10 + (buf[pos] - 48)
                        digits += 1
                        frac += 1
                        pos += 1
                if digits == 0:
                    return row, 1
                exp10 = 0
                if pos < n and (buf[pos] == 101 or buf[pos] == 69):
                    pos += 1
                    eneg = False
                    if pos < n and (buf[pos] == 45 or buf[pos] == 43):
                        eneg = buf[pos] == 45
                        pos += 1
                    edigits = 0
                    while pos < n and 48 <= buf[pos] <= 57:
                        if exp10 < 10000:
                            exp10 = exp10 * 10 + (buf[pos] - 48)
                        edigits += 1
                        pos += 1
                    if edigits == 0:
                        return row, 1
                    if eneg:
                        exp10 = -exp10
                while pos < n and (buf[pos] == 32 or buf[pos] == 9):
                    pos += 1
                if pos + 1 < n and buf[pos] == 13 and buf[pos + 1] == 10:
                    pos += 1
                e = exp10 - frac
                v = 0.0
                if mant != 0:
                    if 0 <= e <= 22:
                        v = float(mant) * pow10[e]
                    elif -22 <= e < 0:
                        v = float(mant) / pow10[-e]
                    else:
                        return row, 1
                flat[col_base[col] + dest * col_width[col]] = (-v if neg else v) * scale[col]
            if field == n_fields - 1:
                if pos < n:
                    if buf[pos] != 10:
                        return row, 1
                    pos += 1
                break
            if pos >= n or buf[pos] != delimiter:
                return row, 1
            pos += 1
            field += 1
    return n_rows, 0


PARALLEL_MIN_BYTES = 8_000_000
"""Files at least this large are parsed in chunks on several threads (the kernels release the GIL)."""


def _line_chunks(data: bytes, start: int, parts: int) -> list[tuple[int, int]]:
    """``data[start:]`` split into up to ``parts`` byte ranges of whole lines."""
    bounds = [start]
    step = (len(data) - start) // parts
    for k in range(1, parts):
        nl = data.find(b"\n", max(bounds[-1], start + k * step))
        if nl < 0 or nl + 1 >= len(data):
            break
        bounds.append(nl + 1)
    bounds.append(len(data))
    return [(lo, hi) for lo, hi in itertools.pairwise(bounds) if hi > lo]


def read_table_fast(
    source: Source,
    *,
    skip_lines: int,
    delimiter: str,
    columns: Sequence[tuple[int, str]],
    n_fields: int,
    string_column: int | None = None,
    scales: Sequence[float] | None = None,
    widths: Sequence[int] | None = None,
) -> tuple[list[np.ndarray[Any, Any]], np.ndarray[Any, Any], list[tuple[bytes, int, int]]] | None:
    """:func:`read_table` for plain delimited files, compiled; None when it cannot read the file exactly.

    Parameters
    ----------
    scales : sequence of float, optional
        Per requested column, a factor applied to the parsed values (unit conversion; default 1).
    widths : sequence of int, optional
        Split the requested columns, in order, into blocks of these widths (default: one block).

    Returns
    -------
    blocks : list of (n, width) float64, C-contiguous
        Per block, its columns; rows grouped by their string-column value (groups in order of first
        appearance, rows in file order within a group), multiplied by ``scales``.
    rows : (n,) int64
        0-based data row of each row of ``values``.
    groups : list of (string value, first, stop)
        Each distinct string-column value and its rows ``values[first:stop]`` (one group without a string
        column; at most :data:`MAX_STRING_GROUPS`).
    """
    if len(delimiter) != 1 or not delimiter.isascii() or delimiter in " \t\r\n.-+eE0123456789":
        return None
    data = source.data()
    start = 0
    for _ in range(skip_lines):
        nl = data.find(b"\n", start)
        if nl < 0:
            return None
        start = nl + 1
    if start >= len(data) or n_fields < 1:
        return None
    out_col = np.full(n_fields, -1, dtype=np.int64)
    for k, (c, _) in enumerate(columns):
        if not 0 <= c < n_fields or out_col[c] >= 0 or c == string_column:
            return None
        out_col[c] = k
    scale = np.ones(len(columns)) if scales is None else np.asarray(scales, dtype=np.float64)
    widths = [len(columns)] if widths is None else list(widths)
    if sum(widths) != len(columns) or min(widths) < 1:
        return None
    parts = min(os.cpu_count() or 1, 4) if len(data) - start >= PARALLEL_MIN_BYTES else 1
    chunks = _line_chunks(data, start, parts)
    buf = np.frombuffer(data, dtype=np.uint8)
    string_field = -1 if string_column is None else string_column

    # ---- pass 1 per chunk: lines and their string-column groups (a line has ≥ n_fields bytes)
    def scan(chunk: tuple[int, int]) -> tuple[Any, ...]:
        lo, hi = chunk
        codes = np.empty((hi - lo) // n_fields + 2, dtype=np.int16)
        names = np.zeros((MAX_STRING_GROUPS, _MAX_STRING_BYTES), dtype=np.uint8)
        name_len = np.zeros(MAX_STRING_GROUPS, dtype=np.int64)
        counts = np.zeros(MAX_STRING_GROUPS, dtype=np.int64)
        rows, groups, status = _scan_groups_kernel(
            buf[lo:hi], ord(delimiter), string_field, codes, names, name_len, counts
        )
        return rows, groups, status, codes, names, name_len, counts

    scanned = map_concurrently(scan, chunks)
    if any(status != 0 for _, _, status, *_ in scanned):
        return None
    # groups in order of first appearance in the file; each chunk's local codes mapped to them
    index: dict[bytes, int] = {}
    maps = []
    for _, n_groups, _, _, names, name_len, _ in scanned:
        local = [index.setdefault(names[g, : name_len[g]].tobytes(), len(index)) for g in range(n_groups)]
        maps.append(np.asarray([*local, 0], dtype=np.int64))
    if len(index) > MAX_STRING_GROUPS:
        return None
    per_chunk = np.zeros((len(chunks), len(index)), dtype=np.int64)
    for c, (_, n_groups, _, _, _, _, counts) in enumerate(scanned):
        per_chunk[c, maps[c][:n_groups]] += counts[:n_groups]
    totals = per_chunk.sum(axis=0)
    n_rows = int(totals.sum())
    if n_rows == 0:
        return None
    group_first = np.concatenate(([0], np.cumsum(totals)[:-1]))
    fills = group_first + np.cumsum(per_chunk, axis=0) - per_chunk  # each chunk's first slot per group
    row_offsets = np.concatenate(([0], np.cumsum([r for r, *_ in scanned])[:-1]))

    # ---- pass 2 per chunk: the numbers, straight into their group's rows
    flat = np.empty(n_rows * len(columns), dtype=np.float64)
    col_base = np.empty(len(columns), dtype=np.int64)
    col_width = np.empty(len(columns), dtype=np.int64)
    k = 0
    for b, w in enumerate(widths):
        for j in range(w):
            col_base[k] = n_rows * sum(widths[:b]) + j
            col_width[k] = w
            k += 1
    rows = np.empty(n_rows, dtype=np.int64)

    def parse(c: int) -> tuple[int, int]:
        lo, hi = chunks[c]
        got, status = _parse_numbers_kernel(
            buf[lo:hi], ord(delimiter), n_fields, out_col, scale, _POW10, flat, col_base, col_width, rows,
            scanned[c][3], scanned[c][0], maps[c], np.ascontiguousarray(fills[c]), int(row_offsets[c]),
        )  # fmt: skip
        return got, status

    parsed = map_concurrently(parse, list(range(len(chunks))))
    expected = [int(r) for r, *_ in scanned]
    if any(status != 0 or got != want for (got, status), want in zip(parsed, expected, strict=True)):
        return None
    groups = []
    first = 0
    for name, total in zip(index, totals, strict=True):
        stop = first + int(total)
        groups.append((name, first, stop))
        first = stop
    blocks = [
        flat[n_rows * sum(widths[:b]) : n_rows * sum(widths[: b + 1])].reshape(n_rows, w)
        for b, w in enumerate(widths)
    ]
    return blocks, rows, groups
