"""Peak seeking against the oracle in the plant-only closed loop, and the dither slope estimator.

The oracle is the same controller handed the true peak creepage (Drive.peak) as its setpoint
(``closed_loop.run(oracle=True)``): ratios are mean force of the peak search / mean force of the oracle run,
same seed, same plant, whole run. Targets from the issue: >= 97 % in the dry start (also from kappa_init 0.025
and 0.07), >= 95 % on a damp rail (mu 0.25), >= 93 % through the low-adhesion patch (mu 0.35 -> 0.10 -> 0.35),
estimator mu RMS <= 0.02 once moving, no spell above 3x the optimal creepage longer than 0.5 s.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from closed_loop import run
from controller.estimator import (DitherSlopeState, dither_lag_steps, dither_slope, dither_slope_init,
                                 dither_slope_step)
from controller.params import EstimatorParams, SlipControllerParams, uniform_shape_search
from controller.slip_controller import ControllerInputs, SlipController
from plant.drive import DRY_RAIL, RailState

EST = EstimatorParams()
LAG = dither_lag_steps(0.4, EST.dt)
LOW = RailState(friction=0.10)


def _patch_rail(t: float) -> RailState:
    return LOW if 3.0 <= t < 6.0 else DRY_RAIL


def _longest_spell(r: dict[str, np.ndarray]) -> float:
    """Longest time [s] with the true creepage above 3x the true optimal creepage."""
    longest = cur = 0
    for over in r["creepage"] > 3.0 * r["peak_xi"]:
        cur = cur + 1 if over else 0
        longest = max(longest, cur)
    return longest * 0.005


def _mu_rms(r: dict[str, np.ndarray]) -> float:
    moving = r["speed"] > 1.0
    return float(np.sqrt(np.mean((r["mu_est"][moving] - r["mu"][moving]) ** 2)))


@pytest.fixture(scope="module")
def dry() -> tuple[dict, dict]:
    kw = dict(seed=21, demand=lambda t: 40e3 * min(1.0, 0.5 + t))
    return run(10.0, **kw), run(10.0, oracle=True, **kw)


@pytest.fixture(scope="module")
def patch() -> tuple[dict, dict]:
    kw = dict(seed=31, rail=_patch_rail, speed0=10.0)
    return run(12.0, **kw), run(12.0, oracle=True, **kw)


def test_dry_start_reaches_the_oracle(dry) -> None:
    seek, oracle = dry
    ratio = float(np.mean(seek["force"]) / np.mean(oracle["force"]))
    print(f"dry start: force ratio to oracle {ratio:.4f}, mu RMS {_mu_rms(seek):.4f}")
    assert ratio >= 0.97                      # target met (measured 0.994 with seed 21; 0.997 since H3)
    assert _mu_rms(seek) <= 0.02
    assert _longest_spell(seek) <= 0.5


def test_adhesion_patch_against_the_oracle(patch) -> None:
    seek, oracle = patch
    ratio = float(np.mean(seek["force"]) / np.mean(oracle["force"]))
    spell = _longest_spell(seek)
    print(f"adhesion patch: force ratio to oracle {ratio:.4f}, longest spell {spell:.3f} s, "
          f"mu RMS {_mu_rms(seek):.4f}")
    assert ratio >= 0.93                      # target met (measured 0.948 with seed 31; 0.998 since H3)
    assert spell <= 0.5
    assert _mu_rms(seek) <= 0.02
    low = (seek["t"] > 3.5) & (seek["t"] < 6.0)     # the setpoint follows the low peak (0.51 %) down
    assert np.median(seek["setpoint"][low]) < 2.0 * np.median(seek["peak_xi"][low])


DAMP = RailState(friction=0.25)


def _ratio(seek: dict, oracle: dict) -> float:
    return float(np.mean(seek["force"]) / np.mean(oracle["force"]))


def _with_kappa(kappa_init: float) -> SlipController:
    p = uniform_shape_search(SlipControllerParams())
    return SlipController(replace(p, peak=replace(p.peak, kappa_init=kappa_init)))


@pytest.mark.parametrize("kappa_init", [0.025, 0.07])
def test_dry_start_is_robust_to_the_initial_setpoint(dry, kappa_init: float) -> None:
    """Before: 0.957 of the oracle from kappa_init 0.025 (the search held in its deadband at low speed)."""
    seek = run(10.0, seed=21, demand=lambda t: 40e3 * min(1.0, 0.5 + t), controller=_with_kappa(kappa_init))
    ratio = _ratio(seek, dry[1])
    print(f"dry start from kappa_init {kappa_init}: force ratio to oracle {ratio:.4f}")
    assert ratio >= 0.97                      # target met (measured 0.984 from 0.025, 0.996 from 0.07, seed 21)
    assert _mu_rms(seek) <= 0.02
    assert _longest_spell(seek) <= 0.5


@pytest.mark.parametrize("seed", [3, 21, 44])
def test_damp_rail_start_against_the_oracle(seed: int) -> None:
    """mu 0.25 from standstill. Before: 0.843 of the oracle (seed 21; the setpoint stuck at 0.6x the peak), and
    0.903 with seed 3 at the time of the issue's target (>= 0.95). Measured now over seeds 1-8, 21, 44: 0.985
    (seed 3) to 0.996, mu RMS 0.0025-0.0027, longest spell beyond 3x the optimum 0.03-0.06 s."""
    kw = dict(seed=seed, demand=lambda t: 40e3 * min(1.0, 0.5 + t), rail=lambda t: DAMP)
    seek, oracle = run(10.0, **kw), run(10.0, oracle=True, **kw)
    ratio = _ratio(seek, oracle)
    print(f"damp start, seed {seed}: force ratio to oracle {ratio:.4f}, spell {_longest_spell(seek):.3f} s")
    assert ratio >= 0.98                      # the target: >= 0.95
    assert _mu_rms(seek) <= 0.004             # target <= 0.02
    assert _longest_spell(seek) <= 0.1        # target <= 0.5 s


def test_traction_comes_back_after_the_patch(patch) -> None:
    """The 2 s after the return to dry rail (t 6..8 s). Before: 0.77 of the oracle (kappa climbed back too
    slowly after the macro-slip recovery had lowered it); measured 1.04 with seed 31."""
    seek, oracle = patch
    back = (seek["t"] > 6.0) & (seek["t"] <= 8.0)
    ratio = float(np.mean(seek["force"][back]) / np.mean(oracle["force"][back]))
    print(f"after the patch: force ratio to oracle {ratio:.4f}")
    assert ratio >= 0.95


def test_setpoint_search_runs_in_log_creepage() -> None:
    """In the deadband the probe climbs at probe_rate * setpoint on a non-negative estimate (at walking pace:
    the creepage's std, 1 %, above the dither's amplitude) and falls at probe_down_rate * setpoint on a
    negative one; a confident slope moves it at gain * (elasticity - target) in log-creepage, within +-rate:
    the same relative rate at 2 % and at 12 %, whatever the creepage's std."""
    from controller.slip_controller import _peak_rate
    params = SlipControllerParams()
    pk = params.peak
    assert _peak_rate(0.3, -1.0, 5.0, 0.015, 0.01, params) == pytest.approx(-pk.probe_down_rate * 0.015)
    assert _peak_rate(0.3, 1.0, 5.0, 0.015, 0.01, params) == pytest.approx(pk.probe_rate * 0.015)
    assert _peak_rate(0.3, -20.0, 5.0, 0.015, 0.01, params) == pytest.approx(-pk.rate * 0.015)
    elasticity = 0.5 * 0.02 / 0.25
    for xi_std in (1e-4, 0.01):
        assert _peak_rate(0.25, 0.5, 0.1, 0.02, xi_std, params) == pytest.approx(
            pk.gain * (elasticity - pk.target_elasticity) * 0.02)
        assert _peak_rate(0.25, 0.5 / 6, 0.01, 0.12, xi_std, params) / 0.12 == pytest.approx(
            _peak_rate(0.25, 0.5, 0.1, 0.02, xi_std, params) / 0.02)


