"""Upload sources: files, folders and zip archives as named byte sources, with size and safety limits.

The limits (:class:`ImportLimits`) are the same wherever a recording is imported — at upload and in the
analysis worker, which imports the stored bytes again: the size of the file as uploaded, the size of its
content once decompressed (gzip and zip alike, counted while decompressing), the expansion ratio, and the
samples per sensor an HDF5 file may declare.
"""

from __future__ import annotations

import gzip
import io
import zipfile
import zlib
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath

from gaitlab.importers.errors import RecordingImportError

DEFAULT_MAX_BYTES = 200 * 1024 * 1024
DEFAULT_MAX_DECOMPRESSED_BYTES = DEFAULT_MAX_BYTES
"""Compression never lets in more content than a plain upload may have."""
DEFAULT_MAX_SAMPLES = 10_000_000
"""Samples per sensor (≈ 14 h at 200 Hz): the longest recording an HDF5 file may declare."""
MAX_EXPANSION_RATIO = 100.0
"""Real recordings compress 2–10-fold; a gzip or zip expanding more than this (above 1 MB) is refused."""
MAX_ZIP_MEMBERS = 1000
ARCHIVE_SUFFIXES = (".zip", ".gz", ".tgz", ".tar", ".7z", ".rar", ".bz2", ".xz")
ZIP_MAGIC = b"PK\x03\x04"
OLE_MAGIC = b"\xd0\xcf\x11\xe0\xa1\xb1\x1a\xe1"
GZIP_MAGIC = b"\x1f\x8b"
HDF5_MAGIC = b"\x89HDF\r\n\x1a\n"


@dataclass(frozen=True)
class ImportLimits:
    """What an import may read: refused with a :class:`RecordingImportError` naming the file above them."""

    max_bytes: int = DEFAULT_MAX_BYTES
    """One file as uploaded (compressed or not), bytes."""
    max_decompressed_bytes: int = DEFAULT_MAX_DECOMPRESSED_BYTES
    """The content after decompression: a gzip file, a zip's members together, an HDF5 file's datasets."""
    max_samples: int = DEFAULT_MAX_SAMPLES
    """Samples per sensor an HDF5 file may declare."""


@dataclass
class Source:
    """One input file: a name for messages, and either a path on disk or bytes in memory."""

    name: str
    path: Path | None = None
    _data: bytes | None = field(default=None, repr=False)
    limits: ImportLimits = field(default_factory=ImportLimits)

    @property
    def filename(self) -> str:
        """The base name (without any archive or folder prefix)."""
        return PurePosixPath(self.name.split("!")[-1]).name

    def head(self, n: int = 65536) -> bytes:
        """The first ``n`` bytes (of the decompressed content for gzip)."""
        if self._data is not None:
            raw = self._data[:n]
        else:
            assert self.path is not None
            with self.path.open("rb") as f:
                raw = f.read(n)
        if raw[:2] == GZIP_MAGIC:
            try:
                d = zlib.decompressobj(wbits=31)
                out = d.decompress(self._data if self._data is not None else self.read_raw(), n)
            except zlib.error as e:
                raise RecordingImportError(f"{self.name}: corrupt gzip data ({e})") from None
            if len(out) < n and not d.eof:
                # all the input used, the stream unfinished: a cut-off file (not an empty one)
                raise RecordingImportError(
                    f"{self.name}: corrupt gzip data (the file ends inside the compressed stream: truncated?)"
                )
            return out
        return raw

    def read_raw(self) -> bytes:
        """The stored bytes (compressed if the file is gzip)."""
        if self._data is not None:
            return self._data
        assert self.path is not None
        return self.path.read_bytes()

    def is_gzip(self) -> bool:
        """True when the content is gzip-compressed."""
        return self.read_raw()[:2] == GZIP_MAGIC if self._data is not None else self._peek(2) == GZIP_MAGIC

    def _peek(self, n: int) -> bytes:
        assert self.path is not None
        with self.path.open("rb") as f:
            return f.read(n)

    def data(self) -> bytes:
        """The full content, gunzipped when needed.

        Decompression is streamed and stops as soon as the content passes the decompression limit or expands
        more than :data:`MAX_EXPANSION_RATIO`-fold (a gzip bomb never gets to use the memory it asks for).
        """
        raw = self.read_raw()
        if raw[:2] != GZIP_MAGIC:
            return raw
        limit = self.limits.max_decompressed_bytes
        out = bytearray()
        try:
            with gzip.GzipFile(fileobj=io.BytesIO(raw)) as g:
                while chunk := g.read(1 << 20):
                    out += chunk
                    if len(out) > limit:
                        raise RecordingImportError(
                            f"{self.name}: decompresses to more than the limit of {_mb(limit)}"
                        )
                    _check_ratio(self.name, len(raw), len(out), "gzip", so_far=True)
        except (OSError, EOFError, zlib.error) as e:
            raise RecordingImportError(f"{self.name}: corrupt gzip data ({e})") from None
        return bytes(out)


