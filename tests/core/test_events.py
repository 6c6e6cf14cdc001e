"""Heel-strike detection against the simulator's truth (full pipeline, estimated calibration) and analytic cases."""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest

from gaitcore.calibration import SensorCalibration, calibrate_sensor, resolve_leg_sign
from gaitcore.conventions import G_MPS2
from gaitcore.events import EventConfig, detect_shank_events, detect_swings, impact_signal
from gaitcore.pipeline import AnalysisConfig, SensorInput, SessionAnalysis, analyze_session
from gaitcore.simulate import GaitScenario, SimulatedRecording, simulate, small_suite, standard_suite

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
from accuracy import SEED, lengths_of

TOLERANCE_S = 0.04
SMALL = {sc.kind: sc for sc in small_suite()}


def _cases() -> dict[str, GaitScenario]:
    turns = SMALL["turns"]
    return {
        "pd": SMALL["pd"],
        "backward": SMALL["backward"],
        "stumble": SMALL["stumble"],
        "turns-50hz": dataclasses.replace(turns, name="turns-50hz", sample_rate_hz=50.0),
        "turns-200hz": dataclasses.replace(turns, name="turns-200hz", sample_rate_hz=200.0),
    }


CASES = _cases()


def _analyze(rec: SimulatedRecording) -> SessionAnalysis:
    inputs = {loc: SensorInput(s.acc_mps2, s.gyr_radps, s.clipped) for loc, s in rec.sensors.items()}
    config = AnalysisConfig(sensors=4, method="complementary")
    return analyze_session(rec.time_s, rec.sample_rate_hz, inputs, lengths_of(rec), config)


@pytest.fixture(scope="module")
def analysed() -> dict[str, tuple[SimulatedRecording, SessionAnalysis]]:
    out = {}
    for k, (name, sc) in enumerate(CASES.items()):
        rec = simulate(sc, seed=100 + k)
        out[name] = (rec, _analyze(rec))
    return out


@pytest.mark.parametrize("name", list(CASES))
def test_heel_strike_recall_and_precision(
    name: str, analysed: dict[str, tuple[SimulatedRecording, SessionAnalysis]]
) -> None:
    rec, analysis = analysed[name]
    n_true = n_found = n_est = n_correct = 0
    for side in ("left", "right"):
        est = analysis.heel_strikes_s[side]
        truth = np.asarray(rec.heel_strikes_s[side])
        n_true += truth.size
        n_est += est.size
        n_found += sum(bool(est.size) and float(np.min(np.abs(est - t))) <= TOLERANCE_S for t in truth)
        n_correct += sum(bool(truth.size) and float(np.min(np.abs(truth - e))) <= TOLERANCE_S for e in est)
    assert n_found / n_true >= 0.99, f"{name}: recall {n_found}/{n_true}"
    assert n_correct / n_est >= 0.99, f"{name}: precision {n_correct}/{n_est}"


@pytest.mark.parametrize("name", ["pd", "backward"])
def test_no_heel_strikes_while_standing_or_freezing(
    name: str, analysed: dict[str, tuple[SimulatedRecording, SessionAnalysis]]
) -> None:
    rec, analysis = analysed[name]
    quiet = np.asarray(rec.standing) | np.asarray(rec.freezing)
    for side in ("left", "right"):
        idx = analysis.shank_events[side].heel_strike_idx
        assert not quiet[idx].any(), f"{side}: heel strike at {rec.time_s[idx[quiet[idx]]]} s"
    if name == "pd":
        assert np.asarray(rec.freezing).any(), "the PD scenario should contain a freezing episode"


def _leg_sign(rec: SimulatedRecording, side: str) -> tuple[SensorCalibration, SensorCalibration, bool]:
    """One leg's shank and thigh calibrated on their own, then the leg's sign resolved by the knee."""
    fs = rec.sample_rate_hz
    shank, thigh = rec.sensors[f"{side}_shank"], rec.sensors[f"{side}_thigh"]
    cal_s = calibrate_sensor(shank.acc_mps2, shank.gyr_radps, fs, "shank")
    cal_t = calibrate_sensor(thigh.acc_mps2, thigh.gyr_radps, fs, "thigh")
    return resolve_leg_sign(
        cal_s, cal_t, shank.acc_mps2, thigh.acc_mps2, shank.gyr_radps, thigh.gyr_radps, fs
    )


