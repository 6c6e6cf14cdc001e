"""Format sniffing and the import entry point :func:`load_recording`."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

from gaitlab.importers.align import build_recording
from gaitlab.importers.apdm import parse_apdm
from gaitlab.importers.canonical import looks_canonical, parse_canonical
from gaitlab.importers.checks import RawStream
from gaitlab.importers.errors import RecordingImportError
from gaitlab.importers.hugadb import looks_hugadb, parse_hugadb
from gaitlab.importers.metabase import looks_metabase, parse_metabase
from gaitlab.importers.model import ImportedRecording
from gaitlab.importers.physilog import looks_physilog, parse_physilog
from gaitlab.importers.sources import (
    DEFAULT_MAX_BYTES,
    HDF5_MAGIC,
    ImportLimits,
    Source,
    collect_sources,
    sources_from_bytes,
)
from gaitlab.importers.tables import decode
from gaitlab.importers.wide import PD_FOG_APDM_MAPPING, ColumnMapping, looks_pd_fog, parse_wide

FORMATS = ("canonical", "metabase", "apdm_h5", "wide_csv", "hugadb", "physilog")


def sniff_format(source: Source, column_mapping: ColumnMapping | None = None) -> str:
    """Name the format of one source from its content (magic bytes, header) and file name."""
    head = source.head()
    if head[:8] == HDF5_MAGIC:
        return "apdm_h5"
    if not head.strip():
        raise RecordingImportError(f"{source.name}: the file is empty")
    if b"\x00" in head[:4096]:
        raise RecordingImportError(
            f"{source.name}: binary content; expected a CSV/text export or an APDM .h5 file"
        )
    cut = head.rfind(b"\n")
    text = decode(source, head[: cut + 1] if cut > 0 else head)
    lines = text.splitlines()
    first = lines[0] if lines else ""
    if looks_hugadb(lines):
        return "hugadb"
    if looks_physilog(lines):
        return "physilog"
    if looks_metabase(first):
        return "metabase"
    if looks_canonical(first):
        return "canonical"
    if column_mapping is not None or looks_pd_fog(first):
        return "wide_csv"
    for separator, said in ((";", "semicolons (';')"), ("\t", "tabs")):
        if separator in first and looks_canonical(first.replace(separator, ",")):
            # the right columns, another separator: a spreadsheet's export in a locale with decimal commas
            raise RecordingImportError(
                f"{source.name}: line 1: the columns are separated by {said}; expected commas between the "
                "columns and '.' as the decimal mark (save the file again as comma-separated CSV)"
            )
    raise RecordingImportError(
        f"{source.name}: line 1: unrecognised header {first[:80]!r}; expected GaitLab canonical CSV "
        "('location,time_s,acc_x_mps2,…'), a MetaBase export ('epoch (ms),…'), HuGaDB ('#Activity'), a Gait Up "
        "Physilog export ('Gait Up - Physilog data export'), an APDM .h5 file, or a wide CSV with a column mapping"
    )


def load_recording(
    paths: Sequence[Path] | Path,
    *,
    mac_map: Mapping[str, str] | None = None,
    column_mapping: ColumnMapping | None = None,
    max_bytes: int = DEFAULT_MAX_BYTES,
    assumed_rate_hz: float | None = None,
    limits: ImportLimits | None = None,
) -> ImportedRecording:
    """Import a recording from one file, several files, a folder or a zip archive.

    Parameters
    ----------
    paths : sequence of Path (or one Path)
        The upload. Folders are searched recursively; zip archives are expanded in memory with safety checks
        (no nested archives, no path traversal, bounded size and expansion ratio).
    mac_map : mapping MAC → location, optional
        For MetaBase exports (MACs with or without colons, any case). Unmapped devices are kept as
        ``device_<MAC>`` and reported in the warnings.
    column_mapping : ColumnMapping, optional
        For wide CSVs; the pd-fog-apdm layout is recognised without one.
    max_bytes : int
        Size limit per file as uploaded, bytes (when ``limits`` is not given).
    assumed_rate_hz : float, optional
        Sample rate for formats without timestamps (HuGaDB); default: the dataset's nominal rate.
    limits : ImportLimits, optional
        Every limit (upload size, decompressed size, HDF5 samples); default: the defaults with ``max_bytes``.

    Returns
    -------
    ImportedRecording
        All sensors on one uniform time grid, in their own axes, SI units.

    Raises
    ------
    RecordingImportError
        For any bad input; the message names the file and, where it applies, the line and column.
    """
    plist = [paths] if isinstance(paths, Path) else list(paths)
    sources, notes = collect_sources(plist, limits or ImportLimits(max_bytes=max_bytes))
    return load_sources(
        sources, notes, mac_map=mac_map, column_mapping=column_mapping, assumed_rate_hz=assumed_rate_hz
    )


def load_bytes(
    name: str,
    data: bytes,
    *,
    mac_map: Mapping[str, str] | None = None,
    column_mapping: ColumnMapping | None = None,
    max_bytes: int = DEFAULT_MAX_BYTES,
    assumed_rate_hz: float | None = None,
    limits: ImportLimits | None = None,
) -> ImportedRecording:
    """Like :func:`load_recording` for an in-memory upload (one file or a zip) named ``name``."""
    sources = sources_from_bytes(name, data, limits or ImportLimits(max_bytes=max_bytes))
    return load_sources(
        sources, [], mac_map=mac_map, column_mapping=column_mapping, assumed_rate_hz=assumed_rate_hz
    )


def load_sources(
    sources: list[Source],
    notes: list[str],
    *,
    mac_map: Mapping[str, str] | None = None,
    column_mapping: ColumnMapping | None = None,
    assumed_rate_hz: float | None = None,
) -> ImportedRecording:
    """Sniff, parse, check and align already-collected sources (shared by the path and bytes entry points)."""
    if not sources:
        raise RecordingImportError("no files to import")
    kinds = {s.name: sniff_format(s, column_mapping) for s in sources}
    fmts = sorted(set(kinds.values()))
    if len(fmts) > 1:
        listing = "; ".join(f"{n}: {k}" for n, k in kinds.items())
        raise RecordingImportError(
            f"the upload mixes formats ({listing}); upload one recording in one format"
        )
    fmt = fmts[0]
    names = [s.name for s in sources]
    warnings = list(notes)
    streams: list[RawStream] = []
    shared_clock = True

    if fmt == "metabase":
        streams, more = parse_metabase(sources, mac_map)
        warnings += more
    elif fmt in ("hugadb", "wide_csv", "apdm_h5") and len(sources) > 1:
        raise RecordingImportError(
            f"{len(sources)} {fmt} files ({', '.join(names[:4])}…); a {fmt} recording is one file — upload one"
        )
    elif fmt == "hugadb":
        streams, more = parse_hugadb(sources[0], assumed_rate_hz)

        warnings += more
    elif fmt == "wide_csv":
        streams = parse_wide(sources[0], column_mapping or PD_FOG_APDM_MAPPING)
    elif fmt == "apdm_h5":
        streams = parse_apdm(sources[0])
    elif fmt == "physilog":
        streams, more, shared_clock = parse_physilog(sources)
        warnings += more
    else:
        for s in sources:
            streams.extend(parse_canonical(s))
    rec = build_recording(fmt, names, streams, warnings, shared_clock=shared_clock)
    return rec
