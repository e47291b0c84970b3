"""A heavy train (120 t per driven axle, default-v2's) in the plant-only closed loop, calibrated as the bench does.

Before this work (4-state filter, white acceleration noise 1e-3 whatever the mass, no running resistance, upward
probe without a bound): the creepage estimate's noise at 1-3 m/s was 0.58 % against a 1 % setpoint, the torque
crawled for ~8 s (utilisation 0.89 over 3-12 s), and on a 30 permille grade the filter's creepage read 1.4 % low.
"""
from __future__ import annotations

import numpy as np
import pytest

from bench.run.controllers import calibrated_params
from closed_loop import run
from controller.params import SlipControllerParams, uniform_shape_search
from controller.slip_controller import SlipController, _peak_rate
from plant.drive import DriveParams, RailState

HEAVY = DriveParams(mass=120e3)


def _between(r: dict, a: float, b: float) -> np.ndarray:
    return (r["t"] > a) & (r["t"] <= b)


@pytest.fixture(scope="module")
def start() -> dict:
    return run(12.0, seed=0, controller=SlipController(uniform_shape_search(calibrated_params("peak-seeking", HEAVY))), params=HEAVY)


def test_low_speed_creepage_estimate_is_smooth_and_unbiased(start) -> None:
    """At 0.5-3 m/s the radar's noise is as large as the setpoint; the heavy train's smooth speed (with the
    modelled resistance) lets the filter average it: error std well below the 0.58 % of before, bias small."""
    r = start
    m = _between(r, 1.0, 3.0)
    err = r["xi_est"][m] - r["creepage"][m]
    print(f"1-3 s (v {r['speed'][m].mean():.2f} m/s): creepage error mean {100 * err.mean():.3f} %, "
          f"std {100 * err.std():.3f} %")
    assert abs(err.mean()) < 0.0015 and err.std() < 0.003


def test_heavy_train_reaches_the_peak_at_low_speed(start) -> None:
    """Utilisation (true F/N over the true peak) over 3-12 s, the train at 1.5-5 m/s; no long spin."""
    r = start
    m = _between(r, 3.0, 12.0)
    util = float(np.mean(r["mu"][m] / r["peak_mu"][m]))
    over = r["creepage"] > 3.0 * r["peak_xi"]
    longest = max((len(s) for s in "".join("1" if o else "0" for o in over).split("0")), default=0) * 0.005
    print(f"3-12 s utilisation {util:.4f}, longest spell beyond 3x the optimum {longest:.3f} s, "
          f"setpoint/peak {np.median(r['setpoint'][m] / r['peak_xi'][m]):.2f}")
    assert util >= 0.95
    assert longest <= 0.5
    assert np.median(r["setpoint"][m]) < 1.5 * np.median(r["peak_xi"][m])   # before: 2.2x


def test_grade_does_not_bias_the_creepage() -> None:
    """A 30 permille grade the controller does not know: the acceleration-bias state takes it up."""
    ctrl = SlipController(uniform_shape_search(calibrated_params("peak-seeking", HEAVY)))
    r = run(8.0, seed=3, controller=ctrl, params=HEAVY, speed0=10.0,
            rail=lambda t: RailState(friction=0.35, grade=30.0))
    m = r["t"] > 2.0
    bias = float(np.mean(r["xi_est"][m] - r["creepage"][m]))
    print(f"creepage bias on the grade {100 * bias:.3f} %")
    assert abs(bias) < 0.002


def test_probe_stops_at_its_kappa_bound() -> None:
    """On an uncertain positive slope the probe climbs below probe_kappa_max and holds above it (the search
    tuned for one curve shape, whose setpoint is kappa * mu)."""
    p = uniform_shape_search(SlipControllerParams())
    mu, kmax = 0.3, p.peak.probe_kappa_max
    sp = 0.9 * kmax * mu
    assert _peak_rate(mu, 1.0, 5.0, sp, 1e-4, p) == pytest.approx(p.peak.probe_rate * sp)
    assert _peak_rate(mu, 1.0, 5.0, 1.1 * kmax * mu, 1e-4, p) == 0.0


def test_flat_falling_branch_moves_the_setpoint_down() -> None:
    """Beyond the peak the curve falls gently (slope -1 at 3x the peak): a confident slope there lowers the
    setpoint at least at gain * target_elasticity * setpoint."""
    p = SlipControllerParams()
    sp = 0.045
    rate = _peak_rate(0.32, -1.0, 0.2, sp, 1e-4, p)
    assert rate <= -p.peak.gain * p.peak.target_elasticity * sp
