"""Frozen, validated parameters of the slip controller, its estimator and its internal wheelset model.

All parameters are SI. Derived quantities (adhesion torque per unit mu, the normalised creep pole...) are
computed by functions and properties, never stored. The whole tree round-trips through JSON
(:func:`save_params` / :func:`load_params`): the tuning job writes its best parameters as such a file.

The controller's model is the *nominal* drive as the controller's designer knows it; it need not equal the
plant's parameters (the tests run the controller against :mod:`plant.drive` with its own defaults).
"""
from __future__ import annotations

import dataclasses
import json
import warnings
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, TypeVar

from plant.errors import ParameterError, check_positive, check_range

from .torsional_damping import TorsionDampingParams


def _check(obj: object, specs: dict[str, tuple[float | None, float | None, str]]) -> None:
    for name, (low, high, unit) in specs.items():
        check_range(name, getattr(obj, name), low, high, unit=unit)


def sign(x: float) -> float:
    """``float(numpy.sign(x))`` of one float without numpy's ~1 us: 1.0 above 0, -1.0 below, 0.0 for either
    zero, NaN for NaN (tested bit for bit)."""
    return 1.0 if x > 0.0 else -1.0 if x < 0.0 else 0.0 if x == 0.0 else float(x)


@dataclass(frozen=True)
class WheelsetModel:
    """The controller's nominal model of one driven axle (axle-referred).

    Parameters
    ----------
    wheel_radius : R [m]
    inertia : J, wheelset plus rotor times gear ratio squared [kg m^2]
    axle_load : N, normal load of both wheels together [N]
    vehicle_mass : mass carried per driven axle [kg] (sets dv/dt = mu N / M)
    torque_lag : first-order lag of the motor torque [s]
    v_reg : creepage regularisation speed, xi = (omega R - v) / max(|v|, v_reg) [m/s]
    davis_a, davis_b, davis_c : nominal running resistance per driven axle, A + B|v| + C v^2 [N], [N s/m],
        [N s^2/m^2] (default 0: not modelled); the estimator's vehicle model subtracts it, so a heavy train's
        smooth speed can be averaged long (small ``accel_noise``) without a creepage bias
    """

    wheel_radius: float = 0.5
    inertia: float = 1000.0
    axle_load: float = 2 * 105e3
    vehicle_mass: float = 30e3
    torque_lag: float = 0.010
    v_reg: float = 0.5
    davis_a: float = 0.0
    davis_b: float = 0.0
    davis_c: float = 0.0

    def __post_init__(self) -> None:
        _check(self, {"wheel_radius": (0.2, 1.5, "m"), "inertia": (1.0, 1e5, "kg m^2"),
                      "axle_load": (1e3, 1e6, "N"), "vehicle_mass": (100.0, 1e7, "kg"),
                      "torque_lag": (0.0, 1.0, "s"), "v_reg": (1e-3, 10.0, "m/s"), "davis_a": (0.0, 1e6, "N"),
                      "davis_b": (0.0, 1e6, "N s/m"), "davis_c": (0.0, 1e6, "N s^2/m^2")})

    @property
    def adhesion_torque_per_mu(self) -> float:
        """N R: axle torque [N m] transmitted per unit traction coefficient."""
        return self.axle_load * self.wheel_radius

    def resistance_accel(self, speed: float) -> float:
        """Deceleration [m/s^2] by the nominal running resistance at ``speed`` [m/s]: (A + B|v| + C v^2)/M,
        signed as the speed (0 at standstill)."""
        v = abs(speed)
        return sign(speed) * (self.davis_a + (self.davis_b + self.davis_c * v) * v) / self.vehicle_mass

    def creep_pole(self, speed: float, slope: float) -> float:
        """a = N R^2 s / (J max(v, v_reg)) [1/s]: pole of the linearised creepage dynamics.

        d(dxi)/dt = R/(J v) dT - a dxi around an operating point of speed ``speed`` [m/s] and creep-curve
        slope ``slope`` = dmu/dxi [-]; a < 0 (falling slope) is an unstable pole.
        """
        v = max(abs(speed), self.v_reg)
        return self.axle_load * self.wheel_radius ** 2 * slope / (self.inertia * v)