def _check_ratio(name: str, compressed: int, expanded: int, kind: str, so_far: bool) -> None:
    """Refuse content over :data:`MAX_EXPANSION_RATIO` times its compressed size (above 1 MB): a bomb."""
    if expanded > MAX_EXPANSION_RATIO * max(compressed, 1) and expanded > 1_000_000:
        raise RecordingImportError(
            f"{name}: {'decompresses' if so_far else 'expands'} more than {MAX_EXPANSION_RATIO:.0f}-fold "
            f"({_mb(compressed)} → {'over ' if so_far else ''}{_mb(expanded)}); refusing files that expand more "
            f"than {MAX_EXPANSION_RATIO:.0f}-fold ({kind} bomb?)"
        )


def _mb(n: int) -> str:
    return f"{n / 1e6:.0f} MB" if n >= 1e6 else f"{n} bytes"


def _check_size(name: str, size: int, max_bytes: int) -> None:
    if size > max_bytes:
        raise RecordingImportError(f"{name}: file is {_mb(size)}, over the upload limit of {_mb(max_bytes)}")


def _zip_sources(name: str, raw: bytes, limits: ImportLimits) -> list[Source]:
    try:
        zf = zipfile.ZipFile(io.BytesIO(raw))
    except zipfile.BadZipFile as e:
        raise RecordingImportError(f"{name}: not a valid zip archive ({e})") from None
    infos = [i for i in zf.infolist() if not i.is_dir()]
    names = {i.filename for i in infos}
    if "[Content_Types].xml" in names or any(n.startswith("xl/") for n in names):
        raise RecordingImportError(
            f"{name}: this is an Excel workbook (xlsx), not a zip of recordings; export each sheet as CSV"
        )
    if len(infos) > MAX_ZIP_MEMBERS:
        raise RecordingImportError(f"{name}: {len(infos)} files in the archive (limit {MAX_ZIP_MEMBERS})")
    total = 0
    for i in infos:
        p = PurePosixPath(i.filename.replace("\\", "/"))
        if p.is_absolute() or ".." in p.parts or ":" in i.filename:
            raise RecordingImportError(f"{name}: unsafe path {i.filename!r} in the archive (path traversal)")
        if i.filename.lower().endswith(ARCHIVE_SUFFIXES):
            raise RecordingImportError(
                f"{name}: nested archive {i.filename!r}; upload a single zip of the recording files"
            )
        total += i.file_size
    if total > limits.max_decompressed_bytes:
        raise RecordingImportError(
            f"{name}: expands to {_mb(total)}, over the decompression limit of "
            f"{_mb(limits.max_decompressed_bytes)}"
        )
    _check_ratio(name, len(raw), total, "zip", so_far=False)
    out = []
    for i in infos:
        base = PurePosixPath(i.filename).name
        if base.startswith(".") or i.filename.startswith("__MACOSX/"):
            continue
        try:
            with zf.open(i) as f:
                data = f.read(i.file_size + 1)
        except (zipfile.BadZipFile, OSError, RuntimeError, NotImplementedError, zlib.error) as e:
            raise RecordingImportError(f"{name}: cannot read {i.filename!r} ({e})") from None
        if len(data) > i.file_size:
            raise RecordingImportError(f"{name}: {i.filename!r} is larger than its declared size")
        if data[:4] == ZIP_MAGIC and not base.lower().endswith((".xlsx", ".csv", ".txt")):
            raise RecordingImportError(f"{name}: nested archive {i.filename!r}")
        out.append(Source(f"{name}!{i.filename}", None, data, limits))
    return out


