"""The slip controller's step, pinned bit for bit: its fast paths (frozen states built without ``__init__``, the
estimator's cached rows and ``dot`` methods...) must give the numbers the plain code gave.

The sha256 digests below were taken with the code of main e5614bc (before those fast paths) on the same seeded
streams: every output and every number of the state after every step, through every mode (dropouts, two
sensor timeouts, a macro-slip, an external setpoint), on a rigid axle, a 5-state filter with running
resistance, and a torsional drive watched with the centre speed.
"""
from __future__ import annotations

import dataclasses
import hashlib
import struct

import numpy as np
import pytest

from controller.params import EstimatorParams, SlipControllerParams, WheelsetModel
from controller.slip_controller import ControllerInputs, SlipController
from controller.torsional_damping import TorsionDampingParams


def _stream(steps: int, *, seed: int, setpoint_every: int = 0, motor: bool = False):
    rng = np.random.default_rng(seed)
    for k in range(steps):
        v = 2.0 + 0.01 * k
        xi = 0.08 if 1200 <= k < 1300 else 0.005 + 0.03 * (k % 600) / 600
        gap = 400 <= k < 440 or 2000 <= k < 2030
        omega = v * (1 + xi) / 0.5 + rng.normal(0, 0.01)
        yield ControllerInputs(
            wheel_speed=None if gap or rng.random() < 0.03 else omega,
            motor_torque=None if rng.random() < 0.03 else 30e3 + rng.normal(0, 300.0) + 5e3 * np.sin(k / 50),
            ground_speed=None if gap or rng.random() < 0.05 else v + rng.normal(0, 0.02),
            demand=None if k % 97 == 5 else 40e3 * min(1.0, k / 300),
            setpoint=0.012 if setpoint_every and k % setpoint_every < setpoint_every // 4 else None,
            motor_speed=omega + 0.3 * np.sin(k * 0.9) if motor else None)


def _pack(h, value) -> None:
    if value is None:
        h.update(b"N")
    elif isinstance(value, np.ndarray):
        h.update(np.ascontiguousarray(value, dtype=float).tobytes())
    elif dataclasses.is_dataclass(value):
        for f in dataclasses.fields(value):
            _pack(h, getattr(value, f.name))
    elif isinstance(value, tuple):
        for v in value:
            _pack(h, v)
    else:
        h.update(struct.pack("<d", float(value)))


def _digest(params: SlipControllerParams, inputs) -> str:
    ctrl = SlipController(params)
    h = hashlib.sha256()
    for i in inputs:
        out = ctrl.step(i)
        _pack(h, out)
        _pack(h, ctrl.state)
    return h.hexdigest()


CASES = {
    "rigid": (lambda: SlipControllerParams(), dict(seed=1)),
    "external setpoint": (lambda: SlipControllerParams(), dict(seed=2, setpoint_every=200)),
    "5 states, resistance": (lambda: SlipControllerParams(
        model=WheelsetModel(vehicle_mass=120e3, davis_a=600.0, davis_b=10.0, davis_c=1.0),
        estimator=EstimatorParams(accel_bias_noise=1e-4)), dict(seed=3)),
    "torsional, centre speed": (lambda: SlipControllerParams(
        torsion=TorsionDampingParams(centre_speed=True)), dict(seed=4, motor=True)),
}

PINS = {
    "rigid": "f2086aae4d9ee9eda75b4cf3df49ddbaa749a27e75ebb16ae4b8f329f48d2e12",
    "external setpoint": "bfc0420952a1c251a24c0f1f3520a0ead0edc42bdc91c50a20d16ea5e1446846",
    "5 states, resistance": "09260a781169ba164e9805659a4f6c77990b28b2776bf33423898446a015188f",
    "torsional, centre speed": "59b55aa54c0b76d7e0768524b643267cc9f50d847700aecab14efb9758e587ca",
}


@pytest.mark.parametrize("case", list(CASES))
def test_the_step_gives_the_pinned_numbers(case) -> None:
    make, stream = CASES[case]
    assert _digest(make(), _stream(2500, **stream)) == PINS[case]
