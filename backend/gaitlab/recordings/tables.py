"""Fast numeric table reading (numpy's C parser) with a slow, precise diagnosis when it fails."""

from __future__ import annotations

import csv
import io
import warnings
from collections.abc import Sequence
from typing import IO, Any

import numpy as np
from numpy.lib.recfunctions import structured_to_unstructured

from gaitlab.recordings.errors import RecordingImportError
from gaitlab.recordings.sources import Source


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
