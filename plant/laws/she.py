"""Shen–Hedrick–Elkins (SHE): Kalker's linear forces saturated by the Vermeulen–Johnson curve (docs/physics.md §5).

Laws ``she`` (constant μ) and ``she-thermal`` (μ(Θ) piecewise linear at the mean contact temperature of the
3D formula, docs/physics.md §6–§7). Linear forces, in this bench's convention (force of the sign of the creepage)::

    Fx_lin = k G a b C11 ξ,   Fy_lin = k (G a b C22 η + G (ab)^{3/2} C23 φ)

with k = ``k_slope`` the roughness factor (docs/physics.md §8). Spin enters the lateral force only; the spin
moment is neglected, so the frictional power is P = v0 (Fx ξ + Fy η) (counted ≥ 0).
The pure functions :func:`she_linear_forces` and :func:`she_forces` take any friction model.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from ..contact import EllipticContact
from ..errors import as_float_array, broadcast, check_range
from ..friction import FrictionModel, PiecewiseLinearFriction, is_friction_model
from ..kalker import kalker_coefficients
from ..temperature import frictional_power, mean_temperature_ellipse
from ..thermal import SHE_SATURATION, SaturatedForces, saturate, saturate_thermal
from .base import CreepForces, CreepLaw, ParamSpec, register

K_SLOPE = ParamSpec("k_slope", 1.0, "-", 1e-3, 1.0,
                    "roughness factor A_real/A_Hertz multiplying Kalker's coefficients (0.2-0.3 in service)")
THETA_BULK = ParamSpec("theta_bulk", 0.0, "K", 0.0, 1000.0,
                       "temperature rise of the surfaces entering the contact (hot wheel tread)")
THERMAL_FRICTION = (
    ParamSpec("mu_ref", 0.30, "-", 1e-3, 2.0, "friction at and below theta_ref"),
    ParamSpec("dmu", -0.18, "-", -2.0, 0.0, "change of mu over the ramp (<= 0, > -mu_ref)"),
    ParamSpec("theta_ref", 0.0, "K", 0.0, 2000.0, "temperature rise where mu starts to fall"),
    ParamSpec("dtheta", 400.0, "K", 1e-3, 5000.0, "length of the temperature ramp of mu"),
)


def piecewise_friction(params: dict[str, float]) -> PiecewiseLinearFriction:
    """The piecewise linear μ(Θ) of a thermal law's resolved parameters (validated by the dataclass; one
    frozen model per set of values, memoised: every law call of a rail condition asks for the same)."""
    return _piecewise_friction(params["mu_ref"], params["dmu"], params["theta_ref"], params["dtheta"])


_piecewise_friction = lru_cache(maxsize=64, typed=True)(PiecewiseLinearFriction)


def creep_forces(sat: SaturatedForces, normal_load: np.ndarray, *, thermal: bool,
                 extra: dict[str, object] | None = None) -> CreepForces:
    """Wrap a saturation result as :class:`CreepForces` (μ and Θ reported for thermal laws)."""
    load = np.broadcast_to(normal_load, sat.fx.shape)
    return CreepForces(sat.fx, sat.fy, load, temperature_rise=sat.temperature_rise if thermal else None,
                       mu=sat.mu, extra={"utilisation": sat.utilisation, "iterations": sat.iterations,
                                         **(extra or {})})


def she_linear_forces(contact: EllipticContact, creepage, lateral_creepage=0.0, spin=0.0, *,
                      k_slope: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Kalker's linear creep forces [N], sign of the creepages, broadcast shape of all inputs.

    Parameters
    ----------
    contact : the Hertzian ellipse (a/b within 0.1…10 for Kalker's table)
    creepage, lateral_creepage : ξ, η [-]
    spin : φ [1/m]
    k_slope : roughness factor multiplying C11, C22, C23 [-]
    """
    xi = as_float_array("creepage", creepage)
    eta = as_float_array("lateral_creepage", lateral_creepage)
    phi = as_float_array("spin", spin)
    k = float(check_range("k_slope", k_slope, 0.0, low_inclusive=False))
    coeff = kalker_coefficients(contact.aspect, contact.material.poisson)
    gab = k * contact.material.shear_modulus * contact.a * contact.b
    xi, eta, phi, gab, c11 = broadcast(creepage=xi, lateral_creepage=eta, spin=phi, contact=gab, c11=coeff.c11)
    fx = gab * c11 * xi
    fy = gab * (coeff.c22 * eta + np.sqrt(contact.a * contact.b) * coeff.c23 * phi)
    return fx, fy


def she_forces(contact: EllipticContact, creepage, lateral_creepage=0.0, spin=0.0,
               friction: FrictionModel | float = 0.3, *, speed=None, k_slope: float = 1.0,
               theta_bulk=0.0, xtol: float = 1e-6) -> CreepForces:
    """SHE creep forces for a constant μ (a number) or, with a friction model, at the thermal fixed point.

    Parameters
    ----------
    contact, creepage, lateral_creepage, spin, k_slope : as :func:`she_linear_forces`
    friction : μ [-] as a number (isothermal; ``speed`` unused), or any :class:`FrictionModel` μ(Θ)
    speed : v0 [m/s], > 0, required with a friction model
    theta_bulk : temperature rise of the incoming surfaces [K]
    xtol : tolerance of the temperature fixed point [K]

    Returns
    -------
    CreepForces (``law`` empty; the registry fills it) with Θ [K] and μ for a friction model.
    """
    fx_lin, fy_lin = she_linear_forces(contact, creepage, lateral_creepage, spin, k_slope=k_slope)
    if not is_friction_model(friction):
        mu = check_range("mu", friction, 0.0, low_inclusive=False)
        return creep_forces(saturate(fx_lin, fy_lin, contact.normal_load, mu, SHE_SATURATION),
                            contact.normal_load, thermal=False)
    v0 = check_range("speed", speed, 0.0, low_inclusive=False, unit="m/s")
    xi, eta = np.asarray(creepage, dtype=float), np.asarray(lateral_creepage, dtype=float)
    power = frictional_power(v0, fx_lin, xi, fy_lin, eta)
    gain = mean_temperature_ellipse(1.0, contact.a, contact.b, v0, contact.material)
    sat = saturate_thermal(fx_lin, fy_lin, contact.normal_load, power, gain, friction, SHE_SATURATION,
                           theta_bulk=theta_bulk, xtol=xtol)
    return creep_forces(sat, contact.normal_load, thermal=True)


def _she(contact, xi, eta, phi, v0, p) -> CreepForces:
    return she_forces(contact, xi, eta, phi, p["mu"], k_slope=p["k_slope"])


def _she_thermal(contact, xi, eta, phi, v0, p) -> CreepForces:
    return she_forces(contact, xi, eta, phi, piecewise_friction(p), speed=v0, k_slope=p["k_slope"],
                      theta_bulk=p["theta_bulk"])


SHE = register(CreepLaw(
    "she", 1, "ellipse", (ParamSpec("mu", 0.30, "-", 1e-3, 2.0, "coefficient of friction"), K_SLOPE), _she,
    "Shen-Hedrick-Elkins: Kalker linear forces (C11, C22, C23, spin on Fy) saturated by Vermeulen-Johnson, "
    "constant mu"))
SHE_THERMAL = register(CreepLaw(
    "she-thermal", 1, "ellipse", (*THERMAL_FRICTION, K_SLOPE, THETA_BULK), _she_thermal,
    "SHE with mu(theta) piecewise linear at the mean contact temperature (3D formula, fixed point solved "
    "by bracketed regula falsi)", thermal=True))
