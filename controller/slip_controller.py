"""Peak-seeking slip controller: pure ``step(state, inputs, params) -> (state, outputs)`` and a thin shell.

Per controller step (``params.dt``, 5 ms):

1. The adhesion filter (:mod:`controller.estimator`) predicts with the held torque feedback and updates
   with the frames that arrived; the dither slope estimate (:func:`controller.estimator.dither_slope_step`)
   takes the new (creepage, mu) pair against the setpoint's square-wave dither.
2. The mode machine (values match the DBC's ``ControllerState``):

   Mode decisions compare the creepage's lower confidence bound xi - confidence * std(xi) with their
   thresholds: near standstill the radar's noise makes xi uncertain, and the torque then simply ramps.

   * ``INIT``: no wheel speed or ground speed yet; torque 0.
   * ``ADHESION``: creepage well below the setpoint; the torque follows the driver's demand (rising at
     most ``torque_rate``). Leaves for PEAK_SEEKING when xi > engage_ratio * setpoint. The spell sweeps the
     creep curve upward: if the mu estimate has fallen since its largest value in the spell by more than
     ``peak.sweep_fall``, the sweep passed the curve's maximum, and the setpoint restarts at the creepage
     estimate of that maximum (when lower than the setpoint).
   * ``PEAK_SEEKING``: the creepage PI (:func:`controller.creepage_loop.scheduled_pi`, the baselines' loop
     too: gains from :mod:`controller.design`, scheduled on speed and slope, conditional-integration
     anti-windup between 0 and the demand) holds the dithered setpoint; the
     setpoint moves toward the adhesion maximum in log-creepage (the peak lies anywhere from 2 % to 20 %
     between rail conditions): d ln(xi_sp)/dt = gain * (elasticity - target) on a confident slope, at most
     ``peak.rate``; on an uncertain one it probes up (a non-negative estimate, where the dither is lost in the
     creepage noise or the estimate puts the set point far below the peak: ``peak.probe_noise``) or down
     (negative), within [setpoint_min, setpoint_max]; at walking pace, where the dither is lost in the noise
     and the loop does not hold the set point, the set point climbs at once to the creepage the wheel is held
     at (``peak.probe_follow``). The scheme is the steepest-gradient maximum-adhesion tracking of the
     literature (the gradient dmu/dxi estimated from a perturbation, here the square-wave dither with an
     instrumental-variable estimate; A. F. Abouzeid et al., "Advanced Maximum Adhesion Tracking Strategies in
     Railway Traction Drives", arXiv:2406.13650, 2024, compare it with perturb-and-observe), with a
     perturb-and-observe probe where the gradient is uncertain. A jump of the mu estimate (a new creep curve,
     ``peak.curve_change``) restarts the slope estimate.
     Back to ADHESION when the demand limits the torque and xi < engage_ratio * setpoint.
   * ``MACRO_SLIP_RECOVERY``: entered on xi > max(ratio * setpoint, setpoint + margin), or on a steeply
     falling slope with rising creepage above the setpoint. The torque drops at once to
     ``recovery_torque`` times the estimated adhesion torque (so the wheel decelerates), the setpoint
     backs off; when xi < exit_ratio * setpoint the PI resumes from the recovery torque (bumpless).
   * ``SENSOR_TIMEOUT``: wheel speed, torque feedback or ground speed silent for longer than its timeout
     (by default the bench's supervision, 3 cycle times: the controller node then holds the torque at 0);
     the filter runs predict-only and the torque ramps down at ``timeout_ramp``. Once all are fresh again
     the controller restarts cleanly in ADHESION: the adhesion filter is re-seeded
     (:func:`controller.estimator.reseed`: the first fresh wheel and ground speeds replace the predicted
     ones, mu restarts from the measured torque), the slope estimator restarts empty, and the torque
     restarts from the *measured* torque (what the motor gives after the hold, not the request the node
     overrode) and ramps back to the demand at ``torque_rate``; the setpoint search keeps its kappa.

3. On a torsional drive (``params.torsion`` set and the motor-side speed given), the watch of
   :mod:`controller.torsional_damping` band-passes the twist rate around the shaft mode; while the mode
   oscillates it backs the PI's set point off by a factor (the search's own set point is kept); the adhesion
   filter keeps the wheel encoder unless ``torsion.centre_speed`` asks for the drive's centre-of-inertia speed
   (off by default: it hides the wheelset's slip from the loop). Without it (a rigid axle) nothing changes.
4. The torque request is clipped to [0, demand]: it never exceeds the driver's demand. The demand is an
   axle torque [N m] (the controller node converts the DBC's TractionDemand in % with ``max_torque``);
   traction only (a negative demand is treated as 0).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from enum import IntEnum
from typing import NamedTuple

import numpy as np

from .creepage_loop import scheduled_pi
from .estimator import (MU, SPEED, DitherSlopeState, EstimatorInputs, FilterMatrices, clip_scalar, creepage,
                        dither_lag_steps, dither_ring_range, dither_slope, dither_slope_init, dither_slope_step,
                        filter_matrices, initial_state, reseed)
from .estimator import step as estimator_step
from .frozen import build
from .params import SlipControllerParams
from .torsional_damping import DampingState, centre_speed, damping_step


class Mode(IntEnum):
    """Controller state, as the DBC's AdhesionEstimate.ControllerState enum."""

    INIT = 0
    ADHESION = 1
    PEAK_SEEKING = 2
    MACRO_SLIP_RECOVERY = 3
    SENSOR_TIMEOUT = 4