def collect_sources(paths: list[Path], limits: ImportLimits) -> tuple[list[Source], list[str]]:
    """Expand folders and zip archives into sources; return them with notes about skipped files."""
    out: list[Source] = []
    notes: list[str] = []
    for p in paths:
        if p.is_dir():
            files = sorted(f for f in p.rglob("*") if f.is_file() and not f.name.startswith("."))
            for f in files:
                if f.name.upper().startswith(("LICENSE", "README")) or (
                    f.suffix.lower() in (".md", ".txt") and ("license" in f.name.lower())
                ):
                    notes.append(f"ignored {f.name} (not a recording)")
                    continue
                out.extend(_file_sources(f, limits))
        elif p.is_file():
            out.extend(_file_sources(p, limits))
        else:
            raise RecordingImportError(f"{p}: no such file or folder")
    if not out:
        raise RecordingImportError(f"{', '.join(str(p) for p in paths) or '(nothing)'}: no files to import")
    return out, notes


def _file_sources(f: Path, limits: ImportLimits) -> list[Source]:
    size = f.stat().st_size
    _check_size(f.name, size, limits.max_bytes)
    if size == 0:
        raise RecordingImportError(f"{f.name}: the file is empty")
    with f.open("rb") as h:
        magic = h.read(8)
    if magic[:4] == ZIP_MAGIC and not f.name.lower().endswith(".zip"):
        _refuse_spreadsheet(f.name, magic, f.read_bytes())
    if magic[:8] == OLE_MAGIC:
        raise RecordingImportError(
            f"{f.name}: this is a legacy Excel/Office file (.xls), not a CSV; export it as CSV"
        )
    if magic[:4] == ZIP_MAGIC:
        return _zip_sources(f.name, f.read_bytes(), limits)
    return [Source(f.name, f, None, limits)]


def _refuse_spreadsheet(name: str, magic: bytes, raw: bytes) -> None:
    if b"[Content_Types].xml" in raw[:65536] or b"xl/" in raw[:65536]:
        raise RecordingImportError(
            f"{name}: this is an Excel workbook (xlsx) renamed to {PurePosixPath(name).suffix or 'no suffix'}, "
            "not a CSV; open it in Excel and save it as CSV"
        )
    raise RecordingImportError(f"{name}: this is a zip archive, not a {PurePosixPath(name).suffix} file")


def sources_from_bytes(name: str, data: bytes, limits: ImportLimits | None = None) -> list[Source]:
    """Sources for an in-memory upload (a zip is expanded; the same safety checks apply)."""
    limits = limits or ImportLimits()
    _check_size(name, len(data), limits.max_bytes)
    if not data:
        raise RecordingImportError(f"{name}: the file is empty")
    if data[:8] == OLE_MAGIC:
        raise RecordingImportError(
            f"{name}: this is a legacy Excel/Office file (.xls), not a CSV; export it as CSV"
        )
    if data[:4] == ZIP_MAGIC:
        if not name.lower().endswith(".zip"):
            _refuse_spreadsheet(name, data[:8], data)
        return _zip_sources(name, data, limits)
    return [Source(name, None, data, limits)]
