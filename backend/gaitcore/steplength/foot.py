"""The foot model shared by every configuration.

:class:`FootModel` and the heel geometry (heel print relative to the ankle, heel correction of a step).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from gaitcore.anthropometry import SegmentLengths
from gaitcore.errors import ConfigurationError
from gaitcore.types import FloatArray


@dataclass(frozen=True)
class FootModel:
    """Foot pitch at a heel strike, for the heel correction (ankle-to-ankle → heel-to-heel).

    The pitch β of a foot (toes up > 0) is its shank tilt θ_s plus the ankle angle (dorsiflexion > 0; 0 when
    the foot is perpendicular to the shank). Shank/thigh sensors do not measure the ankle, so:

    Parameters
    ----------
    lead_ankle_angle_rad : float
        Nominal ankle angle of the *leading* foot at its heel strike. The ankle is close to neutral at
        initial contact (Winter 2009; Perry & Burnfield 2010: about 0°, slightly dorsiflexed in a heel-first
        landing), so the foot lands pitched toes-up by about its shank tilt. Default 0.1 rad (≈ 6°).
    trail_ankle_angle_rad : float
        Nominal ankle angle of the *trailing* foot at the contralateral heel strike (≈ 50 % of its gait
        cycle, terminal stance / pre-swing): the heel has lifted and the foot rolls about the MTP joints with
        the ankle near its peak dorsiflexion (≈ 10–20° relative to a foot perpendicular to the shank).
        Default 0.25 rad (≈ 14°). Used when ``trail_pitch="nominal"`` (or as the fallback).
    trail_pitch : {"height", "nominal"}
        ``"height"`` (default, needs both thighs): both feet are on the (level) floor at a heel strike, so the
        leg geometry's vertical ankle-to-ankle difference (paper eq. 32) fixes how far the trailing heel has
        lifted; the trailing pitch is solved from it (:func:`trailing_pitch_from_height_rad`).
        ``"nominal"``: ``θ_s,trail + trail_ankle_angle_rad``.
    trail_height_std_m, trail_pitch_std_rad : float
        ``trail_pitch="height"``: how far the ankle height implied by the leg geometry is trusted (the foot
        dimensions entered for the patient, good to a cm or two, and the tilts' ankle-height difference) and
        how far the nominal pitch ``θ_s,trail + trail_ankle_angle_rad`` is (ankle angles at terminal stance
        vary from person to person and with speed). The pitch is the most probable under both
        (:func:`trailing_pitch_rad`). When the heel has lifted far, the ankle height barely changes with the
        pitch (the foot nears upright over its ball) and the exact inversion turns a 2 cm error in the
        entered ankle-to-MTP length into a pitch 15° off and steps 3 cm long (simulated fast walking); the
        nominal pitch then weighs in. ``trail_height_std_m = 0``: the exact inversion.
    reference : {"print", "heel"}
        ``"print"`` (default): the heel *print* (where the heel stood on the floor, as a walkway sees it; a
        foot on its ball left its heel print one heel-to-MTP length behind the MTP joints).
        ``"heel"``: the heel's instantaneous position (``ankle + R(β)·(−d, −h)``) even when lifted.
    toe_contact_ankle_angle_rad : float
        Walking backward (:func:`backward_heel_correction_m`): nominal ankle angle of the *striking* foot at
        its initial contact, which lands toes first behind the body. Backward walking's joint angles are
        close to forward walking's played backward (Lee et al. 2013, Gait & Posture 38:674), so this is the
        forward toe-off's plantarflexion, ≈ 15–20° (an assumption from that analogy; no measured
        backward-walking value is used). Default −0.26 rad. With ``trail_pitch="height"`` only the prior of
        the height inversion.
    toe_contact_pitch_std_rad : float
        Walking backward, ``trail_pitch="height"``: how far that nominal pitch is trusted (σ_β of
        :func:`trailing_pitch_rad` for the striking foot). Wider than ``trail_pitch_std_rad`` because the
        nominal angle is an analogy, not a measured value: the ankle height then fixes the pitch except where
        the foot nears upright over its ball. Default 30° (an assumption; its effect: ``docs/observer.md``).
    ahead_ankle_angle_rad : float
        Walking backward: nominal ankle angle of the other foot, ahead of the body, at the striking foot's
        contact. Time-reversed, that instant is the forward gait's opposite toe-off, the end of loading
        response, where the foot is flat with the ankle ≈ 5–10° plantarflexed (Perry & Burnfield 2010); the
        foot is on the floor, so its pitch ``θ_s + angle`` is taken no lower than 0 (flat). Default −0.1 rad.
    """

    lead_ankle_angle_rad: float = 0.1
    trail_ankle_angle_rad: float = 0.25
    trail_pitch: Literal["height", "nominal"] = "height"
    trail_height_std_m: float = 0.01
    trail_pitch_std_rad: float = math.radians(15.0)
    reference: Literal["print", "heel"] = "print"
    toe_contact_ankle_angle_rad: float = -0.26
    toe_contact_pitch_std_rad: float = math.radians(30.0)
    ahead_ankle_angle_rad: float = -0.1

    def __post_init__(self) -> None:
        """Validate the fields."""
        for name in (
            "lead_ankle_angle_rad",
            "trail_ankle_angle_rad",
            "toe_contact_ankle_angle_rad",
            "ahead_ankle_angle_rad",
        ):
            value = float(getattr(self, name))
            if not (math.isfinite(value) and abs(value) <= math.radians(45.0)):
                raise ConfigurationError(f"FootModel.{name}: expected |angle| <= 45°, got {value!r} rad")
        if not (math.isfinite(self.trail_height_std_m) and self.trail_height_std_m >= 0.0):
            raise ConfigurationError(
                f"FootModel.trail_height_std_m: expected a finite value >= 0, got {self.trail_height_std_m!r}"
            )
        for name in ("trail_pitch_std_rad", "toe_contact_pitch_std_rad"):
            std = float(getattr(self, name))
            if not (math.isfinite(std) and std > 0.0):
                raise ConfigurationError(f"FootModel.{name}: expected a finite value > 0, got {std!r}")
        if self.reference not in ("print", "heel"):
            raise ConfigurationError(
                f"FootModel.reference: expected 'print' or 'heel', got {self.reference!r}"
            )
        if self.trail_pitch not in ("height", "nominal"):
            raise ConfigurationError(
                f"FootModel.trail_pitch: expected 'height' or 'nominal', got {self.trail_pitch!r}"
            )


def ankle_height_above_floor_m(foot_pitch_rad: ArrayLike, lengths: SegmentLengths) -> FloatArray:
    """Height of the ankle joint above the floor for a foot on the floor pitched β.

    β ≥ 0 (on the heel): ``d sin β + h cos β``; β < 0 (on the ball): ``−a sin β + h cos β``.

    Parameters
    ----------
    foot_pitch_rad : array_like of float
        β, rad (positive: toes up).
    lengths : SegmentLengths
        The foot geometry: d (heel behind ankle), h (ankle height), a (ankle to MTP), m.

    Returns
    -------
    float64 array of ``foot_pitch_rad``'s shape
        The height, m.
    """
    beta = np.asarray(foot_pitch_rad, dtype=np.float64)
    d, h, a = lengths.heel_behind_ankle_m, lengths.ankle_height_m, lengths.ankle_to_mtp_m
    out = np.where(beta >= 0.0, d * np.sin(beta), -a * np.sin(beta)) + h * np.cos(beta)
    return np.asarray(out, dtype=np.float64)


def trailing_pitch_from_height_rad(ankle_height_m: ArrayLike, lengths: SegmentLengths) -> FloatArray:
    """Pitch of a foot on its ball whose ankle is ``ankle_height_m`` above the floor (heel lifted), rad.

    Inverts ``y = −a sin β + h cos β = R cos(β + γ)`` with ``R = √(a² + h²)``, ``γ = atan2(a, h)``:
    ``β = arccos(y / R) − γ``, clipped to ``[−γ, 0]`` (an ankle lower than with the foot flat gives 0).

    Parameters
    ----------
    ankle_height_m : array_like
        Ankle height above the floor, m.
    lengths : SegmentLengths

    Returns
    -------
    float64 array, rad (≤ 0)
    """
    y = np.asarray(ankle_height_m, dtype=np.float64)
    a, h = lengths.ankle_to_mtp_m, lengths.ankle_height_m
    R, gamma = math.hypot(a, h), math.atan2(a, h)
    beta = np.arccos(np.clip(y / R, -1.0, 1.0)) - gamma
    return np.asarray(np.clip(beta, -gamma, 0.0), dtype=np.float64)


TRAILING_PITCH_GRID = 33
"""Coarse candidate pitches of :func:`trailing_pitch_rad` over ``[−γ, 0]`` (about 2° apart), refined by
Newton steps."""
TRAILING_PITCH_REFINE = 6
"""Newton steps after the coarse grid (each with a halving line search)."""


def trailing_pitch_rad(
    ankle_height_m: ArrayLike,
    nominal_pitch_rad: ArrayLike,
    lengths: SegmentLengths,
    height_std_m: float,
    pitch_std_rad: float,
) -> FloatArray:
    """Pitch of a foot on its ball from its ankle height and a nominal pitch, each with its uncertainty, rad.

    The β in ``[−γ, 0]`` (:func:`trailing_pitch_from_height_rad`) minimising
    ``((y(β) − y) / σ_y)² + ((β − β_nom) / σ_β)²`` with ``y(β) = −a sin β + h cos β = R cos(β + γ)``
    (:func:`ankle_height_above_floor_m`): the exact inversion where the height pins the pitch down, drawn
    towards the nominal pitch where it does not (near ``−γ``, ``dy/dβ → 0``). The best of a coarse grid,
    then Newton steps. ``σ_y = 0``: the exact inversion.

    Parameters
    ----------
    ankle_height_m, nominal_pitch_rad : array_like
        Ankle height above the floor (m) and the nominal pitch (rad), broadcast together.
    lengths : SegmentLengths
    height_std_m : float
        σ_y, m (≥ 0).
    pitch_std_rad : float
        σ_β, rad (> 0).

    Returns
    -------
    float64 array (broadcast shape), rad (≤ 0)
    """
    y, nominal = np.broadcast_arrays(
        np.asarray(ankle_height_m, dtype=np.float64), np.asarray(nominal_pitch_rad, dtype=np.float64)
    )
    if height_std_m <= 0.0:
        return trailing_pitch_from_height_rad(y, lengths)
    a, h = lengths.ankle_to_mtp_m, lengths.ankle_height_m
    R, gamma = math.hypot(a, h), math.atan2(a, h)
    wy, wb = 1.0 / height_std_m**2, 1.0 / pitch_std_rad**2

    def objective(b: FloatArray, y_: FloatArray, nominal_: FloatArray) -> FloatArray:
        return np.asarray(wy * (R * np.cos(b + gamma) - y_) ** 2 + wb * (b - nominal_) ** 2)

    grid = np.linspace(-gamma, 0.0, TRAILING_PITCH_GRID)
    beta = grid[np.argmin(objective(grid, y[..., None], nominal[..., None]), axis=-1)]
    cost = objective(beta, y, nominal)
    for _ in range(TRAILING_PITCH_REFINE):  # Newton (Gauss–Newton where not convex), steps that lower it kept
        height = R * np.cos(beta + gamma)
        dy = -R * np.sin(beta + gamma)  # dy/dβ; d²y/dβ² = −height
        grad = wy * (height - y) * dy + wb * (beta - nominal)
        curv = wy * (dy * dy - (height - y) * height) + wb
        curv = np.where(curv > 0.0, curv, wy * dy * dy + wb)
        step = grad / curv
        for scale in (1.0, 0.5, 0.25):
            trial = np.clip(beta - scale * step, -gamma, 0.0)
            trial_cost = objective(trial, y, nominal)
            better = trial_cost < cost
            beta, cost = np.where(better, trial, beta), np.where(better, trial_cost, cost)
            step = np.where(better, 0.0, step)
    beta = np.where(np.isfinite(y) & np.isfinite(nominal), beta, np.nan)  # no data: no pitch
    return np.asarray(beta, dtype=np.float64)


def heel_forward_of_ankle_m(
    foot_pitch_rad: ArrayLike, lengths: SegmentLengths, reference: Literal["print", "heel"] = "print"
) -> FloatArray:
    """Forward position of the heel (print) relative to the ankle joint centre, for a foot pitched β.

    ``"heel"``: ``−d cos β + h sin β`` (the X of ``R(β)·(−d, −h)``). ``"print"``: the same for β ≥ 0 (foot
    on its heel); for β < 0 (foot on its ball, pivoting about the MTP joints ``a`` ahead of the ankle)
    ``a cos β + h sin β − (a + d)``.

    Parameters
    ----------
    foot_pitch_rad : array_like
        Foot pitch β (toes up > 0), rad.
    lengths : SegmentLengths
        Supplies ``d = heel_behind_ankle_m``, ``h = ankle_height_m``, ``a = ankle_to_mtp_m``.
    reference : {"print", "heel"}

    Returns
    -------
    float64 array (shape of ``foot_pitch_rad``), m (negative: the heel is behind the ankle)
    """
    beta = np.asarray(foot_pitch_rad, dtype=np.float64)
    d, h, a = lengths.heel_behind_ankle_m, lengths.ankle_height_m, lengths.ankle_to_mtp_m
    heel = -d * np.cos(beta) + h * np.sin(beta)
    if reference == "heel":
        return np.asarray(heel, dtype=np.float64)
    on_ball = a * np.cos(beta) + h * np.sin(beta) - (a + d)
    return np.asarray(np.where(beta >= 0.0, heel, on_ball), dtype=np.float64)


def heel_correction_m(
    theta_shank_lead_rad: ArrayLike,
    theta_shank_trail_rad: ArrayLike,
    lengths: SegmentLengths,
    foot: FootModel | None = None,
    *,
    ankle_height_difference_m: ArrayLike | None = None,
) -> FloatArray:
    """Heel-to-heel minus ankle-to-ankle distance at a heel strike (add it to :func:`ankle_to_ankle_m`).

    The leading foot is pitched ``β_lead = θ_s,lead + lead_ankle_angle_rad``. The trailing foot is pitched
    ``θ_s,trail + trail_ankle_angle_rad`` (``trail_pitch="nominal"`` or no height difference given), or —
    ``trail_pitch="height"`` with ``ankle_height_difference_m`` — by the pitch that puts its ankle at the
    height the leg geometry implies, ``height(β_lead) − Δy`` above the floor, weighed against the nominal
    one (:func:`trailing_pitch_rad`). The correction is the
    difference of the two heel offsets (:func:`heel_forward_of_ankle_m`). Two flat feet give 0.

    Parameters
    ----------
    theta_shank_lead_rad, theta_shank_trail_rad : array_like
        Shank tilts at the heel strike, rad.
    lengths : SegmentLengths
    foot : FootModel, optional
    ankle_height_difference_m : array_like, optional
        Leading ankle height minus trailing ankle height (:func:`ankle_height_difference_m`), m.

    Returns
    -------
    float64 array (broadcast shape), m
    """
    foot = FootModel() if foot is None else foot
    beta_lead = np.asarray(theta_shank_lead_rad, dtype=np.float64) + foot.lead_ankle_angle_rad
    beta_trail = np.asarray(theta_shank_trail_rad, dtype=np.float64) + foot.trail_ankle_angle_rad
    if foot.trail_pitch == "height" and ankle_height_difference_m is not None:
        dy = np.asarray(ankle_height_difference_m, dtype=np.float64)
        beta_trail = trailing_pitch_rad(
            ankle_height_above_floor_m(beta_lead, lengths) - dy,
            beta_trail,
            lengths,
            foot.trail_height_std_m,
            foot.trail_pitch_std_rad,
        )
    lead = heel_forward_of_ankle_m(beta_lead, lengths, foot.reference)
    trail = heel_forward_of_ankle_m(beta_trail, lengths, foot.reference)
    return np.asarray(lead - trail, dtype=np.float64)


def backward_heel_correction_m(
    theta_shank_strike_rad: ArrayLike,
    theta_shank_ahead_rad: ArrayLike,
    lengths: SegmentLengths,
    foot: FootModel | None = None,
    *,
    ankle_height_difference_m: ArrayLike | None = None,
) -> FloatArray:
    """Heel-to-heel minus ankle-to-ankle distance at the initial contact of a *backward* step.

    The roles of the feet are those of forward walking mirrored: the striking foot lands toes first behind
    the body, on its ball (pitch ≤ 0), and will leave its heel print one heel-to-MTP length behind its MTP
    joints; the other foot, ahead, stands on its heel or flat (pitch ``max(0, θ_s,ahead +
    ahead_ankle_angle_rad)``) with its heel print under the heel. The foot on its ball is the one whose
    ankle height pins its pitch down (``dy/dβ ≈ −a``, against ``d`` on the heel), so — as for the trailing
    foot of a forward step — its pitch is the one solved from the leg geometry's ankle height difference
    (``trail_pitch="height"``): its ankle stands ``height(β_ahead) + Δy`` above the floor, weighed against
    the nominal ``θ_s,strike + toe_contact_ankle_angle_rad`` (σ ``toe_contact_pitch_std_rad``;
    :func:`trailing_pitch_rad`). The correction
    is the difference of the heel-print offsets (:func:`heel_forward_of_ankle_m`), striking foot minus the
    other, in the facing direction (as :func:`heel_correction_m`, with the striking leg as the lead).

    Parameters
    ----------
    theta_shank_strike_rad, theta_shank_ahead_rad : array_like
        Shank tilts of the striking foot's leg and of the other leg at the contact, rad.
    lengths : SegmentLengths
    foot : FootModel, optional
    ankle_height_difference_m : array_like, optional
        Striking ankle height minus the other ankle's (:func:`ankle_height_difference_m` with the striking
        leg as the lead), m.

    Returns
    -------
    float64 array (broadcast shape), m (usually negative: the striking foot's print lies further behind its
    ankle than the flat foot's)
    """
    foot = FootModel() if foot is None else foot
    beta_ahead = np.maximum(
        np.asarray(theta_shank_ahead_rad, dtype=np.float64) + foot.ahead_ankle_angle_rad, 0.0
    )
    beta_strike = np.asarray(theta_shank_strike_rad, dtype=np.float64) + foot.toe_contact_ankle_angle_rad
    if foot.trail_pitch == "height" and ankle_height_difference_m is not None:
        dy = np.asarray(ankle_height_difference_m, dtype=np.float64)
        beta_strike = trailing_pitch_rad(
            ankle_height_above_floor_m(beta_ahead, lengths) + dy,
            beta_strike,
            lengths,
            foot.trail_height_std_m,
            foot.toe_contact_pitch_std_rad,
        )
    strike = heel_forward_of_ankle_m(beta_strike, lengths, foot.reference)
    ahead = heel_forward_of_ankle_m(beta_ahead, lengths, foot.reference)
    return np.asarray(strike - ahead, dtype=np.float64)
