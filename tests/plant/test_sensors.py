"""Sensor models: quantisation, noise statistics, range, rate, latency in exact samples, seeding."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from plant.errors import ParameterError
from plant.sensors import GROUND_SPEED, MOTOR_TORQUE, WHEEL_SPEED, Sensor, SensorParams, measure


@given(value=st.floats(-300.0, 300.0), resolution=st.sampled_from([1e-3, 4.79e-3, 0.1, 10.0]))
@settings(max_examples=200, deadline=None)
def test_quantisation_without_noise_rounds_to_the_nearest_step(value, resolution):
    params = SensorParams(period=0.005, resolution=resolution)
    y = measure(value, params, np.random.default_rng(0))
    steps = y / resolution
    assert abs(steps - round(steps)) < 1e-6
    assert abs(y - value) <= resolution / 2 * (1 + 1e-9)


def test_additive_and_scale_noise_statistics():
    n = 20_000
    rng = np.random.default_rng(1234)
    add = SensorParams(period=0.005, noise_std=0.05)
    y = np.array([measure(3.0, add, rng) for _ in range(n)])
    assert abs(y.mean() - 3.0) < 4 * 0.05 / math.sqrt(n)
    assert abs(y.std() / 0.05 - 1.0) < 0.03          # std of a std estimate ~ 1/sqrt(2n) = 0.5 %
    scale = SensorParams(period=0.02, scale_noise_std=0.01)
    y = np.array([measure(20.0, scale, rng) for _ in range(n)])
    assert abs(y.std() / (0.01 * 20.0) - 1.0) < 0.03
    assert abs(y.mean() - 20.0) < 4 * 0.2 / math.sqrt(n)


def test_quantisation_noise_is_uniform_for_a_sweep():
    """Without noise, the rounding error over many values has the uniform-distribution std res/sqrt(12)."""
    res = WHEEL_SPEED.resolution
    params = SensorParams(period=0.005, resolution=res)
    values = np.random.default_rng(7).uniform(0.0, 60.0, 5000)
    err = np.array([measure(v, params, np.random.default_rng(0)) for v in values]) - values
    assert abs(err.std() / (res / math.sqrt(12)) - 1.0) < 0.05


def test_default_channels_are_as_documented():
    assert WHEEL_SPEED.resolution == pytest.approx(2 * math.pi / (4 * 256 * 256 * 0.005))
    assert WHEEL_SPEED.period == 0.005 and WHEEL_SPEED.delay_samples == 1
    assert MOTOR_TORQUE.period == 0.005 and GROUND_SPEED.period == 0.020
    assert GROUND_SPEED.scale_noise_std == 0.01
    # creepage resolvable to 1e-4 at 30 m/s through the wheel speed channel (R = 0.5 m)
    assert WHEEL_SPEED.resolution * 0.5 / 30.0 < 1e-4


def test_radar_never_reads_negative():
    rng = np.random.default_rng(3)
    assert min(measure(0.0, GROUND_SPEED, rng) for _ in range(1000)) == 0.0


@pytest.mark.parametrize("delay", [0, 1, 3])
def test_latency_is_exact_in_samples(delay):
    params = SensorParams(period=0.005, latency=delay * 0.005, noise_std=0.01)
    truth = np.arange(20, dtype=float) * 10.0
    sensor = Sensor(params, np.random.default_rng(5))
    out = [sensor.sample(v) for v in truth]
    undelayed = Sensor(SensorParams(period=0.005, noise_std=0.01), np.random.default_rng(5))
    fresh = [undelayed.sample(v) for v in truth]
    assert out[delay:] == fresh[:len(fresh) - delay]
    assert out[:delay] == [fresh[0]] * delay


def test_poll_samples_at_the_sample_rate_on_a_simulated_clock():
    sensor = Sensor(WHEEL_SPEED, np.random.default_rng(0))
    times = np.arange(100) * 1e-3                       # plant steps of 1 ms
    got = [k for k, t in enumerate(times) if sensor.poll(float(t), 10.0) is not None]
    assert got == list(range(0, 100, 5))


def test_same_seed_same_samples_and_other_seed_differs():
    def run(seed):
        s = Sensor(GROUND_SPEED, np.random.default_rng(seed))
        return [s.sample(12.0 + 0.01 * k) for k in range(50)]
    assert run(42) == run(42)
    assert run(42) != run(43)


def test_bad_parameters_are_refused_with_names():
    with pytest.raises(ParameterError, match="period"):
        SensorParams(period=0.0)
    with pytest.raises(ParameterError, match="noise_std"):
        SensorParams(period=0.01, noise_std=-1.0)
    with pytest.raises(ParameterError, match="rng"):
        Sensor(WHEEL_SPEED, 42)  # type: ignore[arg-type]