def test_the_probe_climbs_only_where_the_dither_is_lost_or_the_peak_far() -> None:
    """PeakSeekingParams.probe_noise: on an uncertain positive slope (0.5 +- 1) at a 10 % set point on the wet
    top (mu 0.25: elasticity 0.05 x 0.10 / 0.25 = 0.02) the probe climbs at walking pace (the creepage's std 1.5 %,
    above the dither's 1 %) and holds at speed (std 0.1 %), where the dither will tell; at speed it still
    climbs far below the peak (leaves at 30 m/s: 1.0 +- 1.5 at 1.9 %, mu 0.097: elasticity 0.2, above twice
    the target); probe_noise 0 climbs everywhere, as before; a negative estimate probes down everywhere."""
    from controller.slip_controller import _peak_rate
    params = SlipControllerParams()
    pk = params.peak
    assert _peak_rate(0.25, 0.05, 1.0, 0.10, 0.015, params) == pytest.approx(pk.probe_rate * 0.10)
    assert _peak_rate(0.25, 0.05, 1.0, 0.10, 0.001, params) == 0.0
    assert _peak_rate(0.097, 1.0, 1.5, 0.019, 0.001, params) == pytest.approx(pk.probe_rate * 0.019)
    assert _peak_rate(0.097, 0.25, 1.5, 0.019, 0.001, params) == 0.0          # elasticity 0.05: near the top
    everywhere = replace(params, peak=replace(pk, probe_noise=0.0))
    assert _peak_rate(0.25, 0.05, 1.0, 0.10, 0.001, everywhere) == pytest.approx(pk.probe_rate * 0.10)
    assert _peak_rate(0.25, -0.05, 1.0, 0.10, 0.001, params) == pytest.approx(-pk.probe_down_rate * 0.10)


