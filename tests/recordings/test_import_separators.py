"""Files a clinic's spreadsheet or copy produces that GaitLab refuses: the message says what is wrong (an
outside probe got "unrecognised header 'location;time_s;…'" for a file whose columns were all right, and
"the file is empty" for a cut-off .gz, and "sample rate 0.1 Hz" for times in milliseconds)."""

from __future__ import annotations

import gzip

import pytest

from conftest import canonical_text
from gaitlab.importers import RecordingImportError, load_bytes


@pytest.mark.parametrize(
    ("separator", "said"), [(";", "separated by semicolons (';')"), ("\t", "separated by tabs")]
)
def test_a_canonical_csv_with_another_separator_is_refused_naming_it(separator: str, said: str) -> None:
    text = canonical_text(n=50)
    for variant in (text.replace(",", separator), text.replace(",", separator).replace(".", ",")):
        with pytest.raises(RecordingImportError) as refused:
            load_bytes("walk.csv", variant.encode())
        message = str(refused.value)
        assert message.startswith("walk.csv: line 1: ")
        assert said in message
        assert "expected commas between the columns and '.' as the decimal mark" in message


def test_an_unknown_header_is_still_said_as_such() -> None:
    with pytest.raises(RecordingImportError, match="unrecognised header 'when;what'"):
        load_bytes("walk.csv", b"when;what\n1;2\n")


def test_a_cut_off_gzip_is_called_corrupt_not_empty() -> None:
    whole = gzip.compress(canonical_text(n=300).encode())
    for cut in (b"\x1f\x8b\x08\x00garbage", whole[:40], whole[: len(whole) // 2]):
        with pytest.raises(RecordingImportError) as refused:
            load_bytes("walk.csv.gz", cut)
        assert "corrupt gzip data" in str(refused.value)
        assert "empty" not in str(refused.value)
    with pytest.raises(RecordingImportError, match="the file is empty"):
        load_bytes("walk.csv.gz", gzip.compress(b""))
    assert load_bytes("walk.csv.gz", whole).sample_rate_hz == pytest.approx(100.0)


def test_times_in_milliseconds_are_said_as_such() -> None:
    lines = canonical_text(n=300).splitlines()
    as_ms = [lines[0]] + [
        ",".join([p[0], f"{float(p[1]) * 1000:.1f}", *p[2:]]) for p in (line.split(",") for line in lines[1:])
    ]
    with pytest.raises(RecordingImportError) as refused:
        load_bytes("walk.csv", ("\n".join(as_ms) + "\n").encode())
    message = str(refused.value)
    assert "sample rate 0.1 Hz is below the minimum of 40 Hz" in message
    assert "are they in milliseconds? The time column must be in seconds" in message
    slow = [lines[0]] + [
        ",".join([p[0], f"{float(p[1]) * 10:.3f}", *p[2:]]) for p in (line.split(",") for line in lines[1:])
    ]
    with pytest.raises(RecordingImportError) as refused:
        load_bytes("walk.csv", ("\n".join(slow) + "\n").encode())
    assert "sample rate 10.0 Hz is below the minimum of 40 Hz" in str(refused.value)
    assert "milliseconds" not in str(refused.value)  # 10 Hz is not 1000 times a sensor's rate
