"""Nodes: receive checks (CRC, counter), periodic transmission at the DBC cycle times."""
from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bench.canbus.codec import Codec
from bench.canbus.dbc import cycle_time_s
from bench.clock import to_ns
from bench.nodes.controller_node import ControllerConfig, ControllerNode
from bench.nodes.driver import DriverNode
from bench.run.scenario import DemandEvent, RailEvent, Scenario
from controller.slip_controller import ControllerInputs


@pytest.fixture(scope="module")
def codec() -> Codec:
    return Codec.from_dbc()


def _wheel_speed(codec: Codec, omega: float, counter: int, t: float):
    return codec.message("WheelSpeed", {"WheelAngularSpeed": omega}, counter=counter, timestamp=t)


def test_corrupted_frame_is_discarded_and_counted(codec: Codec) -> None:
    node = ControllerNode(codec=codec)
    assert node.handle(_wheel_speed(codec, 10.0, 0, 0.005))
    assert node.omega == pytest.approx(10.0, abs=1e-4)
    bad = _wheel_speed(codec, 11.0, 1, 0.010)
    bad.data[3] ^= 0x04  # one bit flipped in the signal: the E2E CRC no longer matches
    assert not node.handle(bad)
    assert node.stats.bad["crc_error"] == 1
    assert node.omega == pytest.approx(10.0, abs=1e-4)  # the bad value was not used
    assert node.handle(_wheel_speed(codec, 11.0, 1, 0.015))
    assert node.omega == pytest.approx(11.0, abs=1e-4)
    assert node.stats.received["WheelSpeed"] == 2


def test_a_wheel_speed_jump_no_axle_can_make_is_discarded(codec: Codec) -> None:
    """Valid CRC and counter, implausible content: the controller's nominal axle changes its speed by at most
    2 x (max torque + 1.0 x axle load x R) / J x dt (+ 0.05 rad/s of sensor noise)."""
    node = ControllerNode(codec=codec)
    m = node.controller.params.model
    assert node.max_wheel_accel == pytest.approx(2 * (node.max_torque + m.axle_load * m.wheel_radius) / m.inertia)
    assert node.handle(_wheel_speed(codec, 10.0, 0, 0.005))
    assert not node.handle(_wheel_speed(codec, 60.0, 1, 0.010))  # +50 rad/s in 5 ms
    assert node.stats.bad["implausible"] == 1 and node.omega == pytest.approx(10.0, abs=1e-4)
    reach = node.max_wheel_accel * 0.010 + 0.05  # from the last accepted frame, 10 ms before the next
    assert not node.handle(_wheel_speed(codec, 10.0 + reach + 0.01, 2, 0.015))
    assert node.handle(_wheel_speed(codec, 10.0 + reach - 0.01, 3, 0.015))
    # frames that arrive in a burst are still one sensor period apart when sampled
    assert node.handle(_wheel_speed(codec, 10.0 + reach - 0.01 + 0.5, 4, 0.015))
    trusting = ControllerNode(ControllerConfig(plausibility_factor=None), codec=codec)
    assert trusting.handle(_wheel_speed(codec, 10.0, 0, 0.005)) and trusting.handle(_wheel_speed(codec, 60.0, 1, 0.010))


def test_frozen_counter_is_discarded(codec: Codec) -> None:
    node = ControllerNode(codec=codec)
    assert node.handle(_wheel_speed(codec, 10.0, 5, 0.005))
    assert not node.handle(_wheel_speed(codec, 11.0, 5, 0.010))
    assert node.stats.bad["repeated"] == 1
    assert node.omega == pytest.approx(10.0, abs=1e-4)


def test_frames_not_consumed_are_ignored_not_counted_bad(codec: Codec) -> None:
    node = ControllerNode(codec=codec)
    truth = codec.message("PlantTruth", {"TrueCreepage": 0.01, "CreepForce": 1e4, "TrueMu": 0.2,
                                         "ContactTemperature": 5.0}, counter=0)
    assert not node.handle(truth)  # the controller never reads PlantTruth
    assert node.stats.bad_total == 0 and not node.stats.received