def test_the_climb_follows_the_wheel_only_where_the_dither_is_lost_and_the_wheel_is_held() -> None:
    """probe_follow: the set point 2.5 %, the wheel at 6 % (its lower bound), the creepage std 1 % (walking
    pace), the creepage estimate within 1 % over the last half dither period (the wet start's wheel held by
    the low-speed loop): the climb follows on an uncertain slope of either sign (at walking pace its sign is
    the noise's: -0.1 +- 1.9 on the wet start with seed 1); not when any one condition fails (a wheel
    spinning up from 2 % to 11 % in the window: default-v2's dry start), nor in the one-shape tuning or with
    the rule off."""
    from controller.slip_controller import _follows
    params = SlipControllerParams()

    def ring(spread: float) -> DitherSlopeState:
        """A full ring of creepage estimates spread over ``spread`` [-] (inf: not yet full)."""
        if spread == float("inf"):
            return dither_slope_init(4)
        xi = 0.06 + spread * np.array([0.0, 0.4, 1.0, 0.7])
        return DitherSlopeState(history=np.column_stack([np.zeros(4), xi, np.full(4, 0.25)]), count=4)

    base = dict(setpoint=0.025, xi_low=0.06, xi_std=0.01, ring=ring(0.01), slope=0.1, slope_std=1.0)
    assert _follows(**base, params=params)
    assert _follows(**{**base, "slope": -0.1}, params=params)
    for change in ({"xi_std": 0.001, "ring": ring(0.001)},   # at speed: the dither is seen, the slope will tell
                   {"xi_low": 0.027},                 # within the dither's high level: the loop holds it
                   {"ring": ring(0.09)},              # the wheel spins up: not held
                   {"ring": ring(float("inf"))},      # the window not yet full
                   {"slope": -2.0},                   # a confidently falling slope: beyond the peak
                   {"slope": 2.0}):                   # a confident slope: the gradient rule moves it
        assert not _follows(**{**base, **change}, params=params), change
    assert not _follows(**base, params=uniform_shape_search(params))
    assert not _follows(**base, params=replace(params, peak=replace(params.peak, probe_follow=False)))


def test_the_ring_range_is_the_creepage_spread_of_a_full_window() -> None:
    """dither_ring_range: inf until half a dither period of active steps is in the ring, then the range of
    the creepage estimates in it; an inactive step empties the ring."""
    from controller.estimator import dither_ring_range
    est = EstimatorParams()
    state = dither_slope_init(4)
    for k, xi in enumerate((0.05, 0.06, 0.055, 0.052, 0.058)):
        assert dither_ring_range(state) == (float("inf") if k < 4 else pytest.approx(0.01))
        state = dither_slope_step(state, 0.0, xi, 0.25, est)
    assert dither_ring_range(state) == pytest.approx(0.008)
    assert dither_ring_range(dither_slope_step(state, 0.0, 0.05, 0.25, est, active=False)) == float("inf")


def test_oracle_setpoint_is_used_as_given() -> None:
    ctrl = SlipController()
    for k in range(50):
        out = ctrl.step(ControllerInputs(wheel_speed=20.2 + 1e-3 * k, motor_torque=30e3, ground_speed=10.0,
                                         demand=35e3, setpoint=0.0123))
    assert out.setpoint == pytest.approx(0.0123)
    pk = SlipControllerParams().peak
    out = ctrl.step(ControllerInputs(wheel_speed=20.2, motor_torque=30e3, ground_speed=10.0, demand=35e3,
                                     setpoint=1.0))
    assert out.setpoint == pk.setpoint_max


