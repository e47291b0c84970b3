"""The plant node: the wheelset drive (plant/drive.py) integrated at 1 ms behind a CAN interface.

Consumes ``TractionCommand`` (``TorqueRequest`` [N m], axle) and ``RailCondition`` (friction level, roughness,
grade); sends ``WheelSpeed``, ``MotorFeedback`` and ``VehicleSpeed`` through the sensor models, and the
bench-only ground truth ``PlantTruth`` and ``PlantTruthPeak``; for a torsional drive (``params.torsion`` set)
and a DBC that carries it, also ``DriveTorsion``: the rotor encoder's speed ``MotorAngularSpeed`` (the motor
side of the shaft, axle-referred: the rotor's speed / gear ratio [rad/s], through the encoder model of
``WheelSpeed``) and the bench-only truth ``ShaftTorque`` (axle-referred [N m]). Fail-safe: without a good ``TractionCommand``
(CRC and alive counter checked) for ``command_timeout`` (default: the node's ``timeout_factor``, 3, times the
command's cycle time) the torque request falls to zero (PlantState CommandTimeout) until good commands return;
:attr:`PlantNode.applied_request` is the request the last integration step used.

Timing: at every instant the drive is first integrated up to it (fixed steps of ``step`` seconds with the
request held), then the messages due are sampled from the new state. The truth outputs are those
:func:`plant.drive.step` reports, i.e. at the state entering the last step (at most one plant step old).
"""
from __future__ import annotations

from typing import Mapping

import numpy as np

from bench.canbus.codec import Codec
from bench.canbus.values import PlantState
from bench.clock import to_ns
from bench.nodes.base import DEFAULT_TIMEOUT_FACTOR, Node
from plant.drive import DRY_RAIL, Drive, DriveParams, DriveState, RailState, shaft_torque
from plant.sensors import GROUND_SPEED, MOTOR_TORQUE, WHEEL_SPEED, Sensor, SensorParams