#: the members as module constants for the step (the same objects): on Python 3.11 an enum member read from its
#: class goes through a Python-level descriptor, ~1,000 instructions each
_INIT, _ADHESION, _PEAK_SEEKING, _MACRO_SLIP_RECOVERY, _SENSOR_TIMEOUT = Mode


@dataclass(frozen=True)
class ControllerInputs:
    """Frames received during one step (``None``: missing or late) and the driver's demand.

    wheel_speed [rad/s], motor_torque (axle-referred feedback) [N m], ground_speed [m/s],
    demand: axle torque the driver asks for [N m] (``None``: the last demand holds).
    setpoint: an external creepage setpoint [-] (e.g. an oracle's true peak creepage); when given, it
    replaces the peak search and the dither for this step (clipped to [setpoint_min, setpoint_max]).
    motor_speed: the rotor's encoder on the motor side of a torsional drive's shaft, axle-referred [rad/s].
    """

    wheel_speed: float | None = None
    motor_torque: float | None = None
    ground_speed: float | None = None
    demand: float | None = None
    setpoint: float | None = None
    motor_speed: float | None = None


@dataclass(frozen=True)
class ControllerOutputs:
    """torque_request [N m]; estimates mu, creepage, slope dmu/dxi [-] with standard deviations;
    creepage setpoint [-]; mode."""

    torque_request: float
    mu: float
    creepage: float
    slope: float
    setpoint: float
    mode: Mode
    mu_std: float = 0.0
    creepage_std: float = 0.0
    slope_std: float = 0.0


@dataclass(frozen=True)
class ControllerState:
    """Everything the pure step carries from one call to the next."""

    mode: Mode = Mode.INIT
    time: float = 0.0
    x: np.ndarray | None = None
    P: np.ndarray | None = None
    slope: DitherSlopeState | None = None
    setpoint: float = 0.0
    kappa: float = 0.0
    integrator: float = 0.0
    torque: float = 0.0
    torque_feedback: float = 0.0
    demand: float = 0.0
    creepage: float = 0.0
    mu_ref: float = 0.0
    wheel_age: float = 0.0
    torque_age: float = 0.0
    radar_age: float = 0.0
    torsion: DampingState | None = None
    sweep_mu: float = 0.0
    sweep_xi: float = 0.0


def initial_controller_state(params: SlipControllerParams) -> ControllerState:
    """State before the first frame: INIT, setpoint at ``peak.setpoint_init``, kappa at its start value."""
    pk = params.peak
    return ControllerState(setpoint=pk.setpoint_init, kappa=pk.kappa_init if pk.mu_scaling else pk.setpoint_init)


def _setpoint_scale(mu: float, params: SlipControllerParams) -> float:
    """Setpoint per unit kappa: max(mu, mu_scale_min) when the setpoint scales with mu, else 1."""
    pk = params.peak
    return max(mu, pk.mu_scale_min) if pk.mu_scaling else 1.0


def _sqrt(x: float) -> float:
    """``float(numpy.sqrt(x))`` of one float (correctly rounded either way; NaN below 0, as numpy's)."""
    return math.sqrt(x) if x >= 0.0 else math.nan