@dataclass(frozen=True)
class EstimatorParams:
    """Noise model of the adhesion Kalman filter and settings of the dither slope estimator.

    Parameters
    ----------
    dt : filter step = controller step [s]
    sigma_omega : wheel speed measurement std (noise and quantisation) [rad/s]
    sigma_v : ground speed measurement std, absolute part [m/s]
    sigma_v_rel : ground speed measurement std, part proportional to the speed [-]
    sigma_torque : torque feedback std, enters as process noise on omega [N m]
    accel_noise : vehicle acceleration noise spectral density (resistance, grade, mass error) [m^2/s^3]
    accel_bias_noise : random-walk density of the acceleration-bias state [m^2/s^5]; 0 (default): no such
        state (a 4-state filter), > 0: a fifth state b, the unmodelled deceleration (grade, resistance error)
    accel_bias_std : prior standard deviation of the acceleration bias [m/s^2] (0.3: a 30 permille grade)
    mu_jerk : spectral density of d^2mu/dt^2 (how fast adhesion may change) [1/s^3]
    slope_tau : forgetting time of the dither (instrumental-variable) slope estimator [s]; 0.6 (1.0 before the
        library suite): the slope must turn within a second when the rail changes (wet to dry: the peak falls
        from 12 % to 3 %), chosen on the suite (min force ratio to the oracle 0.943 -> 0.961, docs/controllers.md)
    slope_prior_weight : weight of the dither estimator's prior, in the units of sum(dz dxi) [-]
    slope_limit : largest |slope| taken as plausible (residuals of the dither estimator, PI scheduling) [-]
    slope_prior_std : standard deviation of the dither estimator's prior slope (mean 0) [-]
    initial_mu : prior mean of mu [-]
    initial_mu_std : prior standard deviation of mu at the filter's start and re-seed [-] (0.3: the range of
        rail friction from leaves, ~0.05, to a dry rail, ~0.4; no publication, a bound of the plausible values)
    initial_mu_rate_std : prior standard deviation of dmu/dt at the start and re-seed [1/s] (1.0: mu may
        change by its whole range within a fraction of a second on a patch; no publication)
    radar_lag : latency of the ground speed beyond that of the wheel speed [s] (plant.sensors: 20 - 5 ms)
    reseed_std_omega, reseed_std_speed : standard deviations given to the wheel speed [rad/s] and vehicle
        speed [m/s] when the filter is re-seeded after a sensor fault (:func:`controller.estimator.reseed`):
        large, so the first fresh measurements replace the predict-only values
    """

    dt: float = 0.005
    sigma_omega: float = 0.003
    sigma_v: float = 0.01
    sigma_v_rel: float = 0.01
    sigma_torque: float = 100.0
    accel_noise: float = 1e-3
    accel_bias_noise: float = 0.0
    accel_bias_std: float = 0.3
    mu_jerk: float = 20.0
    slope_tau: float = 0.6
    slope_prior_weight: float = 2e-5
    slope_prior_std: float = 50.0
    slope_limit: float = 100.0
    initial_mu: float = 0.0
    initial_mu_std: float = 0.3
    initial_mu_rate_std: float = 1.0
    radar_lag: float = 0.015
    reseed_std_omega: float = 10.0
    reseed_std_speed: float = 5.0

    def __post_init__(self) -> None:
        _check(self, {"dt": (1e-4, 0.1, "s"), "sigma_omega": (1e-6, 100.0, "rad/s"),
                      "sigma_v": (1e-6, 10.0, "m/s"), "sigma_v_rel": (0.0, 0.5, ""),
                      "sigma_torque": (0.0, 1e6, "N m"), "accel_noise": (1e-9, 1e3, ""),
                      "accel_bias_noise": (0.0, 1e3, "m^2/s^5"), "accel_bias_std": (1e-6, 10.0, "m/s^2"),
                      "mu_jerk": (1e-9, 1e6, ""), "slope_tau": (1e-3, 100.0, "s"),
                      "slope_prior_weight": (1e-12, 1.0, ""), "slope_prior_std": (1e-6, 1e6, ""),
                      "slope_limit": (1e-3, 1e6, ""), "initial_mu": (-1.0, 1.0, ""),
                      "initial_mu_std": (1e-6, 10.0, ""), "initial_mu_rate_std": (1e-6, 100.0, "1/s"),
                      "radar_lag": (0.0, 1.0, "s"), "reseed_std_omega": (1e-6, 1e4, "rad/s"),
                      "reseed_std_speed": (1e-6, 1e3, "m/s")})


