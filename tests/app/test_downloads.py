"""Download names a clinician can file: safe characters only, and a Content-Disposition browsers read."""

from __future__ import annotations

from datetime import UTC, datetime
from urllib.parse import unquote

from gaitlab.downloads import attachment, config_part, download_name, file_part


def test_names_say_what_whose_and_when_in_safe_characters() -> None:
    when = datetime(2026, 11, 3, 10, 0, tzinfo=UTC)
    assert download_name("steps", "MRN 0042", when, *config_part(4, None, "best"), ext="csv") == (
        "steps_MRN-0042_2026-11-03_4-sensors_default-method.csv"
    )
    assert config_part(3, "left", "paper") == ["3-sensors-left-thigh", "paper-method"]
    # path separators, quotes, accents and control characters never reach the name
    assert file_part('../Ünal "x"\r\n/04') == "Unal-x-04"
    assert file_part("***") == "unnamed"
    assert download_name("report", "A_B", None, ext="html") == "report_A-B.html"


def test_content_disposition_reads_back_as_the_name() -> None:
    for name, fallback in (
        ("steps_MRN-1_2026-03-01_4-sensors_default-method.csv", None),
        ('rapport "é".csv', "rapport__é_.csv".replace("é", "_")),
    ):
        kind, plain, extended = attachment(name).split("; ")
        assert kind == "attachment"
        assert plain == f'filename="{fallback or name}"'  # ASCII, no quote or backslash to escape
        charset, _, encoded = extended.removeprefix("filename*=").split("'")
        assert charset == "UTF-8"
        assert unquote(encoded, encoding="utf-8") == name  # RFC 8187: what browsers save the file as
