"""Segment lengths and foot geometry for the leg-geometry step length (paper eqs. 31–35).

Lengths are either measured on the patient (preferred: thigh = greater trochanter → lateral femoral
epicondyle, shank = lateral femoral epicondyle → lateral malleolus, heel-behind-ankle and ankle height with
the foot flat on the floor) or predicted from body height ``H`` by the standard anthropometric ratios of

    D. A. Winter, *Biomechanics and Motor Control of Human Movement*, 4th ed., Wiley 2009, Fig. 4.1
    (segment lengths as fractions of body height, after Drillis & Contini 1966):
    thigh 0.245 H, shank (leg) 0.246 H, foot length 0.152 H, ankle (malleolus) height 0.039 H.

Winter does not give the horizontal position of the ankle joint along the foot. GaitLab assumes that the
ankle joint centre sits 0.20 foot lengths in front of the back of the heel (heel-behind-ankle ≈ 0.030 H) and
that the metatarsophalangeal (MTP) joints, on which the trailing foot pivots when its heel lifts, sit 0.73
foot lengths from the heel (ankle-to-MTP ≈ 0.53 foot lengths ≈ 0.081 H); both are typical adult values, not
Winter's. Measure them when a few centimetres of step length matter.

The distance between the two hip joint centres (the pelvis' rotation about the vertical puts one hip
``w sin χ`` ahead of the other) follows Bell, Pedersen & Brand (1990, J. Biomech. 23:617–621): each hip joint
centre lies 36 % of the inter-ASIS distance lateral of the pelvis' midline, so ``w = 0.72 × inter-ASIS``; the
inter-ASIS distance itself is taken as 0.14 H (a typical adult value, GaitLab's assumption, not Winter's):
``w ≈ 0.10 H``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Final

from gaitcore.conventions import Side
from gaitcore.errors import ConfigurationError

THIGH_RATIO: Final = 0.245
"""Thigh length / body height (Winter 2009, Fig. 4.1)."""
SHANK_RATIO: Final = 0.246
"""Shank (leg) length / body height (Winter 2009, Fig. 4.1)."""
FOOT_LENGTH_RATIO: Final = 0.152
"""Foot length / body height (Winter 2009, Fig. 4.1)."""
ANKLE_HEIGHT_RATIO: Final = 0.039
"""Ankle (malleolus) height above the floor / body height (Winter 2009, Fig. 4.1)."""
HEEL_BEHIND_ANKLE_FOOT_FRACTION: Final = 0.20
"""Heel-to-ankle horizontal distance / foot length (GaitLab assumption, not Winter)."""
ANKLE_TO_MTP_FOOT_FRACTION: Final = 0.53
"""Ankle-to-MTP horizontal distance / foot length (GaitLab assumption, not Winter)."""
HIP_JOINT_ASIS_FRACTION: Final = 0.72
"""Hip joint centres' distance / inter-ASIS distance (Bell, Pedersen & Brand 1990: each 36 % lateral)."""
ASIS_WIDTH_RATIO: Final = 0.14
"""Inter-ASIS distance / body height (GaitLab assumption: a typical adult value, not Winter's)."""

HEIGHT_RANGE_M: Final = (1.0, 2.3)
"""Body heights accepted by :func:`segment_lengths_from_height`, m."""
SEGMENT_RANGE_M: Final = (0.2, 0.7)
"""Plausible shank and thigh lengths, m."""
HEEL_BEHIND_ANKLE_RANGE_M: Final = (0.0, 0.15)
HIP_JOINT_DISTANCE_RANGE_M: Final = (0.08, 0.35)
ANKLE_HEIGHT_RANGE_M: Final = (0.02, 0.15)
ANKLE_TO_MTP_RANGE_M: Final = (0.03, 0.25)


def _check(name: str, value: float, bounds: tuple[float, float]) -> None:
    lo, hi = bounds
    if not (math.isfinite(value) and lo <= value <= hi):
        raise ConfigurationError(f"{name}: {value!r} m is outside the plausible range [{lo}, {hi}] m")