@dataclass(frozen=True)
class PIGains:
    """Normalised creepage-loop PI, scheduled on speed and estimated slope (see :mod:`controller.design`).

    T = (J v / R) (1 + max(a, 0)/omega_b) (kp e + ki int e dt), e = xi_sp - xi, a the creep pole.

    Parameters
    ----------
    kp : normalised proportional gain [1/s]
    ki : normalised integral gain [1/s^2]
    omega_b : slope-scheduling corner [1/s]
    ramp : least rise rate of the integrator [N m/s] while the creepage estimate is below the
        dithered setpoint's low level: at low speed the slope is unknown, the gains are scheduled on slope 0
        while the wheel's creep pole N R^2 s/(J v) is thousands per second, and the integral alone would take
        tens of seconds to raise the torque by the 15 kN m between 0.5 % and the peak (a heavy train's crawl)
    """

    kp: float = 22.0
    ki: float = 60.0
    omega_b: float = 44.0
    ramp: float = 20e3

    def __post_init__(self) -> None:
        _check(self, {"kp": (0.0, 1e5, "1/s"), "ki": (0.0, 1e7, "1/s^2"), "omega_b": (1e-3, 1e6, "1/s"),
                      "ramp": (0.0, 1e9, "N m/s")})

    def schedule(self, model: WheelsetModel, speed: float, slope: float) -> float:
        """Scale factor from the normalised gains to torque gains [N m s] at ``speed`` and ``slope``."""
        v = max(abs(speed), model.v_reg)
        a = max(model.creep_pole(speed, slope), 0.0)
        return model.inertia * v / model.wheel_radius * (1.0 + a / self.omega_b)


