"""Gain design: certificates re-checked numerically, the printed LMI's infeasibility, discrete checks, cache."""

from __future__ import annotations

import math
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from gaitcore.conventions import G_MPS2
from gaitcore.errors import ConfigurationError
from gaitcore.lmi import (
    A_FULL,
    C_FULL,
    E_FULL,
    LmiDesignConfig,
    RegionSpec,
    design_gains,
    lmi_solve_count,
    sector_bounds,
)

RATES_HZ = (50.0, 100.0, 128.0, 200.0)


def test_sector_bounds_match_the_jacobian_of_h() -> None:
    lo, hi = math.radians(-80.0), math.radians(-6.0)
    M, N = sector_bounds(lo, hi)
    phi = np.linspace(lo, hi, 10001)
    np.testing.assert_allclose(M, [G_MPS2 * np.cos(phi).min(), (-G_MPS2 * np.sin(phi)).min()], atol=1e-6)
    np.testing.assert_allclose(N, [G_MPS2 * np.cos(phi).max(), (-G_MPS2 * np.sin(phi)).max()], atol=1e-6)
    # Across 0, ∂h1/∂φ = G cos φ peaks at G.
    M0, N0 = sector_bounds(-0.2, 0.1)
    assert N0[0] == pytest.approx(G_MPS2)
    assert M0[1] < 0.0 < N0[1]  # h2 is not monotonic there


@pytest.mark.parametrize("rate_hz", RATES_HZ)
def test_feasible_design_is_certified_in_every_region(rate_hz: float) -> None:
    gains = design_gains(LmiDesignConfig(), rate_hz)
    assert gains.success, gains.reason
    assert [d.region.name for d in gains.designs] == ["R1", "R2", "R3"]
    for d in gains.designs:
        assert d.status == "optimal"
        assert d.verified_margin < 0.0
        assert d.lyapunov_grid_margin < 0.0
        assert d.discrete_spectral_radius < 1.0
        assert d.discrete_lyapunov_margin < 0.0
        assert np.all(d.multipliers >= 0.0)
        assert np.all(np.isfinite(d.gain))
        # b_ay is never estimated by the certified design.
        np.testing.assert_array_equal(d.gain[2], 0.0)


def test_region_structure_matches_the_notes() -> None:
    r1, r2, r3 = design_gains(LmiDesignConfig(), 100.0).designs
    assert r1.state_indices == (0, 1, 3)
    assert r1.output_indices == (0, 1)
    assert r2.state_indices == (0, 3)
    assert r2.output_indices == (0,)
    # R2 uses y1 only and holds b_ax.
    np.testing.assert_array_equal(r2.gain[:, 1], 0.0)
    np.testing.assert_array_equal(r2.gain[1], 0.0)
    # R1 and R3 are mirror images (φ → −φ flips h2's slope): same gains up to the y2 column's sign.
    np.testing.assert_allclose(r3.gain[:, 0], r1.gain[:, 0], rtol=1e-4, atol=1e-6)
    np.testing.assert_allclose(r3.gain[:, 1], -r1.gain[:, 1], rtol=1e-4, atol=1e-6)


def test_certificate_rechecked_independently_on_random_jacobians() -> None:
    """V̇ + σV < 0 for V = x̃ᵀPx̃ and any constant Jacobian in the sector, from first principles."""
    config = LmiDesignConfig()
    rng = np.random.default_rng(1)
    for d in design_gains(config, 100.0).designs:
        S, out_idx = list(d.state_indices), list(d.output_indices)
        A = A_FULL[np.ix_(S, S)]
        C = C_FULL[np.ix_(out_idx, S)]
        E = E_FULL[:, S]
        L = d.gain[np.ix_(S, out_idx)]
        P = d.lyapunov_matrix
        for _ in range(200):
            J = rng.uniform(d.sector_lower_mps2, d.sector_upper_mps2).reshape(-1, 1)
            F = A - L @ (C + J @ E)
            Q = F.T @ P + P @ F + config.sigma_per_s * P
            assert np.max(np.linalg.eigvalsh(0.5 * (Q + Q.T))) < 0.0


