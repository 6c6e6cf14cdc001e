"""``simulate``: scenario + seed → four simulated leg IMUs with their ground truth.

Sensor model (conventions in ``docs/conventions.md``): the sensor's orientation in the world is
``R_y(h) · R_z(φ) · M`` with heading h, sagittal orientation φ = θ + ψ and the mounting rotation
``M = sensor_to_sagittal`` (sensor axes → sagittal sensor frame). The accelerometer reads the specific force
``f = Rᵀ (a − g_vec)`` with ``g_vec = (0, −G, 0)``; the gyro reads the body rate, which in the sagittal sensor
frame is ``(ḣ sin φ, ḣ cos φ, θ̇)``. Accelerations are fourth-order finite differences of the positions on a
≥ 1 kHz grid of C2 trajectories; θ̇ likewise.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.signal import butter, sosfilt, sosfilt_zi

from gaitcore.conventions import G_MPS2, LEG_LOCATIONS, SIDES, Side
from gaitcore.errors import ConfigurationError
from gaitcore.simulate.config import GaitScenario, SensorErrorConfig
from gaitcore.simulate.kinematics import (
    Kinematics,
    LegKinematics,
    compute_kinematics,
    derivative_at,
    stance_pitch,
)
from gaitcore.simulate.plan import Plan, make_plan
from gaitcore.simulate.recording import SimulatedRecording, SimulatedSensor, StepTruth
from gaitcore.types import BoolArray, FloatArray


def simulate(scenario: GaitScenario, seed: int) -> SimulatedRecording:
    """Simulate one session of ``scenario``; the same ``(scenario, seed)`` always gives the same result.

    Parameters
    ----------
    scenario : GaitScenario
        What to simulate (validated first: a sample rate outside [50, 200] Hz or an inconsistent gait raises
        :class:`~gaitcore.errors.ConfigurationError`).
    seed : int
        Seed of ``numpy.random.default_rng``.

    Returns
    -------
    SimulatedRecording
        Four sensors (``left_shank``, ``right_shank``, ``left_thigh``, ``right_thigh``) sampled at
        ``scenario.sample_rate_hz`` from t = 0, and the truth (tilts, events, steps, masks, positions).
    """
    scenario.validate()
    rng = np.random.default_rng(seed)
    plan = make_plan(scenario, rng)
    kin = compute_kinematics(scenario, plan)
    idx = kin.out_index
    fs = scenario.sample_rate_hz
    time_s = np.arange(kin.n_out) / fs

    sensors: dict[str, SimulatedSensor] = {}
    tilt: dict[str, FloatArray] = {}
    for loc in LEG_LOCATIONS:
        side: Side = "left" if loc.startswith("left") else "right"
        segment = "shank" if loc.endswith("shank") else "thigh"
        sensors[loc], tilt[loc] = _sensor(scenario, plan, kin, rng, side, segment, time_s)

    steps = _step_truth(plan, kin)
    joints: dict[str, FloatArray] = {}
    for s in SIDES:
        leg = kin.legs[s]
        z = leg.lateral_z_m
        for name, x, y in (
            ("hip", leg.hip_x_m, leg.hip_y_m),
            ("knee", leg.knee_x_m, leg.knee_y_m),
            ("ankle", leg.ankle_x_m, leg.ankle_y_m),
            ("heel", leg.heel_x_m, leg.heel_y_m),
            ("toe", leg.toe_x_m, leg.toe_y_m),
        ):
            joints[f"{s}_{name}"] = _world_at(kin, idx, x[idx], y[idx], z)

    standing = (time_s < scenario.standing_start_s) | (time_s >= plan.standing_end_start_s)
    turning = np.zeros(kin.n_out, dtype=bool)
    for rp in plan.ramps:
        turning |= (time_s >= rp.t_a_s) & (time_s <= rp.t_b_s)
    freezing = np.zeros(kin.n_out, dtype=bool)
    for fr in plan.freezes:
        freezing |= (time_s >= fr.t_s) & (time_s <= fr.t_e)
    geom = kin.geometry
    return SimulatedRecording(
        scenario=scenario,
        seed=seed,
        sample_rate_hz=fs,
        time_s=time_s,
        sensors=sensors,
        tilt_rad=tilt,
        heel_strikes_s={s: np.array([p.t_hs_s for p in plan.steps if p.side == s]) for s in SIDES},
        toe_offs_s={s: np.array([sw.t_a_s for sw in plan.swings[s]]) for s in SIDES},
        steps=steps,
        standing=standing,
        turning=turning,
        freezing=freezing,
        segment_lengths_m={
            "left_shank": scenario.shank_m[0],
            "right_shank": scenario.shank_m[1],
            "left_thigh": scenario.thigh_m[0],
            "right_thigh": scenario.thigh_m[1],
        },
        heel_offset_m=(-geom.heel_back_m, -geom.ankle_height_m),
        toe_offset_m=(geom.toe_forward_m, -geom.ankle_height_m),
        heading_rad=kin.heading_rad[idx].copy(),
        foot_contact={s: kin.legs[s].contact[idx].copy() for s in SIDES},
        joints_world_m=joints,
        standing_lean_rad=plan.lean_rad,
        trips_s=np.array([t for t, _ in plan.trips]),
    )


def _world_at(
    kin: Kinematics, idx: np.ndarray, x: FloatArray, y: FloatArray, z: float | FloatArray
) -> FloatArray:
    c, s = np.cos(kin.heading_rad[idx]), np.sin(kin.heading_rad[idx])
    out = np.empty((idx.shape[0], 3))
    out[:, 0] = kin.offset_x_m[idx] + c * x + s * z
    out[:, 1] = y
    out[:, 2] = kin.offset_z_m[idx] - s * x + c * z
    return out


def _rotation_matrix(axis: FloatArray, angle_rad: float) -> FloatArray:
    a = axis / np.linalg.norm(axis)
    K = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    R: FloatArray = np.eye(3) + math.sin(angle_rad) * K + (1.0 - math.cos(angle_rad)) * (K @ K)
    return R


def _mounting(scenario: GaitScenario, rng: np.random.Generator) -> FloatArray:
    """Random sensor→sagittal-frame rotation; rejects mountings with a sensor axis near the lateral axis."""
    limit = math.cos(math.radians(scenario.mounting_min_offplane_deg))
    for _ in range(200):
        if scenario.mounting_max_deg is None:
            q = rng.standard_normal(4)
            w, x, y, z = q / np.linalg.norm(q)
            M = np.array(
                [
                    [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                    [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                    [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
                ]
            )
        else:
            M = _rotation_matrix(
                rng.standard_normal(3), float(rng.uniform(0.0, math.radians(scenario.mounting_max_deg)))
            )
        lateral_in_sensor = M.T @ np.array([0.0, 0.0, 1.0])
        if scenario.mounting_min_offplane_deg == 0.0 or np.max(np.abs(lateral_in_sensor)) <= limit:
            return M
    raise ConfigurationError("mounting: could not draw a rotation satisfying mounting_min_offplane_deg")


def _sensor(
    scenario: GaitScenario,
    plan: Plan,
    kin: Kinematics,
    rng: np.random.Generator,
    side: Side,
    segment: str,
    time_s: FloatArray,
) -> tuple[SimulatedSensor, FloatArray]:
    leg: LegKinematics = kin.legs[side]
    i_side = 0 if side == "left" else 1
    idx = kin.out_index
    dt = 1.0 / kin.fine_rate_hz
    M = _mounting(scenario, rng)
    psi = float(rng.uniform(-1.0, 1.0) * math.radians(scenario.mounting_psi_max_deg))
    if segment == "shank":
        frac_lo, frac_hi = scenario.shank_sensor_fraction
        length = scenario.shank_m[i_side]
        theta = leg.shank_tilt_rad
        px, py = leg.knee_x_m, leg.knee_y_m
        skin = scenario.sensor_skin_offset_m[0]
        anterior = scenario.sensor_anterior_offset_m[0]
    else:
        frac_lo, frac_hi = scenario.thigh_sensor_fraction
        length = scenario.thigh_m[i_side]
        theta = leg.thigh_tilt_rad
        px, py = leg.hip_x_m, leg.hip_y_m
        skin = scenario.sensor_skin_offset_m[1]
        anterior = scenario.sensor_anterior_offset_m[1]
    dist = float(rng.uniform(frac_lo, frac_hi)) * length
    outward = -1.0 if side == "left" else 1.0
    z = leg.lateral_z_m + outward * skin
    # down the segment line by dist, then in front of it by anterior (the line's forward normal)
    sx = px + dist * np.sin(theta) + anterior * np.cos(theta)
    sy = py - dist * np.cos(theta) + anterior * np.sin(theta)
    err = scenario.errors
    fs = scenario.sample_rate_hz
    n = time_s.shape[0]
    # point-sampled: the signals at the output samples only; anti-aliased: on the whole fine grid (but the
    # two samples at either end the finite differences need), filtered, then decimated
    at = np.arange(2, kin.t_s.shape[0] - 2) if err.anti_alias else idx
    acc_clean, gyr_clean = _clean_signals(kin, sx, sy, z, theta, psi, M, at, dt)
    theta_o = theta[idx].copy()

    acc_bias = _bias(rng, err.acc_bias_max_mps2, err.acc_drift_mps2, err, time_s)
    gyr_bias = _bias(rng, err.gyr_bias_max_radps, err.gyr_drift_radps, err, time_s)
    bw = err.noise_bandwidth_hz if err.noise_bandwidth_hz is not None else 0.5 * fs
    acc_noise = err.acc_noise_density_mps2_rthz * math.sqrt(bw) * rng.standard_normal((n, 3))
    gyr_noise = err.gyr_noise_density_radps_rthz * math.sqrt(bw) * rng.standard_normal((n, 3))
    impact = _impacts(scenario, plan, rng, side, segment, psi, M, kin.t_s[at] if err.anti_alias else time_s)
    if err.anti_alias:
        pick = idx - int(at[0])  # positions of the output samples in ``at``
        acc_clean = anti_alias_decimate(acc_clean, pick, err, fs, kin.fine_rate_hz)
        gyr_clean = anti_alias_decimate(gyr_clean, pick, err, fs, kin.fine_rate_hz)
        impact = anti_alias_decimate(impact, pick, err, fs, kin.fine_rate_hz, at_rest=False)
    acc = acc_clean + impact + acc_bias + acc_noise
    gyr = gyr_clean + gyr_bias + gyr_noise
    clipped = np.zeros(n, dtype=bool)
    if err.saturate:
        clipped = np.any(np.abs(acc) > err.acc_range_mps2, axis=1) | np.any(
            np.abs(gyr) > err.gyr_range_radps, axis=1
        )
        acc = np.clip(acc, -err.acc_range_mps2, err.acc_range_mps2)
        gyr = np.clip(gyr, -err.gyr_range_radps, err.gyr_range_radps)
    sensor = SimulatedSensor(
        location=f"{side}_{segment}",
        acc_mps2=acc,
        gyr_radps=gyr,
        sensor_to_sagittal=M,
        mounting_angle_rad=psi,
        acc_bias_mps2=acc_bias,
        gyr_bias_radps=gyr_bias,
        clipped=clipped,
        distance_from_joint_m=dist,
        time_s=time_s,
        sample_rate_hz=fs,
        impact_acc_mps2=impact,
        lateral_offset_m=skin,
        anterior_offset_m=anterior,
    )
    return sensor, theta_o


def _clean_signals(
    kin: Kinematics,
    sx: FloatArray,
    sy: FloatArray,
    z: float,
    theta: FloatArray,
    psi: float,
    M: FloatArray,
    at: np.ndarray,
    dt: float,
) -> tuple[FloatArray, FloatArray]:
    """Error-free specific force and angular rate in the sensor frame at fine-grid indices ``at``, ``(k, 3)``."""
    # world positions on the fine grid around the wanted samples only
    p = [_world_at(kin, at + k, sx[at + k], sy[at + k], z) for k in (-2, -1, 0, 1, 2)]
    acc_w = (-p[0] + 16.0 * p[1] - 30.0 * p[2] + 16.0 * p[3] - p[4]) / (12.0 * dt * dt)
    theta_rate = derivative_at(theta, at, dt, 1)
    h = kin.heading_rad[at]
    h_rate = kin.heading_rate_radps[at]
    c, s = np.cos(h), np.sin(h)
    fx = c * acc_w[:, 0] - s * acc_w[:, 2]
    fy = acc_w[:, 1] + G_MPS2
    fz = s * acc_w[:, 0] + c * acc_w[:, 2]
    phi = theta[at] + psi
    cp, sp = np.cos(phi), np.sin(phi)
    f_sag = np.stack([cp * fx + sp * fy, -sp * fx + cp * fy, fz], axis=1)
    w_sag = np.stack([h_rate * sp, h_rate * cp, theta_rate], axis=1)
    # v_sensor = Mᵀ v_sag, row-wise
    acc: FloatArray = f_sag @ M
    gyr: FloatArray = w_sag @ M
    return acc, gyr


def anti_alias_filter(err: SensorErrorConfig, sample_rate_hz: float, fine_rate_hz: float) -> FloatArray:
    """Second-order sections of the sensor's anti-aliasing low-pass on the internal grid.

    Parameters
    ----------
    err : SensorErrorConfig
        Its ``anti_alias_order`` (Butterworth) and ``anti_alias_cutoff_ratio`` (−3 dB, × the sample rate).
    sample_rate_hz, fine_rate_hz : float
        Output rate and internal-grid rate, Hz.

    Returns
    -------
    (k, 6) float64
        ``scipy.signal`` SOS coefficients at ``fine_rate_hz``.
    """
    sos: FloatArray = butter(
        err.anti_alias_order, err.anti_alias_cutoff_ratio * sample_rate_hz, fs=fine_rate_hz, output="sos"
    )
    return sos


def anti_alias_shift(err: SensorErrorConfig, sample_rate_hz: float, fine_rate_hz: float) -> int:
    """Internal samples the output is shifted back by.

    The filter's group delay at 0 Hz when ``anti_alias_delay_compensated``, else 0. A Butterworth low-pass of
    order n and angular cut-off ωc delays low frequencies by ``1 / (ωc sin(π / 2n))``.
    """
    if not err.anti_alias_delay_compensated:
        return 0
    wc = 2.0 * math.pi * err.anti_alias_cutoff_ratio * sample_rate_hz
    tau_s = 1.0 / (wc * math.sin(math.pi / (2 * err.anti_alias_order)))
    return round(tau_s * fine_rate_hz)


def anti_alias_decimate(
    x: FloatArray,
    pick: np.ndarray,
    err: SensorErrorConfig,
    sample_rate_hz: float,
    fine_rate_hz: float,
    at_rest: bool = True,
) -> FloatArray:
    """The sensor's output stage: ``x`` on the internal grid low-passed causally, read at ``pick``.

    Parameters
    ----------
    x : (N, k) float64
        A signal on the internal grid at ``fine_rate_hz`` (any unit; returned in the same).
    pick : (n,) int
        Internal-grid indices of the output samples (every ``fine_rate_hz / sample_rate_hz``-th).
    err : SensorErrorConfig
        The filter (``anti_alias_order``, ``anti_alias_cutoff_ratio``, ``anti_alias_delay_compensated``).
    sample_rate_hz, fine_rate_hz : float
        Output rate and internal-grid rate, Hz.
    at_rest : bool
        Start the filter in the steady state of ``x[0]`` (a session starts standing) instead of from zero.

    Returns
    -------
    (n, k) float64
        The filtered signal at ``pick + anti_alias_shift(...)``.
    """
    sos = anti_alias_filter(err, sample_rate_hz, fine_rate_hz)
    if at_rest:
        zi = sosfilt_zi(sos)[:, :, None] * x[0][None, None, :]
        y, _ = sosfilt(sos, x, axis=0, zi=zi)
    else:
        y = sosfilt(sos, x, axis=0)
    out: FloatArray = y[pick + anti_alias_shift(err, sample_rate_hz, fine_rate_hz)]
    return out


def _bias(
    rng: np.random.Generator, offset_max: float, drift: float, err: SensorErrorConfig, time_s: FloatArray
) -> FloatArray:
    """Constant per-axis offset plus a two-sinusoid drift of peak ``drift``, ``(n, 3)``."""
    b0 = rng.uniform(-offset_max, offset_max, size=3)
    periods = rng.uniform(err.drift_period_s[0], err.drift_period_s[1], size=(2, 3))
    phases = rng.uniform(0.0, 2.0 * math.pi, size=(2, 3))
    out = np.broadcast_to(b0, (time_s.shape[0], 3)).copy()
    if drift > 0:
        for j in range(2):
            out += 0.5 * drift * np.sin(2.0 * math.pi * time_s[:, None] / periods[j] + phases[j])
    return out


def _impacts(
    scenario: GaitScenario,
    plan: Plan,
    rng: np.random.Generator,
    side: Side,
    segment: str,
    psi: float,
    M: FloatArray,
    time_s: FloatArray,
) -> FloatArray:
    """Damped transients at heel strikes and trips, in the sensor frame, ``(n, 3)`` at the times ``time_s``.

    ``time_s``: the output samples, or the internal grid with ``anti_alias``.
    """
    err = scenario.errors
    n = time_s.shape[0]
    out = np.zeros((n, 3))
    if not err.impacts:
        return out
    fs = scenario.sample_rate_hz
    events = [(p.t_hs_s, p.side, 1.0) for p in plan.steps] + [(t, s_, 1.2) for t, s_ in plan.trips]
    lo, hi = err.impact_shank_mps2 if segment == "shank" else err.impact_thigh_mps2
    # segment frame (anterior, proximal, lateral) → sagittal sensor frame → sensor frame
    cpsi, spsi = math.cos(psi), math.sin(psi)
    Rpsi_T = np.array([[cpsi, spsi, 0.0], [-spsi, cpsi, 0.0], [0.0, 0.0, 1.0]])
    seg_to_sensor = M.T @ Rpsi_T
    outward = -1.0 if side == "left" else 1.0
    for t_e, ev_side, scale in events:
        amp = float(rng.uniform(lo, hi)) * plan.impact_scale * scale
        if ev_side != side:
            amp *= err.impact_contralateral_ratio
        rise = float(rng.uniform(*err.impact_rise_s))
        freq = float(rng.uniform(*err.impact_freq_hz))
        if not err.anti_alias:  # point-sampled: keep the transient resolvable at the output rate
            rise, freq = max(rise, 0.6 / fs), min(freq, 0.3 * fs)
        direction = np.array([-0.35, 1.0, 0.12 * outward]) + 0.1 * rng.standard_normal(3)
        direction /= np.linalg.norm(direction)
        i0 = int(np.searchsorted(time_s, t_e, side="left"))
        i1 = int(np.searchsorted(time_s, t_e + 8.0 * rise, side="right"))
        if i1 <= i0:
            continue
        tau = time_s[i0:i1] - t_e
        shape = amp * (tau / rise) * np.exp(1.0 - tau / rise) * np.cos(2.0 * math.pi * freq * tau)
        out[i0:i1] += shape[:, None] * (seg_to_sensor @ direction)[None, :]
    return out


def _step_truth(plan: Plan, kin: Kinematics) -> StepTruth:
    geom = kin.geometry
    rows_len, rows_ankle, rows_dur, rows_heel = [], [], [], []
    prev_t = math.nan

    def foot_at(side: Side, t: float) -> tuple[float, float]:
        for st in plan.stances[side]:
            if st.t_on_s <= t <= st.t_off_s:
                beta = stance_pitch(st, np.array([t]), plan.freezes, side)
                ax, ay = geom.ankle_from_contact(st.heel_x_m, beta)
                hx, _, _, _ = geom.points(ax, ay, beta)
                return float(hx[0]), float(ax[0])
        raise ConfigurationError(
            f"simulate: {side} foot is not on the ground at {t:.3f} s (inconsistent plan)"
        )

    for k, p in enumerate(plan.steps):
        other: Side = "right" if p.side == "left" else "left"
        heel_s, ankle_s = foot_at(p.side, p.t_hs_s)
        heel_o, ankle_o = foot_at(other, p.t_hs_s)
        rows_len.append(plan.direction * (heel_s - heel_o))
        rows_ankle.append(plan.direction * (ankle_s - ankle_o))
        rows_dur.append(p.t_hs_s - prev_t if k > 0 else math.nan)
        rows_heel.append(heel_s)
        prev_t = p.t_hs_s
    steps = plan.steps

    def flags(name: str) -> BoolArray:
        return np.array([bool(getattr(p, name)) for p in steps], dtype=bool)

    return StepTruth(
        side=np.array([p.side for p in steps], dtype=np.str_),
        heel_strike_s=np.array([p.t_hs_s for p in steps]),
        length_m=np.array(rows_len),
        ankle_length_m=np.array(rows_ankle),
        duration_s=np.array(rows_dur),
        turning=flags("turning"),
        stumble=flags("stumble"),
        backward=flags("backward"),
        transition=flags("transition"),
        heel_x_m=np.array(rows_heel),
    )