@dataclass(frozen=True)
class PeakSeekingParams:
    """Creepage setpoint search toward the adhesion maximum.

    Parameters
    ----------
    setpoint_init, setpoint_min, setpoint_max : creepage setpoint start and limits [-]. The limits bracket the
        peak creepages of the rail-condition library (docs/conditions.md, Polach's fitted sets: 1.9 % on sanded
        rail at 50 m/s ... 22.5 % at walking pace; the ``bench conditions show`` table); the start, 2.5 %, lies
        below the Dry peak at walking pace (3.4 %) and within a factor 2-4 of the wet, leaves and oil peaks at
        speed (5.5-8.7 %), so the first seconds' slope sign corrects it in log-creepage at ``rate``; a start
        beyond the dry peak drives a lightly damped torsional drive into stick-slip before the search has
        turned (stick-slip-v1: torsional RMS 17 % of the shaft torque from 4 %, 9 % from 2.5 %)
    mu_scaling : the search runs on kappa = setpoint / max(mu, mu_scale_min) instead of the setpoint (the peak
        creepage in proportion to the friction level, as in Shen-Hedrick-Elkins' saturation on one curve shape).
        Off by default: across the library's conditions the peak creepage does not follow the level (Wet: 0.23
        at 8.7 %, Dry: 0.41 at 2.5 %, both at 20 m/s), so scaling moves the setpoint the wrong way on a change
    kappa_init : start value of kappa [-] (with ``mu_scaling``; otherwise ``setpoint_init`` is the start)
    mu_scale_min : smallest mu the setpoint is scaled with, and the floor of mu in the elasticity [-]
    rate : largest relative setpoint rate |d ln(xi_sp)/dt| [1/s]: the search runs in log-creepage, since the peak
        moves over a decade between conditions (2 %: a factor e in half a second)
    gain : relative setpoint rate per unit elasticity, d ln(xi_sp)/dt = gain * (s xi_sp/mu - target_elasticity)
        [1/s], on a confident slope estimate
    slope_deadband : |s| below which the slope is uncertain, in standard deviations of the slope estimate [-]:
        the setpoint then climbs at ``probe_rate`` if the estimate is non-negative and falls at
        ``probe_down_rate`` if it is negative
    probe_rate : relative setpoint rate [1/s] on an uncertain non-negative slope: at low speed the dither is
        lost in the creepage noise and the search would otherwise stay where it started (the wet start: the
        peak at 12-18 %); past the peak the slope turns negative and the probe stops
    probe_kappa_max : the probe climbs only while kappa is below this [-] (with ``mu_scaling``; the setpoint
        otherwise)
    probe_down_rate : relative setpoint fall rate [1/s] on an uncertain negative slope: the probe's
        counterpart, so that noise on the flat falling branch beyond the peak does not ratchet the setpoint up
    probe_noise, probe_elasticity : where the probe climbs [-]: on an uncertain non-negative slope the setpoint
        climbs only where the creepage's standard deviation exceeds ``probe_noise`` times the dither's amplitude
        (``dither`` * setpoint: at walking pace, where the dither is lost in the noise and the slope cannot
        become confident), or where the estimate, though uncertain, puts the setpoint's elasticity s xi_sp/mu
        above ``probe_elasticity`` times ``target_elasticity`` (far below the peak: leaves at 30 m/s read
        1.0 +- 1.5 at 1.9 % against a 6 % peak, elasticity 0.2); elsewhere it holds and the dither decides.
        Where the dither is seen, an uncertain slope means the top (the slope near 0) or a loop that does not
        hold the setpoint, and the probe did harm there: on the wet top at speed it climbed past the peak
        until the slope turned confidently negative, a sawtooth of the setpoint between 4 % and 20 %; on the
        sanded rail at 40 m/s (mixed-v1, 75-85 s), while the loop cycled between Adhesion and PeakSeeking with
        the slope sums nearly empty (0.15 +- 44), it ratcheted the setpoint from 6.4 % to 14 % against a 2-3 %
        peak (1.36 s beyond 3x the optimum). With 1.0 and 2.0 (full durations, seed 0) the worst force ratio
        to the oracle went from 0.962 to 0.978 and the spin from 1.36 s to 0 (docs/controllers.md);
        ``probe_noise`` 0: the probe climbs everywhere, as before
    probe_follow, follow_steady : the climb at walking pace: on an uncertain slope the set point rises at once
        to the creepage's lower confidence bound when (a) the creepage's standard deviation exceeds the
        dither's amplitude (the dither is lost in the noise: the slope cannot become confident, the wet
        start's first 2-3 s), (b) the wheel runs above the dither's high level (the low-speed loop, its gain
        in proportion to the speed, does not pull the creepage down to the set point) and (c) the wheel is held
        there: the creepage estimate's range over the last half dither period is below ``follow_steady`` of its
        standard deviations [-]. On the wet start the wheel sits at 5.5-7 % under a 2.5 % set point for a
        second while the peak lies at 16-18 %; the probe alone climbs from 2.5 % at 1 /s, under the wheel's
        creepage. (c) was first "the mu estimate above its 1 s low-pass by 2 of its standard deviations" (the
        force rises): on default-v2's dry start (she-thermal, peak 1.76 %) the torque ramp of Adhesion raised mu
        above its lagging low-pass while the wheel spun up from 2 % to 19 % in 0.05 s, the rule set the set
        point to 9-11 % and the run reached 44 % creepage, 1.52 s beyond 3x the optimum (0.36 s without it),
        so the rule was off. A wheel spinning up is not steady, and default-v2 runs as without the rule (spin
        0.27 s). The slope's sign does not enter: where the dither is lost in the noise it is the noise's (the
        wet start with seed 1: -0.1 +- 1.9 at 0.52 s, and a macro-slip trip at 0.57 s with the set point still
        at 2.5 % cost 0.04 of the oracle's force). With 2.0 (full durations, force over the oracle's): wet
        start 0.985 -> 0.989 (seed 0), 0.947 -> 0.989 (seed 1), wet-to-dry 0.978 -> 0.988 (seed 0), 0.956 ->
        0.971 (seed 1), the other five within 0.002; claim lengths: wet start 0.968 -> 0.978
        (docs/controllers.md)
    curve_change : a new creep curve: when the mu estimate departs from its low-pass (``curve_change_tau``) by
        more than this fraction of it [-], the slope estimator restarts empty. At a condition change (dry to
        leaves: mu 0.36 -> 0.10 in 0.2 s) the old sums read the fall of mu while the creepage rises as a steep
        negative slope (-7 +- 6) that held the setpoint at its minimum; the dither's own mu swing is a few %
    curve_change_tau : time constant of the mu low-pass of ``curve_change`` [s]
    sweep_fall : an observed peak: while the loop is in Adhesion the torque follows the demand and the wheel
        sweeps the creep curve upward; when, on leaving Adhesion, the mu estimate has fallen by more than this
        fraction of its largest value in the spell [-], the sweep passed the curve's maximum and the setpoint
        restarts at the creepage estimate of that maximum (if below the setpoint). It is what brings the
        search down when a dry rail returns under a setpoint made for a wet one (wet-to-dry: 9-11 % set, the
        dry peak at 2.4-3.3 %), where the loop cannot hold the setpoint on the falling branch and cycles
        between Adhesion and PeakSeeking with the slope estimate empty. 0.05: above the mu estimate's noise at
        a held torque, below the fall of the library's curves beyond their peak; 0.10 gave the same claim
        ratios within 0.003 (oil-spot-v1 0.971 instead of 0.974)
    target_elasticity : the search drives the elasticity s xi/mu to this small positive value rather than 0
        [-]: 0.06 holds the set point a little below the peak on the flat top, off the falling branch that
        excites a torsional drive, and beyond the peak the search then descends at gain * (0.06 + |s| xi/mu)
        instead of crawling on a flat curve
    dither : relative amplitude of the square-wave setpoint dither that excites the slope estimate [-] (on
        the flat top of the curve it costs force quadratically; measured choice: docs/measurements.md)
    dither_period : period of the dither [s]
    engage_ratio : the loop leaves Adhesion for PeakSeeking when xi > engage_ratio * setpoint [-]
    """

    setpoint_init: float = 0.025
    setpoint_min: float = 0.01
    setpoint_max: float = 0.3
    mu_scaling: bool = False
    kappa_init: float = 0.045
    mu_scale_min: float = 0.05
    rate: float = 2.0
    gain: float = 10.0
    slope_deadband: float = 1.0
    probe_rate: float = 1.0
    probe_kappa_max: float = 0.3
    probe_down_rate: float = 0.5
    probe_noise: float = 1.0
    probe_elasticity: float = 2.0
    probe_follow: bool = True
    follow_steady: float = 2.0
    curve_change: float = 0.25
    curve_change_tau: float = 1.0
    sweep_fall: float = 0.05
    target_elasticity: float = 0.06
    dither: float = 0.10
    dither_period: float = 0.4
    engage_ratio: float = 0.7

    def __post_init__(self) -> None:
        _check(self, {"setpoint_init": (1e-4, 0.5, ""), "setpoint_min": (1e-4, 0.5, ""),
                      "setpoint_max": (1e-4, 0.5, ""), "kappa_init": (1e-4, 1.0, ""),
                      "mu_scale_min": (1e-3, 1.0, ""), "rate": (0.0, 10.0, "1/s"), "gain": (0.0, 100.0, ""),
                      "slope_deadband": (0.0, 100.0, ""), "probe_rate": (0.0, 10.0, "1/s"),
                      "probe_kappa_max": (1e-4, 1.0, ""), "probe_down_rate": (0.0, 10.0, "1/s"),
                      "probe_noise": (0.0, 100.0, ""), "probe_elasticity": (0.0, 100.0, ""),
                      "follow_steady": (0.0, 100.0, ""),
                      "curve_change": (0.0, 100.0, ""), "curve_change_tau": (1e-3, 100.0, "s"),
                      "target_elasticity": (0.0, 1.0, ""), "dither": (0.0, 0.9, ""),
                      "dither_period": (1e-3, 100.0, "s"), "engage_ratio": (0.0, 1.0, ""),
                      "sweep_fall": (0.0, 1.0, "")})
        if not self.setpoint_min <= self.setpoint_init <= self.setpoint_max:
            raise ParameterError(
                f"setpoint_init: expected in [setpoint_min, setpoint_max] = [{self.setpoint_min:g}, "
                f"{self.setpoint_max:g}], got {self.setpoint_init!r}")


