"""The torsional drivetrain: motor rotor, shaft and wheelset (``DriveParams(torsion=TorsionParams(...))``).

State vector ``x`` (shape (7,), :class:`TorsionalState`): the rigid drive's five (:mod:`plant.drive`; ``omega``
is the wheelset's) and

====  ===========  ========  =====================================================
 idx  name         unit      meaning
====  ===========  ========  =====================================================
 5    motor_omega  rad/s     rotor speed, axle-referred (the rotor's own speed / gear ratio)
 6    twist        rad       shaft twist φ, axle-referred: ∫ (ω_m − ω_w) dt
====  ===========  ========  =====================================================

Equations (axle-referred; J the drive's total inertia, i its gear ratio, TorsionParams k, ζ, J_r)::

    T_s = k φ + c (ω_m − ω_w)          shaft torque,  c = 2 ζ √(k J_m J_w/(J_m + J_w))
    J_m dω_m/dt = T − T_s              J_m = J_r i²  (the motor torque T acts on the rotor)
    J_w dω_w/dt = T_s − 2 F R          J_w = J − J_m
    dφ/dt = ω_m − ω_w

and the rest as the rigid drive (creepage from the wheelset's ω_w). For k → ∞ this is the rigid axle.

The creep force acts on the wheelset like a damper: with dF/dξ the slope of one wheel and ∂ξ/∂ω_w = R/v0 it
adds 2 R² (dF/dξ)/v0 [N m s] to the wheelset; a falling creep curve beyond the peak makes it negative and can
drive the shaft mode unstable (Dybala 2022, doi:10.14311/APP.2022.35.0001: the creep slope as damping of the
torsion system; :mod:`controller.torsion` computes the mode).

Integration (:func:`torsional_step`): the mechanical states (v, ω_w, ω_m, φ) advance by the exponential
Rosenbrock–Euler step x ← x + h φ₁(hA) f(x), with A the Jacobian of the creep coupling, the running resistance
and the shaft; it is exact for the linearised drive, so neither the mode's frequency nor its damping depends
on the step while the creep curve is locally linear, and stiff creep modes (near standstill) decay as they
should. The drive step is cut into ⌈dt f₀ / 0.05⌉ sub-steps (at least 20 per period of the free mode f₀) for
the curve's nonlinearity; the torque lag is exact per sub-step. A free mode at or above the step's Nyquist rate
1/(2 dt) is refused.
"""
from __future__ import annotations

import math
from typing import Mapping, NamedTuple

import numpy as np

from ..errors import ParameterError
from .dynamics import _accelerations, _as_params, _bulk_step, _evaluate, _heating_rate, _torque_target, refuse_step
from .forces import _running_resistance_scalar
from .params import DriveParams
from .state import DriveOutputs, DriveState

#: sub-steps per period of the free shaft mode (at least)
POINTS_PER_PERIOD = 20


class TorsionalState(NamedTuple):
    """The torsional drive's state; ``np.asarray(state)`` is the vector of shape (7,) (module docstring)."""

    speed: float = 0.0
    omega: float = 0.0
    torque: float = 0.0
    theta_bulk: float = 0.0
    position: float = 0.0
    motor_omega: float = 0.0
    twist: float = 0.0

    @classmethod
    def of(cls, state, params: DriveParams) -> "TorsionalState":
        """A TorsionalState from a sequence of 7 numbers, or of the rigid drive's 5 (rotor at the wheelset's speed,
        shaft twisted by the torque it carries, T/k)."""
        values = [float(c) for c in state]
        if len(values) == 7:
            return cls(*values)
        if len(values) != 5:
            raise ParameterError(f"state: expected 5 (rigid) or 7 (torsional) values, got {len(values)}")
        return cls(*values, values[1], values[2] / _shaft(params).stiffness)


def _shaft(p: DriveParams):
    """The drive's :class:`plant.drive.shaft.ShaftConstants` (refuses the rigid axle)."""
    shaft = p.shaft
    if shaft is None:
        raise ParameterError("torsion: expected DriveParams(torsion=TorsionParams(...)) for the torsional drive, "
                             "got None (the rigid axle: use plant.drive.step)")
    return shaft


def inertias(params: DriveParams) -> tuple[float, float]:
    """(J_m, J_w): rotor and wheelset inertia, axle-referred [kg m²]."""
    shaft = _shaft(params)
    return shaft.rotor, shaft.wheelset


def shaft_damping(params: DriveParams) -> float:
    """The shaft's viscous damping c = 2 ζ √(k J_m J_w/(J_m + J_w)) [N m s/rad]."""
    return _shaft(params).damping


