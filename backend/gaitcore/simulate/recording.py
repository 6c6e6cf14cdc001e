"""Result containers of the simulator: the sensor streams and the ground truth of one session."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from gaitcore.simulate.config import GaitScenario
from gaitcore.types import BoolArray, FloatArray, Segment, SegmentSignals


@dataclass(frozen=True)
class SimulatedSensor:
    """One simulated IMU on a leg segment (raw sensor-frame signals plus their truth).

    Parameters
    ----------
    location : str
        ``"left_shank"``, ``"right_shank"``, ``"left_thigh"`` or ``"right_thigh"``.
    acc_mps2 : (n, 3) float64
        Sensor-frame specific force with bias, noise, impacts and clipping, m/s².
    gyr_radps : (n, 3) float64
        Sensor-frame angular rate with bias and noise (and clipping), rad/s.
    sensor_to_sagittal : (3, 3) float64
        Truth rotation ``v_sagittal_sensor_frame = R @ v_sensor``; the sagittal sensor frame has x, y in the
        sagittal plane rotated by φ = θ + ψ from the inertial X, Y and z lateral to the subject's right.
    mounting_angle_rad : float
        Truth in-plane mounting angle ψ.
    acc_bias_mps2, gyr_bias_radps : (n, 3) float64
        Truth biases (constant offset + slow drift) in the sensor frame.
    clipped : (n,) bool
        Samples where any accelerometer or gyro axis saturated.
    distance_from_joint_m : float
        Position along the segment from its proximal joint (knee for the shank, hip for the thigh), m.
    time_s : (n,) float64
        Sample times (the recording's), s.
    sample_rate_hz : float
        Sample rate, Hz.
    impact_acc_mps2 : (n, 3) float64
        The heel-strike and trip transients included in ``acc_mps2`` (sensor frame), m/s².
    lateral_offset_m : float
        Distance of the sensor from the leg's sagittal plane (outward), m.
    anterior_offset_m : float
        Distance of the sensor in front of its segment line, in the sagittal plane, m.
    """

    location: str
    acc_mps2: FloatArray
    gyr_radps: FloatArray
    sensor_to_sagittal: FloatArray
    mounting_angle_rad: float
    acc_bias_mps2: FloatArray
    gyr_bias_radps: FloatArray
    clipped: BoolArray
    distance_from_joint_m: float
    time_s: FloatArray
    sample_rate_hz: float
    impact_acc_mps2: FloatArray
    lateral_offset_m: float
    anterior_offset_m: float = 0.0

    @property
    def segment(self) -> Segment:
        """``"shank"`` or ``"thigh"``."""
        return "shank" if self.location.endswith("shank") else "thigh"

    @property
    def side(self) -> str:
        """``"left"`` or ``"right"``."""
        return self.location.split("_", 1)[0]

    def sagittal(self, standing: BoolArray | None = None) -> SegmentSignals:
        """The raw signals rotated into the sagittal sensor frame with the *true* ``sensor_to_sagittal``.

        Biases, noise and impacts stay in (rotated with the signals); ``standing`` is passed through.
        """
        R = self.sensor_to_sagittal
        acc: FloatArray = np.ascontiguousarray(self.acc_mps2 @ R.T)
        gyr: FloatArray = np.ascontiguousarray(self.gyr_radps @ R.T)
        return SegmentSignals(
            time_s=self.time_s,
            acc_mps2=acc,
            gyr_radps=gyr,
            sample_rate_hz=self.sample_rate_hz,
            segment=self.segment,
            standing=standing,
        )


@dataclass(frozen=True)
class StepTruth:
    """Truth per step (one row per step, arrays of equal length, in time order).

    Parameters
    ----------
    side : (k,) str
        The foot that strikes at the end of the step (``"left"``/``"right"``).
    heel_strike_s : (k,) float64
        Exact time of the initial contact (for backward walking: the toe contact), s.
    length_m : (k,) float64
        Heel-to-heel distance along the direction of progression at that instant, m (≈ 0 for the closing
        step that brings the feet together).
    ankle_length_m : (k,) float64
        Ankle-to-ankle distance along the direction of progression at the same instant, m.
    duration_s : (k,) float64
        Time since the previous contralateral heel strike, s (NaN for the first step of the walk).
    turning, stumble, backward : (k,) bool
        Step taken during a turn / part of a trip (the tripped step and the recovery step) / walking backward.
    transition : (k,) bool
        Gait initiation (first) or termination (closing) step.
    heel_x_m : (k,) float64
        Striking heel's position along the unrolled path (cumulative footholds), m.
    """

    side: NDArray[np.str_]
    heel_strike_s: FloatArray
    length_m: FloatArray
    ankle_length_m: FloatArray
    duration_s: FloatArray
    turning: BoolArray
    stumble: BoolArray
    backward: BoolArray
    transition: BoolArray
    heel_x_m: FloatArray

    def __len__(self) -> int:
        """Number of steps."""
        return int(self.heel_strike_s.shape[0])


@dataclass(frozen=True)
class SimulatedRecording:
    """A simulated four-sensor session with its ground truth.

    Parameters
    ----------
    scenario : GaitScenario
        The configuration simulated.
    seed : int
        The seed used.
    sample_rate_hz : float
        Output sample rate, Hz.
    time_s : (n,) float64
        Sample times ``i / sample_rate_hz``, s.
    sensors : mapping location → SimulatedSensor
        The four leg sensors.
    tilt_rad : mapping location → (n,) float64
        Truth segment tilt θ (conventions: from the downward vertical, distal end forward > 0).
    heel_strikes_s, toe_offs_s : mapping side → (k,) float64
        Exact initial-contact and lift-off times per side, s.
    steps : StepTruth
        Per-step truth.
    standing, turning, freezing : (n,) bool
        Quiet standing (exactly static), heading changing, freezing-of-gait episodes.
    segment_lengths_m : mapping location → float
        Shank (knee→ankle) and thigh (hip→knee) lengths, m.
    heel_offset_m : (float, float)
        Heel position relative to the ankle with the foot flat (x forward, y up), m.
    toe_offset_m : (float, float)
        Ball-of-foot position relative to the ankle with the foot flat, m.
    heading_rad : (n,) float64
        Facing direction (rotation about the vertical, positive = left), rad.
    foot_contact : mapping side → (n,) bool
        Foot on the ground (initial contact to lift-off).
    joints_world_m : mapping name → (n, 3) float64
        World positions (X forward at the start, Y up, Z right at the start) of ``"{side}_hip"``,
        ``"{side}_knee"``, ``"{side}_ankle"``, ``"{side}_heel"``, ``"{side}_toe"``, m.
    standing_lean_rad : (float, float)
        Whole-leg tilt of the standing posture at the start and at the end, rad.
    trips_s : (k,) float64
        Times of the trip perturbations, s.
    """

    scenario: GaitScenario
    seed: int
    sample_rate_hz: float
    time_s: FloatArray
    sensors: Mapping[str, SimulatedSensor]
    tilt_rad: Mapping[str, FloatArray]
    heel_strikes_s: Mapping[str, FloatArray]
    toe_offs_s: Mapping[str, FloatArray]
    steps: StepTruth
    standing: BoolArray
    turning: BoolArray
    freezing: BoolArray
    segment_lengths_m: Mapping[str, float]
    heel_offset_m: tuple[float, float]
    toe_offset_m: tuple[float, float]
    heading_rad: FloatArray
    foot_contact: Mapping[str, BoolArray]
    joints_world_m: Mapping[str, FloatArray]
    standing_lean_rad: tuple[float, float]
    trips_s: FloatArray

    @property
    def n_samples(self) -> int:
        """Number of samples ``n``."""
        return int(self.time_s.shape[0])

    @property
    def duration_s(self) -> float:
        """Time of the last sample, s."""
        return float(self.time_s[-1])