@dataclass(frozen=True)
class ProtectionParams:
    """Macro-slip detection and recovery, sensor timeouts and torque ramps.

    Parameters
    ----------
    confidence : mode decisions use xi - confidence * std(xi) [-]
    macro_slip_ratio : macro-slip when xi > ratio * setpoint [-]
    macro_slip_margin : ... and xi > setpoint + margin [-] (avoids false trips at small setpoints)
    falling_slope : macro-slip also when s < -falling_slope * mu/setpoint and dxi/dt > 0 [-]
    recovery_torque : torque during recovery, as a fraction of the estimated adhesion torque [-]
    recovery_exit_ratio : recovery ends when xi < ratio * setpoint [-]
    recovery_backoff : setpoint multiplied by this on each macro-slip [-]
    wheel_timeout, torque_timeout, radar_timeout : silence that trips SensorTimeout [s]; default 3 cycle
        times of WheelSpeed / MotorFeedback (5 ms) and VehicleSpeed (20 ms), the bench's supervision: the
        controller node holds the torque at 0 after that long, and the controller must know it is held
    torque_rate : largest rise rate of the torque request [N m/s] (falls are not limited)
    timeout_ramp : torque fall rate in SensorTimeout [N m/s]
    """

    confidence: float = 2.0
    macro_slip_ratio: float = 2.5
    macro_slip_margin: float = 0.01
    falling_slope: float = 0.5
    recovery_torque: float = 0.7
    recovery_exit_ratio: float = 1.2
    recovery_backoff: float = 0.8
    wheel_timeout: float = 0.015
    torque_timeout: float = 0.015
    radar_timeout: float = 0.06
    torque_rate: float = 100e3
    timeout_ramp: float = 200e3

    def __post_init__(self) -> None:
        _check(self, {"confidence": (0.0, 10.0, ""), "macro_slip_ratio": (1.0, 100.0, ""), "macro_slip_margin": (0.0, 1.0, ""),
                      "falling_slope": (0.0, 100.0, ""), "recovery_torque": (0.0, 1.0, ""),
                      "recovery_exit_ratio": (0.0, 100.0, ""), "recovery_backoff": (0.1, 1.0, ""),
                      "wheel_timeout": (1e-3, 10.0, "s"), "torque_timeout": (1e-3, 10.0, "s"),
                      "radar_timeout": (1e-3, 10.0, "s"), "torque_rate": (1.0, 1e9, "N m/s"),
                      "timeout_ramp": (1.0, 1e9, "N m/s")})