def test_backward_walking_sign_is_resolved_by_the_knee() -> None:
    rec = simulate(SMALL["backward"], seed=7)
    for side in ("left", "right"):
        shank, thigh = rec.sensors[f"{side}_shank"], rec.sensors[f"{side}_thigh"]
        cal_s, cal_t, flipped = _leg_sign(rec, side)
        assert flipped
        # z agrees with the truth's lateral axis after the flip.
        assert float(cal_s.sensor_to_sagittal[2] @ shank.sensor_to_sagittal[2]) > 0.9
        assert float(cal_t.sensor_to_sagittal[2] @ thigh.sensor_to_sagittal[2]) > 0.9


def test_forward_walking_is_never_flipped() -> None:
    rec = simulate(SMALL["normal"], seed=3)
    for side in ("left", "right"):
        _, _, flipped = _leg_sign(rec, side)
        assert not flipped


def _synthetic_stride(
    fs_hz: float, contact_s: float, impact_mps2: float
) -> tuple[np.ndarray, np.ndarray, int]:
    """Strides of a swing-like rate (a fast positive lobe, a slow negative stance) and an impact at contact."""
    t = np.arange(0.0, 6.0, 1.0 / fs_hz)
    phase = np.mod(t, 1.0)
    swing = (phase >= contact_s - 0.4) & (phase < contact_s)
    rate = np.where(swing, 5.0 * np.sin(np.pi * (phase - contact_s + 0.4) / 0.4), -1.0)
    rate = rate - 1.5 * np.exp(-(((phase - contact_s - 0.05) / 0.03) ** 2))  # rate minimum after contact
    acc = np.zeros((t.size, 3))
    acc[:, 1] = G_MPS2
    onsets = np.flatnonzero(np.diff((phase >= contact_s).astype(int)) == 1) + 1
    for i0 in onsets:
        tau = t[i0:] - t[i0]
        acc[i0:, 1] += impact_mps2 * (tau / 0.006) * np.exp(1.0 - tau / 0.006) * np.exp(-tau / 0.02)
    return acc, rate, int(onsets[1])


@pytest.mark.parametrize("fs_hz", [50.0, 100.0, 200.0])
def test_heel_strike_at_impact_onset(fs_hz: float) -> None:
    acc, rate, onset = _synthetic_stride(fs_hz, contact_s=0.6, impact_mps2=30.0)
    events = detect_shank_events(acc, rate, fs_hz)
    hs = events.heel_strike_idx
    assert hs.size >= 4
    nearest = int(hs[np.argmin(np.abs(hs - onset))])
    assert 0 <= nearest - onset <= 1, f"heel strike at sample {nearest}, impact onset at {onset}"
    assert np.all(events.swing_sign == 1)


@pytest.mark.parametrize(
    ("name", "allowed_misses"),
    [
        ("normal-turn", 0),  # 2 early before
        ("pd-shuffle", 0),  # 2 early before
        # 1 left (62 ms early): the deceleration is the window's largest transient, the impact peaks after
        # the window; and 1 (58 ms late) whose kinematic estimate is 6 samples late: other causes
        ("fast-straight", 1),
        ("asym-neg15", 1),
    ],
)
def test_at_50_hz_the_heel_strike_is_not_taken_from_the_deceleration_before_it(
    name: str, allowed_misses: int
) -> None:
    """At 50 Hz the swing's deceleration just before contact leaves a jerk above the impact's floor; the
    onset must stop at the foot of the impact's own rising edge. The bench suite's 50 Hz walks as
    ``bench/accuracy.py`` draws them: with the rule before (``hs_onset_rise_fraction=0``) 6 of their 255
    heel strikes were 40–62 ms early, now 1 (and 1 late)."""
    suite = standard_suite()
    k, sc = next(
        (k, sc) for k, sc in enumerate(suite) if sc.sample_rate_hz == 50.0 and sc.name.startswith(name)
    )
    rec = simulate(sc, seed=SEED + k)
    inputs = {loc: SensorInput(s.acc_mps2, s.gyr_radps, s.clipped) for loc, s in rec.sensors.items()}
    config = AnalysisConfig(sensors=2, method="best")
    analysis = analyze_session(rec.time_s, rec.sample_rate_hz, inputs, lengths_of(rec), config)
    misses = 0
    for side in ("left", "right"):
        est = analysis.heel_strikes_s[side]
        misses += sum(float(np.min(np.abs(est - t))) > TOLERANCE_S for t in rec.heel_strikes_s[side])
    assert misses <= allowed_misses, f"{sc.name}: {misses} heel strikes off by > 40 ms"