def test_printed_formulation_is_infeasible_with_the_unobservable_mode_as_reason() -> None:
    gains = design_gains(LmiDesignConfig(formulation="printed"), 100.0)
    assert not gains.success
    for d in gains.designs:
        assert not d.success
        assert d.status == "infeasible"
        assert "unobservable" in d.reason
        assert "printed LMI (24) infeasible" in d.reason
        assert d.state_indices == (0, 1, 2, 3)
        np.testing.assert_array_equal(d.gain, 0.0)
    # The argument itself: x̃ = (1, −j1, −j2, 0) is invisible to (A, C + J E) for any J in R1's sector.
    r1 = gains.designs[0]
    J = (0.5 * (r1.sector_lower_mps2 + r1.sector_upper_mps2)).reshape(-1, 1)
    x = np.array([1.0, -J[0, 0], -J[1, 0], 0.0])
    np.testing.assert_allclose((C_FULL + J @ E_FULL) @ x, 0.0, atol=1e-12)
    np.testing.assert_allclose(A_FULL @ x, 0.0, atol=1e-12)
    assert "(+1.000, " in r1.reason


def test_non_monotonic_output_is_reported_not_solved() -> None:
    bad = RegionSpec("R2both", math.radians(-10.0), math.radians(10.0), outputs=(0, 1), states=(0, 1, 3))
    d = design_gains(LmiDesignConfig(regions=(bad,)), 100.0).designs[0]
    assert not d.success
    assert "not monotonic" in d.reason


def test_config_validation() -> None:
    with pytest.raises(ConfigurationError):
        LmiDesignConfig(regions=(RegionSpec("a", -1.0, -0.5), RegionSpec("b", -0.4, 0.3, outputs=(0,))))
    with pytest.raises(ConfigurationError):
        RegionSpec("x", 0.2, 0.1)
    with pytest.raises(ConfigurationError):
        RegionSpec("x", -0.2, 0.1, states=(1, 3))
    with pytest.raises(ConfigurationError):
        design_gains(LmiDesignConfig(), 0.0)


def test_switch_boundaries_are_the_overlap_midpoints() -> None:
    config = LmiDesignConfig()
    np.testing.assert_allclose(config.switch_boundaries_rad, np.radians([-8.0, 8.0]))
    np.testing.assert_allclose(config.overlap_half_widths_rad, np.radians([2.0, 2.0]))


def test_gains_are_cached_per_config_and_rate() -> None:
    config = LmiDesignConfig(sigma_per_s=0.4499)  # a key no other test uses
    first = design_gains(config, 100.0)
    solves = lmi_solve_count()
    assert design_gains(config, 100.0) is first
    assert design_gains(LmiDesignConfig(sigma_per_s=0.4499), 100.0) is first  # equal frozen config
    assert lmi_solve_count() == solves
    # Another rate re-runs only the numpy checks when the continuous design already passes there.
    other = design_gains(config, 128.0)
    assert other is not first
    assert lmi_solve_count() == solves
    assert other.success
    with pytest.raises(ValueError, match="read-only"):
        first.designs[0].gain[0, 0] = 1.0


def test_cold_design_in_a_fresh_interpreter() -> None:
    """The design works from a cold start (cvxpy imported lazily inside it); its time is bench/speed.py's."""
    code = textwrap.dedent(
        """
        import time
        t0 = time.perf_counter()
        from gaitcore.lmi import design_gains, LmiDesignConfig
        g = design_gains(LmiDesignConfig(), 100.0)
        print(time.perf_counter() - t0, g.design_time_s, g.success)
        """
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=60)
    _total_s, design_s, ok = out.stdout.split()
    assert ok == "True"
    assert float(design_s) > 0.0
