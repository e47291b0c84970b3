"""Recovery after sensor faults: re-seeded filter, restart from the measured torque, traction back in < 0.5 s.

The fault is the bench fault matrix's ``sensor-corrupt`` case seen from the controller: for 1 s every sensor
frame is lost with probability 0.5 (a corrupted frame fails its CRC and is dropped), then frames are clean
again. While a sensor is stale the bench's controller node commands zero torque (``safe_hold``).
"""
from __future__ import annotations

import numpy as np
import pytest

from closed_loop import run
from controller.estimator import MU, OMEGA, SPEED, EstimatorInputs, filter_matrices, reseed, step
from controller.params import SlipControllerParams
from controller.slip_controller import ControllerInputs, Mode, SlipController

PARAMS = SlipControllerParams()
FAULT = (1.0, 2.0)


def _corrupt(seed: int):
    rng = np.random.default_rng(seed)

    def drop(t: float, channel: str) -> bool:
        return FAULT[0] <= t < FAULT[1] and bool(rng.random() < 0.5)
    return drop


@pytest.fixture(scope="module")
def faulted() -> dict[str, np.ndarray]:
    return run(3.5, seed=7, demand=lambda t: 40e3, drop=_corrupt(8), safe_hold=True)


def test_torque_is_held_while_stale_and_recovers_within_half_a_second(faulted) -> None:
    """The controller's timeouts are the node's supervision, so it knows when it is held; after the last
    timeout the torque ramps back from the measured torque at ``torque_rate`` (40 kN m in 0.4 s)."""
    r = faulted
    before = float(np.mean(r["torque"][(r["t"] >= FAULT[0] - 0.2) & (r["t"] < FAULT[0])]))
    held = np.nonzero(r["mode"] == Mode.SENSOR_TIMEOUT)[0]
    assert len(held) and np.all((r["t"][held] >= FAULT[0]) & (r["t"][held] <= FAULT[1] + 0.02))
    end = float(r["t"][held[-1]])                                   # the last step held
    after = r["t"] > end
    half = float(r["t"][after & (r["torque"] >= 0.5 * before)][0] - end)
    full = float(r["t"][after & (r["torque"] >= 0.99 * before)][0] - end)
    late = r["torque"][np.argmin(np.abs(r["t"] - (FAULT[1] + 1.0)))]
    print(f"before {before:.0f} N m; last hold at {end:.3f} s; half of it {1e3 * half:.0f} ms later, all of it "
          f"{1e3 * full:.0f} ms later; {late:.0f} N m 1 s after the fault")
    rate = SlipControllerParams().protection.torque_rate
    assert half <= 0.5 * before / rate + 0.02 and full <= 0.5           # the bench's "traction resumed": 0.5 x
    assert late >= 0.9 * before                                     # bench before the fix: 2.5 kN m against 40


def test_estimates_are_good_again_after_the_fault(faulted) -> None:
    """Half a second after the fault the mu estimate is within the dry-start accuracy again."""
    r = faulted
    late = r["t"] >= FAULT[1] + 0.5
    rms = float(np.sqrt(np.mean((r["mu_est"][late] - r["mu"][late]) ** 2)))
    assert rms <= 0.02
    assert np.all(r["mode"][late] != Mode.SENSOR_TIMEOUT)


def test_restart_ramps_from_the_measured_torque() -> None:
    """The node held the torque at 0 while the controller ramped down: it restarts from the feedback (0),
    not from its own request, and rises at most ``torque_rate``."""
    ctrl = SlipController(PARAMS)
    rng = np.random.default_rng(1)
    for k in range(200):
        v = 5.0 + 0.01 * k
        ctrl.step(ControllerInputs(wheel_speed=v * 1.005 / 0.5 + rng.normal(0, 3e-3), motor_torque=30e3,
                                   ground_speed=v if k % 4 == 0 else None, demand=35e3))
    assert ctrl.state.torque > 20e3
    ctrl.step(ControllerInputs(motor_torque=0.0, demand=35e3))
    for _ in range(4):
        out = ctrl.step(ControllerInputs(demand=35e3))
    assert out.mode == Mode.SENSOR_TIMEOUT and out.torque_request > 20e3   # its ramp, overridden by the node
    outs = [ctrl.step(ControllerInputs(wheel_speed=7.0 * 1.0 / 0.5, motor_torque=0.0,
                                       ground_speed=7.0 if k % 4 == 0 else None, demand=35e3)) for k in range(8)]
    assert outs[0].mode == Mode.ADHESION
    rate = PARAMS.protection.torque_rate * PARAMS.dt
    assert outs[0].torque_request <= rate + 1e-9
    assert np.all(np.diff([o.torque_request for o in outs]) <= rate + 1e-9)
    assert outs[-1].mu == pytest.approx(0.0, abs=0.05)          # mu re-seeded from the measured (zero) torque


def test_reseed_lets_the_first_measurements_take_over() -> None:
    """Drifted predict-only state: after the re-seed one update lands on the measurements."""
    model, est = PARAMS.model, PARAMS.estimator
    x = np.array([30.0, 12.0, -0.2, 0.5])                          # far off after a second of bad data
    p = np.diag([1e-4, 1e-4, 1e-4, 1e-4])                          # ... and over-confident
    torque = 0.2 * model.adhesion_torque_per_mu
    x, p = reseed(x, p, model, est, torque=torque)
    assert x[MU] == pytest.approx(0.2) and x[3] == 0.0
    x, p = step(x, p, EstimatorInputs(torque=torque, omega=20.2, speed=10.0), filter_matrices(model, est),
                model, est)
    assert x[OMEGA] == pytest.approx(20.2, abs=1e-3)
    lead = est.radar_lag * model.axle_load / model.vehicle_mass * 0.2     # the radar sees v a lag earlier
    assert x[SPEED] == pytest.approx(10.0 + lead, abs=2e-3)
    assert np.all(np.linalg.eigvalsh(p) > 0)


def test_bench_sensor_corrupt_case_resumes_traction() -> None:
    """The bench fault matrix's case itself (lockstep, CAN frames, E2E): traction resumed within 0.5 s."""
    from bench.faults.matrix import get_case, run_fault_case
    outcome = run_fault_case(get_case("sensor-corrupt"))
    print(f"sensor-corrupt: resumed after {outcome.resumed_after} s")
    assert not outcome.unsafe
    assert outcome.resumed_after is not None and outcome.resumed_after <= 0.5