@dataclass(frozen=True)
class SlipControllerParams:
    """Everything the slip controller needs: model, estimator noise, PI gains, peak seeking, protection, and
    for a torsional drive the watch on its shaft mode (``torsion``; None: a rigid axle, nothing watched)."""

    model: WheelsetModel = field(default_factory=WheelsetModel)
    estimator: EstimatorParams = field(default_factory=EstimatorParams)
    pi: PIGains = field(default_factory=PIGains)
    peak: PeakSeekingParams = field(default_factory=PeakSeekingParams)
    protection: ProtectionParams = field(default_factory=ProtectionParams)
    max_torque: float = 40e3
    torsion: TorsionDampingParams | None = None

    def __post_init__(self) -> None:
        check_positive("max_torque", self.max_torque, unit="N m")
        if self.torsion is not None:
            self.torsion.check_step(self.dt)

    @property
    def dt(self) -> float:
        """Controller step [s] (the estimator's step)."""
        return self.estimator.dt



def uniform_shape_search(params: SlipControllerParams) -> SlipControllerParams:
    """``params`` with the setpoint search tuned for rail conditions that share ONE creep-curve shape scaled
    in mu (the plant's plain :class:`plant.drive.RailState` conditions of the scenarios before the condition
    library: Ertz's law, the peak at xi/mu = 0.046 ... 0.051): the setpoint scaled with mu from kappa 0.045,
    within [0.3 %, 6 %], the probe up to kappa 0.055 and never down, no climb to the wheel's creepage (the
    start on one shape lies at 0.5-1.4 %, where the probe alone reaches it), no restart on a curve change (on one
    shape a mu jump moves the scaled setpoint already), the slope forgotten over 1 s; the log-creepage rates
    are the absolute rates tuned for that plant (0.01 and 0.005 per second) at its dry peak, 1.4 %."""
    peak = dataclasses.replace(params.peak, setpoint_init=0.008, setpoint_min=0.003, setpoint_max=0.06,
                               mu_scaling=True, kappa_init=0.045, rate=0.7, gain=1.0, probe_rate=0.36,
                               probe_kappa_max=0.055, probe_down_rate=0.0, probe_noise=0.0, probe_follow=False,
                               curve_change=100.0)
    return dataclasses.replace(params, peak=peak, estimator=dataclasses.replace(params.estimator, slope_tau=1.0))

