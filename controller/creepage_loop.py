"""The designed creepage loop: the PI :mod:`controller.design` tunes with python-control, as every creepage
controller of the bench runs it (the slip controller, the constant-creepage baseline and the oracle).

    T = clip(T_ff + k (kp e + ki int e dt), 0, T_limit),   k = (J v / R) (1 + max(a, 0)/omega_b),   e = xi_sp - xi

(:meth:`controller.params.PIGains.schedule`; ``a`` the creep pole of the slope the caller schedules on, 0 when it
has no slope estimate). Anti-windup by conditional integration: while the output is saturated the integrator
does not move further into the saturation. While the creepage is below ``ramp_below`` the integrator rises at
least at ``gains.ramp`` (at low speed the scheduled gains are small and the integral alone would take tens of
seconds to raise the torque to the peak). The test is on the creepage estimate itself, not on an upper
confidence bound: near standstill the radar's noise makes std(xi) several percent (0.01 m/s at 0.3 m/s), so a
bound blocked the ramp exactly where it is needed (after a macro-slip cut on a wet start the torque crawled for
2 s; with the estimate: wet-to-dry-v1 +0.65 %, default-v2 +0.5 %, the rest of the suite within 0.05 %). ``T_ff`` is a feedforward
torque (the oracle's torque at the true peak; 0 for the others); the integrator holds the rest.
"""
from __future__ import annotations

from .estimator import clip_scalar
from .params import PIGains, WheelsetModel


def scheduled_pi(integrator: float, *, setpoint: float, creepage: float, speed: float, slope: float, limit: float, gains: PIGains, model: WheelsetModel, dt: float, ramp_below: float,
                 feedforward: float = 0.0) -> tuple[float, float]:
    """One step of the loop (module doc); returns (torque [N m], integrator [N m]).

    Parameters
    ----------
    integrator : the integral part [N m], within [-feedforward, limit - feedforward]
    setpoint, creepage : xi_sp and xi [-]
    speed : v [m/s]; slope : d mu / d xi the gains are scheduled on [-] (>= 0 speeds the loop up)
    limit : largest torque [N m] (the driver's demand, the rise-rate limit)
    dt : step [s]; ramp_below : creepage [-] below which the integrator ramps
    feedforward : T_ff [N m]
    """
    k = gains.schedule(model, speed, slope)
    error = setpoint - creepage
    prop = k * gains.kp * error
    integ = integrator + k * gains.ki * error * dt
    if creepage < ramp_below:
        integ = max(integ, integrator + gains.ramp * dt)
    raw = feedforward + prop + integ
    if raw > limit:
        integ = min(integrator, limit - feedforward - prop) if error > 0 else integ
    elif raw < 0.0:
        integ = max(integrator, -feedforward - prop) if error < 0 else integ
    integ = clip_scalar(integ, -feedforward, limit - feedforward)   # a bounded integrator whatever the gain did
    return clip_scalar(feedforward + prop + integ, 0.0, limit), integ


__all__ = ["scheduled_pi"]
