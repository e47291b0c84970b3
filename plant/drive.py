"""One driven axle of a locomotive: wheelset rotation, vehicle motion, torque lag, wheel heating.

The axle carries two wheels, each on its own Hertzian contact; the creep force of each wheel comes from a
registered creep law (:func:`plant.laws.get_law`, default ``she-thermal``). Everything is axle-referred:
torques and the inertia are those at the axle (motor values follow through the gear ratio).

State vector ``x`` (shape (5,), :class:`DriveState`), in this order:

====  ===========  ========  =====================================================
 idx  name         unit      meaning
====  ===========  ========  =====================================================
 0    speed        m/s       vehicle (ground) speed v
 1    omega        rad/s     wheel angular speed ω
 2    torque       N m       actual axle torque (first-order lag of the request)
 3    theta_bulk   K         wheel tread bulk temperature rise above ambient
 4    position     m         distance travelled
====  ===========  ========  =====================================================

Input vector ``u`` (shape (4,), :func:`drive_input`): torque request [N m] (axle), rail friction level [-],
roughness factor [-], grade [‰] (positive uphill). The last three come from a ``RailCondition`` frame and
are bundled in :class:`RailState`.

Equations (per axle, two wheels of creep force F each, creepage ξ, DriveParams ``p``)::

    ξ      = (ω R − v) / max(|v|, v_reg)                      regularised at standstill
    m dv/dt = 2 F(ξ, v, θ_b, rail) − R_run(v) − m g grade/1000
    J dω/dt = T − 2 F R
    τ dT/dt = clip(T_req, ±T_max) − T
    dθ_b/dt = heating(θ_b, P, v)        P = 2 F (ω R − v), both wheels (plant.heating)
    ds/dt  = v

Pure core and thin shell: :func:`drive_rhs` / :func:`drive_output` (python-control's convention, for
solve_ivp or ``control.nlsys``) and :func:`step` (fixed step, linearly implicit, one law call per step) are
pure; :class:`Drive` holds the state and a creep-curve table (:func:`plant.peak.creep_curve`) so that a
1 ms step costs ~20 µs instead of a law call (~1-2 ms for ``she-thermal``). The grade is part of the rail
input (it arrives in ``RailCondition``), not of the parameters.

The rail friction level sets the law's friction parameter: ``mu`` (constant-μ laws), ``mu_ref`` with ``dmu``
scaled in proportion (thermal laws, so the relative fall of μ with temperature is kept), or ``mu0``
(Polach). The roughness factor sets ``k_slope`` where the law has it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from functools import cached_property, lru_cache, partial
from typing import Mapping, NamedTuple

import numpy as np

from .contact import EllipticContact, LineContact
from .errors import ParameterError, check_positive, check_range
from .heating import DEFAULT_HEATING, TreadHeatingParams, tread_temperature_step
from .laws import CreepForces, CreepLaw, get_law
from .materials import STEEL, Steel

GRAVITY = 9.81
"""Standard gravity [m/s²]."""

_STATE_FIELDS = ("speed", "omega", "torque", "theta_bulk", "position")


class DriveState(NamedTuple):
    """The drive's state; ``np.asarray(state)`` is the state vector of shape (5,) (module docstring)."""

    speed: float = 0.0
    omega: float = 0.0
    torque: float = 0.0
    theta_bulk: float = 0.0
    position: float = 0.0


@dataclass(frozen=True)
class RailState:
    """What the rail offers, as set by a ``RailCondition`` frame.

    Attributes
    ----------
    friction : rail friction level [-]: the law's ``mu`` / ``mu_ref`` / ``mu0`` (module docstring).
        Default 0.35, a dry rail.
    roughness : roughness factor k = A_real/A_Hertz [-], the law's ``k_slope`` (PHYSICS §8). Default 0.3.
    grade : track grade [‰], positive uphill. Default 0.
    """

    friction: float = 0.35
    roughness: float = 0.3
    grade: float = 0.0

    def __post_init__(self) -> None:
        check_range("friction", self.friction, 0.0, 2.0, low_inclusive=False)
        check_range("roughness", self.roughness, 0.0, 1.0, low_inclusive=False)
        check_range("grade", self.grade, -100.0, 100.0, unit="‰")


