"""The controller node: measurements in, ``TractionCommand`` and ``AdhesionEstimate`` out.

It consumes ``DriverDemand``, ``WheelSpeed``, ``MotorFeedback`` and ``VehicleSpeed`` (never ``PlantTruth*``),
runs the constant-creepage PI of :mod:`controller.creep_pi` limited to the driver's demand at every
``TractionCommand`` cycle, and reports a force-balance adhesion estimate. If the wheel speed or ground speed
stops arriving for ``timeout`` seconds the node commands zero torque (Mode SafeHold, ControllerState
SensorTimeout) until fresh measurements arrive.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping

from controller.creep_pi import CreepPI, CreepPIParams, force_balance_mu, measured_creepage
from plant.errors import check_positive

from ..clock import NS_PER_S, to_ns
from ..codec import Codec
from ..dbc import cycle_time_s
from .base import Node

# value tables of the DBC (can_dbc/README.md)
MODE_TRACTION, MODE_SLIP_REDUCTION, MODE_SAFE_HOLD = 1, 2, 3
STATE_INIT, STATE_ADHESION, STATE_SENSOR_TIMEOUT = 0, 1, 4


@dataclass(frozen=True)
class ControllerConfig:
    """What the controller knows about the vehicle (an ECU's calibration, not the plant's state).

    Attributes
    ----------
    pi : CreepPIParams
        The PI (set point, gains, wheel radius, torque at 100 % demand).
    inertia : float
        Axle-referred inertia for the force balance [kg m^2].
    normal_load : float
        Axle normal load, both wheels [N].
    timeout : float
        Sensor timeout [s].
    estimate_filter : float
        Time constant of the low-pass on the adhesion estimate [s].
    """

    pi: CreepPIParams = field(default_factory=CreepPIParams)
    inertia: float = 1000.0
    normal_load: float = 210_000.0
    timeout: float = 0.05
    estimate_filter: float = 0.05

    def __post_init__(self) -> None:
        check_positive("inertia", self.inertia, unit="kg m^2")
        check_positive("normal_load", self.normal_load, unit="N")
        check_positive("timeout", self.timeout, unit="s")
        check_positive("estimate_filter", self.estimate_filter, unit="s")


class ControllerNode(Node):
    """Constant-creepage traction controller on the bus."""

    def __init__(self, config: ControllerConfig = ControllerConfig(), *, codec: Codec,
                 name: str = "Controller") -> None:
        super().__init__(name, codec=codec, cyclic=("TractionCommand", "AdhesionEstimate"),
                         consumes=("DriverDemand", "WheelSpeed", "MotorFeedback", "VehicleSpeed"))
        self.config = config
        self.pi = CreepPI(config.pi)
        self._dt = cycle_time_s(codec.database.get_message_by_name("TractionCommand"))
        self._timeout_ns = to_ns(config.timeout)
        self.demand = 0.0
        self.omega = self.speed = self.motor_torque = 0.0
        self._omega_t: int | None = None
        self._speed_t: int | None = None
        self._accel = 0.0
        self._vehicle_accel = 0.0
        self._now_speed = 0.0
        self.mu_estimate = 0.0
        self.torque = 0.0
        self.state = STATE_INIT

    def _on_frame(self, msg_name: str, signals: Mapping[str, float], t_ns: int) -> None:
        if msg_name == "WheelSpeed":
            omega = float(signals["WheelAngularSpeed"])
            if self._omega_t is not None and t_ns > self._omega_t:
                self._accel = (omega - self.omega) * NS_PER_S / (t_ns - self._omega_t)
            self.omega, self._omega_t = omega, t_ns
        elif msg_name == "MotorFeedback":
            self.motor_torque = float(signals["MotorTorque"])
            self._update_estimate()
        elif msg_name == "VehicleSpeed":
            speed = float(signals["GroundSpeed"])
            if self._speed_t is not None and t_ns > self._speed_t:
                self._vehicle_accel = (speed - self.speed) * NS_PER_S / (t_ns - self._speed_t)
            self.speed, self._speed_t = speed, t_ns
        elif msg_name == "DriverDemand":
            self.demand = float(signals["TractionDemand"]) / 100.0

    def _update_estimate(self) -> None:
        cfg = self.config
        mu = force_balance_mu(self.motor_torque, self._accel, wheel_radius=cfg.pi.wheel_radius,
                              inertia=cfg.inertia, normal_load=cfg.normal_load)
        alpha = 1.0 - math.exp(-self._dt / cfg.estimate_filter)
        self.mu_estimate += alpha * (mu - self.mu_estimate)

    def _fresh(self, now_ns: int) -> bool:
        return (self._omega_t is not None and self._speed_t is not None
                and now_ns - self._omega_t <= self._timeout_ns and now_ns - self._speed_t <= self._timeout_ns)

    def ground_speed(self, now_ns: int) -> float:
        """Ground speed extrapolated to ``now_ns`` from the last two radar samples [m/s] (the radar's 20 ms
        cycle is four times the wheel speed's: a stale ground speed would bias the creepage while
        accelerating)."""
        if self._speed_t is None:
            return 0.0
        return self.speed + self._vehicle_accel * (now_ns - self._speed_t) / NS_PER_S

    def measured_creepage(self, now_ns: int) -> float:
        """Creepage from the latest wheel speed and the extrapolated ground speed [-]."""
        p = self.config.pi
        return measured_creepage(self.omega, self.ground_speed(now_ns), wheel_radius=p.wheel_radius,
                                 v_reg=p.v_reg)

    def _signals(self, msg_name: str, now_ns: int) -> Mapping[str, float]:
        if msg_name == "TractionCommand":
            if self._fresh(now_ns):
                self.torque = self.pi.update(omega=self.omega, speed=self.ground_speed(now_ns),
                                             demand_fraction=self.demand, dt=self._dt)
                self.state = STATE_ADHESION
                limit = self.demand * self.config.pi.max_torque
                mode = MODE_TRACTION if self.torque >= limit - 1.0 else MODE_SLIP_REDUCTION
            else:
                self.pi.reset()
                self.torque = 0.0
                mode = MODE_SAFE_HOLD
                self.state = STATE_INIT if self._omega_t is None else STATE_SENSOR_TIMEOUT
            return {"TorqueRequest": self.torque, "Mode": mode}
        return {"MuEstimate": min(max(self.mu_estimate, 0.0), 1.0), "CreepageEstimate": min(max(self.measured_creepage(now_ns), -1.0), 1.0),
                "SlopeEstimate": 0.0, "CreepageSetpoint": self.config.pi.setpoint,
                "ControllerState": self.state}