def _timed_out(wheel_age: float, torque_age: float, radar_age: float, params: SlipControllerParams, dt: float
               ) -> bool:
    """A sensor silent for longer than its timeout (ages in whole steps of ``dt``: a tolerance of half a step)."""
    prot, tol = params.protection, 0.5 * dt
    return (wheel_age > prot.wheel_timeout + tol or torque_age > prot.torque_timeout + tol
            or radar_age > prot.radar_timeout + tol)


def _outputs(state: ControllerState, params: SlipControllerParams, *,
             estimates: tuple[float, float, float, float] | None = None) -> ControllerOutputs:
    """The outputs of ``state``; ``estimates`` = (xi, var(xi), slope, std(slope)) when the caller has them
    (the same numbers :func:`creepage` and :func:`dither_slope` give for the state)."""
    if state.x is None:
        return ControllerOutputs(torque_request=state.torque, mu=0.0, creepage=0.0, slope=0.0,
                                 setpoint=state.setpoint, mode=state.mode)
    if estimates is None:
        estimates = creepage(state.x, state.P, params.model) + dither_slope(state.slope, params.estimator)
    xi, xi_var, slope, slope_std = estimates
    return build(ControllerOutputs, {"torque_request": state.torque, "mu": state.x.item(MU), "creepage": xi,
                                     "slope": slope, "setpoint": state.setpoint, "mode": state.mode,
                                     "mu_std": _sqrt(state.P.item(MU, MU)), "creepage_std": _sqrt(xi_var),
                                     "slope_std": slope_std})


def _dither(time: float, dt: float, half: int, params: SlipControllerParams) -> float:
    """Signed relative dither [-] of the square wave at ``time`` [s], ``half`` steps of ``dt`` per half period
    (``dither_lag_steps``; the step index is rounded, so the wave has exactly that many)."""
    return params.peak.dither if int(round(time / dt)) // half % 2 == 0 else -params.peak.dither


def _pi(setpoint: float, integrator: float, xi: float, speed: float, slope: float, demand: float,
        params: SlipControllerParams, *, dither: float, dt: float) -> tuple[float, float]:
    """The designed loop (:func:`controller.creepage_loop.scheduled_pi`) at the dithered ``setpoint`` [-]; the
    integrator ramps while the creepage is below the dither's low level. Returns (torque, integrator) in N m."""
    return scheduled_pi(integrator, setpoint=setpoint * (1.0 + dither), creepage=xi, speed=speed, slope=slope,
                        limit=demand, gains=params.pi, model=params.model, dt=dt,
                        ramp_below=setpoint * (1.0 - params.peak.dither))


def _probes(xi_std: float, elasticity: float, setpoint: float, params: SlipControllerParams) -> bool:
    """Whether the probe may climb on an uncertain non-negative slope: where the creepage's std ``xi_std`` [-]
    exceeds ``probe_noise`` times the dither's amplitude at ``setpoint`` (walking pace: the dither is lost in
    the noise), or where the estimate's ``elasticity`` [-] is above ``probe_elasticity`` times the target (far
    below the peak); not where the dither is seen near the top (``PeakSeekingParams.probe_noise``)."""
    pk = params.peak
    return (xi_std > pk.probe_noise * pk.dither * setpoint
            or elasticity > pk.probe_elasticity * pk.target_elasticity)


def _peak_rate(mu: float, slope: float, slope_std: float, setpoint: float, xi_std: float,
               params: SlipControllerParams) -> float:
    """Setpoint rate [1/s] from the slope estimate, a search in log-creepage: d ln(xi_sp)/dt is
    ``gain * (elasticity - target_elasticity)`` within +-``rate`` on a confident slope (elasticity
    s xi_sp / mu = d ln mu / d ln xi), ``+probe_rate`` on an uncertain positive slope below ``probe_kappa_max``
    where the probe is needed (:func:`_probes`, the creepage's std ``xi_std`` [-]), ``-probe_down_rate`` on an
    uncertain negative one, 0 otherwise."""
    pk = params.peak
    elasticity = slope * setpoint / max(abs(mu), pk.mu_scale_min)
    if abs(slope) <= pk.slope_deadband * slope_std:      # probe upward on an uncertain non-negative slope,
        below = setpoint / _setpoint_scale(mu, params) < pk.probe_kappa_max       # up to the prior's bound
        if slope < 0.0:
            return -pk.probe_down_rate * setpoint
        climbs = slope > 0.0 and below and _probes(xi_std, elasticity, setpoint, params)
        return pk.probe_rate * setpoint if climbs else 0.0
    return float(clip_scalar(pk.gain * (elasticity - pk.target_elasticity), -pk.rate, pk.rate)) * setpoint