def free_mode_frequency(params: DriveParams) -> float:
    """Natural frequency of the shaft mode without the rail [Hz] (rotor against wheelset)."""
    return _shaft(params).omega0 / (2.0 * math.pi)


def shaft_torque(state, params: DriveParams) -> float:
    """T_s = k φ + c (ω_m − ω_w) [N m], axle-referred, of a :class:`TorsionalState` (or its 7 numbers)."""
    s = state if isinstance(state, TorsionalState) else TorsionalState(*(float(c) for c in state))
    shaft = _shaft(params)
    return shaft.stiffness * s.twist + shaft.damping * (s.motor_omega - s.omega)


def substeps(dt: float, params: DriveParams) -> int:
    """Sub-steps of a drive step ``dt`` [s]: at least :data:`POINTS_PER_PERIOD` per period of the free mode.

    Raises
    ------
    ParameterError : the free mode is at or above the step's Nyquist rate 1/(2 dt)
    """
    shaft = _shaft(params)
    f0 = shaft.omega0 / (2.0 * math.pi)
    nyquist = 0.5 / dt
    if f0 >= nyquist:
        k_max = shaft.stiffness * (nyquist / f0) ** 2
        raise ParameterError(f"shaft_stiffness: the free torsional mode ({f0:.4g} Hz) must lie below the plant's "
                             f"Nyquist rate {nyquist:.4g} Hz (step {dt * 1e3:g} ms); expected < {k_max:.4g} N m/rad, "
                             f"got {shaft.stiffness:.4g}")
    return max(1, math.ceil(dt * f0 * POINTS_PER_PERIOD - 1e-9))


def mechanical_jacobian(params: DriveParams, slope: float, dxi_dv: float, dxi_dw: float, dresistance: float
                        ) -> np.ndarray:
    """∂f/∂(v, ω_w, ω_m, φ) of the mechanical states, shape (4, 4).

    ``slope`` dF/dξ of one wheel [N], ``dxi_dv`` [s/m] and ``dxi_dw`` [s] the creepage's derivatives,
    ``dresistance`` dR_run/dv [N s/m] (what :func:`plant.drive.dynamics._evaluate` and the running resistance
    give at the operating point).
    """
    return np.array(_jacobian_rows(params, slope, dxi_dv, dxi_dw, dresistance))


def _jacobian_rows(p: DriveParams, slope: float, dxi_dv: float, dxi_dw: float, dresistance: float
                   ) -> list[list[float]]:
    """:func:`mechanical_jacobian` as nested lists of floats."""
    rotor, wheelset, k, c, _ = _shaft(p)
    r = p.wheel_radius
    return [
        [(2.0 * slope * dxi_dv - dresistance) / p.mass, 2.0 * slope * dxi_dw / p.mass, 0.0, 0.0],
        [-2.0 * r * slope * dxi_dv / wheelset, (-2.0 * r * slope * dxi_dw - c) / wheelset, c / wheelset, k / wheelset],
        [0.0, c / rotor, -c / rotor, -k / rotor],
        [0.0, -1.0, 1.0, 0.0],
    ]


def _mechanical_rates(s: TorsionalState, force: float, torque: float, resistance: float, grade: float,
                      p: DriveParams) -> tuple[float, float, float, float]:
    """(dv/dt, dω_w/dt, dω_m/dt, dφ/dt) for the creep force of one wheel [N] and the motor torque [N m]."""
    rotor, wheelset, k, c, _ = _shaft(p)
    ts = k * s.twist + c * (s.motor_omega - s.omega)
    dv, _ = _accelerations(force, 0.0, resistance, grade, p)
    return dv, (ts - 2.0 * force * p.wheel_radius) / wheelset, (torque - ts) / rotor, s.motor_omega - s.omega


def _rigid(s: TorsionalState) -> DriveState:
    return DriveState(s.speed, s.omega, s.torque, s.theta_bulk, s.position)


def _motor_side(out: DriveOutputs, s: TorsionalState, p: DriveParams) -> DriveOutputs:
    """The outputs with the motor speed of the rotor (not of the wheelset)."""
    return out._replace(motor_speed=s.motor_omega * p.gear_ratio)


def torsional_outputs(state, u, params: DriveParams, curve=None) -> DriveOutputs:
    """The outputs :func:`torsional_step` reports from ``state`` (those at the state entering it), without
    stepping; ``u`` and ``curve`` as there."""
    s = TorsionalState.of(state, params)
    return _motor_side(_evaluate(_rigid(s), u, params, curve)[0], s, params)