def test_periodic_transmission_follows_dbc_cycle_times(codec: Codec) -> None:
    scenario = Scenario("t-v1", 1.0, (DemandEvent(0.0, 0.5), RailEvent(0.25, 0.1, condition="Wet")))
    node = DriverNode(scenario, codec=codec)
    cycle = to_ns(cycle_time_s(codec.database.get_message_by_name("DriverDemand")))
    sent = []
    node.start(0)
    t = 0
    while t <= to_ns(1.0):
        for f in node.advance(t):
            sent.append((t, codec.decode(f)))
        t = node.next_due_ns()
    demand_times = [t for t, f in sent if f.name == "DriverDemand"]
    assert demand_times == list(range(0, to_ns(1.0) + 1, cycle))
    assert [f.counter for t, f in sent if f.name == "DriverDemand"][:18] == [*range(16), 0, 1]
    rail = [(t, f) for t, f in sent if f.name == "RailCondition"]
    assert len(rail) == 1 and rail[0][0] == to_ns(0.25)
    assert rail[0][1].signals["FrictionCoefficient"] == pytest.approx(0.1, abs=1e-4)
    assert all(f.signals["TractionDemand"] == pytest.approx(50.0) for t, f in sent if f.name == "DriverDemand")


def _frame(codec: Codec, name: str, value: float, counter: int, t: float):
    signal = {"MotorFeedback": "MotorTorque", "VehicleSpeed": "GroundSpeed"}[name]
    return codec.message(name, {signal: value}, counter=counter, timestamp=t)


def test_a_motor_torque_jump_no_drive_can_make_is_discarded(codec: Codec) -> None:
    """The drive follows requests in 0..T with the lag tau: from T0, in dt, its torque reaches T0 d .. T0 d +
    2 T (1 - d), d = exp(-dt/tau) (+-500 N m of sensor noise), T the controller's max torque."""
    node = ControllerNode(codec=codec)
    m = node.controller.params.model
    d, d2, d3 = (math.exp(-n * 0.005 / m.torque_lag) for n in (1, 2, 3))  # 1, 2, 3 sensor periods of 5 ms
    assert node.handle(_frame(codec, "MotorFeedback", 30e3, 0, 0.005))
    assert not node.handle(_frame(codec, "MotorFeedback", 30e3 * d - 600.0, 1, 0.010))
    # the counter says the next one was sampled two periods after the last accepted one
    assert not node.handle(_frame(codec, "MotorFeedback", 30e3 * d2 + 2 * node.max_torque * (1 - d2) + 600.0, 2,
                                  0.010))
    assert node.stats.bad["implausible"] == 2 and node.motor_torque == pytest.approx(30e3, abs=0.1)
    assert node.handle(_frame(codec, "MotorFeedback", 30e3 * d3 - 400.0, 3, 0.010))
    # however long since the last one: no drive on traction requests reads far below zero
    assert not node.handle(_frame(codec, "MotorFeedback", -5000.0, 4, 10.0))


def test_readings_in_a_burst_are_judged_over_the_periods_their_counters_step(codec: Codec) -> None:
    """A late controller reads a stalled plant's frames in a burst (arrival times equal): each is judged over as
    many sensor periods as its alive counter stepped from the last accepted one, not over the arrival gap."""
    node = ControllerNode(codec=codec)
    m = node.controller.params.model
    d2 = math.exp(-2 * 0.005 / m.torque_lag)
    assert node.handle(_frame(codec, "MotorFeedback", 30e3, 0, 0.100))
    # one frame lost on the way, the next sampled two periods later: the torque fell towards 30e3 d2
    assert node.handle(_frame(codec, "MotorFeedback", 30e3 * d2 - 400.0, 2, 0.100))
    # one period later, arriving at the same instant: judged over one period (its floor: last value x d - 500)
    d = math.exp(-0.005 / m.torque_lag)
    assert not node.handle(_frame(codec, "MotorFeedback", (30e3 * d2 - 400.0) * d - 600.0, 3, 0.100))
    assert node.stats.bad["implausible"] == 1


