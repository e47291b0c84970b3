"""The pure core of the drive: python-control's rhs/output (:func:`drive_rhs`, :func:`drive_output`), the
linearly implicit fixed step (:func:`step`) and the bulk temperature of the tread."""
from __future__ import annotations

import math
from typing import Mapping, NoReturn

import numpy as np

from ..errors import ParameterError
from ..heating import contact_entry_temperature, tread_temperature_step
from .forces import _law_forces, contact_temperature, _running_resistance_scalar
from .params import DriveParams
from .state import DriveOutputs, DriveState

GRAVITY = 9.81
"""Standard gravity [m/s²]."""

_new = tuple.__new__
"""``_new(DriveState, (…))`` makes the NamedTuple without its Python ``__new__`` (half the cost per step)."""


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


def _rigid_only(p: DriveParams) -> DriveParams:
    """``p``, refused when it describes a torsional drive (whose states the rigid equations do not have)."""
    if p.torsion is not None:
        raise ParameterError(f"torsion: the rigid drive's step got a torsional drivetrain ({p.torsion.name}); "
                             f"expected torsion=None, or plant.drive.torsional_step / torsional_rhs")
    return p


def refuse_step(dt: float) -> NoReturn:
    """Raise the ParameterError of a step ``dt`` [s] that is not > 0 (a NaN included)."""
    raise ParameterError(f"dt: expected > 0 s, got {dt!r}")


def bulk_temperature_step(theta_bulk: float, power: float, speed: float, contact_temperature: float | None,
                          dt: float, params: DriveParams) -> float:
    """θ_b [K] after ``dt`` [s] of :func:`plant.heating.tread_temperature_step` with the axle's frictional
    ``power`` [W] (half per wheel) held; ``contact_temperature`` (thermal laws: Θ = θ_b/2 + Θ_eq [K], the tread
    on a cold rail, :mod:`plant.heating`) caps the heating at θ_b ≤ 2 Θ_eq, where Θ stops exceeding θ_b;
    None for isothermal laws (no cap)."""
    if params.heating is None:
        return float(theta_bulk)
    entry = float(contact_entry_temperature(max(theta_bulk, 0.0)))
    flash = None if contact_temperature is None else max(contact_temperature - entry, 0.0)
    return float(tread_temperature_step(max(theta_bulk, 0.0), 0.5 * abs(power), speed, dt, params.heating,
                                        flash_rise=flash))


def _bulk_step(theta_bulk: float, power: float, speed: float, out: DriveOutputs, dt: float, p: DriveParams
               ) -> float:
    """:func:`bulk_temperature_step` capped by the contact temperature in ``out`` when the law is thermal."""
    temp = out.contact_temperature if p.creep_law.thermal else None
    return bulk_temperature_step(theta_bulk, power, speed, temp, dt, p)


_RATE_DT = 1e-3  # [s]; the bulk time constant is minutes, so a 1 ms step gives the rate to ~1e-5


def _heating_rate(theta_bulk: float, out: DriveOutputs, speed: float, p: DriveParams) -> float:
    """dθ_b/dt [K/s] from the heating model's step over a short interval."""
    return (_bulk_step(theta_bulk, out.frictional_power, speed, out, _RATE_DT, p) - theta_bulk) / _RATE_DT


def _torque_target(request: float, p: DriveParams) -> float:
    """Where the axle torque heads: the request clipped to ±``max_torque`` [N m], as
    ``max(-max_torque, min(max_torque, request))`` (a NaN to +max_torque) without the builtins' call cost."""
    limit = p.max_torque
    upper = request if request < limit else limit
    return upper if upper > -limit else -limit


def _accelerations(force: float, torque: float, resistance: float, grade: float, p: DriveParams
                   ) -> tuple[float, float]:
    """(dv/dt [m/s²], dω/dt [rad/s²]) from the creep force of one wheel [N], the axle torque [N m], the running
    resistance [N] and the grade [‰] (equations in :mod:`plant.drive`)."""
    return ((2.0 * force - resistance - p.mass * GRAVITY * grade * 1e-3) / p.mass,
            (torque - 2.0 * force * p.wheel_radius) / p.inertia)


