"""The vectorised thermal fixed point: convergence for steep μ(Θ), tolerance, per-point independence."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from plant.errors import ConvergenceError, ParameterError
from plant.friction import ConstantFriction, PiecewiseLinearFriction
from plant.thermal import CARTER_SATURATION, SHE_SATURATION, saturate, saturate_thermal

STEEP = PiecewiseLinearFriction(0.30, -0.18, 10.0, 30.0)   # drop 0.18 over 30 K


def _case(n, seed):
    rng = np.random.default_rng(seed)
    fx = rng.uniform(-3e6, 3e6, n)          # linear forces up to 100 × μN
    load = 1e5
    power = np.abs(fx) * rng.uniform(0.0, 0.05, n) * rng.uniform(5, 40, n)
    gain = rng.uniform(1e-3, 5e-3, n)   # K/W, wheel-rail ellipses at 5…40 m/s
    return fx, np.zeros(n), load, power, gain


def _residual(sol, power_lin, fx_lin, gain, bulk=0.0):
    # Θ − Θ_b − K P(Θ), P = (|F|/|F_lin|) P_lin
    return sol.temperature_rise - bulk - gain * power_lin * np.abs(sol.fx) / np.maximum(np.abs(fx_lin), 1e-300)


def test_steep_friction_converges_where_plain_iteration_oscillates():
    fx, fy, load, power, gain = _case(2000, 1)
    sol = saturate_thermal(fx, fy, load, power, gain, STEEP, SHE_SATURATION, xtol=1e-9)
    assert np.max(np.abs(_residual(sol, power, fx, gain))) < 1e-8
    np.testing.assert_allclose(sol.mu, STEEP(sol.temperature_rise), rtol=1e-14)
    # plain fixed-point iteration Θ ← K P(μ(Θ)) does not settle for many of these points
    theta = np.zeros_like(fx)
    for _ in range(200):
        theta = gain * power * np.abs(saturate(fx, fy, load, STEEP(theta), SHE_SATURATION).fx) / np.abs(fx)
    assert np.mean(np.abs(theta - sol.temperature_rise) > 1.0) > 0.05


def test_bulk_temperature_raises_theta_and_lowers_force():
    fx, fy, load, power, gain = _case(200, 2)
    cold = saturate_thermal(fx, fy, load, power, gain, STEEP, SHE_SATURATION)
    hot = saturate_thermal(fx, fy, load, power, gain, STEEP, SHE_SATURATION, theta_bulk=20.0)
    assert np.all(hot.temperature_rise >= cold.temperature_rise)
    assert np.all(np.abs(hot.fx) <= np.abs(cold.fx) + 1e-9)
    assert np.max(np.abs(_residual(hot, power, fx, gain, 20.0))) < 1e-5


def test_constant_friction_matches_isothermal():
    fx, fy, load, power, gain = _case(300, 3)
    th = saturate_thermal(fx, fy, load, power, gain, ConstantFriction(0.3), CARTER_SATURATION)
    iso = saturate(fx, fy, load, 0.3, CARTER_SATURATION)
    np.testing.assert_allclose(th.fx, iso.fx, rtol=1e-12)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 40))
def test_result_independent_of_other_points(seed, n):
    fx, fy, load, power, gain = _case(n, seed)
    whole = saturate_thermal(fx, fy, load, power, gain, STEEP, SHE_SATURATION)
    for i in range(n):
        one = saturate_thermal(fx[i], 0.0, load, power[i], gain[i], STEEP, SHE_SATURATION)
        assert float(one.fx) == pytest.approx(whole.fx[i], rel=1e-12, abs=1e-9)
        assert float(one.temperature_rise) == pytest.approx(whole.temperature_rise[i], abs=1e-6)


def test_large_arrays_are_processed_in_blocks_with_the_same_result():
    fx, fy, load, power, gain = _case(20000, 4)  # more than one block
    whole = saturate_thermal(fx, fy, load, power, gain, STEEP, SHE_SATURATION)
    part = saturate_thermal(fx[-500:], fy[-500:], load, power[-500:], gain[-500:], STEEP, SHE_SATURATION)
    np.testing.assert_allclose(whole.fx[-500:], part.fx, rtol=1e-12)


def test_iteration_limit_and_bad_bulk():
    fx, fy, load, power, gain = _case(50, 5)
    with pytest.raises(ConvergenceError, match="iterations"):
        saturate_thermal(fx, fy, load, power, gain, STEEP, SHE_SATURATION, xtol=1e-12, max_iter=1)
    with pytest.raises(ParameterError, match="theta_bulk"):
        saturate_thermal(fx, fy, load, power, gain, STEEP, SHE_SATURATION, theta_bulk=-1.0)