def torsional_rhs(t: float, x, u, params: DriveParams | Mapping[str, object]) -> np.ndarray:
    """dx/dt of the torsional drive, python-control's ``updfcn(t, x, u, params)`` convention.

    ``x`` shape (7,) (module docstring), ``u`` the rigid drive's input (shape (4,)); returns shape (7,).
    """
    p = _as_params(params)
    s = TorsionalState(*(float(c) for c in np.asarray(x, dtype=float).reshape(7)))
    u = np.asarray(u, dtype=float).reshape(4)
    out, (force, _, _, _) = _evaluate(_rigid(s), u, p)
    resistance, _ = _running_resistance_scalar(s.speed, p)
    dv, dww, dwm, dphi = _mechanical_rates(s, force, s.torque, resistance, float(u[3]), p)
    return np.array([dv, dww, (_torque_target(float(u[0]), p) - s.torque) / p.torque_lag,
                     _heating_rate(s.theta_bulk, out, s.speed, p), s.speed, dwm, dphi])


def torsional_output(t: float, x, u, params: DriveParams | Mapping[str, object]) -> np.ndarray:
    """Outputs y (the fields of :class:`DriveOutputs`, shape (9,)), python-control's ``outfcn``; the motor
    speed is the rotor's."""
    p = _as_params(params)
    s = TorsionalState(*(float(c) for c in np.asarray(x, dtype=float).reshape(7)))
    out, _ = _evaluate(_rigid(s), np.asarray(u, dtype=float), p)
    return np.array(_motor_side(out, s, p), dtype=float)


def _expm(m: np.ndarray) -> np.ndarray:
    """Matrix exponential of a small matrix: scaling and squaring with a degree-10 Taylor polynomial
    (‖m/2^s‖₁ ≤ 1/2: relative truncation below 2e-11)."""
    norm = float(np.abs(m).sum(axis=0).max())
    squarings = max(0, math.ceil(math.log2(norm / 0.5))) if norm > 0.5 else 0
    a = m / 2.0**squarings
    eye = np.eye(len(m))
    result = eye + a / 10.0
    for k in range(9, 0, -1):
        result = eye + (a @ result) / k
    for _ in range(squarings):
        result = result @ result
    return result


def _phi1_times_4(m: list[list[float]], v: list[float]) -> tuple[float, ...]:
    """:func:`_phi1_times` of a 4 × 4 matrix and a 4-vector as lists: the Horner branch in plain floats
    (:func:`_norm1_4`, :func:`_horner4`: the same floats), the exponential branch through numpy."""
    if _norm1_4(m) <= 1.0:
        return _horner4(m, v)
    return tuple(_phi1_times(np.array(m), np.array(v)).tolist())


def _phi1_times(m: np.ndarray, v: np.ndarray) -> np.ndarray:
    """φ₁(m) v = Σ m^j v/(j+1)! for a small matrix ``m`` and vector ``v``: Horner on the vector (degree 14,
    truncation below 1e-12) when ‖m‖₁ ≤ 1, else from the exponential of the augmented matrix [[m, v], [0, 0]]."""
    if float(np.abs(m).sum(axis=0).max()) <= 1.0:
        r = v
        for j in range(15, 1, -1):
            r = v + (m @ r) / j
        return r
    n = len(v)
    aug = np.zeros((n + 1, n + 1))
    aug[:n, :n], aug[:n, n] = m, v
    return _expm(aug)[:n, n]


def _norm1_4(m: list[list[float]]) -> float:
    """‖m‖₁ (largest column sum of |m|) of a 4 × 4 matrix as nested lists, each column summed top to bottom
    as numpy's ``np.abs(m).sum(axis=0)`` does (the same float)."""
    (a00, a01, a02, a03), (a10, a11, a12, a13), (a20, a21, a22, a23), (a30, a31, a32, a33) = m
    return max(((abs(a00) + abs(a10)) + abs(a20)) + abs(a30), ((abs(a01) + abs(a11)) + abs(a21)) + abs(a31),
               ((abs(a02) + abs(a12)) + abs(a22)) + abs(a32), ((abs(a03) + abs(a13)) + abs(a23)) + abs(a33))


