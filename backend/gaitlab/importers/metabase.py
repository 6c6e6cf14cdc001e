"""MbientLab MetaBase CSV exports: one file per device and sensor stream.

File name ``<session>_MetaWear_<date>_<MAC>_<Sensor>_<rate>Hz_<fw>.csv``; header
``epoch (ms),time (-13:00),elapsed (s),x-axis (g),y-axis (g),z-axis (g)`` (older exports: ``epoc (ms)``,
``timestamp (-0700)``). The ``time (…)`` column is ignored (its offset is a constant string, not a UTC
offset); accelerometer and gyroscope are aligned on ``epoch (ms)``, never by row number. Devices are told
apart by the MAC in the file name and mapped to locations with ``mac_map``.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from gaitlab.importers.checks import ACC_UNITS, GYR_UNITS, RawStream, check_nan, check_time
from gaitlab.importers.errors import RecordingImportError
from gaitlab.importers.sources import Source
from gaitlab.importers.tables import header_lines, read_table

_NAME = re.compile(
    r"^(?P<session>.*?)_?MetaWear_(?P<date>[\dT.\-]+)_(?P<mac>[0-9A-Fa-f]{12})_(?P<sensor>[A-Za-z]+)_",
    re.ASCII,
)
_UNIT = re.compile(r"\(([^)]*)\)\s*$")
ACC_UNIT_NAMES = {"g": "g", "m/s^2": "mps2", "m/s²": "mps2", "m/s2": "mps2"}
GYR_UNIT_NAMES = {"deg/s": "dps", "°/s": "dps", "dps": "dps", "rad/s": "radps"}
IGNORED_STREAMS = ("Magnetometer", "Pressure", "Temperature", "Light", "Quaternion", "Euler", "Gravity")


def normalise_mac(mac: str) -> str:
    """``eb:94:2c:ed:94:72`` → ``EB942CED9472``."""
    return re.sub(r"[^0-9A-Fa-f]", "", mac).upper()


def pretty_mac(mac: str) -> str:
    """``EB942CED9472`` → ``EB:94:2C:ED:94:72``."""
    return ":".join(mac[i : i + 2] for i in range(0, len(mac), 2))


def looks_metabase(first_line: str) -> bool:
    """True for a MetaBase header (``epoch (ms)`` or the older ``epoc (ms)`` first column)."""
    return first_line.strip().lower().startswith(("epoch (ms)", "epoc (ms)"))


@dataclass
class _File:
    source: Source
    session: str
    date: str
    mac: str
    sensor: str


def _identify(source: Source) -> _File:
    m = _NAME.match(source.filename)
    if m is None:
        raise RecordingImportError(
            f"{source.name}: MetaBase file name does not carry the device MAC and stream, expected "
            "'<session>_MetaWear_<date>_<MAC>_<Accelerometer|Gyroscope>_<rate>Hz_<fw>.csv'"
        )
    return _File(source, m["session"], m["date"], m["mac"].upper(), m["sensor"])


def _read(f: _File, units: Mapping[str, str], what: str) -> tuple[np.ndarray, np.ndarray, str, np.ndarray]:
    header = header_lines(f.source, 1)[0]
    cols = [c.strip() for c in header.split(",")]
    if len(cols) < 6 or not looks_metabase(cols[0]) or not cols[2].lower().startswith("elapsed"):
        raise RecordingImportError(
            f"{f.source.name}: line 1: expected a MetaBase header 'epoch (ms),time (…),elapsed (s),x-axis (…),"
            f"y-axis (…),z-axis (…)', found {header[:100]!r}"
        )
    found = set()
    for c in cols[3:6]:
        m = _UNIT.search(c)
        u = m.group(1).strip().lower() if m else ""
        if u not in units:
            raise RecordingImportError(
                f"{f.source.name}: line 1, column {c!r}: unit {u!r} is not a {what} unit ({', '.join(units)})"
            )
        found.add(units[u])
    values, _ = read_table(
        f.source,
        skip_lines=1,
        delimiter=",",
        columns=[(0, cols[0]), (3, cols[3]), (4, cols[4]), (5, cols[5])],
        n_fields=len(cols),
    )
    values = np.ascontiguousarray(values)
    return values[:, 0] / 1000.0, values[:, 1:4], found.pop(), np.arange(values.shape[0], dtype=np.int64) + 2


def parse_metabase(
    sources: list[Source], mac_map: Mapping[str, str] | None
) -> tuple[list[RawStream], list[str]]:
    """Pair accelerometer and gyroscope files per device, align them on epoch time, map MACs to locations."""
    notes: list[str] = []
    by_mac: dict[str, dict[str, list[_File]]] = {}
    for s in sources:
        f = _identify(s)
        if f.sensor in IGNORED_STREAMS:
            notes.append(f"ignored {s.filename} ({f.sensor} is not used)")
            continue
        if f.sensor not in ("Accelerometer", "Gyroscope"):
            raise RecordingImportError(f"{s.name}: unknown MetaBase stream {f.sensor!r}")
        by_mac.setdefault(f.mac, {}).setdefault(f.sensor, []).append(f)
    if not by_mac:
        raise RecordingImportError("MetaBase upload has no Accelerometer/Gyroscope files")
    mapping = {normalise_mac(k): v for k, v in (mac_map or {}).items()}
    streams = []
    for mac, kinds in by_mac.items():
        for kind, other in (("Accelerometer", "Gyroscope"), ("Gyroscope", "Accelerometer")):
            if kind not in kinds:
                names = ", ".join(f.source.filename for f in kinds[other])
                raise RecordingImportError(
                    f"device {pretty_mac(mac)}: {other} file ({names}) without a matching {kind} file"
                )
            if len(kinds[kind]) > 1:
                names = ", ".join(f.source.filename for f in kinds[kind])
                raise RecordingImportError(
                    f"device {pretty_mac(mac)}: {len(kinds[kind])} {kind} files ({names}); upload one recording "
                    "(session) per device"
                )
        fa, fg = kinds["Accelerometer"][0], kinds["Gyroscope"][0]
        if (fa.session, fa.date) != (fg.session, fg.date):
            raise RecordingImportError(
                f"device {pretty_mac(mac)}: mismatched accelerometer/gyroscope files: {fa.source.filename} is "
                f"session {fa.session!r} started {fa.date}, {fg.source.filename} is session {fg.session!r} "
                f"started {fg.date}"
            )
        loc = mapping.get(mac)
        if loc is None:
            loc = f"device_{mac}"
            known = ", ".join(pretty_mac(m) for m in mapping) or "none given"
            notes.append(
                f"device {pretty_mac(mac)} is not mapped to a location (mapped: {known}); kept as {loc}"
            )
        ta, acc, ua, la = _read(fa, ACC_UNIT_NAMES, "acceleration")
        tg, gyr, ug, lg = _read(fg, GYR_UNIT_NAMES, "angular rate")
        g_stream = RawStream(loc, tg, gyr, gyr, ua, ug, fg.source.name, fg.source.name, lg)
        check_nan(g_stream)
        check_time(g_stream)
        tg, gyr = g_stream.time_s, g_stream.gyr_radps
        a_stream = RawStream(loc, ta, acc, acc, ua, ug, fa.source.name, fa.source.name, la)
        check_nan(a_stream)
        check_time(a_stream)
        ta, acc = a_stream.time_s, a_stream.acc_mps2
        la = a_stream.line_numbers if a_stream.line_numbers is not None else np.arange(ta.shape[0]) + 2
        lo, hi = max(ta[0], tg[0]), min(ta[-1], tg[-1])
        span = max(ta[-1] - ta[0], tg[-1] - tg[0])
        if hi - lo < 0.5 * span:
            raise RecordingImportError(
                f"device {pretty_mac(mac)}: mismatched accelerometer/gyroscope files: their epoch ranges overlap "
                f"by {max(hi - lo, 0.0):.1f} s of {span:.1f} s ({fa.source.filename}, {fg.source.filename})"
            )
        keep = (ta >= lo) & (ta <= hi)
        ta, acc = ta[keep], acc[keep]
        gyr_on_a = np.column_stack([np.interp(ta, tg, gyr[:, j]) for j in range(3)])
        streams.append(
            RawStream(
                location=loc,
                time_s=ta,
                acc_mps2=acc * ACC_UNITS[ua],
                gyr_radps=gyr_on_a * GYR_UNITS[ug],
                acc_unit=ua,
                gyr_unit=ug,
                acc_file=fa.source.name,
                gyr_file=fg.source.name,
                line_numbers=la[keep],
                device_id=pretty_mac(mac),
                warnings=a_stream.warnings + [f"gyroscope: {w}" for w in g_stream.warnings],
            )
        )
    for m in mapping:
        if m not in by_mac:
            notes.append(f"mapped device {pretty_mac(m)} ({mapping[m]}) has no files in the upload")
    return streams, notes