@dataclass(frozen=True)
class SegmentLengths:
    """Leg segment lengths and foot geometry of one patient (all in metres).

    Parameters
    ----------
    left_shank_m, right_shank_m : float
        Knee → ankle joint centre distance.
    left_thigh_m, right_thigh_m : float
        Hip → knee joint centre distance.
    heel_behind_ankle_m : float
        Horizontal distance from the back of the heel to the ankle joint centre with the foot flat.
    ankle_height_m : float
        Height of the ankle joint centre above the floor with the foot flat.
    ankle_to_mtp_m : float
        Horizontal distance from the ankle joint centre forward to the MTP joints (the pivot of a foot whose
        heel has lifted) with the foot flat.
    source : str
        ``"measured"``, ``"height"`` (Winter's ratios) or free text; carried into reports.
    hip_joint_distance_m : float, optional
        Distance between the two hip joint centres (0.72 × the inter-ASIS distance when that is measured);
        None: from the height the leg lengths imply (:attr:`hip_width_m`).

    Raises
    ------
    ConfigurationError
        A value is not finite or outside its plausible range.
    """

    left_shank_m: float
    right_shank_m: float
    left_thigh_m: float
    right_thigh_m: float
    heel_behind_ankle_m: float
    ankle_height_m: float
    ankle_to_mtp_m: float
    source: str = "measured"
    hip_joint_distance_m: float | None = None

    def __post_init__(self) -> None:
        """Validate the fields."""
        for name in ("left_shank_m", "right_shank_m", "left_thigh_m", "right_thigh_m"):
            _check(name, float(getattr(self, name)), SEGMENT_RANGE_M)
        _check("heel_behind_ankle_m", float(self.heel_behind_ankle_m), HEEL_BEHIND_ANKLE_RANGE_M)
        _check("ankle_height_m", float(self.ankle_height_m), ANKLE_HEIGHT_RANGE_M)
        _check("ankle_to_mtp_m", float(self.ankle_to_mtp_m), ANKLE_TO_MTP_RANGE_M)
        if self.hip_joint_distance_m is not None:
            _check("hip_joint_distance_m", float(self.hip_joint_distance_m), HIP_JOINT_DISTANCE_RANGE_M)

    def shank_m(self, side: Side) -> float:
        """Shank length of ``side``, m."""
        return self.left_shank_m if side == "left" else self.right_shank_m

    def thigh_m(self, side: Side) -> float:
        """Thigh length of ``side``, m."""
        return self.left_thigh_m if side == "left" else self.right_thigh_m

    @property
    def hip_width_m(self) -> float:
        """Distance between the hip joint centres, m.

        As given, else ``0.72 × 0.14 H`` (Bell et al. 1990 and GaitLab's inter-ASIS assumption, module
        docstring) with ``H`` the height whose Winter ratios give the mean leg length (thigh + shank).
        """
        if self.hip_joint_distance_m is not None:
            return float(self.hip_joint_distance_m)
        leg = 0.5 * (self.left_thigh_m + self.right_thigh_m + self.left_shank_m + self.right_shank_m)
        return HIP_JOINT_ASIS_FRACTION * ASIS_WIDTH_RATIO * leg / (THIGH_RATIO + SHANK_RATIO)

    @property
    def foot_heel_to_mtp_m(self) -> float:
        """Heel → MTP horizontal distance with the foot flat, m."""
        return self.heel_behind_ankle_m + self.ankle_to_mtp_m


def segment_lengths_from_height(
    height_m: float,
    *,
    heel_behind_ankle_m: float | None = None,
    ankle_height_m: float | None = None,
    ankle_to_mtp_m: float | None = None,
) -> SegmentLengths:
    """Predict segment lengths and foot geometry from body height (Winter's anthropometric ratios).

    Thigh = 0.245 H, shank = 0.246 H, ankle height = 0.039 H (Winter, *Biomechanics and Motor Control of
    Human Movement*, 4th ed., 2009, Fig. 4.1); foot length 0.152 H, of which 0.20 lies behind the ankle and
    0.53 between the ankle and the MTP joints (GaitLab assumptions, see the module docstring). Both sides get
    the same lengths.

    Parameters
    ----------
    height_m : float
        Standing body height, m (1.0–2.3).
    heel_behind_ankle_m, ankle_height_m, ankle_to_mtp_m : float, optional
        Measured foot geometry overriding the ratio-based values.

    Returns
    -------
    SegmentLengths
        With ``source="height"``.

    Raises
    ------
    ConfigurationError
        Height (or an override) outside its plausible range.
    """
    if not (math.isfinite(height_m) and HEIGHT_RANGE_M[0] <= height_m <= HEIGHT_RANGE_M[1]):
        raise ConfigurationError(
            f"height_m: {height_m!r} m is outside the plausible range [{HEIGHT_RANGE_M[0]}, {HEIGHT_RANGE_M[1]}] m"
        )
    foot_m = FOOT_LENGTH_RATIO * height_m
    shank = SHANK_RATIO * height_m
    thigh = THIGH_RATIO * height_m
    return SegmentLengths(
        left_shank_m=shank,
        right_shank_m=shank,
        left_thigh_m=thigh,
        right_thigh_m=thigh,
        heel_behind_ankle_m=(
            HEEL_BEHIND_ANKLE_FOOT_FRACTION * foot_m if heel_behind_ankle_m is None else heel_behind_ankle_m
        ),
        ankle_height_m=ANKLE_HEIGHT_RATIO * height_m if ankle_height_m is None else ankle_height_m,
        ankle_to_mtp_m=ANKLE_TO_MTP_FOOT_FRACTION * foot_m if ankle_to_mtp_m is None else ankle_to_mtp_m,
        source="height",
    )
