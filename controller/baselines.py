"""Baseline slip controllers and the registry of controllers by name.

Every controller here has the shell interface of :class:`controller.slip_controller.SlipController`:
``step(ControllerInputs) -> ControllerOutputs`` once per ``params.dt`` (5 ms), frames that did not arrive
given as ``None``. All of them run the same adhesion Kalman filter (:mod:`controller.estimator`, predict-only
for missing frames) for their creepage measurement and their adhesion estimate, so a comparison isolates the
*creepage strategy*:

``constant-creepage``
    The common-practice PI of :mod:`controller.creep_pi` (:func:`creep_pi_step`) at a fixed creepage set
    point, on the filter's creepage: :data:`CONSTANT_CREEPAGE_SETPOINT`, the same in every scenario.
``creep-speed``
    Drive speed = train speed + a fixed fraction of the nominal slip speed at the adhesion peak: a wheel-speed
    reference ``omega_ref = (v + k v_slip_peak) / R`` (``v`` the filter's ground speed) and a PI on the wheel
    speed. The slip *speed* is fixed, so the creepage it implies falls as 1/v. Its figures depend on how
    true the filter's ground speed is: the 4-state filter before the running resistance was modelled ran
    0.04-0.15 m/s ahead of the train at 20-55 m/s, so this loop held a TRUE slip of 0.28-0.39 m/s instead of
    0.24 (seed 0: dry-start-v1 0.971, high-speed-v2 0.836 of the oracle); the calibrated filter is unbiased
    and the true slip is the 0.24 m/s asked for (0.20-0.31 in 5 s windows; 0.914, 0.720): the drop is the
    strategy's, not a fault.
``oracle``
    The constant-creepage loop with its set point at the TRUE peak creepage of the plant, taken from the
    bench-only ``PlantTruthPeak.PeakCreepage`` (:meth:`OracleController.observe_truth_peak`), acting on the
    TRUE creepage ``PlantTruth.TrueCreepage`` (:meth:`OracleController.observe_truth`) instead of the filter's
    (which reads 0.2-0.3 % low near the peak: on the estimate the loop would sit beyond the peak). No real ECU
    can know either: this is the upper bound the other controllers are measured against, and the only
    controller allowed to read plant truth. The filter still runs for its mu estimate.
``peak-seeking``
    :class:`controller.slip_controller.SlipController` (the Kalman slope estimate moves the set point toward
    the adhesion maximum).

The baselines' ``ControllerState`` values: Init (no measurements yet), Adhesion (torque limited by the
driver's demand, or the torque ramping up before the loop engages), PeakSeeking (the value 2: the creepage /
wheel-speed loop is engaged), SensorTimeout
(a sensor silent beyond its timeout: predict-only filter, torque ramps down). Slope estimates are 0 (none).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Callable, Protocol

import numpy as np

from plant.errors import ParameterError, check_positive, check_range

from .creep_pi import CreepPIParams, CreepPIState, creep_pi_step, tracking_pi
from .estimator import (MU, OMEGA, SPEED, EstimatorInputs, FilterMatrices, creepage, filter_matrices,
                        initial_state)
from .estimator import step as estimator_step
from .params import EstimatorParams, SlipControllerParams, WheelsetModel, params_from_dict, params_to_dict
from .slip_controller import ControllerInputs, ControllerOutputs, Mode, SlipController


@dataclass(frozen=True)
class BaselineParams:
    """What every baseline shares: the nominal model, the filter, torque limits and sensor timeouts.

    Parameters
    ----------
    model : the controller's nominal wheelset model
    estimator : noise model of the adhesion filter (``estimator.dt`` is the controller step) [s]
    max_torque : axle torque at 100 % demand [N m]
    torque_rate : largest rise rate of the torque request [N m/s] (as the slip controller's)
    timeout_ramp : torque fall rate while a sensor is silent [N m/s]
    wheel_timeout, torque_timeout, radar_timeout : silence that trips SensorTimeout [s]
    confidence, engage_ratio : as the slip controller's: the torque ramps toward the demand (Adhesion) until
        the creepage's lower confidence bound xi - confidence * std(xi) exceeds engage_ratio times the set
        point; then the loop takes over, and hands back when the demand limits it again [-]
    """

    model: WheelsetModel = field(default_factory=WheelsetModel)
    estimator: EstimatorParams = field(default_factory=EstimatorParams)
    max_torque: float = 40e3
    torque_rate: float = 100e3
    timeout_ramp: float = 200e3
    wheel_timeout: float = 0.05
    torque_timeout: float = 0.05
    radar_timeout: float = 0.2
    confidence: float = 2.0
    engage_ratio: float = 0.7

    def __post_init__(self) -> None:
        check_range("confidence", self.confidence, 0.0, 10.0)
        check_range("engage_ratio", self.engage_ratio, 0.0, 1.0)
        for name, unit in (("max_torque", "N m"), ("torque_rate", "N m/s"), ("timeout_ramp", "N m/s"),
                           ("wheel_timeout", "s"), ("torque_timeout", "s"), ("radar_timeout", "s")):
            check_positive(name, getattr(self, name), unit=unit)

    @property
    def dt(self) -> float:
        """Controller step [s]."""
        return self.estimator.dt


#: the constant-creepage baseline's set point [-], the same in every scenario: tuned once, the way practice
#: does, on the dry start (``dry-start-v1``, seed 0, on this filter's creepage): mean force 67.34 / 68.27 /
#: 68.34 / 68.28 / 67.98 / 67.61 kN at 1.0 / 1.2 / 1.3 / 1.4 / 1.6 / 1.8 %. (The true dry-rail optimum at
#: low speed is 1.6-1.7 %; the filter's creepage reads low near the peak, so the tuned value is lower.)
CONSTANT_CREEPAGE_SETPOINT = 0.013


@dataclass(frozen=True)
class ConstantCreepageParams(BaselineParams):
    """Constant-creepage PI (and the oracle's loop): ``pi.setpoint`` [-] (default
    :data:`CONSTANT_CREEPAGE_SETPOINT`), ``pi.kp`` [N m], ``pi.ki`` [N m/s]
    (``pi.max_torque`` and ``pi.wheel_radius`` are not used: those of the baseline and its model are).

    The gains hold at ``gain_speed`` [m/s] and are scheduled in proportion to the speed, max(|v|, v_reg) /
    gain_speed (the torque per unit creepage of the wheelset, J v / R, grows with the speed; fixed gains
    tuned at 20 m/s chatter on the estimate's noise near standstill and are sluggish at 45 m/s).
    """

    pi: CreepPIParams = field(default_factory=lambda: CreepPIParams(setpoint=CONSTANT_CREEPAGE_SETPOINT))
    gain_speed: float = 20.0

    def __post_init__(self) -> None:
        super().__post_init__()
        check_positive("gain_speed", self.gain_speed, unit="m/s")


@dataclass(frozen=True)
class CreepSpeedParams(BaselineParams):
    """Creep-speed control: ``omega_ref = (v + fraction * slip_speed_peak) / R``, PI on the wheel speed.

    Parameters
    ----------
    fraction : k, the fraction of the nominal peak slip speed held [-]
    slip_speed_peak : nominal slip speed at the adhesion peak [m/s] (dry rail, 1.5 % at 20 m/s)
    kp : proportional gain [N m s/rad]
    ki : integral gain [N m/rad]
    """

    fraction: float = 0.8
    slip_speed_peak: float = 0.3
    kp: float = 2e4
    ki: float = 2e5

    def __post_init__(self) -> None:
        super().__post_init__()
        check_range("fraction", self.fraction, 0.0, 10.0)
        check_positive("slip_speed_peak", self.slip_speed_peak, unit="m/s")
        check_range("kp", self.kp, 0.0, unit="N m s/rad")
        check_range("ki", self.ki, 0.0, unit="N m/rad")


@dataclass(frozen=True)
class BaselineState:
    """What the pure baseline step carries: filter (x (4,), P (4, 4)), PI integrator [N m], torque [N m],
    held torque feedback and demand [N m], sensor ages [s], mode and the creepage set point in use [-]."""

    mode: Mode = Mode.INIT
    x: np.ndarray | None = None
    P: np.ndarray | None = None
    integrator: float = 0.0
    torque: float = 0.0
    torque_feedback: float = 0.0
    demand: float = 0.0
    setpoint: float = 0.0
    wheel_age: float = 0.0
    torque_age: float = 0.0
    radar_age: float = 0.0


#: loop(state, xi, omega, v, limit, params) -> (torque [N m], integrator [N m], creepage set point [-])
Loop = Callable[[BaselineState, float, float, float, float, Any], tuple[float, float, float]]


def creepage_loop(state: BaselineState, xi: float, omega: float, v: float, limit: float,
                  params: ConstantCreepageParams) -> tuple[float, float, float]:
    """The constant-creepage PI (:func:`controller.creep_pi.creep_pi_step`) at ``state.setpoint``, gains
    scheduled on the speed ``v`` [m/s] (:class:`ConstantCreepageParams`)."""
    k = max(abs(v), params.model.v_reg) / params.gain_speed
    pi = replace(params.pi, setpoint=state.setpoint, kp=k * params.pi.kp, ki=k * params.pi.ki)
    pi_state, torque = creep_pi_step(CreepPIState(state.integrator), creepage=xi, demand_torque=limit,
                                     dt=params.dt, params=pi)
    return torque, pi_state.integral, state.setpoint


def wheel_speed_loop(state: BaselineState, xi: float, omega: float, v: float, limit: float,
                     params: CreepSpeedParams) -> tuple[float, float, float]:
    """PI on the wheel speed toward ``(v + k v_slip_peak)/R``, anti-windup by tracking the limit."""
    r = params.model.wheel_radius
    slip = params.fraction * params.slip_speed_peak
    torque, integral = tracking_pi(state.integrator, (v + slip) / r - omega, kp=params.kp, ki=params.ki,
                                   dt=params.dt, limit=limit)
    return torque, integral, slip / max(abs(v), params.model.v_reg)


def baseline_step(state: BaselineState, inputs: ControllerInputs, params: BaselineParams, mats: FilterMatrices,
                  loop: Loop, *, measured_creepage: float | None = None) -> tuple[BaselineState, ControllerOutputs]:
    """One step of ``params.dt``: filter, sensor supervision, then ``loop`` limited to [0, demand] and the
    torque rise rate.

    ``measured_creepage`` [-]: when given (the oracle's true creepage), the loop and the engage / hand-back
    logic act on it (no uncertainty) instead of the filter's creepage; the filter still runs (mu estimate).
    """
    dt, model = params.dt, params.model
    demand = max(0.0, min(float(inputs.demand) if inputs.demand is not None else state.demand, params.max_torque))
    feedback = float(inputs.motor_torque) if inputs.motor_torque is not None else state.torque_feedback
    state = replace(state, demand=demand, torque_feedback=feedback,
                    wheel_age=0.0 if inputs.wheel_speed is not None else state.wheel_age + dt,
                    torque_age=0.0 if inputs.motor_torque is not None else state.torque_age + dt,
                    radar_age=0.0 if inputs.ground_speed is not None else state.radar_age + dt)
    if state.x is None:
        if inputs.wheel_speed is None or inputs.ground_speed is None:
            return state, _outputs(state, params)
        x, p = initial_state(model, params.estimator, omega=inputs.wheel_speed, speed=inputs.ground_speed)
    else:
        x, p = estimator_step(state.x, state.P, EstimatorInputs(torque=feedback, omega=inputs.wheel_speed,
                                                                speed=inputs.ground_speed), mats, model,
                              params.estimator)
    state = replace(state, x=x, P=p)
    xi, xi_var = creepage(x, p, model)
    if measured_creepage is not None:
        xi, xi_var = float(measured_creepage), 0.0
    if (state.wheel_age > params.wheel_timeout or state.torque_age > params.torque_timeout
            or state.radar_age > params.radar_timeout):
        torque = max(0.0, state.torque - params.timeout_ramp * dt)
        state = replace(state, mode=Mode.SENSOR_TIMEOUT, torque=torque, integrator=torque)
        return state, _outputs(state, params)
    limit = min(demand, state.torque + params.torque_rate * dt)
    xi_low = xi - params.confidence * float(np.sqrt(xi_var))
    torque, integ, sp = loop(state, xi, float(x[OMEGA]), float(x[SPEED]), limit, params)
    if state.mode != Mode.PEAK_SEEKING:                   # ramp toward the demand until the loop engages
        torque = limit
        if xi_low > params.engage_ratio * sp:
            mode = Mode.PEAK_SEEKING
            integ = torque
        else:
            mode, integ = Mode.ADHESION, torque
    else:
        mode = Mode.ADHESION if torque >= demand - 1.0 and xi < params.engage_ratio * sp else Mode.PEAK_SEEKING
    state = replace(state, mode=mode, torque=torque, integrator=integ, setpoint=sp)
    return state, _outputs(state, params)


def _outputs(state: BaselineState, params: BaselineParams) -> ControllerOutputs:
    if state.x is None:
        return ControllerOutputs(torque_request=state.torque, mu=0.0, creepage=0.0, slope=0.0,
                                 setpoint=state.setpoint, mode=state.mode)
    xi, xi_var = creepage(state.x, state.P, params.model)
    return ControllerOutputs(torque_request=state.torque, mu=float(state.x[MU]), creepage=xi, slope=0.0,
                             setpoint=state.setpoint, mode=state.mode, mu_std=float(np.sqrt(state.P[MU, MU])),
                             creepage_std=float(np.sqrt(xi_var)))


class BaselineController:
    """Stateful shell over :func:`baseline_step` with one loop."""

    def __init__(self, params: BaselineParams, loop: Loop, *, setpoint: float = 0.0) -> None:
        self.params = params
        self._loop = loop
        self._mats = filter_matrices(params.model, params.estimator)
        self.state = BaselineState(setpoint=setpoint)

    def step(self, inputs: ControllerInputs) -> ControllerOutputs:
        self.state, out = baseline_step(self.state, inputs, self.params, self._mats, self._loop)
        return out


class OracleController(BaselineController):
    """The constant-creepage loop on the plant's TRUE creepage at its TRUE peak creepage (bench-only upper
    bound, see module doc). Until the first ``PlantTruth`` frame it acts on the filter's creepage."""

    def __init__(self, params: ConstantCreepageParams) -> None:
        super().__init__(params, creepage_loop, setpoint=params.pi.setpoint)
        #: latest ``PlantTruth.TrueCreepage`` [-] (None: none received yet)
        self.true_creepage: float | None = None

    def observe_truth_peak(self, peak_creepage: float) -> None:
        """Take ``PlantTruthPeak.PeakCreepage`` [-] as the set point (clipped to the PI's range [1e-4, 0.5])."""
        self.state = replace(self.state, setpoint=float(np.clip(peak_creepage, 1e-4, 0.5)))

    def observe_truth(self, true_creepage: float) -> None:
        """Take ``PlantTruth.TrueCreepage`` [-] as the creepage the loop acts on from the next step on."""
        self.true_creepage = float(true_creepage)

    def step(self, inputs: ControllerInputs) -> ControllerOutputs:
        self.state, out = baseline_step(self.state, inputs, self.params, self._mats, self._loop,
                                        measured_creepage=self.true_creepage)
        return out


class Controller(Protocol):
    """What the controller node drives: ``step`` once per ``params.dt``."""

    params: Any

    def step(self, inputs: ControllerInputs) -> ControllerOutputs: ...


@dataclass(frozen=True)
class ControllerSpec:
    """A registered controller: its parameter class, how to build it, and whether it reads plant truth
    (``reads_truth_peak``: it consumes the bench-only ``PlantTruth`` and ``PlantTruthPeak`` frames through
    ``observe_truth(TrueCreepage)`` and ``observe_truth_peak(PeakCreepage)``; only the oracle does)."""

    name: str
    params_class: type
    build: Callable[[Any], Controller]
    description: str
    reads_truth_peak: bool = False

    def default_params(self, *, model: WheelsetModel | None = None, max_torque: float | None = None) -> Any:
        """Default parameters, calibrated with ``model`` and ``max_torque`` [N m] when given."""
        p = self.params_class()
        if model is not None:
            p = replace(p, model=model)
        if max_torque is not None:
            p = replace(p, max_torque=max_torque)
        return p

    def params_from(self, data: dict[str, Any]) -> Any:
        """Parameters from a (partial) JSON object; missing keys take defaults, unknown keys raise."""
        if issubclass(self.params_class, ConstantCreepageParams) and isinstance(data, dict) and "pi" in data:
            pi = params_from_dict(CreepPIParams, data["pi"])
            return replace(params_from_dict(self.params_class, {k: v for k, v in data.items() if k != "pi"}), pi=pi)
        return params_from_dict(self.params_class, data)

    def make(self, params: Any = None) -> Controller:
        if params is None:
            params = self.params_class()
        if not isinstance(params, self.params_class):
            raise ParameterError(f"controller {self.name!r}: expected {self.params_class.__name__} parameters, "
                                 f"got {type(params).__name__}")
        return self.build(params)


CONTROLLERS: dict[str, ControllerSpec] = {s.name: s for s in (
    ControllerSpec("peak-seeking", SlipControllerParams, SlipController,
                   "Kalman adhesion + slope estimate, set point moved toward the adhesion peak"),
    ControllerSpec("constant-creepage", ConstantCreepageParams,
                   lambda p: BaselineController(p, creepage_loop, setpoint=p.pi.setpoint),
                   "PI at a fixed creepage set point (1.3 %, tuned once on the dry start), common practice"),
    ControllerSpec("creep-speed", CreepSpeedParams, lambda p: BaselineController(p, wheel_speed_loop),
                   "wheel-speed PI at train speed + a fixed fraction of the nominal peak slip speed"),
    ControllerSpec("oracle", ConstantCreepageParams, OracleController,
                   "creepage PI on the TRUE creepage at the TRUE peak creepage (reads PlantTruth and "
                   "PlantTruthPeak): the upper bound",
                   reads_truth_peak=True),
)}


def get_controller(name: str) -> ControllerSpec:
    """The registered controller ``name``; unknown names raise ParameterError listing the known ones."""
    try:
        return CONTROLLERS[name]
    except KeyError:
        raise ParameterError(f"controller: expected one of {list_controllers()}, got {name!r}") from None


def list_controllers() -> list[str]:
    """Registered controller names, the default (peak-seeking) first."""
    return list(CONTROLLERS)


def params_json(params: Any) -> dict[str, Any]:
    """Nested dict of any controller's parameters (for recordings and files)."""
    return params_to_dict(params)
