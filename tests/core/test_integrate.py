"""gaitcore.integrate: the cubic (four-point) integration rule of rates and accelerations — analytic oracles."""

from __future__ import annotations

import numpy as np
import pytest

from gaitcore.integrate import add_trapezoid_correction, cumulative_integral, interval_integrals


def test_exact_for_cubics_on_every_interval() -> None:
    fs = 50.0
    t = np.arange(60) / fs
    y = 2.0 - 3.0 * t + 5.0 * t**2 - 4.0 * t**3
    got = cumulative_integral(y, 1.0 / fs)
    exact = 2.0 * t - 1.5 * t**2 + 5.0 / 3.0 * t**3 - t**4
    assert got[0] == 0.0
    # the end intervals too (the one-sided four-point rule)
    np.testing.assert_allclose(np.diff(got), np.diff(exact), atol=1e-12)
    np.testing.assert_allclose(cumulative_integral(y[:4], 1.0 / fs), exact[:4], atol=1e-12)


@pytest.mark.parametrize("fs", [50.0, 100.0])
def test_fourth_order_on_a_swing_like_rate(fs: float) -> None:
    """A 2 Hz swing with its harmonics (≈ a shank's rate): the angle, end intervals included, to a fifth of the
    trapezoid's error, and the error falls 16-fold when the rate doubles (fourth order) where the trapezoid's
    falls 4-fold."""

    def errors(rate_hz: float) -> tuple[float, float]:
        t = np.arange(round(3.0 * rate_hz)) / rate_hz
        w = 2 * np.pi * 2.0
        angle = 0.4 * np.sin(w * t) + 0.1 * np.sin(3 * w * t + 0.5)
        rate = 0.4 * w * np.cos(w * t) + 0.3 * w * np.cos(3 * w * t + 0.5)
        got = cumulative_integral(rate, 1.0 / rate_hz) + angle[0]
        trap = np.concatenate(([0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) / rate_hz))) + angle[0]

        def err(x: np.ndarray) -> float:
            return float(np.max(np.abs(x - angle)))

        e_cubic, e_trap = err(got), err(trap)
        return e_cubic, e_trap

    e_cubic, e_trap = errors(fs)
    assert e_cubic < 0.2 * e_trap
    e_cubic2, e_trap2 = errors(2 * fs)
    assert 12.0 < e_cubic / e_cubic2 < 20.0
    assert 3.0 < e_trap / e_trap2 < 5.0


def test_closer_than_scipys_cumulative_simpson() -> None:
    """Independent reference: scipy's Simpson rule (a quadratic per interval) against the cubic here, on a 7 Hz
    component at 50 Hz (a shank's heel-strike band) — the reason the rule is written here."""
    from scipy.integrate import cumulative_simpson

    dt = 1.0 / 50.0
    t = np.arange(500) * dt
    w = 2 * np.pi * 7.0
    y = np.cos(w * t + 0.3)
    exact = (np.sin(w * t + 0.3) - np.sin(0.3)) / w
    ours = np.abs(np.diff(cumulative_integral(y, dt)) - np.diff(exact))
    simpson = np.abs(np.diff(cumulative_simpson(y, dx=dt, initial=0.0)) - np.diff(exact))
    assert ours.max() < 0.5 * simpson.max()
    assert (
        np.abs(cumulative_integral(y, dt) - exact).max()
        < np.abs(cumulative_simpson(y, dx=dt, initial=0.0) - exact).max()
    )


def test_columns_and_short_inputs() -> None:
    y = np.column_stack([np.ones(10), np.arange(10.0)])
    got = cumulative_integral(y, 0.5)
    np.testing.assert_allclose(got[:, 0], 0.5 * np.arange(10))
    np.testing.assert_allclose(got[:, 1], 0.5 * 0.5 * np.arange(10.0) ** 2)  # exact for a line
    np.testing.assert_allclose(cumulative_integral(np.array([1.0, 3.0]), 1.0), [0.0, 2.0])  # trapezoid
    assert cumulative_integral(np.array([4.0]), 1.0).tolist() == [0.0]
    assert interval_integrals(np.array([4.0]), 1.0).shape == (0,)


def test_trapezoid_correction_is_the_difference_of_the_rules() -> None:
    y = np.random.default_rng(3).standard_normal(40)
    increments = 0.5 * (y[1:] + y[:-1]) * 0.02
    twice = np.concatenate([increments, [0.5]])  # (n,) like the estimator's increments; the last left alone
    add_trapezoid_correction(y, 0.02, increments, twice)
    np.testing.assert_allclose(increments, interval_integrals(y, 0.02), atol=1e-15)
    np.testing.assert_allclose(twice[:-1], increments, atol=0.0)
    assert twice[-1] == 0.5
    constant = np.full(9, 0.14)
    add_trapezoid_correction(np.full(10, 7.0), 0.02, constant)
    assert np.all(constant == 0.14)
    short = np.ones(2)
    add_trapezoid_correction(np.ones(3), 0.02, short)
    assert short.tolist() == [1.0, 1.0]
