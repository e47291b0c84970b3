"""Sensor draws its noise in blocks: the readings stay those of measure() taking two draws per sample."""
from __future__ import annotations

from collections import deque

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from plant.sensors import GROUND_SPEED, MOTOR_TORQUE, NOISE_BLOCK, WHEEL_SPEED, Sensor, SensorParams, measure


def _reference(params: SensorParams, seed: int, values) -> list[float]:
    """The readings of the one-sample-at-a-time definition: measure() per sample, then the delay line."""
    rng = np.random.default_rng(seed)
    line: deque[float] = deque()
    out = []
    for v in values:
        y = measure(v, params, rng)
        if not line:
            line.extend([y] * params.delay_samples)
        line.append(y)
        out.append(line.popleft())
    return out


@pytest.mark.parametrize("params", [WHEEL_SPEED, MOTOR_TORQUE, GROUND_SPEED], ids=["wheel", "torque", "radar"])
def test_block_draws_give_the_per_sample_readings(params: SensorParams) -> None:
    n = 2 * NOISE_BLOCK + 17  # across block boundaries
    values = np.linspace(-5.0, 50.0, n) * (1000.0 if params is MOTOR_TORQUE else 1.0)
    sensor = Sensor(params, np.random.default_rng(42))
    got = [sensor.sample(float(v)) for v in values]
    assert got == _reference(params, 42, values)  # exact: the same floats, not approximately


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), scale=st.floats(0.0, 0.5), noise=st.floats(0.0, 3.0),
       resolution=st.sampled_from([0.0, 1e-3, 0.25]), n=st.integers(1, 700))
def test_block_draws_property(seed: int, scale: float, noise: float, resolution: float, n: int) -> None:
    params = SensorParams(period=0.005, latency=0.01, resolution=resolution, noise_std=noise,
                          scale_noise_std=scale, low=-20.0, high=20.0)
    values = np.sin(np.arange(n) * 0.01) * 25.0
    sensor = Sensor(params, np.random.default_rng(seed))
    assert [sensor.sample(float(v)) for v in values] == _reference(params, seed, values)


def test_noise_statistics_of_the_radar() -> None:
    """1 % scale noise plus 0.01 m/s at 30 m/s: std sqrt(0.3^2 + 0.01^2) = 0.30 m/s, mean 30 m/s."""
    sensor = Sensor(GROUND_SPEED, np.random.default_rng(1))
    y = np.array([sensor.sample(30.0) for _ in range(20_000)])[1:]  # the first reading fills the delay line
    assert abs(y.mean() - 30.0) < 4 * 0.3 / np.sqrt(y.size)
    assert y.std() == pytest.approx(np.hypot(0.3, 0.01), rel=0.03)