def _follows(setpoint: float, xi_low: float, xi_std: float, ring: DitherSlopeState, slope: float,
             slope_std: float, params: SlipControllerParams) -> bool:
    """Whether the search's set point [-] climbs at once to the creepage's lower confidence bound ``xi_low``
    (``peak.probe_follow``): where the dither is lost in the creepage noise (``xi_std`` above the dither's
    amplitude, at walking pace), the slope estimate is uncertain (of either sign: there its sign is the
    noise's), the wheel runs above the dither's high level (``xi_low`` > setpoint * (1 + dither): the loop
    does not hold the set point) and is held there (the creepage estimate's range over the last half dither
    period in the slope estimator's ``ring``, :func:`~controller.estimator.dither_ring_range`, below
    ``follow_steady`` * ``xi_std``: not a wheel spinning up; taken last, only where the rest holds: it is the
    one check that costs a pass over the ring). Creepages are the filter's estimates [-]."""
    pk = params.peak
    return (pk.probe_follow and xi_std > pk.dither * setpoint and xi_low > setpoint * (1.0 + pk.dither)
            and abs(slope) <= pk.slope_deadband * slope_std and dither_ring_range(ring) < pk.follow_steady * xi_std)


class _Received(NamedTuple):
    """What this step's inputs give: the demand and torque feedback in force [N m] and each sensor's age [s]."""

    demand: float
    feedback: float
    wheel_age: float
    torque_age: float
    radar_age: float


def _received(state: ControllerState, inputs: ControllerInputs, params: SlipControllerParams, dt: float
              ) -> _Received:
    """The held or new demand (within [0, max_torque]) and torque feedback [N m], and the sensors' ages [s]
    after a step of ``dt``."""
    demand = max(0.0, min(float(inputs.demand) if inputs.demand is not None else state.demand, params.max_torque))
    feedback = float(inputs.motor_torque) if inputs.motor_torque is not None else state.torque_feedback
    return _Received(demand, feedback, 0.0 if inputs.wheel_speed is not None else state.wheel_age + dt,
                     0.0 if inputs.motor_torque is not None else state.torque_age + dt,
                     0.0 if inputs.ground_speed is not None else state.radar_age + dt)


def _estimate(state: ControllerState, inputs: ControllerInputs, got: _Received, timed_out: bool,
              params: SlipControllerParams, mats: FilterMatrices):
    """The adhesion filter after this step's inputs: (x, P, slope state, mode, torque [N m], integrator [N m]);
    started on the first wheel and ground speeds (INIT -> ADHESION), re-seeded on the return from a sensor
    timeout (the torque held at most at the feedback, the integrator cleared). ``state.x`` must not be None
    unless both speeds are given."""
    model, pk = params.model, params.peak
    mode, torque, integ, slope_state = state.mode, state.torque, state.integrator, state.slope
    if state.x is None:
        x, p = initial_state(model, params.estimator, omega=inputs.wheel_speed, speed=inputs.ground_speed)
        return x, p, dither_slope_init(dither_lag_steps(pk.dither_period, params.dt)), _ADHESION, torque, integ
    x, p = state.x, state.P
    if mode == _SENSOR_TIMEOUT and not timed_out:
        x, p = reseed(x, p, model, params.estimator, torque=got.feedback)        # clean restart (docstring)
        slope_state = dither_slope_init(dither_lag_steps(pk.dither_period, params.dt))
        torque, integ = min(torque, max(got.feedback, 0.0)), 0.0
    measured = build(EstimatorInputs, {"torque": got.feedback, "omega": inputs.wheel_speed,
                                       "speed": inputs.ground_speed})
    x, p = estimator_step(x, p, measured, mats, model, params.estimator)
    return x, p, slope_state, mode, torque, integ


def _macro_slip(xi: float, xi_low: float, sp: float, rising: bool, s_hat: float, s_std: float, mu: float,
                params: SlipControllerParams) -> bool:
    """Macro slip: the creepage's lower bound beyond max(ratio * setpoint, setpoint + margin), or a steeply
    falling slope while the creepage rises above the setpoint."""
    prot = params.protection
    return xi_low > max(prot.macro_slip_ratio * sp, sp + prot.macro_slip_margin) or (
        rising and xi > sp and s_hat < -prot.falling_slope * max(mu, params.peak.mu_scale_min) / sp and s_hat < -s_std)


