"""A constant-creepage PI slip controller: the stand-in until the Kalman-based slip controller lands.

The controller measures creepage from wheel angular speed and ground speed, drives it to a fixed set point
(1 % by default) with a PI on the axle torque, and never asks for more than the driver's demand:

    xi = (omega R - v) / max(|v|, v_reg)
    e  = xi_set - xi
    u  = clip(Kp e + I, 0, T_demand),     dI/dt = Ki e

Anti-windup by integrator tracking: whenever the output saturates, the integrator is reset to the value that
puts the unsaturated output exactly on the limit (``I = u - Kp e``), so the controller leaves saturation the
moment the error changes sign. Pure step function :func:`creep_pi_step` plus the thin shell :class:`CreepPI`.
No CAN, no clock: the caller passes ``dt``.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

from plant.errors import check_positive, check_range


@dataclass(frozen=True)
class CreepPIParams:
    """Parameters of the constant-creepage PI (SI units; torques axle-referred).

    Attributes
    ----------
    setpoint : float
        Creepage set point [-] (0.01 = 1 %).
    kp : float
        Proportional gain [N m per unit creepage].
    ki : float
        Integral gain [N m / s per unit creepage].
    wheel_radius : float
        Wheel rolling radius [m].
    v_reg : float
        Regularisation speed of the creepage near standstill [m/s] (the plant's convention).
    max_torque : float
        Axle torque at 100 % traction demand [N m].
    """

    setpoint: float = 0.01
    kp: float = 1.0e6
    ki: float = 5.0e7
    wheel_radius: float = 0.5
    v_reg: float = 0.5
    max_torque: float = 60.0e3

    def __post_init__(self) -> None:
        check_range("setpoint", self.setpoint, 0.0, 0.5)
        check_range("kp", self.kp, 0.0, unit="N m")
        check_range("ki", self.ki, 0.0, unit="N m/s")
        check_positive("wheel_radius", self.wheel_radius, unit="m")
        check_positive("v_reg", self.v_reg, unit="m/s")
        check_positive("max_torque", self.max_torque, unit="N m")


@dataclass(frozen=True, slots=True)
class CreepPIState:
    """Integrator state [N m]."""

    integral: float = 0.0


def measured_creepage(omega: float, speed: float, *, wheel_radius: float, v_reg: float) -> float:
    """Creepage ``(omega R - v) / max(|v|, v_reg)`` [-] from wheel speed [rad/s] and ground speed [m/s]."""
    return (omega * wheel_radius - speed) / max(abs(speed), v_reg)


def creep_pi_step(state: CreepPIState, *, creepage: float, demand_torque: float, dt: float,
                  params: CreepPIParams) -> tuple[CreepPIState, float]:
    """One PI update.

    Parameters
    ----------
    state : CreepPIState
        Integrator before the step.
    creepage : float
        Measured creepage [-].
    demand_torque : float
        Upper limit of the output, the driver's demand [N m] (>= 0; 0 forces the output to 0).
    dt : float
        Time since the last update [s].
    params : CreepPIParams

    Returns
    -------
    (CreepPIState, float)
        The new state and the torque request in ``[0, demand_torque]`` [N m].
    """
    torque, integral = tracking_pi(state.integral, params.setpoint - creepage, kp=params.kp, ki=params.ki,
                                   dt=dt, limit=max(0.0, demand_torque))
    return CreepPIState(integral), torque


def tracking_pi(integral: float, error: float, *, kp: float, ki: float, dt: float, limit: float
                ) -> tuple[float, float]:
    """PI output clipped to ``[0, limit]``, anti-windup by tracking: a saturated output resets the
    integrator to ``output - kp error``. Returns (output, integrator) in the units of ``limit``."""
    integral = integral + ki * error * dt
    raw = kp * error + integral
    torque = min(max(raw, 0.0), limit)
    if torque != raw:  # saturated: track the limit (anti-windup)
        integral = torque - kp * error
    return torque, integral


def force_balance_mu(motor_torque: float, angular_acceleration: float, *, wheel_radius: float,
                     inertia: float, normal_load: float) -> float:
    """Adhesion in use from the wheelset's torque balance: ``(T - J domega/dt) / (R N)`` [-].

    A crude stand-in for the Kalman adhesion estimator (no noise model): torque [N m], angular acceleration
    [rad/s^2], inertia [kg m^2] and axle normal load [N].
    """
    return (motor_torque - inertia * angular_acceleration) / (wheel_radius * normal_load)


@dataclass
class CreepPI:
    """Stateful shell around :func:`creep_pi_step`."""

    params: CreepPIParams = field(default_factory=CreepPIParams)
    state: CreepPIState = field(default_factory=CreepPIState)

    def update(self, *, omega: float, speed: float, demand_fraction: float, dt: float) -> float:
        """Torque request [N m] from wheel speed [rad/s], ground speed [m/s], demand in [0, 1] and ``dt`` [s]."""
        p = self.params
        xi = measured_creepage(omega, speed, wheel_radius=p.wheel_radius, v_reg=p.v_reg)
        demand = min(max(demand_fraction, 0.0), 1.0) * p.max_torque
        self.state, torque = creep_pi_step(self.state, creepage=xi, demand_torque=demand, dt=dt, params=p)
        return torque

    def reset(self) -> None:
        self.state = replace(self.state, integral=0.0)
