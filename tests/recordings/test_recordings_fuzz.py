"""Fuzzing: whatever the bytes, the importers raise only RecordingImportError."""

from __future__ import annotations

import contextlib

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gaitlab.importers import RecordingImportError, load_bytes
from gaitlab.importers.canonical import CANONICAL_HEADER

_cell = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-(10**6), 10**6).map(str),
    st.text(alphabet="abc_,.-e\t \"'\n", max_size=6),
)
_row = st.lists(_cell, min_size=0, max_size=10).map(lambda r: ",".join(r))
_headers = st.sampled_from(
    [
        CANONICAL_HEADER,
        "epoch (ms),time (-13:00),elapsed (s),x-axis (g),y-axis (g),z-axis (g)",
        "#Activity\twalking",
        "subject_ID,time,imu_ankle_l_ax",
        "",
    ]
)


def _call(name: str, data: bytes) -> None:
    with contextlib.suppress(RecordingImportError):
        load_bytes(name, data, max_bytes=1_000_000)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(header=_headers, rows=st.lists(_row, max_size=30))
def test_fuzz_text(header: str, rows: list[str]) -> None:
    _call("x.csv", ("\n".join([header, *rows])).encode())


@settings(max_examples=150, deadline=None)
@given(data=st.binary(max_size=400), name=st.sampled_from(["a.csv", "b.zip", "c.h5", "d.txt", "e.csv.gz"]))
def test_fuzz_bytes(data: bytes, name: str) -> None:
    _call(name, data)


@settings(max_examples=60, deadline=None)
@given(
    prefix=st.sampled_from([b"PK\x03\x04", b"\x1f\x8b", b"\x89HDF\r\n\x1a\n", b"\xd0\xcf\x11\xe0"]),
    rest=st.binary(max_size=300),
)
def test_fuzz_magic(prefix: bytes, rest: bytes) -> None:
    _call("m.csv", prefix + rest)
    _call("m.zip", prefix + rest)
