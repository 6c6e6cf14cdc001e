"""Per-sensor bias standard errors and the "resolved to 20 %" rule (:mod:`gaitcore.uncertainty`)."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from gaitcore.conventions import Side
from gaitcore.estimators.best import BestEstimatorConfig
from gaitcore.pipeline import AnalysisConfig, SensorInput, SessionAnalysis, analyze_session
from gaitcore.simulate import SimulatedRecording, simulate, small_suite
from gaitcore.uncertainty import RESOLVED_SIGMAS, BiasUncertainty, bias_uncertainties

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
from accuracy import lengths_of


def _unc(value: float, std: float) -> BiasUncertainty:
    return BiasUncertainty(
        gyr_z_radps=value,
        gyr_z_std_radps=std,
        acc_mps2=np.array([value, -value]),
        acc_std_mps2=np.array([std, math.nan]),
        acc_source="knee constraint",
    )


def test_resolved_when_two_standard_errors_fit_in_the_fraction() -> None:
    assert RESOLVED_SIGMAS == 2.0
    assert _unc(0.1, 0.01).resolved(0.2) == {"b_gz": True, "b_ax": True, "b_ay": False}  # 0.02 ≤ 0.02; NaN
    assert _unc(-0.1, 0.0101).resolved(0.2)["b_ax"] is False
    assert _unc(-0.1, 0.0101).resolved(0.25)["b_ax"] is True
    assert _unc(0.0, 0.0).resolved(0.2)["b_gz"] is True  # an exact zero, known exactly
    assert _unc(0.0, 1e-9).resolved(0.2)["b_gz"] is False  # a tiny offset is never resolved to a fraction


def _analysis(sensors: int, method: str = "best") -> tuple[SimulatedRecording, SessionAnalysis]:
    rec = simulate(next(s for s in small_suite() if s.name.startswith("small-normal")), 3)
    inputs = {loc: SensorInput(s.acc_mps2, s.gyr_radps, s.clipped) for loc, s in rec.sensors.items()}
    config = AnalysisConfig(sensors=sensors, method=method)  # type: ignore[arg-type]
    return rec, analyze_session(rec.time_s, rec.sample_rate_hz, inputs, lengths_of(rec), config)


@pytest.mark.parametrize("sensors", [4, 3, 2])
def test_standard_errors_by_source_and_against_the_truth(sensors: int) -> None:
    """With a leg's shank and thigh the accelerometer biases' standard errors are the knee fit's; without,
    the smoother's. The estimates are the analysis's own, and the truth is within 3σ for every bias the
    estimator resolves (and b_ax of a lone shank, not observable, is never resolved)."""
    rec, analysis = _analysis(sensors)
    unc = bias_uncertainties(analysis)
    measured = {loc for loc, seg in analysis.segments.items() if not seg.predicted}
    assert set(unc) == measured
    k = int(analysis.time_s.shape[0]) - 1
    n_resolved = 0
    for loc, u in unc.items():
        seg = analysis.segments[loc]
        assert seg.estimate is not None
        assert seg.calibration is not None
        np.testing.assert_array_equal(u.acc_mps2, seg.estimate.bias_acc_mps2[k])
        assert u.gyr_z_radps == seg.estimate.bias_gyr_z_radps[k]
        side: Side = "left" if loc.startswith("left") else "right"
        with_knee = f"{side}_thigh" in measured and f"{side}_shank" in measured
        assert u.acc_source == ("knee constraint" if with_knee else "smoother")
        fit = analysis.knee_fits.get(side)
        if with_knee:
            assert fit is not None
            own = fit.bias_shank_std_mps2 if loc.endswith("shank") else fit.bias_thigh_std_mps2
            # the window mean's error, plus the random walk's drift off that mean at the last sample
            q = BestEstimatorConfig().acc_bias_rw_mps2_rthz
            window_s = fit.bias_fit_end_s - fit.bias_fit_start_s
            after_s = float(analysis.time_s[-1]) - fit.bias_fit_end_s
            assert window_s > 5.0
            assert after_s >= 0.0
            np.testing.assert_allclose(
                u.acc_std_mps2, np.sqrt(own**2 + q**2 * (window_s / 3.0 + after_s)), rtol=1e-12
            )
        R = seg.calibration.sensor_to_sagittal
        true_acc = (R @ rec.sensors[loc].acc_bias_mps2[k])[:2]
        true_gz = float((R @ rec.sensors[loc].gyr_bias_radps[k])[2])
        resolved = u.resolved(0.2)
        if not with_knee:
            assert not resolved["b_ax"]
        pairs = {
            "b_gz": (u.gyr_z_radps, u.gyr_z_std_radps, true_gz),
            "b_ax": (float(u.acc_mps2[0]), float(u.acc_std_mps2[0]), float(true_acc[0])),
            "b_ay": (float(u.acc_mps2[1]), float(u.acc_std_mps2[1]), float(true_acc[1])),
        }
        for name, (est, std, true) in pairs.items():
            assert math.isfinite(std), (loc, name)
            assert std > 0.0, (loc, name)
            if resolved[name]:
                n_resolved += 1
                assert abs(est - true) <= 3.0 * std, (loc, name, est, true, std)
    # not vacuous: measured 9 / 6 / 1 of the 12 / 9 / 6 biases resolved with 4 / 3 / 2 sensors
    assert n_resolved >= {4: 7, 3: 5, 2: 1}[sensors], n_resolved


def test_no_standard_errors_from_a_method_without_them() -> None:
    _, analysis = _analysis(4, method="paper")
    assert analysis.knee_fits == {}
    assert bias_uncertainties(analysis) == {}