def test_no_impact_falls_back_to_the_rate_minimum() -> None:
    fs_hz = 100.0
    acc, rate, onset = _synthetic_stride(fs_hz, contact_s=0.6, impact_mps2=0.0)
    hs = detect_shank_events(acc, rate, fs_hz).heel_strike_idx
    nearest = int(hs[np.argmin(np.abs(hs - onset))])
    assert abs(nearest - onset) <= round(0.08 * fs_hz)


def test_standing_gives_no_swings() -> None:
    fs_hz = 100.0
    rng = np.random.default_rng(0)
    n = int(20 * fs_hz)
    tremor = 0.3 * np.sin(2 * np.pi * 5.0 * np.arange(n) / fs_hz)  # freezing-like 5 Hz trembling
    rate = 0.02 * rng.standard_normal(n) + tremor
    acc = np.tile([0.0, G_MPS2, 0.0], (n, 1)) + 0.05 * rng.standard_normal((n, 3))
    starts, _, _, _ = detect_swings(rate, fs_hz, EventConfig())
    assert starts.size == 0
    assert detect_shank_events(acc, rate, fs_hz).heel_strike_idx.size == 0


def test_impact_signal_is_axial_and_causal() -> None:
    n = 50
    acc = np.tile([0.0, G_MPS2, 0.0], (n, 1))
    acc[20, 1] += 10.0  # along the limb: seen from the sample itself on
    acc[35, 0] += 10.0  # across the limb: not seen
    e = impact_signal(acc)
    assert e[:20].max() == 0.0
    assert e[20] == pytest.approx(10.0, rel=1e-2)
    assert e[34:40].max() < 0.5


def test_simultaneous_heel_strikes_keep_the_alternating_foot() -> None:
    """Both feet on one sample is impossible: the foot that struck last before it loses its duplicate (every
    per-heel-strike array with it); nothing changes without a coincidence."""
    from gaitcore.events import ShankEvents, drop_simultaneous_heel_strikes

    def ev(hs: list[int]) -> ShankEvents:
        a = np.array(hs, dtype=np.int64)
        return ShankEvents(a, a - 40, a - 20, np.ones(a.size, dtype=np.int8))

    events = {"left": ev([100, 300, 500]), "right": ev([200, 300, 400])}
    out = drop_simultaneous_heel_strikes(events)  # before 300 the right struck last (200): right's 300 goes
    assert out["left"].heel_strike_idx.tolist() == [100, 300, 500]
    assert out["right"].heel_strike_idx.tolist() == [200, 400]
    assert out["right"].toe_off_idx.tolist() == [160, 360]
    assert out["right"].swing_sign.shape == (2,)
    first = drop_simultaneous_heel_strikes({"left": ev([50, 250]), "right": ev([50, 150])})
    # none before: the right strikes next (150), so the left keeps the sample
    assert first["left"].heel_strike_idx.tolist() == [50, 250]
    assert first["right"].heel_strike_idx.tolist() == [150]
    clean = {"left": ev([100]), "right": ev([200])}
    assert drop_simultaneous_heel_strikes(clean)["left"] is clean["left"]


def _lobes_reference(
    rate: np.ndarray, threshold: float, min_peak: float, min_duration_s: float, dt_s: float
) -> list[tuple[int, int, int, float, int]]:
    """The swing-lobe candidates, written out plainly: runs of one sign, then the three tests."""
    sign = [1 if x > threshold else (-1 if x < -threshold else 0) for x in rate.tolist()]
    out, start = [], 0
    for stop in range(1, len(sign) + 1):
        if stop < len(sign) and sign[stop] == sign[start]:
            continue
        s = sign[start]
        run = [x * s for x in rate[start:stop].tolist()]
        peak = start + int(np.argmax(run))  # argmax: the first of equal maxima
        if s != 0 and max(run) >= min_peak and (stop - start) * dt_s >= min_duration_s:
            out.append((start, stop, peak, max(run), s))
        start = stop
    return out


