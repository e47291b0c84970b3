"""Slip controller: pure/shell agreement, demand limit, timeouts, params JSON, closed loop on plant.drive."""
from __future__ import annotations

import numpy as np
import pytest

from closed_loop import run
from controller.estimator import filter_matrices
from controller.params import EstimatorParams, PIGains, SlipControllerParams, load_params, params_from_dict, save_params
from controller.slip_controller import ControllerInputs, Mode, SlipController, initial_controller_state, step
from plant.drive import DRY_RAIL, RailState
from plant.errors import ParameterError


def _frames(k: int, rng: np.random.Generator) -> ControllerInputs:
    v = 10.0 + 0.01 * k
    return ControllerInputs(wheel_speed=v * 1.01 / 0.5 + rng.normal(0, 3e-3), motor_torque=30e3,
                            ground_speed=v if k % 4 == 0 else None, demand=35e3)


def test_pure_step_and_shell_agree() -> None:
    params = SlipControllerParams()
    shell, state = SlipController(params), initial_controller_state(params)
    mats = filter_matrices(params.model, params.estimator)
    for k in range(200):
        inp = _frames(k, np.random.default_rng(k))
        state, out = step(state, inp, params, mats)
        assert shell.step(inp) == out


def test_sensor_timeout_ramps_torque_down_and_recovers() -> None:
    ctrl = SlipController()
    rng = np.random.default_rng(0)
    for k in range(100):
        ctrl.step(_frames(k, rng))
    before = ctrl.state.torque
    outs = [ctrl.step(ControllerInputs(demand=35e3)) for _ in range(40)]
    assert outs[-1].mode == Mode.SENSOR_TIMEOUT and outs[-1].torque_request < before
    timed = [o for o in outs if o.mode == Mode.SENSOR_TIMEOUT]
    assert len(timed) >= 25
    assert all(b.torque_request < a.torque_request or b.torque_request == 0 for a, b in zip(timed, timed[1:]))
    out = [ctrl.step(_frames(k, rng)) for k in range(100, 110)][-1]
    assert out.mode != Mode.SENSOR_TIMEOUT


def test_params_json_round_trip(tmp_path) -> None:
    params = SlipControllerParams()
    path = tmp_path / "best.json"
    save_params(params, path)
    assert load_params(path) == params
    path.write_text('{"peak": {"rate": 0.02}}')
    assert load_params(path).peak.rate == 0.02
    path.write_text('{"peak": {"rat": 0.02}}')
    with pytest.raises(ParameterError, match="rat"):
        load_params(path)


def test_params_retired_keys_load_with_a_warning(tmp_path) -> None:
    path = tmp_path / "old.json"
    path.write_text('{"estimator": {"slope_q_slope": 2000.0, "slope_tau": 2.0}}')
    with pytest.warns(UserWarning, match="EstimatorParams: parameter 'slope_q_slope' is retired"):
        params = load_params(path)
    assert params.estimator.slope_tau == 2.0
    assert params.estimator == EstimatorParams(slope_tau=2.0)
    with pytest.raises(ParameterError, match="slope_q_slop"):
        params_from_dict(EstimatorParams, {"slope_q_slop": 2000.0})
    with pytest.raises(ParameterError, match="slope_r"):          # retired for the estimator only
        params_from_dict(PIGains, {"slope_r": 1e-5})


@pytest.fixture(scope="module")
def dry_start() -> dict[str, np.ndarray]:
    return run(10.0, seed=21, demand=lambda t: 40e3 * min(1.0, 0.5 + t))


def test_demand_never_exceeded(dry_start) -> None:
    assert np.all(dry_start["torque"] <= dry_start["demand"] + 1e-9)
    assert np.all(dry_start["torque"] >= 0.0)


def test_dry_start_tractive_force_near_the_peak(dry_start) -> None:
    """Mean traction coefficient once moving against the true peak (plant.drive.peak via Drive.peak)."""
    moving = dry_start["speed"] > 1.0
    ratio = float(np.mean(dry_start["mu"][moving]) / np.mean(dry_start["peak_mu"][moving]))
    print(f"mean F / F_peak once moving: {ratio:.4f}")
    assert ratio >= 0.97   # measured 0.988 (dither slope estimator, kappa setpoint); ratio to the oracle: test_peak_seeking


@pytest.mark.parametrize("seed", [31, 1, 2])
def test_friction_drop_limits_spin(seed: int) -> None:
    """mu 0.35 -> 0.10 at 3 s from 10 m/s: the wheel does spin up (the creepage reaches 7-8x the new optimum),
    the macro-slip protection engages within 20 ms and ends within 0.25 s (3.20-3.25 s), and the creepage stays beyond 3x the
    optimal creepage for 0.135-0.165 s (seeds 31, 1, 2, 3; the issue's target: at most 0.5 s)."""
    wet = RailState(friction=0.10)
    r = run(8.0, seed=seed, rail=lambda t: DRY_RAIL if t < 3.0 else wet, speed0=10.0)
    after = r["t"] > 3.0
    t = r["t"][after]
    over = r["creepage"][after] > 3.0 * r["peak_xi"][after]
    longest, run_len = 0, 0
    for o in over:
        run_len = run_len + 1 if o else 0
        longest = max(longest, run_len)
    print(f"longest spell above 3x the optimal creepage: {longest * 0.005:.3f} s")
    assert 0.05 <= longest * 0.005 <= 0.2
    recovering = t[r["mode"][after] == Mode.MACRO_SLIP_RECOVERY]
    assert recovering.size and recovering[0] <= 3.05 and recovering[-1] <= 3.3
    assert not np.any(over[t > 3.3])          # back under 3x the optimum for good
