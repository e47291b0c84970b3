"""Sensor models: noise, quantisation, range, sample rate and latency, seeded through an injected Generator.

A reading is made in this order (:func:`measure`, pure)::

    y = clip(round_to(x (1 + σ_rel n1) + σ_abs n2 + bias, resolution), low, high)     n1, n2 ~ N(0, 1)

and :class:`Sensor` (the thin stateful shell) samples every ``period`` seconds of simulated time and hands
the reading out ``latency`` later: a delay line of exactly ``round(latency / period)`` samples.

Defaults (:data:`WHEEL_SPEED`, :data:`MOTOR_TORQUE`, :data:`GROUND_SPEED`):

* wheel speed: incremental encoder, 256 lines, quadrature (x4) and 256-fold sin/cos interpolation, speed from
  the counts over one 5 ms period: resolution 2π/(262 144 · 5 ms) = 4.79e-3 rad/s (creepage 8e-5 at
  30 m/s, R = 0.5 m); white noise 2e-3 rad/s; 5 ms period, one period (5 ms) latency.
* motor torque feedback (axle-referred, from the drive's current model): 10 N m steps, noise 40 N m
  (0.1 % of 40 kN m); 5 ms period, 5 ms latency.
* ground speed: Doppler radar, 1 % scale noise (1σ) plus 0.01 m/s, 1 mm/s steps, never negative
  (a Doppler radar without direction sensing); 20 ms period, 20 ms latency.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from .errors import ParameterError, check_positive, check_range


@dataclass(frozen=True)
class SensorParams:
    """One sensor channel.

    Attributes
    ----------
    period : sample period [s], > 0
    latency : delay from sampling to availability [s], >= 0; rounded to whole periods (:attr:`delay_samples`)
    resolution : quantisation step [unit], 0 for none
    noise_std : additive white Gaussian noise, 1σ [unit]
    scale_noise_std : multiplicative noise, 1σ [-] (0.01 = 1 %)
    bias : constant offset [unit]
    low, high : range of the output [unit] (readings are clipped), None for unbounded
    """

    period: float
    latency: float = 0.0
    resolution: float = 0.0
    noise_std: float = 0.0
    scale_noise_std: float = 0.0
    bias: float = 0.0
    low: float | None = None
    high: float | None = None

    def __post_init__(self) -> None:
        check_positive("period", self.period, "s")
        check_range("latency", self.latency, 0.0, unit="s")
        check_range("resolution", self.resolution, 0.0)
        check_range("noise_std", self.noise_std, 0.0)
        check_range("scale_noise_std", self.scale_noise_std, 0.0, 1.0)
        check_range("bias", self.bias)
        if self.low is not None and self.high is not None and not self.low < self.high:
            raise ParameterError(f"low, high: expected low < high, got {self.low!r}, {self.high!r}")

    @property
    def delay_samples(self) -> int:
        """Latency in whole sample periods."""
        return int(round(self.latency / self.period))

    @classmethod
    def encoder(cls, *, lines: int = 256, interpolation: int = 256, period: float = 0.005,
                latency: float = 0.005, noise_std: float = 2e-3) -> "SensorParams":
        """Wheel angular speed [rad/s] from an incremental encoder counted over one period.

        Resolution 2π/(4 · lines · interpolation · period): quadrature edges (x4) and sin/cos interpolation.
        """
        check_range("lines", lines, 1)
        check_range("interpolation", interpolation, 1)
        check_positive("period", period, "s")
        resolution = 2.0 * math.pi / (4 * lines * interpolation * period)
        return cls(period=period, latency=latency, resolution=resolution, noise_std=noise_std)


WHEEL_SPEED = SensorParams.encoder()
MOTOR_TORQUE = SensorParams(period=0.005, latency=0.005, resolution=10.0, noise_std=40.0)
GROUND_SPEED = SensorParams(period=0.020, latency=0.020, resolution=1e-3, noise_std=0.01, scale_noise_std=0.01,
                            low=0.0)


#: samples whose noise a Sensor draws from its Generator at once
NOISE_BLOCK = 256


def measure(value: float, params: SensorParams, rng: np.random.Generator) -> float:
    """One reading of the true ``value``: noise, bias, quantisation, range (module docstring). Pure but for
    the two normal draws taken from ``rng`` (always two, so streams stay aligned whatever the settings)."""
    n1, n2 = rng.standard_normal(2)
    return reading(value, params, float(n1), float(n2))


def reading(value: float, params: SensorParams, n1: float, n2: float) -> float:
    """The reading of the true ``value`` for the standard normal draws ``n1`` (scale) and ``n2`` (additive):
    the deterministic part of :func:`measure` (scalar math, no numpy)."""
    y = value * (1.0 + params.scale_noise_std * n1) + params.noise_std * n2 + params.bias
    if params.resolution > 0.0:
        y = round(y / params.resolution) * params.resolution
    if params.low is not None and y < params.low:
        y = params.low
    if params.high is not None and y > params.high:
        y = params.high
    return float(y)


class Sensor:
    """A sampled sensor with a delay line, on a simulated clock.

    Parameters
    ----------
    params : the channel's SensorParams
    rng : the Generator all noise is drawn from (inject one per sensor, seeded, for reproducible runs)
    start : time of the first sample [s]

    The normal draws are taken from ``rng`` in blocks of :data:`NOISE_BLOCK` samples (two per sample), in
    the order :func:`measure` takes them one sample at a time: numpy's ``standard_normal(2 k)`` is the
    concatenation of ``k`` calls of ``standard_normal(2)``, so the readings are those of :func:`measure` on
    the same Generator -- only the Generator runs ahead of the samples taken (do not share it with anything
    else that draws, or the streams interleave differently).
    """

    def __init__(self, params: SensorParams, rng: np.random.Generator, *, start: float = 0.0) -> None:
        if not isinstance(rng, np.random.Generator):
            raise ParameterError(f"rng: expected a numpy.random.Generator, got {type(rng).__name__}")
        self.params = params
        self._rng = rng
        self._line: deque[float] = deque()
        self._index = 0
        self._start = float(start)
        self._noise: list[float] = []  # normal draws not used yet, next one last
        self.last: float | None = None

    @property
    def next_time(self) -> float:
        """Simulated time of the next sample [s] (computed from the sample count: no drift)."""
        return self._start + self._index * self.params.period

    def sample(self, value: float) -> float:
        """Take one sample of the true ``value`` and return the reading available now (``delay_samples``
        samples old; until the line has filled, the first reading)."""
        noise = self._noise
        if not noise:
            noise.extend(reversed(self._rng.standard_normal(2 * NOISE_BLOCK).tolist()))
        y = reading(value, self.params, noise.pop(), noise.pop())
        if not self._line:
            self._line.extend([y] * self.params.delay_samples)
        self._line.append(y)
        self._index += 1
        self.last = self._line.popleft()
        return self.last

    def poll(self, time: float, value: float) -> float | None:
        """Sample if one is due at simulated ``time`` [s] and return the reading, else None.

        Call it at least once per period (e.g. at every plant step); a late call samples once, not twice.
        """
        if time + 1e-12 < self.next_time:
            return None
        reading = self.sample(value)
        missed = int((time + 1e-12 - self._start) / self.params.period) + 1
        self._index = max(self._index, missed)
        return reading
