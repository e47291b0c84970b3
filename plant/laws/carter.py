"""Carter's line contact (docs/physics.md §4): ``carter`` (constant μ) and ``carter-thermal`` (μ(Θ)).

Per unit width, with κ = |ξ| R/(μ a): F'/(μN') = 2κ − κ² for κ ≤ 1, else 1, of the sign of ξ; the adhesion
zone at the leading edge has a'/a = 1 − κ (reported as ``extra["stick_ratio"]``). Equivalently the linear
force F'_lin = π a G ξ/(2(1−ν)) is saturated with x = F'_lin/(μN') = 2κ (:data:`CARTER_SATURATION`).
``carter-thermal`` takes μ(Θ) at the mean temperature of the 2D formula
Θ_mean = 0.426 μ|ξ| p0 √(a v0/(λρc)) (:func:`plant.temperature.mean_temperature_line`).
Carter's theory is two-dimensional and longitudinal: lateral creepage and spin must be zero.
"""
from __future__ import annotations

import numpy as np

from ..contact import LineContact
from ..errors import ParameterError, as_float_array, broadcast, check_range
from ..friction import FrictionModel, is_friction_model
from ..temperature import frictional_power, mean_temperature_line
from ..thermal import CARTER_SATURATION, saturate, saturate_thermal
from .base import CreepForces, CreepLaw, ParamSpec, register
from .she import THERMAL_FRICTION, THETA_BULK, creep_forces, piecewise_friction


def carter_slope(contact: LineContact) -> np.ndarray:
    """Initial slope dF'/dξ = π a G/(2(1−ν)) [N/m per unit creepage]."""
    m = contact.material
    return np.pi * contact.a * m.shear_modulus / (2.0 * (1.0 - m.poisson))


def carter_forces(contact: LineContact, creepage, friction: FrictionModel | float = 0.3, *, speed=None,
                  theta_bulk=0.0, xtol: float = 1e-6) -> CreepForces:
    """Carter's force per unit width [N/m] for a constant μ (a number) or a friction model μ(Θ).

    Parameters
    ----------
    contact : line contact (load per width N' [N/m], half-width a [m])
    creepage : ξ [-], broadcasting with the contact's arrays
    friction : μ [-] as a number, or any :class:`FrictionModel` (then ``speed`` v0 [m/s] is required)
    theta_bulk : temperature rise of the incoming surfaces [K]
    xtol : tolerance of the temperature fixed point [K]

    Returns
    -------
    CreepForces with fy = 0 and ``extra["stick_ratio"]`` a'/a [-]; Θ [K] and μ for a friction model.
    """
    xi = as_float_array("creepage", creepage)
    xi, slope, load = broadcast(creepage=xi, contact=carter_slope(contact), load_per_width=contact.load_per_width)
    fx_lin = slope * xi
    zero = np.zeros_like(fx_lin)
    if is_friction_model(friction):
        v0 = check_range("speed", speed, 0.0, low_inclusive=False, unit="m/s")
        gain = mean_temperature_line(1.0, contact.a, v0, contact.material)
        sat = saturate_thermal(fx_lin, zero, load, frictional_power(v0, fx_lin, xi), gain, friction,
                               CARTER_SATURATION, theta_bulk=theta_bulk, xtol=xtol)
    else:
        sat = saturate(fx_lin, zero, load, check_range("mu", friction, 0.0, low_inclusive=False),
                       CARTER_SATURATION)
    stick = np.sqrt(1.0 - sat.utilisation)  # 1 − κ, since h = 1 − (1 − κ)²
    return creep_forces(sat, load, thermal=is_friction_model(friction), extra={"stick_ratio": stick})


def _only_longitudinal(eta: np.ndarray, phi: np.ndarray) -> None:
    for name, value in (("lateral_creepage", eta), ("spin", phi)):
        if np.any(value != 0.0):
            raise ParameterError(f"{name}: expected 0 for Carter's 2D longitudinal line contact, "
                                 f"got {float(value[value != 0.0].ravel()[0])!r}")


def _carter(contact, xi, eta, phi, v0, p) -> CreepForces:
    _only_longitudinal(eta, phi)
    return carter_forces(contact, xi * np.ones_like(v0), p["mu"])


def _carter_thermal(contact, xi, eta, phi, v0, p) -> CreepForces:
    _only_longitudinal(eta, phi)
    return carter_forces(contact, xi, piecewise_friction(p), speed=v0, theta_bulk=p["theta_bulk"])


CARTER = register(CreepLaw(
    "carter", 1, "line", (ParamSpec("mu", 0.30, "-", 1e-3, 2.0, "coefficient of friction"),), _carter,
    "Carter (1926) 2D rolling contact, constant mu; extra['stick_ratio'] = a'/a"))
CARTER_THERMAL = register(CreepLaw(
    "carter-thermal", 1, "line", (*THERMAL_FRICTION, THETA_BULK), _carter_thermal,
    "Carter with mu(theta) piecewise linear at the mean temperature of the 2D formula", thermal=True))
