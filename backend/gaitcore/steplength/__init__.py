"""Step length for the three sensor configurations of the reference paper (Section III), heel-to-heel.

A *step* runs from one heel strike to the next contralateral heel strike and is named by the side that
strikes at its end (``docs/conventions.md``). Its length is what a clinical walkway reports: the distance
along the direction of progression from the trailing foot's heel print to the leading foot's heel print.

Configurations
--------------
* **4 sensors** (both shanks and thighs), :func:`geometry_step_lengths`: the leg geometry of eqs. (31)–(33)
  at the heel strike gives the ankle-to-ankle distance; :func:`heel_correction_m` adds the foot geometry.
  The paper's eq. (33) adds four sine terms because its angles are measured positive in opposite directions
  on the two legs; with our θ (positive = distal end forward on both legs) it is a difference::

      ankle_lead − ankle_trail = L_t,lead sin θ_t,lead + L_s,lead sin θ_s,lead
                                 − L_t,trail sin θ_t,trail − L_s,trail sin θ_s,trail

  (both hips at the same sagittal position; the hips' lateral separation does not enter the sagittal plane).
* **3 sensors** (both shanks, one thigh), :func:`three_sensor_step_lengths`: the missing thigh is predicted by
  :func:`predict_missing_thigh_rad` (eqs. 34–35: a 4th-order polynomial fitted to the measured thigh's swing,
  shifted to the other leg's swing; in stance the shank angle plus the measured leg's knee offset), then the
  4-sensor geometry is used.
* **2 sensors** (both shanks), :func:`integrated_step_lengths`: the de-biased specific force is rotated into
  the inertial frame, gravity is removed and the horizontal acceleration is integrated twice over each foot's
  movement (paper III-A), from one foot-flat phase to the next, where the ankle is still and the sensor
  rotates about it (the ankle → sensor vector is fitted per recording, :func:`fit_ankle_lever_m`). That
  gives each foot's *stride* (previous heel print to new heel print); steps are recovered by
  :func:`solve_alternating_steps`.

Foot model
----------
The heel print of a foot pitched by β (toes up > 0) relative to its ankle joint: a foot resting on its heel
(β ≥ 0: leading foot at heel strike) has its heel at ``ankle + R(β)·(−d_heel, −h_ankle)``; a foot resting on
the ball of the foot (β < 0: trailing foot whose heel has lifted, rotating about the MTP joints) left its
heel print one heel-to-MTP length behind the MTP joints, ``X_ankle + a cos β + h sin β − (a + d)``. The two
agree at β = 0 (foot flat: heel print ``d`` behind the ankle). The pitch is the shank tilt plus a nominal
ankle angle (dorsiflexion > 0), a config field of :class:`FootModel` for each foot.

Modules
-------
``table`` (:class:`StepLength`, the flags, :func:`step_windows`, :func:`flag_steps`), ``foot`` (the foot model),
``geometry`` (4 sensors), ``pelvis`` (the pelvis' rotation in the geometry), ``three_sensor`` (3 sensors; the fusion of two estimates), ``integration``
(2 sensors) and ``solve`` (steps from strides). Import from this package; the modules are its layout.
"""

from __future__ import annotations

from gaitcore.steplength.foot import (
    FootModel,
    ankle_height_above_floor_m,
    backward_heel_correction_m,
    heel_correction_m,
    heel_forward_of_ankle_m,
    trailing_pitch_from_height_rad,
    trailing_pitch_rad,
)
from gaitcore.steplength.geometry import (
    ankle_height_difference_m,
    ankle_to_ankle_m,
    geometry_step_lengths,
    hip_height_offsets_m,
)
from gaitcore.steplength.integration import (
    AnkleLeverFit,
    IntegrationConfig,
    IntegrationMethod,
    ankle_strides_m,
    fit_ankle_lever_m,
    foot_flat_intervals,
    inertial_acceleration_mps2,
    integrate_displacement_m,
    integrated_step_lengths,
)
from gaitcore.steplength.pelvis import (
    PelvisSensorCheck,
    PelvisSensorConfig,
    check_pelvis_sensor,
    hip_lead_m,
    pelvis_sensor_yaw_rate_radps,
    pelvis_yaw_rad,
    typical_stride_s,
)
from gaitcore.steplength.solve import (
    solve_alternating_steps,
)
from gaitcore.steplength.table import (
    INFORMATIONAL_FLAGS,
    SPLIT_FLAGS,
    STEP_FLAGS,
    FlagConfig,
    StepFlag,
    StepLength,
    flag_steps,
    step_windows,
)
from gaitcore.steplength.three_sensor import (
    ThighPredictionConfig,
    backward_like,
    fuse_step_lengths,
    predict_missing_thigh_rad,
    swing_intervals,
    three_sensor_step_lengths,
)

__all__ = [
    "INFORMATIONAL_FLAGS",
    "SPLIT_FLAGS",
    "STEP_FLAGS",
    "AnkleLeverFit",
    "FlagConfig",
    "FootModel",
    "IntegrationConfig",
    "IntegrationMethod",
    "PelvisSensorCheck",
    "PelvisSensorConfig",
    "StepFlag",
    "StepLength",
    "ThighPredictionConfig",
    "ankle_height_above_floor_m",
    "ankle_height_difference_m",
    "ankle_strides_m",
    "ankle_to_ankle_m",
    "backward_heel_correction_m",
    "backward_like",
    "check_pelvis_sensor",
    "fit_ankle_lever_m",
    "flag_steps",
    "foot_flat_intervals",
    "fuse_step_lengths",
    "geometry_step_lengths",
    "heel_correction_m",
    "heel_forward_of_ankle_m",
    "hip_height_offsets_m",
    "hip_lead_m",
    "inertial_acceleration_mps2",
    "integrate_displacement_m",
    "integrated_step_lengths",
    "pelvis_sensor_yaw_rate_radps",
    "pelvis_yaw_rad",
    "predict_missing_thigh_rad",
    "solve_alternating_steps",
    "step_windows",
    "swing_intervals",
    "three_sensor_step_lengths",
    "trailing_pitch_from_height_rad",
    "trailing_pitch_rad",
    "typical_stride_s",
]
