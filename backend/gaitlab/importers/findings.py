"""Import findings as a clinician reads them: the recording's warnings with the saturated channels of a sensor
said once, and the sensors no analysis uses kept to one line (the full list stays in the API's
``RecordingOut.import_details``)."""

from __future__ import annotations

import re
from collections.abc import Sequence

ANALYSED_LOCATIONS = frozenset(
    {"left_shank", "right_shank", "left_thigh", "right_thigh", "pelvis", "sacrum", "lumbar"}
)
"""Locations an analysis reads (the legs' shanks and thighs, the pelvis' rotation)."""
UNUSED_LOCATIONS = frozenset({"left_foot", "right_foot"})
"""Locations the importer names that no analysis reads: their findings change no result."""

_LOCATED = re.compile(r"^([a-z]+_[A-Za-z0-9]+): (.+)$")
_SATURATES = re.compile(
    r"^channel (?P<channel>\S+) saturates at ±(?P<limit>\S+) (?P<unit>\S+) on (?P<share>[\d.]+) % of the "
    r"samples \((?P<why>.+)\)$"
)
_WHAT = {
    "m/s²": ("accelerometer", "its samples there are flagged clipped"),
    "rad/s": (
        "gyroscope",
        "the tilt integrated from it is wrong there: its steps are kept out of the means (check the sensor's "
        "gyroscope range setting)",
    ),
}


def _share(pct: float) -> str:
    return "under 0.1 %" if pct < 0.05 else f"up to {pct:.1f} %"


def clinician_findings(warnings: Sequence[str]) -> list[str]:
    """``warnings`` (``Recording.warnings``: recording-level lines, then ``"<location>: <finding>"``) for a
    clinician: each sensor's saturated channels in one line per sensor and instrument with the largest share
    (``under 0.1 %`` rather than ``0.0 %``), every finding of a sensor at a location no analysis reads (a foot)
    in one closing line; other lines as they are, in their order."""
    out: list[str] = []
    saturated: dict[tuple[str, str], tuple[str, float, int]] = {}
    ignored: list[str] = []
    for w in warnings:
        located = _LOCATED.match(w)
        if located is None:
            out.append(w)
            continue
        where, message = located.group(1), located.group(2)
        if where in UNUSED_LOCATIONS:
            if where not in ignored:
                ignored.append(where)
            continue
        sat = _SATURATES.match(message)
        if (
            sat is None
            or sat.group("unit") not in _WHAT
            or not (where in ANALYSED_LOCATIONS or where.startswith("device_"))
        ):
            out.append(w)
            continue
        key = (where, sat.group("unit"))
        if key not in saturated:
            out.append(f"\0{where}\0{sat.group('unit')}")
        limit, share, n = saturated.get(key, (sat.group("limit"), 0.0, 0))
        saturated[key] = (limit, max(share, float(sat.group("share"))), n + 1)
    result = []
    for line in out:
        if line.startswith("\0"):
            _, where, unit = line.split("\0")
            limit, share, n = saturated[(where, unit)]
            what, effect = _WHAT[unit]
            axes = f"{n} axes" if n > 1 else "1 axis"
            result.append(
                f"{where.replace('_', ' ', 1)}: the {what} reached its limit (±{limit} {unit}) on {axes}, "
                f"{_share(share)} of the samples — {effect}"
            )
        else:
            result.append(line)
    if ignored:
        names = ", ".join(w.replace("_", " ") for w in ignored)
        result.append(f"Findings on sensors no analysis uses ({names}) do not affect the results.")
    return result
