"""Fixtures for the drive tests.

TODO(she-thermal): until plant/laws/she.py is committed, a minimal local SHE law with the mean-temperature
coupling (PHYSICS §5-§7, bisection on the increasing g(Θ)) stands in for ``she-thermal``; it is registered
only while a test uses it and removed afterwards, so it never shows in other tests' registries.
"""
from __future__ import annotations

import numpy as np
import pytest

from plant.friction import PiecewiseLinearFriction
from plant.kalker import kalker_coefficients
from plant.laws import base
from plant.laws.base import CreepForces, CreepLaw, ParamSpec
from plant.temperature import mean_temperature_ellipse


def _local_she_thermal(contact, xi, eta, phi, v0, p) -> CreepForces:
    mat = contact.material
    c = kalker_coefficients(contact.aspect, mat.poisson)
    n = contact.normal_load
    f_lin = p["k_slope"] * mat.shear_modulus * contact.a * contact.b * c.c11 * xi
    mu_of = PiecewiseLinearFriction(p["mu_ref"], p["dmu"], p["theta_ref"], p["dtheta"])

    def force(mu):
        x = np.abs(f_lin) / (mu * n)
        alpha = np.where(x <= 3.0, 1.0 - x / 3.0 + x * x / 27.0, 1.0 / np.maximum(x, 3.0))
        return alpha * f_lin

    def g(theta):
        power = v0 * force(mu_of(theta)) * xi
        return theta - p["theta_bulk"] - mean_temperature_ellipse(power, contact.a, contact.b, v0, mat)

    lo = np.full(np.shape(xi), p["theta_bulk"])
    hi = lo + mean_temperature_ellipse(v0 * force(mu_of(lo)) * xi, contact.a, contact.b, v0, mat) + 1e-9
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        up = g(mid) > 0
        hi, lo = np.where(up, mid, hi), np.where(up, lo, mid)
    theta = 0.5 * (lo + hi)
    mu = mu_of(theta)
    fx = force(mu)
    return CreepForces(fx, np.zeros_like(fx), np.broadcast_to(n, fx.shape), theta, None, mu)


LOCAL_LAW = CreepLaw(
    "e-local-she-thermal", 1, "ellipse",
    (ParamSpec("mu_ref", 0.3, low=0.01, high=2.0), ParamSpec("dmu", -0.18, low=-2.0, high=0.0),
     ParamSpec("theta_ref", 0.0, "K", 0.0), ParamSpec("dtheta", 400.0, "K", 1e-3),
     ParamSpec("k_slope", 0.3, low=1e-3, high=1.0), ParamSpec("theta_bulk", 0.0, "K", 0.0, 2000.0)),
    _local_she_thermal, "stand-in for she-thermal in the drive tests", thermal=True)


@pytest.fixture(scope="session")
def law_name():
    """``she-thermal`` once it is registered, else the local stand-in (registered for the session)."""
    names = {law.name for law in base.list_laws()}
    if "she-thermal" in names:
        yield "she-thermal"
        return
    base.register(LOCAL_LAW)
    yield LOCAL_LAW.name
    base._REGISTRY.pop(LOCAL_LAW.full_name, None)
