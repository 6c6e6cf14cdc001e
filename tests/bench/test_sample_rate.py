"""Sample-rate estimation from the signals (bench/sample_rate.py): what it achieves, measured against truth.

The estimator is exact on simulated walks (≤ 2 % with the simulator's default sensor errors) but not on real
recordings with known rates (pd-fog APDM, 128 Hz: foot sensors −10 … +5 %, shank/thigh mostly no estimate) and
it gives no estimate at all on HuGaDB (clipping, accelerometers far from 1 g). That is worse than HuGaDB's
nominal 58 Hz (±4 %), so the importer keeps the assumption; the real-data tests below pin that measured
behaviour (tighten them if the method improves, and only then integrate it).
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pytest

from gaitcore.errors import NotEnoughGaitError, SignalError
from gaitcore.simulate import GaitScenario, simulate

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))

from sample_rate import estimate_sample_rate, sensor_sample_rate, stride_windows

DATA = Path(__file__).resolve().parents[2] / ".." / "shared" / "data"
APDM = sorted((DATA / "pd-fog-apdm").glob("*.csv.gz"))
HUGADB = sorted((DATA / "hugadb").glob("HuGaDB_v1_walking_*.txt"))


def own_calibration(acc: np.ndarray, gyr: np.ndarray) -> tuple[float, np.ndarray]:
    """Gravity reading and gyro bias from the quietest 5 % of the samples (what a caller without a calibration has)."""
    quiet = np.linalg.norm(gyr, axis=1)
    q = quiet < np.quantile(quiet, 0.05)
    return float(np.median(np.linalg.norm(acc[q], axis=1))), np.median(gyr[q], axis=0)


def estimate(sensors: Sequence[tuple[np.ndarray, np.ndarray, np.ndarray | None]], nominal_hz: float) -> float:
    cal = [own_calibration(a, g) for a, g, _ in sensors]
    return estimate_sample_rate(
        sensors, nominal_hz, gravity_mps2=[c[0] for c in cal], gyr_bias_radps=[c[1] for c in cal]
    ).rate_hz


@pytest.mark.parametrize("fs", [50.0, 58.0, 100.0])
def test_simulated_walk_rate_recovered(fs: float) -> None:
    # Default simulator errors (biases, drift, noise, impacts, saturation); search centred 3 % off the truth.
    rec = simulate(GaitScenario(name="rate", sample_rate_hz=fs, kind="normal", walk_distance_m=40.0), seed=2)
    sensors = [(s.acc_mps2, s.gyr_radps, s.clipped) for s in rec.sensors.values()]
    rate = estimate(sensors, 0.97 * fs)
    assert abs(rate / fs - 1.0) <= 0.02  # measured: +1.6 %, +1.6 %, +0.5 %


def test_result_reports_spread_and_sensors() -> None:
    rec = simulate(
        GaitScenario(name="rate", sample_rate_hz=58.0, kind="normal", walk_distance_m=40.0), seed=2
    )
    sensors = [(s.acc_mps2, s.gyr_radps, s.clipped) for s in rec.sensors.values()]
    cal = [own_calibration(a, g) for a, g, _ in sensors]
    r = estimate_sample_rate(
        sensors, 58.0, gravity_mps2=[c[0] for c in cal], gyr_bias_radps=[c[1] for c in cal]
    )
    finite = [x for x in r.per_sensor_rate_hz if np.isfinite(x)]
    assert len(r.per_sensor_rate_hz) == 4
    assert len(finite) >= 3
    assert r.spread_hz == pytest.approx(max(finite) - min(finite))
    assert r.n_strides >= 4 * 8


def test_clipped_strides_are_dropped() -> None:
    rec = simulate(
        GaitScenario(name="rate", sample_rate_hz=58.0, kind="normal", walk_distance_m=40.0), seed=2
    )
    s = rec.sensors["left_shank"]
    a, _ = stride_windows(s.gyr_radps, 58.0)
    clipped = np.zeros(s.acc_mps2.shape[0], bool)
    clipped[a[:5] + 3] = True
    a2, e2 = stride_windows(s.gyr_radps, 58.0, clipped)
    assert a2.size == a.size - 5
    assert not any(clipped[x:y].any() for x, y in zip(a2, e2, strict=True))


def test_bad_input() -> None:
    with pytest.raises(SignalError, match=r"\(n, 3\)"):
        sensor_sample_rate(
            np.zeros((10, 2)), np.zeros((10, 2)), 58.0, gravity_mps2=9.81, gyr_bias_radps=np.zeros(3)
        )
    with pytest.raises(SignalError, match="clipped"):
        sensor_sample_rate(
            np.zeros((10, 3)),
            np.zeros((10, 3)),
            58.0,
            gravity_mps2=9.81,
            gyr_bias_radps=np.zeros(3),
            clipped=np.zeros(9, bool),
        )
    still = np.tile([0.0, 0.0, 9.81], (2000, 1))
    with pytest.raises(NotEnoughGaitError, match="stride windows"):
        sensor_sample_rate(still, np.zeros((2000, 3)), 58.0, gravity_mps2=9.81, gyr_bias_radps=np.zeros(3))
    with pytest.raises(NotEnoughGaitError):
        estimate_sample_rate(
            [(still, np.zeros((2000, 3)), None)], 58.0, gravity_mps2=[9.81], gyr_bias_radps=[np.zeros(3)]
        )


@pytest.mark.skipif(
    not APDM, reason="../shared/data/pd-fog-apdm is absent (real recordings are not in the repository)"
)
def test_apdm_known_rate_measured_accuracy() -> None:
    """Timestamps withheld, true 128 Hz. Feet only (shank/thigh mostly find no zero crossing).

    Measured: +1.2, −2.3, −10.2, +5.1 % — not better than a ±4 % nominal assumption, hence not integrated.
    """
    from gaitlab.importers.load import load_recording

    errors = []
    for f in APDM:
        rec = load_recording(f)
        feet = [rec.sensors[k] for k in ("left_foot", "right_foot")]
        rate = estimate([(s.acc_mps2, s.gyr_radps, s.clipped) for s in feet], 0.97 * 128.0)
        errors.append(rate / 128.0 - 1.0)
    assert max(abs(e) for e in errors) <= 0.12


@pytest.mark.skipif(
    not HUGADB, reason="../shared/data/hugadb is absent (real recordings are not in the repository)"
)
def test_hugadb_gives_no_estimate_and_import_keeps_the_assumption() -> None:
    from gaitlab.importers.load import load_recording

    for f in HUGADB:
        rec = load_recording(f)
        sensors = [(s.acc_mps2, s.gyr_radps, s.clipped) for s in rec.sensors.values()]
        with pytest.raises(NotEnoughGaitError):
            estimate(sensors, 58.0)
        assert rec.sample_rate_hz == 58.0
        assert any("sample rate ASSUMED" in w for w in rec.warnings)