def _loop_pairs(slope: float, n: int, rng: np.random.Generator, *, reaction: float = 0.8, noise_std: float = 1.5e-3):
    """A loop that reacts to the noise of its creepage measurement: xi = r - reaction * noise."""
    for k in range(n):
        d = 0.15 if (k // LAG) % 2 == 0 else -0.15
        noise = rng.normal(0.0, noise_std)
        xi_true = 0.012 * (1 + d) - reaction * noise
        yield 0.012 * d, xi_true + noise, 0.3 + slope * (xi_true - 0.012) + rng.normal(0.0, 5e-4)


def test_dither_estimator_has_no_errors_in_variables_bias() -> None:
    """A plain regression of mu on the noisy creepage sees 'xi up, mu down'; the instrument does not.

    Dither +-0.0018 (var 3.24e-6), noise var 16e-6, reaction 0.8: OLS expects
    s (var r - 0.8 * 0.2 var n) / (var r + 0.2^2 var n) = 8 (3.24 - 2.56) / (3.24 + 0.64) = 1.4.
    """
    rng = np.random.default_rng(4)
    est = EstimatorParams(slope_tau=20.0)          # remember the whole 20 s sequence
    state, xs, ms = dither_slope_init(LAG), [], []
    for z, xi, mu in _loop_pairs(8.0, 4000, rng, noise_std=4e-3):
        state = dither_slope_step(state, z, xi, mu, est)
        xs.append(xi), ms.append(mu)
    slope, std = dither_slope(state, est)
    ols = np.polyfit(xs, ms, 1)[0]
    print(f"IV slope {slope:.2f} +- {std:.2f}, OLS {ols:.2f} (true 8)")
    assert std < 1.5 and slope == pytest.approx(8.0, abs=3 * std)
    assert ols < 4.0                          # the bias the instrument removes is real in this loop


@settings(max_examples=25, deadline=None)
@given(offset_xi=st.floats(-0.01, 0.01), offset_mu=st.floats(-0.2, 0.2), seed=st.integers(0, 2**31))
def test_dither_estimator_ignores_constant_offsets(offset_xi: float, offset_mu: float, seed: int) -> None:
    """Lag-m differences: a constant creepage bias (radar scale error) or mu level does not move the slope."""
    pairs = list(_loop_pairs(5.0, 400, np.random.default_rng(seed)))
    a, b = dither_slope_init(LAG), dither_slope_init(LAG)
    for z, xi, mu in pairs:
        a = dither_slope_step(a, z, xi, mu, EST)
        b = dither_slope_step(b, z, xi + offset_xi, mu + offset_mu, EST)
    assert dither_slope(b, EST) == pytest.approx(dither_slope(a, EST), rel=1e-6, abs=1e-9)


def test_inactive_steps_restart_the_differences() -> None:
    """No difference spans an inactive step: after one, m steps pass before the sums move again."""
    rng = np.random.default_rng(2)
    state = dither_slope_init(LAG)
    for z, xi, mu in _loop_pairs(5.0, 200, rng):
        state = dither_slope_step(state, z, xi, mu, EST)
    state = dither_slope_step(state, 0.0, 0.05, 0.1, EST, active=False)
    frozen = (state.num, state.den)
    for z, xi, mu in list(_loop_pairs(5.0, LAG, rng)):
        state = dither_slope_step(state, z, xi, mu, EST)
    assert (state.num, state.den) == frozen


@pytest.mark.parametrize("sweep_fall", [0.05, 1.0])
def test_a_sweep_past_the_peak_brings_the_setpoint_to_it(sweep_fall: float) -> None:
    """A setpoint far beyond the peak (8 % on the dry rail at 10 m/s, peak 1.55 %): in Adhesion the torque follows the
    demand and the wheel sweeps the curve past its maximum before the creepage reaches the engage level; with
    ``sweep_fall`` 0.05 (the default) the loop then engages at the creepage estimate of the observed maximum
    (within 0.7-1.5x the true peak creepage), with the rule off (1.0: mu would have to fall below 0) it engages
    at the 8 % it was given."""
    base = SlipControllerParams()
    peak = replace(base.peak, setpoint_init=0.08, sweep_fall=sweep_fall)
    r = run(2.5, seed=5, speed0=10.0, controller=SlipController(replace(base, peak=peak)))
    engaged = np.flatnonzero(r["mode"] == 2)[0]
    setpoint, optimum = r["setpoint"][engaged], r["peak_xi"][engaged]
    if sweep_fall < 1.0:
        assert 0.7 * optimum <= setpoint <= 1.5 * optimum, (setpoint, optimum)
    else:
        assert setpoint == pytest.approx(0.08), setpoint
