"""Planar-with-turns two-leg walking simulator with known ground truth for every output.

``simulate(scenario, seed)`` builds the session's kinematics on a ≥ 1 kHz grid — footholds fixed in stance
(contact rocker → foot flat → off rocker), C2 swing curves, a hip whose height never exceeds what the legs
reach, two-link inverse kinematics for the knee (flexing forward), a heading for turns — and samples four
leg IMUs (shank and thigh of each leg, arbitrarily rotated on the limb) with BMI160-like offsets, drift, noise,
heel-strike impacts and saturation. The truth covers tilts, events, step lengths, masks and joint positions.
Conventions: ``docs/conventions.md``.
"""

from gaitcore.simulate.config import (
    GAIT_KINDS,
    KIND_PRESETS,
    MAX_SAMPLE_RATE_HZ,
    MIN_SAMPLE_RATE_HZ,
    GaitKind,
    GaitPreset,
    GaitScenario,
    SensorErrorConfig,
)
from gaitcore.simulate.core import simulate
from gaitcore.simulate.recording import SimulatedRecording, SimulatedSensor, StepTruth
from gaitcore.simulate.suites import small_suite, standard_suite

__all__ = [
    "GAIT_KINDS",
    "KIND_PRESETS",
    "MAX_SAMPLE_RATE_HZ",
    "MIN_SAMPLE_RATE_HZ",
    "GaitKind",
    "GaitPreset",
    "GaitScenario",
    "SensorErrorConfig",
    "SimulatedRecording",
    "SimulatedSensor",
    "StepTruth",
    "simulate",
    "small_suite",
    "standard_suite",
]
