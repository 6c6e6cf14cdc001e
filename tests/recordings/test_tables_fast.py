"""The compiled table reader against numpy's general reader: same values bit for bit, same grouping, same
rows — in one chunk and split into chunks read on several threads; anything unusual declines (None)."""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np
import pytest

from gaitlab.importers import tables
from gaitlab.importers.sources import Source
from gaitlab.importers.tables import read_table, read_table_fast

COLUMNS = [(1, "time_s"), (2, "a"), (3, "b"), (5, "c")]
N_FIELDS = 6


def _number(rng: np.random.Generator) -> str:
    v = float(rng.normal(0, 10) * 10.0 ** int(rng.integers(-3, 4)))
    style = int(rng.integers(0, 5))
    if style == 0:
        return f"{v:.5f}"
    if style == 1:
        return f"{v:.6e}"
    if style == 2:
        return f" {v:+.3f} "  # sign and blanks
    if style == 3:
        return str(int(v))
    return f"{v:.15g}"  # 15 significant digits (17 exceed the exact mantissa: the reader declines)


def _file(rng: np.random.Generator, n_rows: int, crlf: bool = False) -> tuple[bytes, list[bytes]]:
    # left_shank and right_shank interleave all along; right_thigh only appears in the last quarter, so a
    # chunked read meets it in a later chunk first.
    names = []
    lines = ["location,time_s,a,b,skip,c"]
    for i in range(n_rows):
        loc = (
            ("left_shank", "right_shank")[i % 2]
            if i < 3 * n_rows // 4
            else ("right_thigh", "left_shank")[i % 2]
        )
        names.append(loc.encode())
        lines.append(",".join([loc, f"{i / 100:.2f}", _number(rng), _number(rng), "x", _number(rng)]))
    end = "\r\n" if crlf else "\n"
    return (end.join(lines) + end).encode(), names


def _reference(data: bytes) -> tuple[np.ndarray[Any, Any], np.ndarray[Any, Any]]:
    values, strings = read_table(
        Source("f.csv", None, data), skip_lines=1, delimiter=",", columns=COLUMNS, n_fields=N_FIELDS,
        string_column=0,
    )  # fmt: skip
    assert strings is not None
    return np.array(values), strings


def _check_against_reference(data: bytes, names: list[bytes]) -> None:
    fast = read_table_fast(
        Source("f.csv", None, data), skip_lines=1, delimiter=",", columns=COLUMNS, n_fields=N_FIELDS,
        string_column=0, widths=[1, 3],
    )  # fmt: skip
    assert fast is not None
    (time_s, abc), rows, groups = fast
    values, _ = _reference(data)
    # groups in order of first appearance, each holding its rows in file order
    assert [g[0] for g in groups] == [b"left_shank", b"right_shank", b"right_thigh"]
    for name, first, stop in groups:
        want = np.flatnonzero(np.array(names) == name)
        assert rows[first:stop].tolist() == want.tolist()
    # bit-identical to numpy's reader (its strtod), row by row through ``rows``
    assert np.array_equal(time_s[:, 0], values[rows, 0])
    assert np.array_equal(abc, values[rows, 1:])
    assert time_s.flags.c_contiguous
    assert abc.flags.c_contiguous


def test_fast_reader_matches_numpy_in_one_chunk() -> None:
    data, names = _file(np.random.default_rng(1), 3000)
    assert len(data) < tables.PARALLEL_MIN_BYTES
    _check_against_reference(data, names)


@pytest.mark.parametrize("crlf", [False, True])
def test_fast_reader_matches_numpy_in_chunks_on_threads(monkeypatch: pytest.MonkeyPatch, crlf: bool) -> None:
    data, names = _file(np.random.default_rng(2), 20000, crlf=crlf)
    monkeypatch.setattr(tables, "PARALLEL_MIN_BYTES", 1000)
    monkeypatch.setattr(tables.os, "cpu_count", lambda: 4)
    chunks = tables._line_chunks(data, data.index(b"\n") + 1, 4)
    assert len(chunks) == 4
    assert all(data[hi - 1 : hi] == b"\n" for _, hi in chunks)
    _check_against_reference(data, names)


def test_line_chunks_cover_the_data_in_whole_lines() -> None:
    data = b"h\n" + b"".join(b"%d,%d\n" % (i, i * i) for i in range(1000)) + b"7,49"  # no final newline
    chunks = tables._line_chunks(data, 2, 3)
    assert chunks[0][0] == 2
    assert chunks[-1][1] == len(data)
    assert all(a[1] == b[0] for a, b in itertools.pairwise(chunks))
    assert all(data[lo - 1 : lo] == b"\n" for lo, _ in chunks)
    # a file shorter than the parts asked for: fewer chunks, never an empty one
    assert tables._line_chunks(b"h\n1,2\n", 2, 4) == [(2, 6)]


@pytest.mark.parametrize(
    "bad",
    [
        b"left_shank,1.0,nan,2,x,3",
        b"left_shank,1.0,,2,x,3",
        b"left_shank,1.0,2,3,x",
        b"",
        b"left_shank,1e400,2,3,x,4",
        b"left_shank,1.0,0.012940638143982072,2,x,3",
    ],
    ids=["nan", "empty-field", "short-row", "blank-line", "huge-exponent", "17-digits"],
)
def test_fast_reader_declines_what_it_cannot_read_exactly_in_any_chunk(
    monkeypatch: pytest.MonkeyPatch, bad: bytes
) -> None:
    data, _ = _file(np.random.default_rng(3), 4000)
    lines = data.split(b"\n")
    lines[len(lines) - 10] = bad  # in the last chunk
    monkeypatch.setattr(tables, "PARALLEL_MIN_BYTES", 1000)
    out = read_table_fast(
        Source("f.csv", None, b"\n".join(lines)), skip_lines=1, delimiter=",", columns=COLUMNS,
        n_fields=N_FIELDS, string_column=0,
    )  # fmt: skip
    assert out is None


def test_fast_reader_declines_more_distinct_strings_than_it_tracks(monkeypatch: pytest.MonkeyPatch) -> None:
    # every chunk within the limit, the file as a whole beyond it
    lines = [b"location,time_s,a,b,skip,c"] + [
        b"loc%03d,%d.0,1,2,x,3" % (i // 20, i) for i in range(20 * (tables.MAX_STRING_GROUPS + 4))
    ]
    monkeypatch.setattr(tables, "PARALLEL_MIN_BYTES", 1000)
    monkeypatch.setattr(tables.os, "cpu_count", lambda: 2)
    out = read_table_fast(
        Source("f.csv", None, b"\n".join(lines) + b"\n"), skip_lines=1, delimiter=",", columns=COLUMNS,
        n_fields=N_FIELDS, string_column=0,
    )  # fmt: skip
    assert out is None
