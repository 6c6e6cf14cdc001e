"""Tilt/bias estimators behind one interface (:class:`TiltEstimator`), selected by name.

``get_estimator("paper")`` — the paper's switched-gain LMI observer; ``"gyro"`` and ``"complementary"`` —
simple baselines; ``"best"`` — GaitLab's shipped estimator (its own module registers it). Benches iterate
:func:`available_methods` to run every method side by side on the same signals.
"""

from gaitcore.estimators.base import (
    ESTIMATORS,
    StandingCalibration,
    TiltEstimator,
    available_methods,
    get_estimator,
    mounting_angle_from_standing,
    register_estimator,
    standing_calibration,
)

__all__ = [
    "ESTIMATORS",
    "StandingCalibration",
    "TiltEstimator",
    "available_methods",
    "get_estimator",
    "mounting_angle_from_standing",
    "register_estimator",
    "standing_calibration",
]