def drive_rhs(t: float, x, u, params: DriveParams | Mapping[str, object]) -> np.ndarray:
    """dx/dt of the drive, python-control's ``updfcn(t, x, u, params)`` convention.

    Parameters
    ----------
    t : time [s] (unused: the drive is time-invariant)
    x : state, shape (5,) (:mod:`plant.drive` for the order and units)
    u : input (torque request [N m], friction [-], roughness [-], grade [‰]), shape (4,)
    params : DriveParams (or a mapping of its fields)

    Returns
    -------
    dx/dt, shape (5,).
    """
    p = _rigid_only(_as_params(params))
    state = DriveState(*(float(c) for c in np.asarray(x, dtype=float).reshape(5)))
    u = np.asarray(u, dtype=float).reshape(4)
    out, (force, _, _, _) = _evaluate(state, u, p)
    resistance, _ = _running_resistance_scalar(state.speed, p)
    dv, dw = _accelerations(force, state.torque, resistance, float(u[3]), p)
    return np.array([
        dv, dw,
        (_torque_target(float(u[0]), p) - state.torque) / p.torque_lag,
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

    With ``curve`` (a :class:`plant.drive.peak.CreepCurve` covering the operating point) the law values come from
    its table; otherwise from one law call at ξ and ξ + h (the slope by a forward difference).
    """
    v, omega, torque, theta_b, _ = state
    radius, v_reg = p.wheel_radius, p.v_reg
    speed = abs(v)
    v0 = v_reg if v_reg > speed else speed          # max(|v|, v_reg), in max's own order
    slip = omega * radius - v
    xi = slip / v0
    xc = (xi if xi > -1.0 else -1.0) if xi < 1.0 else 1.0   # max(-1, min(1, ξ)), a NaN to 1 as there
    if curve is not None:
        f0, slope, mu, temp = curve.at(xc, v0)
    else:
        f0, slope, mu, temp = _law_point(p, float(u[1]), float(u[2]), theta_b, xc, v0)
    load, gear = p.wheel_load, p.gear_ratio
    force = 2.0 * f0
    out = _new(DriveOutputs, (xi, force, f0 / load, slope / load, mu, temp, abs(force * slip), torque / gear,
                              omega * gear))
    if abs(xi) >= 1.0:  # clipped: the law sees ξ = ±1 whatever the speeds
        return out, (f0, slope, 0.0, 0.0)
    dxi_dv = -(1.0 + (xi if v > 0 else -xi)) / v0 if speed > v_reg else -1.0 / v0
    return out, (f0, slope, dxi_dv, radius / v0)


def _law_point(p: DriveParams, friction: float, roughness: float, theta_b: float, xc: float, v0: float
               ) -> tuple[float, float, float, float]:
    """(F, dF/dξ of one wheel, μ, Θ) from one law call at ξ and ξ + h (the slope by a forward difference)."""
    h = 1e-6 + 1e-3 * abs(xc)
    x2 = xc + h if xc + h <= 1.0 else xc - h
    forces = _law_forces(p, p.rail_params(friction, roughness), theta_b, np.array([xc, x2]), np.array([v0, v0]))
    f0, f1 = float(forces.fx[0]), float(forces.fx[1])
    mu = friction if forces.mu is None else float(forces.mu[0])
    return f0, (f1 - f0) / (x2 - xc), mu, float(contact_temperature(forces, theta_b)[0])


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
    state : DriveState or a sequence of 5 numbers (:mod:`plant.drive`)
    u : input (torque request [N m], friction [-], roughness [-], grade [‰]), :func:`drive_input`
    dt : step [s], > 0
    params : DriveParams
    curve : optional :class:`plant.drive.peak.CreepCurve` that covers the operating point (its ``covers``): law
        values are then interpolated from it instead of calling the law (what :class:`Drive` does)
    heat : advance the bulk temperature (False: the caller does it less often, as :class:`Drive` does)

    Returns
    -------
    (new state, outputs at the state entering the step)
    """
    if not dt > 0.0:
        refuse_step(dt)
    p = _rigid_only(params)
    s = state if isinstance(state, DriveState) else DriveState(*(float(c) for c in state))
    return _advance(s, u, float(u[0]), float(u[3]), dt, p, curve, heat)


def _advance(s: DriveState, u, torque_request: float, grade: float, dt: float, p: DriveParams, curve, heat: bool
             ) -> tuple[DriveState, DriveOutputs]:
    """:func:`step` without its checks (what :class:`plant.drive.Drive` calls every step): ``s`` a DriveState,
    ``torque_request`` and ``grade`` u[0] and u[3] as floats, ``dt`` > 0, ``p`` a rigid drive's."""
    out, (force, slope, dxi_dv, dxi_dw) = _evaluate(s, u, p, curve)
    speed, omega, torque, theta_b, position = s
    # torque lag, exact for a held request; its mean over the step drives the wheel
    target = _torque_target(torque_request, p)
    lag = p.torque_lag
    decay = math.exp(-dt / lag)
    torque_new = target + (torque - target) * decay
    torque_mean = target + (torque - target) * (1.0 - decay) * lag / dt
    # linearly implicit Euler on (v, ω)
    m, inertia, radius = p.mass, p.inertia, p.wheel_radius
    resistance, dresistance = _running_resistance_scalar(speed, p)
    f_v, f_w = _accelerations(force, torque_mean, resistance, grade, p)
    a11 = (2.0 * slope * dxi_dv - dresistance) / m
    a12 = 2.0 * slope * dxi_dw / m
    a21 = -2.0 * radius * slope * dxi_dv / inertia
    a22 = -2.0 * radius * slope * dxi_dw / inertia
    m11, m12, m21, m22 = 1.0 - dt * a11, -dt * a12, -dt * a21, 1.0 - dt * a22
    det = m11 * m22 - m12 * m21
    if det < 0.1:  # only for an absurdly steep falling creep curve: fall back to the explicit step
        m11, m12, m21, m22, det = 1.0, 0.0, 0.0, 1.0, 1.0
    v_new = speed + dt * (f_v * m22 - m12 * f_w) / det
    omega_new = omega + dt * (m11 * f_w - m21 * f_v) / det
    if heat:
        theta_b = _bulk_step(theta_b, out.frictional_power, speed, out, dt, p)
    return _new(DriveState, (v_new, omega_new, torque_new, theta_b, position + 0.5 * (speed + v_new) * dt)), out
