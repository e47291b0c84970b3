"""How far the mean-temperature laws lie from the local-temperature solutions.

carter-thermal vs line-local (line contact: the centre line of the CONTACT case, a = 5.879 mm,
p0 = 770.5 MPa) and she-thermal vs strip-local (the CONTACT ellipse, N = 100 kN), both with
mu = 0.30 falling by 0.18 over 400 K, over creepage 0.1 … 10 % and speed 5, 30, 50 m/s.

Measured (this sweep, default grids), force deviation (mean law − local)/(mu_ref N):
    line:    −0.14 % … +2.03 % (max at xi = 10 %, 50 m/s; below 0.2 % up to xi = 1 %)
    ellipse: −3.09 % … +2.63 % (the −3 % at xi ≤ 0.3 % is SHE's isothermal saturation shape, not heat;
             the thermal part grows to +2.6 % at xi = 10 %, 50 m/s)
At high creepage and speed the mean laws overestimate the force: the local temperature peaks behind the
centre where the pressure is still high, so the pressure-weighted Θ that sets the force exceeds the
uniform mean that the mean laws use. Mean temperature, (mean law − local)/local for xi ≥ 1 %:
    line ≤ 6.0 %, ellipse ≤ 5.0 % (at xi ≤ 0.3 % the mean laws, which assume the heat of full sliding,
    are 1.8 to 2.1 times the local mean at xi = 0.1 %: in partial slip the heat is released late, in the trailing slip zone).
Asserted bounds sit a little above the measurements (rounded up by about 0.3–0.5 points), so that a
change in any of the four laws that moves them apart shows up.
"""
from __future__ import annotations

import numpy as np
import pytest

from plant.contact import EllipticContact, LineContact
from plant.laws import get_law

XI = np.array([0.001, 0.003, 0.01, 0.03, 0.1])[:, None]
SPEED = np.array([5.0, 30.0, 50.0])[None, :]
PARAMS = dict(mu_ref=0.30, dmu=-0.18, theta_ref=0.0, dtheta=400.0)
CASES = {
    "line": (LineContact(np.pi * 5.879e-3 * 770.5e6 / 2.0, 5.879e-3), "carter-thermal", "line-local",
             0.025, 0.065),
    "ellipse": (EllipticContact(100e3, 5.879e-3, 10.540e-3), "she-thermal", "strip-local", 0.035, 0.055),
}


@pytest.fixture(scope="module", params=sorted(CASES))
def sweep(request):
    contact, mean_name, local_name, force_bound, temp_bound = CASES[request.param]
    mean = get_law(mean_name)(contact, XI, speed=SPEED, params=PARAMS)
    local = get_law(local_name)(contact, XI, speed=SPEED, params=PARAMS)
    return mean, local, force_bound, temp_bound


def test_force_deviation_within_measured_bound(sweep):
    mean, local, force_bound, _ = sweep
    deviation = (mean.fx - local.fx) / (PARAMS["mu_ref"] * local.normal_load)
    assert np.max(np.abs(deviation)) <= force_bound
    # the thermal part: at the hottest point the mean law gives more force than the local solution
    assert deviation[-1, -1] > 0.01
    # ... and the gap widens with speed at the highest creepage
    assert deviation[-1, 0] < deviation[-1, 1] < deviation[-1, 2]


def test_mean_temperature_deviation_within_measured_bound(sweep):
    mean, local, _, temp_bound = sweep
    hot = XI[:, 0] >= 0.01
    rel = (mean.temperature_rise - local.temperature_rise) / local.temperature_rise
    assert np.max(np.abs(rel[hot])) <= temp_bound
    # in partial slip the local heat comes late: the mean laws are hotter than the local mean
    assert np.all(rel[0] > 0.5)
    # local hot spots: the maximum is well above the mean everywhere
    assert np.all(local.max_temperature_rise > 1.25 * local.temperature_rise)   # measured ≥ 1.32 (line), 1.57 (ellipse)