class PlantNode(Node):
    """One driven axle on the bus.

    Parameters
    ----------
    params : DriveParams
        The drive.
    codec : bench.canbus.codec.Codec
    seed : int
        Seed of the sensor noise (one ``numpy.random.Generator``).
    rail : RailState
        Rail condition until the first ``RailCondition`` frame.
    state : DriveState
        Initial state of the drive (default: at rest, cold).
    step : float
        Integration step [s].
    command_timeout : float, optional
        Torque request falls to zero after this long without a valid ``TractionCommand`` [s]; default
        ``timeout_factor`` x its cycle time (15 ms with the package DBC).
    timeout_factor : float
        Supervision timeout of the consumed cyclic messages in multiples of their cycle time.
    sensors : mapping of message name to SensorParams
        Overrides of the sensor models (plant.sensors defaults: encoder, torque feedback, radar); each sensor
        draws from its own Generator spawned from ``seed``.
    conditions : mapping of ConditionCode to DriveParams
        The drive on each rail condition of the library the run uses (:mod:`bench.run.rails`): a
        ``RailCondition`` frame with one of these codes switches the creep law and its parameters; other codes
        keep ``params`` (a friction level on the scenario's own law).
    """

    def __init__(self, params: DriveParams, *, codec: Codec, seed: int = 0, rail: RailState = DRY_RAIL,
                 state: DriveState = DriveState(),
                 step: float = 1e-3, command_timeout: float | None = None,
                 sensors: Mapping[str, SensorParams] = {}, name: str = "Plant",
                 timeout_factor: float = DEFAULT_TIMEOUT_FACTOR,
                 conditions: Mapping[int, DriveParams] = {}) -> None:
        super().__init__(name, codec=codec, consumes=("TractionCommand", "RailCondition"),
                         timeout_factor=timeout_factor)
        if command_timeout is not None:
            self.supervise("TractionCommand", command_timeout)
        self.params = params
        self.condition_drives = dict(conditions)
        self.drive = Drive(params, state, rail=rail)
        rngs = [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(4)]
        self.sensors = {"WheelSpeed": Sensor(sensors.get("WheelSpeed", WHEEL_SPEED), rngs[0]),
                        "MotorFeedback": Sensor(sensors.get("MotorFeedback", MOTOR_TORQUE), rngs[1]),
                        "VehicleSpeed": Sensor(sensors.get("VehicleSpeed", GROUND_SPEED), rngs[2]),
                        "DriveTorsion": Sensor(sensors.get("DriveTorsion", WHEEL_SPEED), rngs[3])}
        self.torque_request = 0.0
        #: torque request the last integration step applied [N m] (0 while the command is stale)
        self.applied_request = 0.0
        self._step_ns = to_ns(step)
        self._dt = self._step_ns / 1e9
        self._last_step_ns = 0
        self.outputs = self.drive.evaluate()
        self._every(step, self._integrate)
        self._send_cyclic("WheelSpeed", "MotorFeedback", "VehicleSpeed", "PlantTruth", "PlantTruthPeak")
        if params.torsion is not None and any(m.name == "DriveTorsion" for m in codec.database.messages):
            self._send_cyclic("DriveTorsion")

    # -- inputs ----------------------------------------------------------------------------------------
    def _on_start(self, now_ns: int) -> None:
        self._last_step_ns = now_ns

    def _on_frame(self, msg_name: str, signals: Mapping[str, float], t_ns: int) -> None:
        if msg_name == "TractionCommand":
            self.torque_request = float(signals["TorqueRequest"])
        else:
            self.drive.use(self.condition_drives.get(int(signals["ConditionCode"]), self.params))
            self.drive.rail = RailState(friction=float(signals["FrictionCoefficient"]),
                                        roughness=float(signals["RoughnessFactor"]), grade=float(signals["Grade"]))

    @property
    def state(self):
        """The drive's state (plant.drive.DriveState)."""
        return self.drive.state

    @property
    def rail(self) -> RailState:
        return self.drive.rail

    def _commanded(self, now_ns: int) -> bool:
        return self.fresh("TractionCommand", now_ns)

    def _request(self, now_ns: int) -> float:
        return self.torque_request if self.fresh("TractionCommand", now_ns) else 0.0

    # -- dynamics --------------------------------------------------------------------------------------
    def _integrate(self, now_ns: int) -> None:
        request = self.applied_request = self._request(now_ns)
        last, step_ns, dt, drive = self._last_step_ns, self._step_ns, self._dt, self.drive
        while last + step_ns <= now_ns:
            self.outputs = drive.step(request, dt)
            last = self._last_step_ns = last + step_ns

    def plant_state(self, now_ns: int) -> int:
        """PlantState enum value: Standstill, CommandTimeout or Running."""
        s = self.drive.state
        if abs(s.speed) < 1e-3 and abs(s.torque) < 1.0:
            return PlantState.Standstill
        return PlantState.Running if self._commanded(now_ns) else PlantState.CommandTimeout

    # -- outputs ---------------------------------------------------------------------------------------
    def _signals(self, msg_name: str, now_ns: int) -> Mapping[str, float]:
        s, out = self.drive.state, self.outputs
        if msg_name == "WheelSpeed":
            return self.saturated(msg_name, {"WheelAngularSpeed": self.sensors[msg_name].sample(s.omega)})
        if msg_name == "MotorFeedback":
            return self.saturated(msg_name, {"MotorTorque": self.sensors[msg_name].sample(s.torque)})
        if msg_name == "VehicleSpeed":
            return self.saturated(msg_name, {"GroundSpeed": self.sensors[msg_name].sample(s.speed)})
        if msg_name == "PlantTruth":
            return self.saturated(msg_name, {"TrueCreepage": out.creepage, "CreepForce": out.creep_force,
                                             "TrueMu": out.traction_coeff,
                                             "ContactTemperature": out.contact_temperature})
        if msg_name == "DriveTorsion":
            return self.saturated(msg_name, {
                "MotorAngularSpeed": self.sensors[msg_name].sample(s.motor_omega),
                "ShaftTorque": shaft_torque(s, self.drive.params)})
        peak_mu, peak_xi = self._peak()
        return {**self.saturated(msg_name, {"PeakMu": peak_mu, "PeakCreepage": peak_xi,
                                            "WheelBulkTemperature": s.theta_bulk}),
                "PlantState": int(self.plant_state(now_ns))}

    def _peak(self) -> tuple[float, float]:
        """Peak of the creep curve at the current operating point, from the drive's cached creep-curve table
        (:meth:`plant.drive.Drive.peak`: a few microseconds, within ~1e-4 in F/N of the exact
        :func:`plant.drive.peak.creep_peak`, which costs milliseconds)."""
        return self.drive.peak()