@pytest.mark.parametrize("seed", range(6))
def test_swing_lobes_match_a_plain_reference(seed: int) -> None:
    """The compiled lobe scan against the plain loop: sign jumps across zero in one sample, runs that end
    on the last sample, plateaus of equal peaks (the first counts), thresholds met exactly."""
    from gaitcore.events import _lobes_kernel

    rng = np.random.default_rng(seed)
    rate = np.repeat(rng.normal(0.0, 1.5, 400), rng.integers(1, 30, 400))  # plateaus of equal values
    rate[rng.integers(0, rate.size, 50)] *= -1.0  # one-sample jumps across zero
    rate[-25:] = 2.5  # a lobe that runs to the end
    rate[100:110] = 0.35  # exactly at the threshold: not beyond it
    dt_s = 0.01
    for threshold, min_peak, min_s in ((0.35, 1.0, 0.12), (0.35, 0.0, 0.0), (0.1, 2.0, 0.05)):
        got = _lobes_kernel(rate, threshold, min_peak, min_s, dt_s)
        want = _lobes_reference(rate, threshold, min_peak, min_s, dt_s)
        assert len(want) > 3
        assert [tuple(a.tolist()) for a in got] == [tuple(col) for col in zip(*want, strict=True)]
        assert got[4].dtype == np.int8


@pytest.mark.parametrize("sample_rate_hz", [50.0, 100.0, 128.0])
def test_turning_is_grown_by_the_window_the_convolution_gives(sample_rate_hz: float) -> None:
    """The turn mask grows 0.3 s each side (cumulative counts): the same samples as convolving the mask with
    a box of 2·grow + 1 ones, and never longer than the recording (the convolution was, below the box)."""
    from gaitcore.events import detect_turning, lowpass

    cfg = EventConfig()
    grow = max(1, round(0.3 * sample_rate_hz))
    rng = np.random.default_rng(int(sample_rate_hz))
    for n in (700, 3001, 8000):
        turns = np.zeros(n)
        for start in rng.integers(0, n - 50, 3):  # turns of 0.5–1.5 s, one running off the end
            turns[start : start + int(rng.integers(25, 150))] = rng.choice([-1.5, 1.5])
        turns[-20:] = 1.5
        yaws = [turns + rng.normal(0.0, 0.3, n) for _ in range(3)]
        got = detect_turning(yaws, sample_rate_hz, cfg)
        raw = np.abs(lowpass(np.mean(np.vstack(yaws), axis=0), cfg.turn_lowpass_hz, sample_rate_hz))
        raw_turning = raw > cfg.turn_rate_radps
        assert 0 < raw_turning.sum() < n
        want = np.convolve(raw_turning.astype(np.float64), np.ones(2 * grow + 1), mode="same") > 0
        assert np.array_equal(got, want)
    short = detect_turning([np.full(10, 2.0)], sample_rate_hz, cfg)
    assert short.shape == (10,)
    assert short.all()


