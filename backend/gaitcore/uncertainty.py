"""How well an analysis determined each sensor's biases: standard errors, and whether a bias is resolved.

A bias is *observable* or not by the structure of the problem (``gaitcore.estimators.best``: the component
across gravity needs the knee constraint). Whether one recording determined it to a given precision is a
second question, answered per sensor by the estimator's own standard errors:

- ``b_ax``, ``b_ay`` of a leg with both sensors: the knee-constraint fit's cluster-robust sandwich
  (:func:`gaitcore.knee.knee_bias_std_mps2`; the fit's bias is the smoother's start value, held by a tight
  prior). That is the error of the bias's mean over the fit's window (the first
  ``KNEE_FIT_WINDOW_WALKING_S`` of walking, T long); a bias that drifts as the estimator's own random walk
  (``q = BestEstimatorConfig.acc_bias_rw_mps2_rthz``) is off that mean at a sample Δt after the window's
  end by a variance ``q²(T/3 + Δt)``, which is added;
- ``b_gz``, and ``b_ax``, ``b_ay`` of a sensor without the constraint: the smoother's posterior standard
  deviation (:meth:`gaitcore.estimators.best.BestEstimator.estimate_detailed`), which includes the model's
  random walk of the bias since the data last pinned it.

A bias is **resolved** to a fraction f when ``RESOLVED_SIGMAS · std ≤ f · |estimate|``: its ≈ 95 % interval
lies within f of the value. How often 2σ covers the error on the simulated suite: ``bench/accuracy.py`` and
``docs/observer.md`` ("Measurements behind the code's constants").
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from gaitcore.conventions import Location, Side
from gaitcore.estimators.base import get_estimator
from gaitcore.pipeline import SessionAnalysis
from gaitcore.types import FloatArray

RESOLVED_SIGMAS = 2.0
"""A bias is resolved to a fraction f when this many standard errors are within f of its |estimate|."""

AccSource = Literal["knee constraint", "smoother"]


@dataclass(frozen=True)
class BiasUncertainty:
    """One sensor's bias estimates at the last analysed sample with their standard errors.

    Parameters
    ----------
    gyr_z_radps, gyr_z_std_radps : float
        The sagittal gyro bias b_gz and its standard error, rad/s.
    acc_mps2, acc_std_mps2 : (2,) float64
        The accelerometer biases (b_ax, b_ay) in the sagittal sensor frame and their standard errors, m/s²
        (NaN: not estimated, e.g. a knee fit with too few blocks).
    acc_source : {"knee constraint", "smoother"}
        Where ``acc_std_mps2`` comes from (module docstring).
    """

    gyr_z_radps: float
    gyr_z_std_radps: float
    acc_mps2: FloatArray
    acc_std_mps2: FloatArray
    acc_source: AccSource

    def components(self) -> dict[str, tuple[float, float]]:
        """``{"b_gz", "b_ax", "b_ay"}`` → (estimate, standard error), in rad/s and m/s²."""
        return {
            "b_gz": (self.gyr_z_radps, self.gyr_z_std_radps),
            "b_ax": (float(self.acc_mps2[0]), float(self.acc_std_mps2[0])),
            "b_ay": (float(self.acc_mps2[1]), float(self.acc_std_mps2[1])),
        }

    def resolved(self, fraction: float = 0.2) -> dict[str, bool]:
        """``{"b_gz", "b_ax", "b_ay"}`` → whether that bias is resolved to ``fraction`` of its value."""
        return {
            name: math.isfinite(std) and RESOLVED_SIGMAS * std <= fraction * abs(value)
            for name, (value, std) in self.components().items()
        }


def bias_uncertainties(analysis: SessionAnalysis) -> dict[Location, BiasUncertainty]:
    """The measured sensors' biases with standard errors at the analysis's last sample.

    Re-runs the estimator's detailed pass on each sensor's signals (the analysis keeps only the plain
    estimates), so it costs about one more analysis.

    Parameters
    ----------
    analysis : SessionAnalysis

    Returns
    -------
    dict of location → BiasUncertainty
        The measured sensors'; empty for an estimator without ``estimate_detailed`` (only ``best`` has it).
    """
    estimator = get_estimator(analysis.method)
    detailed = getattr(estimator, "estimate_detailed", None)
    if detailed is None:
        return {}
    out: dict[Location, BiasUncertainty] = {}
    for loc, seg in analysis.segments.items():
        if seg.predicted or seg.signals is None or seg.estimate is None:
            continue
        side: Side = "left" if loc.startswith("left") else "right"
        fit = analysis.knee_fits.get(side)
        knee_bias = knee_std = None
        if fit is not None:
            shank = loc.endswith("shank")
            knee_bias = fit.bias_shank_mps2 if shank else fit.bias_thigh_mps2
            knee_std = fit.bias_shank_std_mps2 if shank else fit.bias_thigh_std_mps2
        result = detailed(seg.signals, acc_bias_mps2=knee_bias)
        k = -1
        if knee_std is not None and fit is not None:
            window_s = fit.bias_fit_end_s - fit.bias_fit_start_s
            after_s = max(0.0, float(seg.signals.time_s[k]) - fit.bias_fit_end_s)
            rw = float(getattr(getattr(estimator, "config", None), "acc_bias_rw_mps2_rthz", 0.0))
            knee_std = np.sqrt(np.asarray(knee_std) ** 2 + rw**2 * (window_s / 3.0 + after_s))
        out[loc] = BiasUncertainty(
            gyr_z_radps=float(seg.estimate.bias_gyr_z_radps[k]),
            gyr_z_std_radps=float(result.bias_gyr_z_std_radps[k]),
            acc_mps2=np.array(seg.estimate.bias_acc_mps2[k], dtype=np.float64),
            acc_std_mps2=np.array(
                knee_std if knee_std is not None else result.bias_acc_std_mps2[k], dtype=np.float64
            ),
            acc_source="knee constraint" if knee_std is not None else "smoother",
        )
    return out
