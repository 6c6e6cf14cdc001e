"""Reference case: TRIPOD's treadmill walk (Physilog IMUs on both shanks, OptoGait walkway), for ``bench/real.py``.

Data: ``../shared/data/tripod-treadmill`` (its README in ``../shared/data/README.md``): subject FZ at preferred
speed, ``Sub_FZ/PWS/IMU/{LS,RS}.csv.gz`` (left/right shank, Physilog export, imported by the app's own
importer) and ``Sub_FZ/PWS/OptoGait/optogait.csv`` (one row per foot contact: side, ``Split`` = contact time
on the walkway's clock, ``Step`` and ``Stride`` in cm, relative to the belt).

How the walkway table becomes the reference (stated rules, no tuning to the IMU):
- rows 1–2 are contacts whose ``Step``/``Stride`` are distances from the trigger, not steps (the README): their
  heel strikes are kept, their lengths are NaN; the protocol starts with the right foot (row 1 is ``R``);
- the walk is the run of contacts from row 1 while the walkway measured a real step: sides alternating, a step
  time ``TStep`` of 0.3–1.5 s and a contact time ``TContact`` of 0.3–1.5 s (from row 3 on). The rows after it
  (the subject leaving the belt: two contacts at one instant, missing step times, 4.5 s contacts) are not
  steps and are left out;
- the IMUs and the walkway share no clock, and the two shank sensors share none either: ``clock="per_side"``.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from gaitlab.importers import load_recording
from real_cases import ReferenceCase, SideReference

FOLDER = "tripod-treadmill"
TRIAL = ("Sub_FZ", "PWS")
STEP_TIME_RANGE_S = (0.3, 1.5)
CONTACT_TIME_RANGE_S = (0.3, 1.5)


def _float(text: str) -> float:
    text = text.strip()
    return float(text.replace(",", ".")) if text else math.nan


def height_m(meta_csv: Path, subject: str) -> float:
    """The subject's height from ``MetaInfo.csv`` (``;``-separated, decimal commas, cm)."""
    with meta_csv.open(newline="") as f:
        for row in csv.DictReader(f, delimiter=";"):
            if row["Subject Alias"].strip() == subject:
                return _float(row["Height (cm)"]) / 100.0
    raise ValueError(f"{meta_csv}: no subject {subject!r}")


def walkway_contacts(optogait_csv: Path) -> list[dict[str, float | str]]:
    """The walk's contacts (side, time_s, step_m, stride_m) by the rules of the module docstring."""
    with optogait_csv.open(newline="") as f:
        rows = list(csv.DictReader(f))
    contacts: list[dict[str, float | str]] = []
    for row in rows:
        side = row["L/R"].strip()
        if side not in ("L", "R") or not row["#"].strip().isdigit():
            continue  # the trigger START / STOP rows
        number = int(row["#"])
        t = _float(row["Split"])
        step_s, contact_s = _float(row["TStep"]), _float(row["TContact"])
        if number >= 3:
            alternates = bool(contacts) and contacts[-1]["side"] != side
            plausible = (
                STEP_TIME_RANGE_S[0] <= step_s <= STEP_TIME_RANGE_S[1]
                and CONTACT_TIME_RANGE_S[0] <= contact_s <= CONTACT_TIME_RANGE_S[1]
            )
            if not (alternates and plausible):
                break
        lengths_known = number >= 3
        contacts.append(
            {
                "side": side,
                "time_s": t,
                "step_m": _float(row["Step"]) / 100.0 if lengths_known else math.nan,
                "stride_m": _float(row["Stride"]) / 100.0 if lengths_known else math.nan,
            }
        )
    return contacts


def _side(contacts: list[dict[str, float | str]], code: str) -> SideReference:
    mine = [c for c in contacts if c["side"] == code]
    return SideReference(
        heel_strikes_s=np.array([c["time_s"] for c in mine], dtype=np.float64),
        stride_lengths_m=np.array([c["stride_m"] for c in mine], dtype=np.float64),
        step_lengths_m=np.array([c["step_m"] for c in mine], dtype=np.float64),
    )


def cases(data_dir: Path) -> list[ReferenceCase]:
    """The treadmill case, or ``[]`` when ``data_dir/tripod-treadmill`` is absent."""
    root = data_dir / FOLDER
    trial = root.joinpath(*TRIAL)
    imu = trial / "IMU"
    shanks = [imu / "LS.csv.gz", imu / "RS.csv.gz"]
    opto = trial / "OptoGait" / "optogait.csv"
    if not all(p.is_file() for p in [*shanks, opto, root / "MetaInfo.csv"]):
        return []
    contacts = walkway_contacts(opto)
    subject = TRIAL[0].removeprefix("Sub_")
    return [
        ReferenceCase(
            name=f"tripod_{subject}_{TRIAL[1]}",
            recording=load_recording(shanks),
            height_m=height_m(root / "MetaInfo.csv", subject),
            configurations=("2",),
            left=_side(contacts, "L"),
            right=_side(contacts, "R"),
            clock="per_side",
            source="TRIPOD (Trautmann et al. 2021) subject FZ, treadmill at preferred speed; Physilog shanks LS/RS, "
            "OptoGait walkway",
        )
    ]