def _soft_shank(
    fs_hz: float,
    duration_s: float,
    impact_every: int = 0,
    impact_floors: float = 0.0,
    transients: bool = True,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Strides of a shank sensor whose impacts stay in its noise (the TRIPOD treadmill's left Physilog: 84 of
    114 windows below the noise floor), with a later transient (foot flat, 47 ms after contact) just over
    the floor (1.2 ×; the treadmill's misplaced ones 3.8 against 3.4) on every third stride (``transients``).
    On every ``impact_every``-th of those strides (0: none) a clean impact at contact whose impact-signal
    peak is ``impact_floors`` times the noise floor. The rate's minimum (kinematic estimate) is 20 ms after
    contact.

    Returns acc (n, 3) m/s², rate (n,) rad/s, contact sample indices (k,).
    """
    rng = np.random.default_rng(20)
    contact_s = 0.6
    t = np.arange(0.0, duration_s, 1.0 / fs_hz)
    phase = np.mod(t, 1.0)
    swing = (phase >= contact_s - 0.4) & (phase < contact_s)
    rate = np.where(swing, 5.0 * np.sin(np.pi * (phase - contact_s + 0.4) / 0.4), -1.0)
    rate = rate - 1.5 * np.exp(-(((phase - contact_s - 0.02) / 0.03) ** 2))  # minimum 20 ms after contact
    acc = rng.normal(0.0, 0.05, (t.size, 3))
    acc[:, 1] += G_MPS2
    floor = EventConfig().hs_impact_noise_ratio * float(np.median(impact_signal(acc)))
    contacts = np.flatnonzero(np.diff((phase >= contact_s).astype(int)) == 1) + 1
    for i0 in contacts[::3] if transients else []:
        acc[i0 + round(0.047 * fs_hz), 1] += 0.6 * floor  # second difference 2 × 0.6 = 1.2 floors
    if impact_every:
        tau = t - t[0]
        pulse = (tau / 0.006) * np.exp(1.0 - tau / 0.006) * np.exp(-tau / 0.02)
        unit = float(np.max(np.abs(np.diff(pulse, 2))))  # the pulse's impact-signal peak per m/s²
        for i0 in contacts[:: 3 * impact_every]:
            acc[i0:, 1] += impact_floors * floor / unit * pulse[: t.size - i0]
    return acc, rate, contacts


def _offsets_s(hs_idx: np.ndarray, contacts: np.ndarray, fs_hz: float) -> np.ndarray:
    return np.array([hs_idx[np.argmin(np.abs(hs_idx - c))] - c for c in contacts]) / fs_hz


@pytest.mark.parametrize("fs_hz", [100.0, 128.0, 200.0])
def test_a_shank_that_does_not_see_its_impacts_keeps_the_kinematic_estimate(fs_hz: float) -> None:
    """The later transients just over the floor are not the contact. Before issue 20 they were taken as the
    impact (47 ms late on those strides); the heel strikes are the kinematic estimate (20 ms after
    contact)."""
    acc, rate, contacts = _soft_shank(fs_hz, 10.0)
    hs = detect_shank_events(acc, rate, fs_hz).heel_strike_idx
    assert hs.size == contacts.size
    offsets_s = _offsets_s(hs, contacts, fs_hz)
    assert np.all(np.abs(offsets_s) <= TOLERANCE_S), np.round(1000 * offsets_s)


@pytest.mark.parametrize("fs_hz", [100.0, 128.0, 200.0])
def test_clear_impacts_on_a_mostly_soft_shank_stay_at_contact(fs_hz: float) -> None:
    """A PD walk that mixes weak and strong strikes: on a shank whose windows are mostly noise, the strides
    with a clean impact far above the floor (9 ×, about a 6.5 m/s² impact at 100 Hz) keep their impact
    onset. Before (review 2, finding 1) the no-impact rule took no window at all and moved them to the rate
    minimum (+10–25 ms)."""
    acc, rate, contacts = _soft_shank(fs_hz, 20.0, impact_every=1, impact_floors=9.0)
    hs = detect_shank_events(acc, rate, fs_hz).heel_strike_idx
    offsets_s = _offsets_s(hs, contacts, fs_hz)
    assert np.all(np.abs(offsets_s) <= TOLERANCE_S), np.round(1000 * offsets_s)
    impact = offsets_s[::3] * fs_hz  # in samples
    assert np.all((impact >= 0) & (impact <= 1)), np.round(1000 * offsets_s[::3])


@pytest.mark.parametrize("fs_hz", [100.0, 128.0, 200.0])
def test_a_short_recording_does_not_decide_that_a_shank_sees_no_impacts(fs_hz: float) -> None:
    """Six strides (fewer windows than ``hs_no_impact_min_windows``), two with an impact at contact at 1.5 ×
    the noise floor, the others noise: a median of six peaks is no evidence that the sensor misses its
    impacts, so the impacts are taken (before: the rule fired and both strikes went to the rate minimum)."""
    assert EventConfig().hs_no_impact_min_windows > 6
    acc, rate, contacts = _soft_shank(fs_hz, 6.0, impact_every=1, impact_floors=1.5, transients=False)
    hs = detect_shank_events(acc, rate, fs_hz).heel_strike_idx
    assert hs.size == contacts.size == 6
    offsets_s = _offsets_s(hs, contacts, fs_hz)
    impact = offsets_s[::3] * fs_hz
    assert np.all((impact >= 0) & (impact <= 1)), np.round(1000 * offsets_s[::3])
