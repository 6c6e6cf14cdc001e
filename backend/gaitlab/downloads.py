"""Names of downloaded files a clinician can file (patient's MRN, visit date, what the file holds), and their
``Content-Disposition`` header."""

from __future__ import annotations

import re
import unicodedata
from datetime import datetime
from urllib.parse import quote

_UNSAFE = re.compile(r"[^A-Za-z0-9.-]+")


def file_part(text: str) -> str:
    """``text`` in characters safe in a file name on every system: letters and digits without accents, ``.``
    and ``-``; any other run (``_`` too: it separates the parts) becomes one ``-``. Never empty."""
    plain = unicodedata.normalize("NFKD", text).encode("ascii", "ignore").decode("ascii")
    return _UNSAFE.sub("-", plain).strip("-.") or "unnamed"


def download_name(kind: str, mrn: str, visit_at: datetime | None, *details: str, ext: str) -> str:
    """``steps_MRN-0042_2026-11-03_4-sensors_default-method.csv``: what, whose (MRN), when (the visit's date),
    then ``details``; every part through :func:`file_part`."""
    parts = [kind, mrn, *([] if visit_at is None else [f"{visit_at:%Y-%m-%d}"]), *details]
    return "_".join(file_part(p) for p in parts if p) + "." + file_part(ext)


def attachment(filename: str) -> str:
    """``Content-Disposition: attachment`` naming ``filename`` twice (RFC 6266): a plain ASCII ``filename`` for
    old clients and ``filename*`` (RFC 8187, UTF-8, percent-encoded) for the rest."""
    fallback = "".join(c if c.isascii() and (c.isalnum() or c in "._-") else "_" for c in filename)
    return f"attachment; filename=\"{fallback}\"; filename*=UTF-8''{quote(filename, safe='')}"


def config_part(sensors: int, thigh: str | None, method: str) -> list[str]:
    """The analysis' configuration as file-name parts: ``["3-sensors-left-thigh", "default-method"]``."""
    where = f"{sensors}-sensors" + (f"-{thigh}-thigh" if thigh else "")
    return [where, "default-method" if method == "best" else f"{method}-method"]
