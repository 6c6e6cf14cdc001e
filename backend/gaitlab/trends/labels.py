"""Human labels of the internal names trends and reports show (tests, configurations, methods, step flags)."""

from __future__ import annotations

import re
from collections.abc import Sequence

TEST_LABELS = {
    "straight_walk": "straight walk",
    "timed_up_and_go": "timed up and go",
    "free_walk": "free walk",
}

METHOD_LABELS = {
    "best": "default method",
    "paper": "paper's method (published reference)",
    "complementary": "complementary filter",
    "gyro": "gyroscope integration",
}

FLAG_LABELS = {
    "turning": "turning",
    "not_converged": "angle estimate not settled",
    "clipped": "sensor saturated",
    "gyro_clipped": "gyroscope saturated",
    "implausible_length": "implausible length",
    "irregular": "irregular timing",
    "stumble": "stumble",
    "bout_start": "first step of a walk",
    "weak_anchor": "no standing start",
    "backward": "backward step",
    "unsynchronised": "sensors without a common clock (no left/right split)",
}


def test_label(test: str) -> str:
    return TEST_LABELS.get(test, test.replace("_", " "))


def method_label(method: str) -> str:
    return METHOD_LABELS.get(method, method.replace("_", " "))


def flag_label(flag: str) -> str:
    return FLAG_LABELS.get(flag, flag.replace("_", " "))


def config_label(sensors: int, thigh: str | None, method: str) -> str:
    """``4 sensors · best`` as a clinician reads it: "4 sensors (shanks and thighs), default method"."""
    where = {4: "shanks and thighs", 2: "shanks"}.get(sensors, f"shanks and {thigh or 'one'} thigh")
    return f"{sensors} sensors ({where}), {method_label(method)}"


def condition_label(condition: str | None) -> str:
    return condition.strip() if condition and condition.strip() else "condition not recorded"


_LOCATED = re.compile(r"^([a-z]+_[a-z]+): (.+)$")
_SATURATES = re.compile(r"^channel (\S+) saturates at ±(\S+) (\S+) on ([\d.]+) % of the samples \((.+)\)$")
# a sensor's saturated instrument as gaitlab.importers.findings.clinician_findings words it
_SENSOR_SATURATES = re.compile(
    r"^(?P<where>[^:]+): the (?P<what>\w+) reached its limit \((?P<limit>[^)]+)\) on (?P<axes>\d+ ax[ie]s), "
    r"(?:under 0\.1 %|up to (?P<pct>[\d.]+) %) of the samples — (?P<effect>.+)$"
)


def summarise_warnings(warnings: Sequence[str]) -> list[str]:
    """The session's warnings for a report: a message repeated for several sensors said once with the sensors
    named (``no standing period; mounting angle assumed 0 (left shank, right shank)``), the saturated channels
    in one line with the largest share; other warnings as they are, in their order."""
    out: list[str] = []
    by_message: dict[str, list[str]] = {}
    saturated: dict[tuple[str, str, str], tuple[list[str], float]] = {}
    for w in warnings:
        located = _LOCATED.match(w)
        if located is None:
            out.append(w)
            continue
        where, message = located.group(1).replace("_", " "), located.group(2)
        sat = _SATURATES.match(message)
        if sat is not None:
            key = (sat.group(2), sat.group(3), sat.group(5))
            channels, share = saturated.get(key, ([], 0.0))
            saturated[key] = ([*channels, sat.group(1)], max(share, float(sat.group(4))))
            if len(channels) == 0:
                out.append(f"\0sat{len(saturated) - 1}")
            continue
        if message not in by_message:
            out.append(f"\0msg{message}")
        by_message.setdefault(message, []).append(where)
    sat_lines = [
        f"{len(ch)} channel(s) saturate at ±{limit} {unit} on up to {share:g} % of the samples ({why}): {', '.join(ch)}"
        for (limit, unit, why), (ch, share) in saturated.items()
    ]
    result = []
    for line in out:
        if line.startswith("\0sat"):
            result.append(sat_lines[int(line[4:])])
        elif line.startswith("\0msg"):
            message = line[4:]
            result.append(f"{message} ({', '.join(by_message[message])})")
        else:
            result.append(line)
    return _group_sensor_saturation(result)


def _group_sensor_saturation(lines: Sequence[str]) -> list[str]:
    """Several sensors' saturated instruments (the clinician's wording, one line per sensor) in one line naming
    the sensors with their axes and the largest share; a single sensor's line as it is."""
    groups: dict[tuple[str, str, str], list[tuple[str, str, float]]] = {}
    for line in lines:
        m = _SENSOR_SATURATES.match(line)
        if m is not None:
            key = (m["what"], m["limit"], m["effect"])
            groups.setdefault(key, []).append((m["where"], m["axes"], float(m["pct"] or 0.0)))
    out: list[str] = []
    said: set[tuple[str, str, str]] = set()
    for line in lines:
        m = _SENSOR_SATURATES.match(line)
        if m is None or len(groups[(m["what"], m["limit"], m["effect"])]) < 2:
            out.append(line)
            continue
        key = (m["what"], m["limit"], m["effect"])
        if key in said:
            continue
        said.add(key)
        sensors = groups[key]
        top = max(pct for _, _, pct in sensors)
        share = "under 0.1 %" if top < 0.05 else f"up to {top:.1f} %"
        named = ", ".join(f"{where} {axes}" for where, axes, _ in sensors)
        out.append(
            f"{len(sensors)} sensors: the {key[0]} reached its limit ({key[1]}) on {share} of the samples — "
            f"{key[2]} ({named})"
        )
    return out
