"""Frames, signs and units used throughout the core (see ``docs/conventions.md``).

Inertial sagittal frame: X forward (direction of progression), Y up, Z = X × Y to the subject's right.
Segment tilt θ: angle of the proximal→distal line from the downward vertical, positive when the distal end
is forward; the distal end sits at ``proximal + L·(sin θ, −cos θ)``. Sensor orientation φ = θ + ψ, ψ the
sensor's mounting angle (the only meaning of ψ). Accelerometers report specific force:
``acc_x = a_x' + G sin φ + b_ax``, ``acc_y = a_y' + G cos φ + b_ay``; the gyro reads ``gyr_z = φ̇ + b_gz``.

Yaw (rotation about the vertical Y): positive by the right-hand rule about +Y, counter-clockwise seen from
above (X toward the subject's left). The pelvis' rotation about the vertical from the walking direction is χ
(``pelvis_yaw_rad``), with that sign: χ > 0 puts the right hip ahead of the left by ``w sin χ``.
"""

import math
from typing import Final, Literal

G_MPS2: Final = 9.80665
"""Standard gravity, m/s²."""
MG_MPS2: Final = 1e-3 * G_MPS2
"""One milli-g, m/s² (sensor offsets are specified in mg)."""
RAD_PER_DEG: Final = math.pi / 180.0
"""Degrees to radians (``x_deg * RAD_PER_DEG``)."""

Side = Literal["left", "right"]
SIDES: Final[tuple[Side, Side]] = ("left", "right")

Location = Literal["left_shank", "right_shank", "left_thigh", "right_thigh"]
LEG_LOCATIONS: Final[tuple[Location, ...]] = ("left_shank", "right_shank", "left_thigh", "right_thigh")

PELVIS_LOCATIONS: Final[tuple[str, ...]] = ("pelvis", "sacrum", "lumbar")
"""Locations of a sensor worn on the pelvis (the importers' names: Physilog's ``SA`` is ``sacrum``, APDM's and
pd-fog-apdm's ``Lumbar`` is ``lumbar``); the analysis takes the first present, in this order, for the pelvis'
rotation about the vertical (:func:`gaitcore.steplength.pelvis_sensor_yaw_rate_radps`)."""


def location(side: Side, segment: Literal["shank", "thigh"]) -> Location:
    """Return the location name of ``segment`` on ``side`` (e.g. ``("left", "shank") → "left_shank"``).

    Parameters
    ----------
    side : {"left", "right"}
    segment : {"shank", "thigh"}

    Returns
    -------
    Location
    """
    return f"{side}_{segment}"  # type: ignore[return-value]


def other_side(side: Side) -> Side:
    """Return the contralateral side.

    Parameters
    ----------
    side : {"left", "right"}

    Returns
    -------
    {"left", "right"}
    """
    return "right" if side == "left" else "left"