DRY_RAIL = RailState()


def drive_input(torque_request: float, rail: RailState = DRY_RAIL) -> np.ndarray:
    """The input vector u = (torque request [N m], friction [-], roughness [-], grade [‰]), shape (4,)."""
    return np.array([torque_request, rail.friction, rail.roughness, rail.grade], dtype=float)


@dataclass(frozen=True)
class DriveParams:
    """Parameters of one driven axle (defaults: PHYSICS §10, a Bo'Bo' locomotive with a light train).

    Attributes
    ----------
    wheel_radius : R [m], default 0.5
    gear_ratio : motor speed / axle speed [-], default 5.0 (for reporting motor torque and speed only)
    torque_lag : time constant τ of the motor torque [s], default 0.010
    inertia : axle-referred inertia J = J_wheelset + J_rotor i² [kg m²], default 1000
    mass : vehicle mass carried per driven axle [kg], default 30 000: an 86 t, four-axle locomotive with
        34 t of train, i.e. 120 t over four driven axles. Includes the wheelset's own mass; the rotating
        inertia is in ``inertia``.
    wheel_load : normal load of each of the two wheels [N], default 105 000 (21.4 t axle load)
    curvature_x, curvature_y : half the relative principal curvatures A, B of each wheel/rail contact [1/m],
        defaults 1.015 and 0.4215 (PHYSICS §2 check case: a ≈ 6.0 mm, b ≈ 10.7 mm at 105 kN)
    davis_a : constant running resistance per axle [N], default 600
    davis_b : linear running resistance per axle [N s/m], default 10
    davis_c : quadratic (aerodynamic) running resistance per axle [N s²/m²], default 1.0
    max_torque : limit of the axle torque request [N m], default 40 000 (80 kN at the rail, 0.38 of 2 N)
    law : creep law name (:func:`plant.laws.get_law`), default ``she-thermal``
    law_params : overrides of the law's parameters as (name, value) pairs (a mapping is accepted and
        converted); the friction level and roughness of :class:`RailState` and the bulk temperature of the
        state replace ``mu``/``mu_ref``/``mu0``, ``k_slope`` and ``theta_bulk`` at every evaluation.
        Default: none, i.e. the law's defaults; for ``she-thermal`` ``dmu = −0.18`` over ``dtheta = 400 K``
        from ``theta_ref = 0`` (CONTACT's examples), which with the default rail (friction 0.35, roughness
        0.3) puts the dry peak at F/N = 0.347 … 0.322 and ξ = 1.7 … 1.4 % for 0.5 … 50 m/s.
    reference_friction : the friction level at which ``law_params``' ``dmu`` holds; ``dmu`` scales by
        friction / reference_friction [-], default 0.30
    heating : tread heating model parameters (:class:`plant.heating.TreadHeatingParams`, default its
        defaults: τ of minutes); each wheel's tread receives its contact's power. None: no heating.
    v_reg : creepage regularisation speed [m/s], default 0.5: ξ = (ωR − v)/max(|v|, v_reg), and the law
        sees the rolling speed max(|v|, v_reg)
    v_static : speed below which the constant running resistance fades in linearly [m/s], default 0.05
    material : wheel and rail steel
    """

    wheel_radius: float = 0.5
    gear_ratio: float = 5.0
    torque_lag: float = 0.010
    inertia: float = 1000.0
    mass: float = 30_000.0
    wheel_load: float = 105_000.0
    curvature_x: float = 1.015
    curvature_y: float = 0.4215
    davis_a: float = 600.0
    davis_b: float = 10.0
    davis_c: float = 1.0
    max_torque: float = 40_000.0
    law: str = "she-thermal"
    law_params: tuple[tuple[str, float], ...] = ()
    reference_friction: float = 0.30
    heating: TreadHeatingParams | None = DEFAULT_HEATING
    v_reg: float = 0.5
    v_static: float = 0.05
    material: Steel = STEEL

    def __post_init__(self) -> None:
        for name, unit in (("wheel_radius", "m"), ("gear_ratio", ""), ("torque_lag", "s"),
                           ("inertia", "kg m^2"), ("mass", "kg"), ("wheel_load", "N"), ("curvature_x", "1/m"),
                           ("curvature_y", "1/m"), ("max_torque", "N m"), ("reference_friction", ""),
                           ("v_reg", "m/s"), ("v_static", "m/s")):
            check_positive(name, getattr(self, name), unit)
        for name in ("davis_a", "davis_b", "davis_c"):
            check_range(name, getattr(self, name), 0.0)
        pairs = self.law_params.items() if isinstance(self.law_params, Mapping) else self.law_params
        object.__setattr__(self, "law_params", tuple((str(k), float(v)) for k, v in pairs))
        law = get_law(self.law)  # unknown names raise ParameterError listing the known laws
        law.resolve_params(dict(self.law_params))  # unknown keys and out-of-range values raise

    @cached_property
    def creep_law(self) -> CreepLaw:
        """The registered law named by ``law``."""
        return get_law(self.law)

    @cached_property
    def contact(self) -> EllipticContact:
        """The Hertzian ellipse of one wheel under ``wheel_load``."""
        return EllipticContact.from_curvatures(self.wheel_load, self.curvature_x, self.curvature_y, self.material)

    @cached_property
    def law_contact(self) -> tuple[EllipticContact | LineContact, float]:
        """The contact the law expects and the factor from the law's force to the force of one wheel.

        Line-contact laws get a strip of the ellipse's half-width ``a`` and the ellipse's peak pressure,
        N' = 3N/(4b), whose width 4b/3 carries the whole wheel load; their force per width is scaled back.
        """
        ellipse = self.contact
        if self.creep_law.contact_kind == "ellipse":
            return ellipse, 1.0
        width = float(4.0 * ellipse.b / 3.0)
        return LineContact(self.wheel_load / width, float(ellipse.a), self.material), width

    def rail_params(self, friction: float, roughness: float) -> dict[str, float]:
        """The law's resolved parameters for a rail friction level and roughness (module docstring).

        Memoised per parameter set (a rail condition changes seldom; the hot path must not re-validate).
        """
        return dict(self._rail_resolver(float(friction), float(roughness)))

    @cached_property
    def _rail_resolver(self):
        return lru_cache(maxsize=32)(partial(_rail_params, self))

    def __getstate__(self) -> dict[str, object]:
        """Pickle the fields only (spawned processes): the cached derived values are recomputed there."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def __setstate__(self, state: dict[str, object]) -> None:
        for name, value in state.items():
            object.__setattr__(self, name, value)


def _rail_params(p: DriveParams, friction: float, roughness: float) -> tuple[tuple[str, float], ...]:
    law = p.creep_law
    given = dict(p.law_params)
    names = {spec.name for spec in law.params}
    if "mu" in names:
        given["mu"] = friction
    if "mu0" in names:
        given["mu0"] = friction
    if "mu_ref" in names:
        given["mu_ref"] = friction
        if "dmu" in names:
            dmu = given.get("dmu", law.defaults["dmu"])
            given["dmu"] = dmu * friction / p.reference_friction
    if "k_slope" in names:
        given["k_slope"] = roughness
    return tuple(law.resolve_params(given).items())




class DriveOutputs(NamedTuple):
    """What the drive shows at one instant (both wheels of the axle); a NamedTuple, cheap to make per step.

    Attributes
    ----------
    creepage : ξ = (ωR − v)/max(|v|, v_reg) [-] (the law sees it clipped to ±1)
    creep_force : longitudinal creep force on the axle, both wheels [N]
    traction_coeff : creep force / wheel load, F/N [-]
    slope : d(traction_coeff)/dξ at the operating point [-]
    mu : coefficient of friction in use [-] (the law's mean μ; the rail friction level if the law has none)
    contact_temperature : mean contact temperature rise above ambient [K] (the bulk rise if the law is
        isothermal)
    frictional_power : power dissipated in both contacts, 2 F (ωR − v) [W]
    motor_torque : axle torque / gear ratio [N m]
    motor_speed : ω × gear ratio [rad/s]
    """

    creepage: float
    creep_force: float
    traction_coeff: float
    slope: float
    mu: float
    contact_temperature: float
    frictional_power: float
    motor_torque: float
    motor_speed: float


def wheel_forces(params: DriveParams, rail: RailState, theta_bulk: float, creepage, speed) -> CreepForces:
    """Creep forces of ONE wheel at creepages ξ and rolling speeds v0 (arrays that broadcast), vectorised.

    The law is found in the registry (``params.law``) and called with its parameters resolved once per rail
    condition; creepage is clipped to ±1 and speed raised to ``v_reg``, so the law's own input checks are
    satisfied by construction and skipped on this hot path. For line-contact laws the force per width is
    scaled to the wheel (:attr:`DriveParams.law_contact`).

    Returns
    -------
    CreepForces with ``fx`` [N] of one wheel, shape of the broadcast inputs.
    """
    xi = np.clip(np.asarray(creepage, dtype=float), -1.0, 1.0)
    v0 = np.maximum(np.abs(np.asarray(speed, dtype=float)), params.v_reg)
    xi, v0 = np.broadcast_arrays(xi, v0)
    return _law_forces(params, params.rail_params(rail.friction, rail.roughness), theta_bulk, xi, v0)


def _law_forces(p: DriveParams, law_params: dict[str, float], theta_bulk: float, xi: np.ndarray,
                v0: np.ndarray) -> CreepForces:
    if "theta_bulk" in law_params:
        law_params["theta_bulk"] = max(float(theta_bulk), 0.0)
    contact, scale = p.law_contact
    zeros = np.zeros(xi.shape)
    forces = p.creep_law.function(contact, xi, zeros, zeros, v0, law_params)
    if scale != 1.0:
        forces = CreepForces(forces.fx * scale, forces.fy * scale, forces.normal_load * scale,
                             forces.temperature_rise, forces.max_temperature_rise, forces.mu, forces.law,
                             forces.extra)
    return forces


def running_resistance(speed, params: DriveParams) -> tuple[np.ndarray, np.ndarray]:
    """Davis resistance per axle R_run(v) = (A + B|v| + C v²) sgn(v) [N] and its derivative dR/dv [N s/m].

    The constant term fades in linearly below ``v_static`` so that it never pushes a vehicle at rest.
    """
    v = np.asarray(speed, dtype=float)
    av = np.abs(v)
    fade = np.minimum(av / params.v_static, 1.0)
    sign = np.sign(v)
    force = sign * (params.davis_a * fade + params.davis_b * av + params.davis_c * av * av)
    dforce = np.where(av < params.v_static, params.davis_a / params.v_static, 0.0) \
        + params.davis_b + 2.0 * params.davis_c * av
    return force, dforce


def _running_resistance_scalar(v: float, p: DriveParams) -> tuple[float, float]:
    """:func:`running_resistance` for one speed, in plain floats (the per-step path)."""
    av = abs(v)
    if av < p.v_static:
        return p.davis_a * v / p.v_static + math.copysign(p.davis_b * av + p.davis_c * av * av, v), \
            p.davis_a / p.v_static + p.davis_b + 2.0 * p.davis_c * av
    return math.copysign(p.davis_a + p.davis_b * av + p.davis_c * av * av, v), p.davis_b + 2.0 * p.davis_c * av


def _as_params(params: DriveParams | Mapping[str, object]) -> DriveParams:
    """python-control passes ``params`` as a dict: accept DriveParams, ``{"drive": DriveParams}`` (cheap: use
    this with ``control.nlsys(..., params={"drive": p})``) or a mapping of DriveParams fields."""
    if isinstance(params, DriveParams):
        return params
    if isinstance(params, Mapping) and isinstance(params.get("drive"), DriveParams) and len(params) == 1:
        return params["drive"]
    try:
        return DriveParams(**dict(params or {}))
    except TypeError as err:
        raise ParameterError(f"drive params: expected DriveParams or a mapping of its fields, got {params!r}") from err


def bulk_temperature_step(theta_bulk: float, power: float, speed: float, contact_temperature: float | None,
                          dt: float, params: DriveParams) -> float:
    """θ_b [K] after ``dt`` [s] of :func:`plant.heating.tread_temperature_step` with the axle's frictional
    ``power`` [W] (half per wheel) held; ``contact_temperature`` (thermal laws: Θ = θ_b + Θ_mean [K]) caps the
    heating so that Θ ≤ 2 Θ_mean (PHYSICS §6); None for isothermal laws (no cap)."""
    if params.heating is None:
        return float(theta_bulk)
    flash = None if contact_temperature is None else max(contact_temperature - theta_bulk, 0.0)
    return float(tread_temperature_step(max(theta_bulk, 0.0), 0.5 * abs(power), speed, dt, params.heating,
                                        flash_rise=flash))


_RATE_DT = 1e-3  # [s]; the bulk time constant is minutes, so a 1 ms step gives the rate to ~1e-5


def _heating_rate(theta_bulk: float, out: DriveOutputs, speed: float, p: DriveParams) -> float:
    """dθ_b/dt [K/s] from the heating model's step over a short interval."""
    temp = out.contact_temperature if p.creep_law.thermal else None
    return (bulk_temperature_step(theta_bulk, out.frictional_power, speed, temp, _RATE_DT, p) - theta_bulk) / _RATE_DT


def drive_rhs(t: float, x, u, params: DriveParams | Mapping[str, object]) -> np.ndarray:
    """dx/dt of the drive, python-control's ``updfcn(t, x, u, params)`` convention.

    Parameters
    ----------
    t : time [s] (unused: the drive is time-invariant)
    x : state, shape (5,) (module docstring for the order and units)
    u : input (torque request [N m], friction [-], roughness [-], grade [‰]), shape (4,)
    params : DriveParams (or a mapping of its fields)

    Returns
    -------
    dx/dt, shape (5,).
    """
    p = _as_params(params)
    state = DriveState(*(float(c) for c in np.asarray(x, dtype=float).reshape(5)))
    u = np.asarray(u, dtype=float).reshape(4)
    out, (force, _, _, _) = _evaluate(state, u, p)
    resistance, _ = _running_resistance_scalar(state.speed, p)
    target = min(p.max_torque, max(-p.max_torque, float(u[0])))
    return np.array([
        (2.0 * force - resistance - p.mass * GRAVITY * float(u[3]) * 1e-3) / p.mass,
        (state.torque - 2.0 * force * p.wheel_radius) / p.inertia,
        (target - state.torque) / p.torque_lag,
        _heating_rate(state.theta_bulk, out, state.speed, p),
        state.speed,
    ])


def drive_output(t: float, x, u, params: DriveParams | Mapping[str, object]) -> np.ndarray:
    """Outputs y, python-control's ``outfcn(t, x, u, params)``: the fields of :class:`DriveOutputs` in order.

    ``x`` of shape (5,); returns shape (9,).
    """
    p = _as_params(params)
    out, _ = _evaluate(DriveState(*np.asarray(x, dtype=float)), np.asarray(u, dtype=float), p)
    return np.array(out, dtype=float)


def _evaluate(state: DriveState, u, p: DriveParams, curve=None
              ) -> tuple[DriveOutputs, tuple[float, float, float, float]]:
    """Outputs at ``state`` and, for the integrator, (F, dF/dξ of one wheel, ∂ξ/∂v, ∂ξ/∂ω).

    With ``curve`` (a :class:`plant.peak.CreepCurve` covering the operating point) the law values come from
    its table; otherwise from one law call at ξ and ξ + h (the slope by a forward difference).
    """
    v, omega, torque, theta_b = state.speed, state.omega, state.torque, state.theta_bulk
    friction, roughness = float(u[1]), float(u[2])
    radius = p.wheel_radius
    v0 = max(abs(v), p.v_reg)
    slip = omega * radius - v
    xi = slip / v0
    clipped = abs(xi) >= 1.0
    xc = max(-1.0, min(1.0, xi))
    if curve is not None:
        f0, slope, mu, temp = curve.at(xc, v0)
    else:
        h = 1e-6 + 1e-3 * abs(xc)
        x2 = xc + h if xc + h <= 1.0 else xc - h
        forces = _law_forces(p, p.rail_params(friction, roughness), theta_b, np.array([xc, x2]),
                             np.array([v0, v0]))
        f0, f1 = float(forces.fx[0]), float(forces.fx[1])
        slope = (f1 - f0) / (x2 - xc)
        mu = friction if forces.mu is None else float(forces.mu[0])
        temp = theta_b if forces.temperature_rise is None else float(forces.temperature_rise[0])
    load = p.wheel_load
    out = DriveOutputs(creepage=xi, creep_force=2.0 * f0, traction_coeff=f0 / load, slope=slope / load, mu=mu,
                       contact_temperature=temp, frictional_power=abs(2.0 * f0 * slip),
                       motor_torque=torque / p.gear_ratio, motor_speed=omega * p.gear_ratio)
    if clipped:
        dxi_dv = dxi_dw = 0.0
    else:
        dxi_dw = radius / v0
        dxi_dv = -(1.0 + (xi if v > 0 else -xi)) / v0 if abs(v) > p.v_reg else -1.0 / v0
    return out, (f0, slope, dxi_dv, dxi_dw)


def step(state, u, dt: float, params: DriveParams, *, curve=None, heat: bool = True
         ) -> tuple[DriveState, DriveOutputs]:
    """Advance the drive by ``dt`` [s]: a linearly implicit step, stable at any creep stiffness.

    * torque: the exact solution of the first-order lag over the step (the request is held);
    * (v, ω): one linearly implicit (Rosenbrock–Euler) step, (I − dt A) Δ = dt f, with A the Jacobian of the
      creep coupling (slope dF/dξ from a second point of the same vectorised law call) and of the running
      resistance; A-stable, so the wheel's creep mode (time constant J v0/(2 k R²), well below 1 ms near
      standstill) is damped instead of exploding; the torque enters as its mean over the step;
    * bulk temperature: ``plant.heating.step`` with the power at the start of the step;
    * position: trapezoidal.

    Parameters
    ----------
    state : DriveState or a sequence of 5 numbers (module docstring)
    u : input (torque request [N m], friction [-], roughness [-], grade [‰]), :func:`drive_input`
    dt : step [s], > 0
    params : DriveParams
    curve : optional :class:`plant.peak.CreepCurve` that covers the operating point (its ``covers``): law
        values are then interpolated from it instead of calling the law (what :class:`Drive` does)
    heat : advance the bulk temperature (False: the caller does it less often, as :class:`Drive` does)

    Returns
    -------
    (new state, outputs at the state entering the step)
    """
    if not dt > 0.0:
        raise ParameterError(f"dt: expected > 0 s, got {dt!r}")
    p = params
    s = state if isinstance(state, DriveState) else DriveState(*(float(c) for c in state))
    t_req, grade = float(u[0]), float(u[3])
    out, (force, slope, dxi_dv, dxi_dw) = _evaluate(s, u, p, curve)
    # torque lag, exact for a held request; its mean over the step drives the wheel
    target = max(-p.max_torque, min(p.max_torque, t_req))
    decay = math.exp(-dt / p.torque_lag)
    torque_new = target + (s.torque - target) * decay
    torque_mean = target + (s.torque - target) * (1.0 - decay) * p.torque_lag / dt
    # linearly implicit Euler on (v, ω)
    m, inertia, radius = p.mass, p.inertia, p.wheel_radius
    resistance, dresistance = _running_resistance_scalar(s.speed, p)
    f_v = (2.0 * force - resistance - m * GRAVITY * grade * 1e-3) / m
    f_w = (torque_mean - 2.0 * force * radius) / inertia
    a11 = (2.0 * slope * dxi_dv - dresistance) / m
    a12 = 2.0 * slope * dxi_dw / m
    a21 = -2.0 * radius * slope * dxi_dv / inertia
    a22 = -2.0 * radius * slope * dxi_dw / inertia
    m11, m12, m21, m22 = 1.0 - dt * a11, -dt * a12, -dt * a21, 1.0 - dt * a22
    det = m11 * m22 - m12 * m21
    if det < 0.1:  # only for an absurdly steep falling creep curve: fall back to the explicit step
        m11, m12, m21, m22, det = 1.0, 0.0, 0.0, 1.0, 1.0
    dv = dt * (f_v * m22 - m12 * f_w) / det
    dw = dt * (m11 * f_w - m21 * f_v) / det
    v_new = s.speed + dv
    theta_new = s.theta_bulk
    if heat:
        temp = out.contact_temperature if p.creep_law.thermal else None
        theta_new = bulk_temperature_step(s.theta_bulk, out.frictional_power, s.speed, temp, dt, p)
    new = DriveState(v_new, s.omega + dw, torque_new, theta_new, s.position + 0.5 * (s.speed + v_new) * dt)
    return new, out


class Drive:
    """Thin stateful shell around :func:`step`: holds the state, the rail and a cached creep curve.

    The law is evaluated on a table (:func:`plant.peak.creep_curve`) rebuilt only when the rolling speed
    leaves its speed bracket (5 %), the bulk temperature moves by more than ``theta_tol`` or the rail
    changes; each step then costs a table look-up instead of a law call.

    Parameters
    ----------
    params : DriveParams
    state : initial state (default: at rest, cold)
    rail : initial rail condition
    theta_tol : bulk temperature change that triggers a new table [K]
    heating_interval : the bulk temperature (τ of minutes) is advanced with the mean power of this
        interval [s] instead of every step
    """

    def __init__(self, params: DriveParams, state: DriveState = DriveState(), rail: RailState = DRY_RAIL, *,
                 theta_tol: float = 0.1, heating_interval: float = 0.1) -> None:
        self.params = params
        self.state = DriveState(*(float(c) for c in state))
        self.rail = rail
        self.theta_tol = float(theta_tol)
        self.outputs: DriveOutputs | None = None
        self._curve = None
        self.curve_builds = 0
        self.heating_interval = float(heating_interval)
        self._energy = self._heat_time = 0.0

    def curve(self):
        """The creep curve table at the current operating point (rebuilt if it no longer covers it)."""
        v0 = max(abs(self.state.speed), self.params.v_reg)
        c = self._curve
        if c is None or not c.covers(v0, self.state.theta_bulk, self.rail, theta_tol=self.theta_tol):
            from .peak import creep_curve  # plant.peak builds on this module
            c = self._curve = creep_curve(self.params, self.rail, self.state.theta_bulk, v0)
            self.curve_builds += 1
        return c

    def step(self, torque_request: float, dt: float) -> DriveOutputs:
        """Advance by ``dt`` [s] under ``torque_request`` [N m]; returns the outputs at the entering state."""
        rail = self.rail
        u = (float(torque_request), rail.friction, rail.roughness, rail.grade)
        state, out = step(self.state, u, dt, self.params, curve=self.curve(), heat=False)
        self._energy += out.frictional_power * dt
        self._heat_time += dt
        if self._heat_time >= self.heating_interval - 1e-12:
            temp = out.contact_temperature if self.params.creep_law.thermal else None
            theta = bulk_temperature_step(state.theta_bulk, self._energy / self._heat_time, state.speed, temp,
                                          self._heat_time, self.params)
            state = state._replace(theta_bulk=theta)
            self._energy = self._heat_time = 0.0
        self.state, self.outputs = state, out
        return out

    def peak(self) -> tuple[float, float]:
        """(peak F/N [-], creepage at the peak [-]) at the current operating point, from the cached table."""
        v0 = max(abs(self.state.speed), self.params.v_reg)
        return self.curve().peak(v0, self.params.wheel_load)
