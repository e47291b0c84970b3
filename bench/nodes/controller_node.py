"""The controller node: measurements in, ``TractionCommand`` and ``AdhesionEstimate`` out.

It consumes ``DriverDemand``, ``WheelSpeed``, ``MotorFeedback`` and ``VehicleSpeed`` and, at every
``TractionCommand`` cycle (the DBC's cycle time), steps a slip controller from the registry of :mod:`controller.baselines`
(``peak-seeking`` by default: :class:`controller.slip_controller.SlipController`) with the frames that arrived
since the last step (``None`` for a missing or late one: the Kalman filter then runs predict-only) and the
driver's demand (``TractionDemand`` [%] times the controller's ``max_torque``). It sends the torque request in
``TractionCommand`` (Mode Traction when the demand limits, SlipReduction when the slip loop does, SafeHold in
SensorTimeout) and the estimates in ``AdhesionEstimate``. A controller whose parameters watch a torsional drive
(``torsion``, :mod:`controller.torsional_damping`) also consumes ``DriveTorsion`` for the motor-side encoder's
``MotorAngularSpeed``. Only the ``oracle`` baseline also consumes the
bench-only ``PlantTruth`` and ``PlantTruthPeak`` (its loop acts on the true creepage at the true peak creepage --
the upper bound, which no real controller can have); every other controller never sees plant truth. Fail-safe: every consumed message is
supervised (base :class:`~bench.nodes.base.Node`: ``timeout_factor`` x its cycle time, or ``timeout``); while
any of them is stale the node commands zero torque (Mode SafeHold, ControllerState SensorTimeout) until every
input is fresh again; the controller's step without the missing frames runs its estimator predict-only.

Plausibility (a frame with a valid CRC and counter but content no axle can produce, e.g. a masquerading or
faulty sender): a sensor frame whose change from the last accepted one of its message exceeds what the
controller's nominal vehicle can do in the time between them (at least one sensor period) is discarded
(``implausible``), as if lost; if they keep coming the message times out and the node holds torque down. With
``k = plausibility_factor``, the nominal model (:class:`controller.params.WheelsetModel`) and the
controller's ``max_torque`` ``T``:

- ``WheelSpeed``: ``|d omega| <= k (T + max_adhesion N R) / J dt + wheel_speed_margin``;
- ``MotorFeedback``: the drive follows its request with the first-order lag ``tau``, and the bench's
  controllers request traction only (0..T), so from ``T0`` it reaches ``T0 d .. T0 d + k T (1 - d)``, ``d =
  exp(-dt / tau)``, widened by ``torque_margin`` (a negative reading beyond the margin is refused);
- ``VehicleSpeed``: the vehicle accelerates by at most the creep force, ``|dv| <= k max_adhesion N / M dt +
  ground_speed_margin + ground_speed_scale_margin |v|`` (the radar's noise scales with the speed).

A forged value within those bounds cannot be told from a measured one (docs/faults.md).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

from bench.canbus.codec import Codec
from bench.canbus.dbc import cycle_time_s
from bench.canbus.e2e import COUNTER_MODULO
from bench.canbus.values import ControllerState
from bench.canbus.values import Mode as CommandMode
from bench.clock import NS_PER_S, to_ns
from bench.nodes.base import Node
from bench.nodes.events import Level
from controller.baselines import ControllerSpec, get_controller
from controller.frozen import build
from controller.slip_controller import ControllerInputs, ControllerOutputs, Mode
from plant.errors import ParameterError, check_positive, check_range

#: consumed messages, all supervised
INPUTS = ("DriverDemand", "WheelSpeed", "MotorFeedback", "VehicleSpeed")

#: the enum members the per-step path compares and sends (on Python 3.11 a member read from its class goes
#: through a Python-level descriptor, ~1,000 instructions each)
_HOLDING = (Mode.SENSOR_TIMEOUT, Mode.INIT)
_SAFE_HOLD, _TRACTION, _SLIP_REDUCTION = CommandMode.SafeHold, CommandMode.Traction, CommandMode.SlipReduction


@dataclass(frozen=True)
class ControllerConfig:
    """The node's input supervision.

    Attributes
    ----------
    timeout : float, optional
        Timeout of every consumed message [s]; default ``timeout_factor`` x each message's cycle time.
    timeout_factor : float
        Supervision timeout in multiples of the cycle time (when ``timeout`` is None).
    plausibility_factor : float, optional
        Margin on the nominal vehicle's fastest change in the sensor plausibility checks (module docstring);
        None: no check. 2 by default: the controller's model need not be the plant's (no source: a
        deliberately loose bound).
    max_adhesion : float
        Adhesion coefficient bounding the creep force in that check [-]; 1 by default, above any dry-rail value
        (no source: a bound, not a calibration).
    wheel_speed_margin : float
        Allowance for the wheel-speed sensor's noise and quantisation between two readings [rad/s]; 0.05 by
        default, ten times the package encoder's 2e-3 rad/s noise plus 4.8e-3 rad/s steps (plant/sensors.py).
    torque_margin : float
        The same for the motor torque feedback [N m]; 500 by default, ten times its 40 N m noise plus 10 N m
        steps (plant/sensors.py).
    ground_speed_margin, ground_speed_scale_margin : float
        The same for the radar [m/s] and [-] of the speed; 0.1 m/s and 0.1 by default, ten times its 0.01 m/s
        and seven times the 1.4 % (1 sigma) its 1 % scale noise gives the difference of two readings
        (plant/sensors.py).
    """

    timeout: float | None = None
    timeout_factor: float = 3.0
    plausibility_factor: float | None = 2.0
    max_adhesion: float = 1.0
    wheel_speed_margin: float = 0.05
    torque_margin: float = 500.0
    ground_speed_margin: float = 0.1
    ground_speed_scale_margin: float = 0.1

    def __post_init__(self) -> None:
        if self.timeout is not None:
            check_positive("timeout", self.timeout, unit="s")
        if self.plausibility_factor is not None:
            check_positive("plausibility_factor", self.plausibility_factor)
        check_positive("max_adhesion", self.max_adhesion)
        check_range("wheel_speed_margin", self.wheel_speed_margin, 0.0, unit="rad/s")
        check_range("torque_margin", self.torque_margin, 0.0, unit="N m")
        check_range("ground_speed_margin", self.ground_speed_margin, 0.0, unit="m/s")
        check_range("ground_speed_scale_margin", self.ground_speed_scale_margin, 0.0)


class ControllerNode(Node):
    """A registered slip controller on the bus (module docstring).

    Parameters
    ----------
    config : ControllerConfig
        Supervision timeouts.
    codec : bench.canbus.codec.Codec
    controller : str
        Registered controller name (:func:`controller.baselines.list_controllers`).
    controller_params : optional
        The controller's parameters (its spec's ``params_class``; a run's are calibrated for its vehicle,
        :meth:`bench.run.spec.RunSpec.params`); default: the controller's plain defaults.

    Raises
    ------
    ParameterError
        When the controller's step is not the DBC's ``TractionCommand`` cycle time.
    """

    def __init__(self, config: ControllerConfig = ControllerConfig(), *, codec: Codec,
                 name: str = "Controller", controller: str = "peak-seeking",
                 controller_params: Any = None) -> None:
        spec: ControllerSpec = get_controller(controller)
        consumes = INPUTS + (("PlantTruth", "PlantTruthPeak") if spec.reads_truth_peak else ())
        if getattr(controller_params, "torsion", None) is not None and \
                any(m.name == "DriveTorsion" for m in codec.database.messages):
            consumes += ("DriveTorsion",)   # the motor-side encoder of a torsional drive (not in INPUTS: optional)
        super().__init__(name, codec=codec, cyclic=("TractionCommand", "AdhesionEstimate"),
                         consumes=consumes, timeout_factor=config.timeout_factor)
        if config.timeout is not None:
            for msg_name in INPUTS:
                self.supervise(msg_name, config.timeout)
        self.config = config
        self.spec = spec
        self.controller = spec.make(controller_params)
        self._dt = cycle_time_s(codec.database.get_message_by_name("TractionCommand"))
        if abs(self.controller.params.dt - self._dt) > 1e-9:
            raise ParameterError(f"controller_params: expected a step equal to the TractionCommand cycle "
                                 f"{self._dt:g} s, got {self.controller.params.dt!r}")
        self.demand = 0.0
        self._max_torque = self.max_torque          # the controller's parameters are fixed for the run
        self.omega = self.speed = self.motor_torque = 0.0
        #: newest value of each measurement since the last controller step (ControllerInputs field names)
        self._pending: dict[str, float] = {}
        self.outputs: ControllerOutputs | None = None
        self.torque = 0.0
        self.state = int(ControllerState.Init)
        model = getattr(self.controller.params, "model", None)
        k = config.plausibility_factor
        checked = k is not None and model is not None
        #: bound of |d omega / dt| for the WheelSpeed plausibility check [rad/s^2] (None: no check)
        self.max_wheel_accel = None if not checked else \
            k * (self.max_torque + config.max_adhesion * model.axle_load * model.wheel_radius) / model.inertia
        #: bound of |dv/dt| for the VehicleSpeed plausibility check [m/s^2] (None: no check)
        self.max_vehicle_accel = None if not checked else k * config.max_adhesion * model.axle_load / model.vehicle_mass
        def around(rate: float, margin: float, scale: float = 0.0):
            def reach(dt: float, v: float) -> tuple[float, float]:
                r = rate * dt + margin + scale * abs(v)
                return v - r, v + r
            return reach

        def lagged(dt: float, v: float) -> tuple[float, float]:
            d = math.exp(-dt / model.torque_lag)
            return v * d - config.torque_margin, v * d + k * self.max_torque * (1.0 - d) + config.torque_margin

        #: message -> (signal, reach(elapsed [s], last value) = the plausible (lowest, highest) value) of the
        #: checked ones
        self._reach: dict[str, tuple[str, Any]] = {} if not checked else {
            "WheelSpeed": ("WheelAngularSpeed", around(self.max_wheel_accel, config.wheel_speed_margin)),
            "MotorFeedback": ("MotorTorque", lagged),
            "VehicleSpeed": ("GroundSpeed", around(self.max_vehicle_accel, config.ground_speed_margin,
                                                   config.ground_speed_scale_margin)),
        }
        #: message -> (arrival [ns], value, alive counter) of its last accepted frame
        self._last_value: dict[str, tuple[int, float]] = {}
        self._sensor_cycle_ns = {name: to_ns(cycle_time_s(codec.database.get_message_by_name(name)) or 0.0)
                                 for name in self._reach}

    @property
    def max_torque(self) -> float:
        """Axle torque at 100 % demand [N m] (the controller's)."""
        return float(self.controller.params.max_torque)

    def _plausible(self, msg_name: str, signals: Mapping[str, float], t_ns: int, counter: int) -> bool:
        checked = self._reach.get(msg_name)
        if checked is None:
            return True
        signal, reach = checked
        value = float(signals[signal])
        last = self._last_value.get(msg_name)
        if last is not None:
            t0, value0, counter0 = last
            # two readings were sampled at least as many sensor periods apart as their alive counters step,
            # however close they arrive (a real-time plant that stalled, or a controller scheduled late, reads
            # its frames in a burst; frames lost between them widen the window as they should)
            periods = (counter - counter0) % COUNTER_MODULO or 1
            elapsed = max(t_ns - t0, periods * self._sensor_cycle_ns[msg_name]) / NS_PER_S
            low, high = reach(elapsed, value0)
            if not low <= value <= high:
                return False
        self._last_value[msg_name] = (t_ns, value, counter)
        return True

    def _on_frame(self, msg_name: str, signals: Mapping[str, float], t_ns: int) -> None:
        if msg_name == "WheelSpeed":
            self.omega = self._pending["wheel_speed"] = float(signals["WheelAngularSpeed"])
        elif msg_name == "MotorFeedback":
            self.motor_torque = self._pending["motor_torque"] = float(signals["MotorTorque"])
        elif msg_name == "VehicleSpeed":
            self.speed = self._pending["ground_speed"] = float(signals["GroundSpeed"])
        elif msg_name == "DriveTorsion":
            self._pending["motor_speed"] = float(signals["MotorAngularSpeed"])
        elif msg_name == "DriverDemand":
            self.demand = float(signals["TractionDemand"]) / 100.0
        elif msg_name == "PlantTruthPeak":  # consumed by the oracle only (spec.reads_truth_peak)
            self.controller.observe_truth_peak(float(signals["PeakCreepage"]), float(signals["PeakMu"]))
        elif msg_name == "PlantTruth":      # consumed by the oracle only (spec.reads_truth_peak)
            self.controller.observe_truth(float(signals["TrueCreepage"]))

    def _fresh(self, now_ns: int) -> bool:
        for msg_name in INPUTS:
            if not self.fresh(msg_name, now_ns):
                return False
        return True

    def _step(self) -> ControllerOutputs:
        pending, self._pending = self._pending, {}
        inputs = build(ControllerInputs, {"wheel_speed": pending.get("wheel_speed"),
                                          "motor_torque": pending.get("motor_torque"),
                                          "ground_speed": pending.get("ground_speed"),
                                          "demand": max(0.0, self.demand) * self._max_torque, "setpoint": None,
                                          "motor_speed": pending.get("motor_speed")})
        self.outputs = self.controller.step(inputs)
        return self.outputs

    def _signals(self, msg_name: str, now_ns: int) -> Mapping[str, float]:
        if msg_name == "TractionCommand":
            before = self.state
            out = self._step()
            if self._fresh(now_ns):
                self.torque = out.torque_request
                self.state = int(out.mode)
                limit = max(0.0, self.demand) * self._max_torque
                mode = (_SAFE_HOLD if out.mode in _HOLDING else
                        _TRACTION if self.torque >= limit - 1.0 else _SLIP_REDUCTION)
            else:
                self.torque = 0.0
                mode = _SAFE_HOLD
                started = any(self.last_received_ns(m) is not None for m in INPUTS)
                self.state = int(ControllerState.SensorTimeout if started else ControllerState.Init)
            if self.state != before:
                self._event(now_ns, Level.WARNING if self.state == ControllerState.SensorTimeout else Level.INFO,
                            f"controller state {ControllerState(before).name} -> {ControllerState(self.state).name}")
            return {"TorqueRequest": self.torque, "Mode": int(mode)}
        out = self.outputs
        if out is None:
            return {"MuEstimate": 0.0, "CreepageEstimate": 0.0, "SlopeEstimate": 0.0, "CreepageSetpoint": 0.0,
                    "ControllerState": self.state}
        signals = self.saturated(msg_name, {"MuEstimate": out.mu, "CreepageEstimate": out.creepage,
                                            "SlopeEstimate": out.slope, "CreepageSetpoint": out.setpoint})
        signals["ControllerState"] = self.state        # saturated() gives a new dict
        return signals
