"""Every CSV the app writes goes through :func:`csv_text`: cells that a spreadsheet would run as a formula are
defused (CSV/formula injection, OWASP's rule).

A text cell that starts with ``=``, ``+``, ``-``, ``@``, a tab or a carriage return gets a leading ``'``, which
spreadsheets show as text and do not evaluate (``=HYPERLINK(…)`` → ``'=HYPERLINK(…)``). Numbers the app writes
itself — ``int``, ``float`` or :class:`Fixed` cells, never text from a request — stay as they are, so a negative
step length is still ``-0.1234``, a number a spreadsheet can add up, not the text ``'-0.1234``.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

FORMULA_PREFIXES = ("=", "+", "-", "@", "\t", "\r")


@dataclass(frozen=True)
class Fixed:
    """A number written with a fixed number of decimals (``Fixed(-0.12, 4)`` → ``-0.1200``); never escaped."""

    value: float
    decimals: int

    def __str__(self) -> str:
        return f"{self.value:.{self.decimals}f}"


Cell = str | int | float | Fixed | None


def safe_cell(value: Cell) -> str:
    """The text of one cell: numbers as written, ``None`` empty, text defused when it could start a formula."""
    if value is None:
        return ""
    if isinstance(value, bool):  # a bool is an int to Python, but it is text to the reader
        return str(value).lower()
    if isinstance(value, Fixed):
        return str(value)
    if isinstance(value, int | float):
        return str(value)
    text = str(value)
    return "'" + text if text.startswith(FORMULA_PREFIXES) else text


def csv_text(header: Sequence[str], rows: Iterable[Sequence[Cell]], lineterminator: str = "\r\n") -> str:
    """A whole CSV document (header first), every cell passed through :func:`safe_cell`."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator=lineterminator)
    writer.writerow([safe_cell(h) for h in header])
    for row in rows:
        writer.writerow([safe_cell(v) for v in row])
    return out.getvalue()