def _horner4(m: list[list[float]], v: list[float]) -> tuple[float, float, float, float]:
    """``r = v; r = v + (m @ r) / j`` for j = 15 … 2 with a 4 × 4 ``m`` (nested lists) and 4-vector ``v``, in
    Python floats: each row · r is summed as numpy's matmul sums a 4-element dot on x86-64,
    (m₀r₀ + m₂r₂) + (m₁r₁ + m₃r₃), so every result is bit-identical to the numpy expression (tested on random
    matrices) at a third of its cost."""
    (a00, a01, a02, a03), (a10, a11, a12, a13), (a20, a21, a22, a23), (a30, a31, a32, a33) = m
    v0, v1, v2, v3 = v
    r0, r1, r2, r3 = v
    for j in range(15, 1, -1):
        r0, r1, r2, r3 = (v0 + ((a00 * r0 + a02 * r2) + (a01 * r1 + a03 * r3)) / j,
                          v1 + ((a10 * r0 + a12 * r2) + (a11 * r1 + a13 * r3)) / j,
                          v2 + ((a20 * r0 + a22 * r2) + (a21 * r1 + a23 * r3)) / j,
                          v3 + ((a30 * r0 + a32 * r2) + (a31 * r1 + a33 * r3)) / j)
    return r0, r1, r2, r3


def _substep(s: TorsionalState, u, h: float, p: DriveParams, curve) -> tuple[TorsionalState, DriveOutputs]:
    t_req, grade = float(u[0]), float(u[3])
    out, (force, slope, dxi_dv, dxi_dw) = _evaluate(_rigid(s), u, p, curve)
    target = _torque_target(t_req, p)
    decay = math.exp(-h / p.torque_lag)
    torque_new = target + (s.torque - target) * decay
    torque_mean = target + (s.torque - target) * (1.0 - decay) * p.torque_lag / h
    resistance, dresistance = _running_resistance_scalar(s.speed, p)
    rates = _mechanical_rates(s, force, torque_mean, resistance, grade, p)
    # h φ₁(hA) f from the exponential of the augmented matrix, in coordinates where the twist is scaled by
    # the free mode ω₀ (ψ = ω₀ φ), so that the shaft's entries are ω₀ h and the Taylor series needs few squarings
    # (in plain floats: the same products and quotients, element by element, as on numpy arrays)
    omega0 = _shaft(p).omega0
    jac = [[h * a for a in row] for row in _jacobian_rows(p, slope, dxi_dv, dxi_dw, dresistance)]
    jac[3] = [a * omega0 for a in jac[3]]
    for row in jac:
        row[3] = row[3] / omega0
    rates = [h * x for x in rates]
    rates[3] = rates[3] * omega0
    dv, dww, dwm, dpsi = _phi1_times_4(jac, rates)
    dphi = dpsi / omega0
    v_new = s.speed + dv
    new = TorsionalState(v_new, s.omega + dww, torque_new, s.theta_bulk, s.position + 0.5 * (s.speed + v_new) * h,
                         s.motor_omega + dwm, s.twist + dphi)
    return new, out


def torsional_step(state, u, dt: float, params: DriveParams, *, curve=None, heat: bool = True
                   ) -> tuple[TorsionalState, DriveOutputs]:
    """Advance the torsional drive by ``dt`` [s] in :func:`substeps` exponential Rosenbrock–Euler sub-steps.

    Parameters
    ----------
    state : TorsionalState, or 7 numbers, or the rigid drive's 5 (:meth:`TorsionalState.of`)
    u : input (torque request [N m], friction [-], roughness [-], grade [‰]), :func:`plant.drive.drive_input`
    dt : step [s], > 0, with the free shaft mode below its Nyquist rate 1/(2 dt)
    params : DriveParams with ``torsion`` set
    curve, heat : as :func:`plant.drive.step`

    Returns
    -------
    (new state, outputs at the state entering the step; the motor speed is the rotor's)

    Raises
    ------
    ParameterError : dt ≤ 0, no ``torsion`` in ``params``, or a mode above the Nyquist rate
    """
    if not dt > 0.0:
        refuse_step(dt)
    p = params
    s = TorsionalState.of(state, p)
    n = substeps(dt, p)
    h = dt / n
    first = None
    for _ in range(n):
        s_in = s
        s, out = _substep(s, u, h, p, curve)
        if first is None:
            first = _motor_side(out, s_in, p)
            entering = s_in
    if heat:
        s = s._replace(theta_bulk=_bulk_step(entering.theta_bulk, first.frictional_power, entering.speed, first, dt,
                                             p))
    return s, first


__all__ = ["POINTS_PER_PERIOD", "TorsionalState", "free_mode_frequency", "inertias", "mechanical_jacobian",
           "shaft_damping", "shaft_torque", "substeps", "torsional_output", "torsional_rhs", "torsional_step"]