def _engage(torque: float, sp: float, xi: float, speed: float, s_sched: float, params: SlipControllerParams) -> float:
    """The integrator [N m] that starts the PI at ``torque`` (bumpless)."""
    k = params.pi.schedule(params.model, speed, s_sched)
    return torque - k * params.pi.kp * (sp - xi)


def _torsion(state: ControllerState, inputs: ControllerInputs, feedback: float,
             params: SlipControllerParams) -> tuple[DampingState | None, ControllerInputs]:
    """The torsional watch after this step's speeds (None: no torsional drive seen) and the inputs the filter
    takes: the wheel speed, replaced by the drive's centre-of-inertia speed when ``torsion.centre_speed`` asks
    for it and both encoders are there."""
    tp = params.torsion
    if tp is None or (state.torsion is None and inputs.motor_speed is None):
        return state.torsion, inputs
    tors = damping_step(state.torsion or DampingState(), inputs.wheel_speed, inputs.motor_speed, feedback, tp,
                        inertia=params.model.inertia, dt=params.dt)
    if tp.enabled and tp.centre_speed and inputs.wheel_speed is not None and inputs.motor_speed is not None:
        inputs = replace(inputs, wheel_speed=centre_speed(inputs.wheel_speed, inputs.motor_speed, tp))
    return tors, inputs