T = TypeVar("T")


def params_to_dict(params: object) -> dict[str, Any]:
    """Nested plain dict of a (nested) parameter dataclass, ready for ``json.dump``; an optional part that is
    None (:data:`OPTIONAL_PARTS`) is left out, so files and recordings without it read as before."""
    data = dataclasses.asdict(params)  # type: ignore[call-overload]
    return {k: v for k, v in data.items() if not (k in OPTIONAL_PARTS and v is None)}


#: optional nested parts (field name -> class): absent or None in a file means None
OPTIONAL_PARTS: dict[str, type] = {"torsion": TorsionDampingParams}


RETIRED_KEYS: dict[str, tuple[str, ...]] = {"EstimatorParams": ("slope_q_intercept", "slope_q_slope", "slope_r")}
"""Parameters removed from a class (by class name) that saved files may still carry: the (xi, mu) Kalman slope
filter's, replaced by the dither slope estimator. :func:`params_from_dict` ignores them with a warning."""


def params_from_dict(cls: type[T], data: dict[str, Any]) -> T:
    """Build ``cls`` from a nested dict; missing keys take defaults, unknown keys raise ParameterError.

    Keys in :data:`RETIRED_KEYS` for ``cls`` are ignored with a UserWarning.
    """
    if not isinstance(data, dict):
        raise ParameterError(f"{cls.__name__}: expected a JSON object, got {type(data).__name__}")
    retired = RETIRED_KEYS.get(cls.__name__, ())
    for k in data:
        if k in retired:
            warnings.warn(f"{cls.__name__}: parameter {k!r} is retired (no effect) and ignored", UserWarning)
    data = {k: v for k, v in data.items() if k not in retired}
    known = {f.name: f for f in fields(cls)}  # type: ignore[arg-type]
    unknown = sorted(set(data) - set(known))
    if unknown:
        raise ParameterError(f"{cls.__name__}: unknown parameter {unknown[0]!r}; expected one of {', '.join(known)}")
    values: dict[str, Any] = {}
    for name, value in data.items():
        ftype = known[name].type
        sub = _NESTED.get(ftype if isinstance(ftype, str) else getattr(ftype, "__name__", ""))
        if name in OPTIONAL_PARTS:
            sub = None if value is None else OPTIONAL_PARTS[name]
        values[name] = params_from_dict(sub, value) if sub is not None else value
    return cls(**values)


_NESTED: dict[str, type] = {c.__name__: c for c in
                            (WheelsetModel, EstimatorParams, PIGains, PeakSeekingParams, ProtectionParams)}


def save_params(params: SlipControllerParams, path: str | Path) -> None:
    """Write ``params`` as an indented JSON file."""
    Path(path).write_text(json.dumps(params_to_dict(params), indent=2, sort_keys=True) + "\n")


def load_params(path: str | Path) -> SlipControllerParams:
    """Read a JSON file written by :func:`save_params` (or a partial one: missing keys take defaults)."""
    try:
        data = json.loads(Path(path).read_text())
    except json.JSONDecodeError as err:
        raise ParameterError(f"{path}: not valid JSON ({err})") from err
    return params_from_dict(SlipControllerParams, data)
