"""Wide CSV with a column mapping: one time column, one column per axis per sensor (e.g. pd-fog-apdm).

A :class:`ColumnMapping` says which column holds which (location, quantity, axis, unit); it converts to and
from a plain dict so a clinic can save it as a named template. ``PD_FOG_APDM_MAPPING`` is built in.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from gaitlab.importers.checks import ACC_UNITS, AXES, GYR_UNITS, RawStream
from gaitlab.importers.errors import RecordingImportError
from gaitlab.importers.sources import Source
from gaitlab.importers.tables import header_lines, read_table

TIME_UNITS = {"s": 1.0, "ms": 1e-3, "us": 1e-6}


@dataclass(frozen=True)
class ColumnSpec:
    """One mapped column: ``column`` holds ``quantity`` ("acc" or "gyr") along ``axis`` at ``location``."""

    column: str
    location: str
    quantity: str
    axis: str
    unit: str

    def __post_init__(self) -> None:
        if self.quantity not in ("acc", "gyr"):
            raise RecordingImportError(
                f"column {self.column!r}: quantity must be 'acc' or 'gyr', got {self.quantity!r}"
            )
        if self.axis not in AXES:
            raise RecordingImportError(f"column {self.column!r}: axis must be x, y or z, got {self.axis!r}")
        allowed = ACC_UNITS if self.quantity == "acc" else GYR_UNITS
        if self.unit not in allowed:
            raise RecordingImportError(
                f"column {self.column!r}: unit {self.unit!r} not one of {', '.join(allowed)} for {self.quantity}"
            )


_NOT_DELIMITERS = frozenset(".+-\"'\r\n")
"""Characters (besides letters and digits) that are part of numbers, quoting or line ends."""


@dataclass(frozen=True)
class ColumnMapping:
    """How to read a wide CSV: the time column and its unit, and one :class:`ColumnSpec` per data column.

    Every mapped location needs all six columns (acc x, y, z and gyr x, y, z). Unmapped columns are ignored.
    A location in ``optional_locations`` may be absent from a file as a whole (all six columns missing): it is
    then left out of the recording; a file with only some of its columns is refused.
    """

    name: str
    time_column: str
    columns: tuple[ColumnSpec, ...]
    time_unit: str = "s"
    delimiter: str = ","
    optional_locations: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.time_unit not in TIME_UNITS:
            raise RecordingImportError(
                f"mapping {self.name!r}: time_unit must be one of {', '.join(TIME_UNITS)}"
            )
        if len(self.delimiter) != 1:
            raise RecordingImportError(f"mapping {self.name!r}: delimiter must be one character")
        if self.delimiter.isalnum() or self.delimiter in _NOT_DELIMITERS:
            # a newline made every line one field, a digit or '.' split the numbers themselves
            raise RecordingImportError(
                f"mapping {self.name!r}: delimiter {self.delimiter!r} cannot separate numbers (it may not be a "
                "letter, digit, '.', '+', '-', quote or line break); expected e.g. ',', ';' or a tab"
            )
        seen: dict[tuple[str, str, str], str] = {}
        for c in self.columns:
            key = (c.location, c.quantity, c.axis)
            if key in seen:
                raise RecordingImportError(
                    f"mapping {self.name!r}: {c.location} {c.quantity}_{c.axis} mapped twice "
                    f"({seen[key]!r} and {c.column!r})"
                )
            seen[key] = c.column
        for loc in self.locations:
            missing = [f"{q}_{a}" for q in ("acc", "gyr") for a in AXES if (loc, q, a) not in seen]
            if missing:
                raise RecordingImportError(
                    f"mapping {self.name!r}: location {loc} lacks {', '.join(missing)}"
                )
        unknown = [loc for loc in self.optional_locations if loc not in self.locations]
        if unknown:
            raise RecordingImportError(
                f"mapping {self.name!r}: optional location(s) {', '.join(unknown)} are not mapped"
            )
        if self.columns and set(self.optional_locations) >= set(self.locations):
            raise RecordingImportError(f"mapping {self.name!r}: at least one location must be required")

    @property
    def locations(self) -> tuple[str, ...]:
        """Mapped locations, in first-seen order."""
        return tuple(dict.fromkeys(c.location for c in self.columns))

    def to_dict(self) -> dict[str, Any]:
        """A plain, JSON-serialisable dict (for saving as a named template)."""
        return {
            "name": self.name,
            "time_column": self.time_column,
            "time_unit": self.time_unit,
            "delimiter": self.delimiter,
            "optional_locations": list(self.optional_locations),
            "columns": [
                {
                    "column": c.column,
                    "location": c.location,
                    "quantity": c.quantity,
                    "axis": c.axis,
                    "unit": c.unit,
                }
                for c in self.columns
            ],
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> ColumnMapping:
        """Inverse of :meth:`to_dict`; raises :class:`RecordingImportError` on a malformed dict."""
        try:
            cols = tuple(
                ColumnSpec(
                    str(c["column"]), str(c["location"]), str(c["quantity"]), str(c["axis"]), str(c["unit"])
                )
                for c in d["columns"]
            )
            return cls(
                name=str(d["name"]),
                time_column=str(d["time_column"]),
                columns=cols,
                time_unit=str(d.get("time_unit", "s")),
                delimiter=str(d.get("delimiter", ",")),
                optional_locations=tuple(str(loc) for loc in d.get("optional_locations", ())),
            )
        except (KeyError, TypeError) as e:
            raise RecordingImportError(f"column mapping: missing or malformed entry ({e!r})") from None


def _pd_fog_mapping() -> ColumnMapping:
    # The 11-sensor trials carry all of these; the 6-sensor ones only chest, lumbar, ankles and feet.
    locs = {
        "ankle_l": "left_shank",
        "ankle_r": "right_shank",
        "thigh_l": "left_thigh",
        "thigh_r": "right_thigh",
        "foot_l": "left_foot",
        "foot_r": "right_foot",
        "lumbar": "lumbar",
        "chest": "chest",
        "head": "head",
        "wrist_l": "left_wrist",
        "wrist_r": "right_wrist",
    }
    cols = []
    for src, loc in locs.items():
        for q, unit in (("a", "mps2"), ("g", "radps")):
            for ax in AXES:
                cols.append(ColumnSpec(f"imu_{src}_{q}{ax}", loc, "acc" if q == "a" else "gyr", ax, unit))
    required = ("left_shank", "right_shank")
    return ColumnMapping(
        name="pd-fog-apdm",
        time_column="time",
        columns=tuple(cols),
        time_unit="s",
        optional_locations=tuple(loc for loc in locs.values() if loc not in required),
    )


PD_FOG_APDM_MAPPING = _pd_fog_mapping()
"""Built-in mapping for the pd-fog-apdm wide CSV layout (APDM Opal, m/s² and rad/s)."""


def looks_pd_fog(first_line: str) -> bool:
    """True when the header is the pd-fog-apdm layout."""
    cols = [c.strip() for c in first_line.split(",")]
    return "time" in cols and "imu_ankle_l_ax" in cols


def parse_wide(source: Source, mapping: ColumnMapping) -> list[RawStream]:
    """Parse a wide CSV with ``mapping``.

    Every mapped column must be in the header, except those of an optional location that is absent as a whole
    (that location is left out). Extra columns are ignored.
    """
    header = header_lines(source, 1)[0]
    cols = [c.strip() for c in header.split(mapping.delimiter)]
    index = {c: i for i, c in enumerate(cols)}
    absent = {
        loc
        for loc in mapping.optional_locations
        if all(c.column not in index for c in mapping.columns if c.location == loc)
    }
    present = tuple(c for c in mapping.columns if c.location not in absent)
    wanted = [mapping.time_column] + [c.column for c in present]
    missing = [c for c in wanted if c not in index]
    if missing:
        shown = ", ".join(repr(c) for c in missing[:8]) + (" …" if len(missing) > 8 else "")
        raise RecordingImportError(
            f"{source.name}: line 1: column(s) {shown} of mapping {mapping.name!r} not in the header "
            f"(found {len(cols)} columns: {', '.join(cols[:6])}…)"
        )
    values, _ = read_table(
        source,
        skip_lines=1,
        delimiter=mapping.delimiter,
        columns=[(index[c], c) for c in wanted],
        n_fields=len(cols),
    )
    values = np.ascontiguousarray(values)
    t = values[:, 0] * TIME_UNITS[mapping.time_unit]
    pos = {c.column: k + 1 for k, c in enumerate(present)}
    rows = np.arange(values.shape[0], dtype=np.int64) + 2
    out = []
    for loc in dict.fromkeys(c.location for c in present):
        spec = {(c.quantity, c.axis): c for c in present if c.location == loc}
        acc = np.column_stack(
            [values[:, pos[spec["acc", a].column]] * ACC_UNITS[spec["acc", a].unit] for a in AXES]
        )
        gyr = np.column_stack(
            [values[:, pos[spec["gyr", a].column]] * GYR_UNITS[spec["gyr", a].unit] for a in AXES]
        )
        out.append(
            RawStream(
                location=loc,
                time_s=t,
                acc_mps2=acc,
                gyr_radps=gyr,
                acc_unit=spec["acc", "x"].unit,
                gyr_unit=spec["gyr", "x"].unit,
                acc_file=source.name,
                gyr_file=source.name,
                line_numbers=rows,
                channel_names=tuple(spec[q, a].column for q in ("acc", "gyr") for a in AXES),
            )
        )
    return out