def test_a_ground_speed_jump_no_vehicle_can_make_is_discarded(codec: Codec) -> None:
    """The vehicle accelerates by at most 2 x 1.0 x N / M (the creep force) (+ 0.1 m/s + 10 % of the speed for
    the radar's noise)."""
    node = ControllerNode(codec=codec)
    m = node.controller.params.model
    assert node.max_vehicle_accel == pytest.approx(2 * m.axle_load / m.vehicle_mass)
    reach = node.max_vehicle_accel * 0.020 + 0.1 + 0.1 * 20.0  # one 20 ms radar period at 20 m/s
    assert node.handle(_frame(codec, "VehicleSpeed", 20.0, 0, 0.020))
    assert not node.handle(_frame(codec, "VehicleSpeed", 20.0 + reach + 0.01, 1, 0.040))
    assert node.stats.bad["implausible"] == 1 and node.speed == pytest.approx(20.0, abs=1e-3)
    assert node.handle(_frame(codec, "VehicleSpeed", 20.0 + reach - 0.01, 2, 0.040))
    trusting = ControllerNode(ControllerConfig(plausibility_factor=None), codec=codec)
    assert trusting.handle(_frame(codec, "VehicleSpeed", 20.0, 0, 0.020))
    assert trusting.handle(_frame(codec, "VehicleSpeed", 40.0, 1, 0.040))


@pytest.mark.parametrize("pending", [{}, {"wheel_speed": 10.2, "ground_speed": 5.0},
                                     {"wheel_speed": 10.2, "motor_torque": 3e3, "ground_speed": 5.0,
                                      "motor_speed": 10.3}])
def test_the_step_hands_the_controller_the_inputs_the_constructor_gives(codec: Codec, pending) -> None:
    """The node builds the step's ControllerInputs without their __init__ (controller.frozen.build): the same
    instance, attributes in the same order, as ControllerInputs(demand=..., **pending)."""
    node = ControllerNode(codec=codec)
    seen, step = [], node.controller.step

    def recorded(inputs):
        seen.append(inputs)
        return step(inputs)

    node.controller.step = recorded
    node.demand, node._pending = 0.4, dict(pending)
    node._step()
    expected = ControllerInputs(demand=0.4 * node.max_torque, **pending)
    assert seen == [expected] and list(vars(seen[0])) == list(vars(expected)) and node._pending == {}


def _reference_saturate(x: float, low, high) -> float:
    """Node.saturated's clamp of one value before it was written inline."""
    if x != x:
        return 0.0 if low is None else float(low)
    if low is not None and x < low:
        return float(low)
    return float(high) if high is not None and x > high else x


_SATURATE_CODEC = Codec.from_dbc()


@settings(max_examples=300, deadline=None)
@given(message=st.sampled_from(_SATURATE_CODEC.database.messages), data=st.data())
def test_saturated_clamps_each_signal_like_the_reference(message, data) -> None:
    node = DriverNode(Scenario("t-v1", 1.0, ()), codec=_SATURATE_CODEC)
    names = data.draw(st.lists(st.sampled_from([s.name for s in message.signals]), unique=True, min_size=1))
    values = {n: data.draw(st.one_of(st.floats(), st.integers(-10**6, 10**6), st.booleans())) for n in names}
    got = node.saturated(message.name, values)
    ranges = {s.name: (s.minimum, s.maximum) for s in message.signals}
    expected = {n: _reference_saturate(float(x), *ranges[n]) for n, x in values.items()}
    assert list(got) == list(expected)
    assert all(type(got[n]) is type(expected[n]) and (got[n] == expected[n] or got[n] != got[n] and
                                                        expected[n] != expected[n]) for n in got)