def step(state: ControllerState, inputs: ControllerInputs, params: SlipControllerParams,
         mats: FilterMatrices | None = None) -> tuple[ControllerState, ControllerOutputs]:
    """Advance the controller by one step of ``params.dt``.

    ``mats`` are the adhesion filter's matrices (:func:`controller.estimator.filter_matrices`), computed here
    when not given; pass them to save the matrix exponentials on every call. The new state is built once, at
    the end (no ``dataclasses.replace`` on the way: ~25 us each).
    """
    dt, model, prot, pk = params.dt, params.model, params.protection, params.peak
    mats = mats or filter_matrices(model, params.estimator)
    got = _received(state, inputs, params, dt)
    demand = got.demand
    tors, inputs = _torsion(state, inputs, got.feedback, params)
    timed_out = _timed_out(got.wheel_age, got.torque_age, got.radar_age, params, dt)
    if state.x is None and (inputs.wheel_speed is None or inputs.ground_speed is None):   # INIT: wait for both
        state = ControllerState(mode=state.mode, time=state.time + dt, slope=state.slope, setpoint=state.setpoint,
                                kappa=state.kappa, integrator=state.integrator, torque=0.0,
                                torque_feedback=got.feedback, demand=demand, creepage=state.creepage,
                                wheel_age=got.wheel_age, torque_age=got.torque_age, radar_age=got.radar_age,
                                torsion=tors)
        return state, _outputs(state, params)
    x, p, slope_state, mode, torque, integ = _estimate(state, inputs, got, timed_out, params, mats)
    last_torque = torque                                  # the rate limit's reference (after a restart)

    xi, xi_var = creepage(x, p, model)
    xi_std = _sqrt(xi_var)
    xi_low = xi - prot.confidence * xi_std                # mode decisions on a lower confidence bound
    mu, speed = x.item(MU), x.item(SPEED)
    external = inputs.setpoint is not None
    # the slope sums run through torque saturation at the demand: the instrument (the dither) stays
    # exogenous and the (xi, mu) pairs stay on the creep curve, only the excitation is weaker
    half = dither_lag_steps(pk.dither_period, dt)
    z = 0.0 if external else state.setpoint * _dither(state.time - dt, dt, half, params)  # last step's dither
    slope_state = dither_slope_step(slope_state, z, xi, mu, params.estimator, active=mode == _PEAK_SEEKING)
    mu_ref = state.mu_ref + dt / pk.curve_change_tau * (mu - state.mu_ref)
    if abs(mu - mu_ref) > pk.curve_change * max(abs(mu_ref), pk.mu_scale_min):   # a new creep curve: the pairs
        slope_state, mu_ref = dither_slope_init(slope_state.history.shape[0]), mu   # of the old one mislead
    s_hat, s_std = dither_slope(slope_state, params.estimator)
    s_sched = float(clip_scalar(s_hat - s_std, 0.0, params.estimator.slope_limit))  # gains on a lower bound
    kappa = state.kappa
    scale = _setpoint_scale(mu, params)
    sp = float(clip_scalar(float(inputs.setpoint) if external else kappa * scale, pk.setpoint_min,
                           pk.setpoint_max))
    macro = _macro_slip(xi, xi_low, sp, xi > state.creepage, s_hat, s_std, mu, params)

    estimates = (xi, xi_var, s_hat, s_std)
    sweep_mu, sweep_xi = (state.sweep_mu, state.sweep_xi) if state.mode == _ADHESION else (mu, xi)
    if timed_out:
        mode = _SENSOR_TIMEOUT
        torque = max(0.0, torque - prot.timeout_ramp * dt)
    elif mode == _SENSOR_TIMEOUT:
        mode = _ADHESION
    elif macro and mode in (_ADHESION, _PEAK_SEEKING):
        mode = _MACRO_SLIP_RECOVERY
        slope_state = dither_slope_init(slope_state.history.shape[0])  # a new curve
        estimates = (xi, xi_var) + dither_slope(slope_state, params.estimator)
        kappa = max(pk.setpoint_min / scale, min(kappa, sp / scale) * prot.recovery_backoff)
        sp = max(pk.setpoint_min, sp * prot.recovery_backoff)
    if mode == _MACRO_SLIP_RECOVERY:
        torque = prot.recovery_torque * (max(mu, 0.0) * model.adhesion_torque_per_mu)
        if xi < prot.recovery_exit_ratio * sp:
            mode, integ = _PEAK_SEEKING, _engage(torque, sp, xi, speed, s_sched, params)
    elif mode == _ADHESION:
        torque = min(demand, torque + prot.torque_rate * dt)
        if state.mode == _ADHESION and mu > state.sweep_mu:
            sweep_mu, sweep_xi = mu, xi
        if xi_low > pk.engage_ratio * sp:
            if (mu < (1.0 - pk.sweep_fall) * sweep_mu and sweep_xi < sp and state.mode == _ADHESION):
                sp = max(pk.setpoint_min, sweep_xi)          # the sweep passed the curve's maximum
                kappa = sp / scale
            mode, integ = _PEAK_SEEKING, _engage(torque, sp, xi, speed, s_sched, params)
    if mode == _PEAK_SEEKING:
        held = sp if tors is None else sp * tors.factor     # the torsional watch's back-off
        torque, integ = _pi(held, integ, xi, speed, s_sched, demand, params,
                            dither=0.0 if external else _dither(state.time, dt, half, params), dt=dt)
        if not external:
            sp = float(clip_scalar(sp + _peak_rate(mu, s_hat, s_std, sp, xi_std, params) * dt, pk.setpoint_min,
                                   pk.setpoint_max))
            if _follows(sp, xi_low, xi_std, slope_state, s_hat, s_std, params):
                sp = float(min(xi_low, pk.setpoint_max))    # the climb takes the creepage the wheel has
            kappa = sp / scale
        if torque >= demand and xi < pk.engage_ratio * sp:
            mode = _ADHESION
    torque = float(clip_scalar(min(torque, last_torque + prot.torque_rate * dt), 0.0, demand))
    state = build(ControllerState, {"mode": mode, "time": state.time + dt, "x": x, "P": p, "slope": slope_state,
                                    "setpoint": sp, "kappa": kappa, "integrator": integ, "torque": torque,
                                    "torque_feedback": got.feedback, "demand": demand, "creepage": xi,
                                    "mu_ref": mu_ref, "wheel_age": got.wheel_age, "torque_age": got.torque_age,
                                    "radar_age": got.radar_age, "torsion": tors, "sweep_mu": sweep_mu,
                                    "sweep_xi": sweep_xi})
    return state, _outputs(state, params, estimates=estimates)


class SlipController:
    """Stateful shell: holds the state and the filter matrices, calls :func:`step`."""

    def __init__(self, params: SlipControllerParams | None = None) -> None:
        self.params = params or SlipControllerParams()
        self._mats = filter_matrices(self.params.model, self.params.estimator)
        self.state = initial_controller_state(self.params)

    def step(self, inputs: ControllerInputs) -> ControllerOutputs:
        self.state, out = step(self.state, inputs, self.params, self._mats)
        return out
