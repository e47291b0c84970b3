"""Coefficient of friction as a function of the contact temperature rise Θ [K above ambient].

Each model is a frozen dataclass, callable on arrays (``mu(theta)``), non-increasing in Θ (friction follows
the strength of steel, docs/physics.md §7), with ``mu_max`` (its value at Θ = 0) and ``mu_min`` (its infimum),
which the thermal couplings use to bracket their fixed point.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from .errors import ParameterError, as_float_array, check_positive, check_range


@runtime_checkable
class FrictionModel(Protocol):
    """μ(Θ): vectorised, non-increasing, bounded by ``mu_min`` ≤ μ ≤ ``mu_max``."""

    def __call__(self, theta: np.ndarray) -> np.ndarray: ...

    @property
    def mu_max(self) -> float: ...

    @property
    def mu_min(self) -> float: ...


@dataclass(frozen=True)
class ConstantFriction:
    """μ independent of temperature."""

    mu: float = 0.3

    def __post_init__(self) -> None:
        check_range("mu", self.mu, 0.0, 2.0, low_inclusive=False)

    def __call__(self, theta) -> np.ndarray:
        return np.full(np.shape(theta), float(self.mu))

    @property
    def mu_max(self) -> float:
        return float(self.mu)

    @property
    def mu_min(self) -> float:
        return float(self.mu)


@dataclass(frozen=True)
class PiecewiseLinearFriction:
    """CONTACT's form: μ_ref up to Θ_ref, then linear by Δμ over ΔΘ, constant beyond Θ_ref + ΔΘ.

    Attributes
    ----------
    mu_ref : friction at and below Θ_ref [-]
    dmu : change of μ over the ramp, ≤ 0 [-] (e.g. −0.18)
    theta_ref : temperature rise where the ramp starts [K]
    dtheta : length of the ramp [K], > 0
    """

    mu_ref: float = 0.30
    dmu: float = -0.18
    theta_ref: float = 0.0
    dtheta: float = 400.0

    def __post_init__(self) -> None:
        check_range("mu_ref", self.mu_ref, 0.0, 2.0, low_inclusive=False)
        check_range("dmu", self.dmu, -float(self.mu_ref), 0.0, low_inclusive=False)
        check_range("theta_ref", self.theta_ref, 0.0, unit="K")
        check_positive("dtheta", self.dtheta, "K")

    def __call__(self, theta) -> np.ndarray:
        ramp = np.clip((np.asarray(theta, dtype=float) - self.theta_ref) / self.dtheta, 0.0, 1.0)
        return self.mu_ref + self.dmu * ramp

    @property
    def mu_max(self) -> float:
        return float(self.mu_ref)

    @property
    def mu_min(self) -> float:
        return float(self.mu_ref + self.dmu)


@dataclass(frozen=True)
class ExponentialFriction:
    """A smooth monotone curve: μ = μ_∞ + (μ_0 − μ_∞) exp(−Θ/Θ_c).

    Attributes
    ----------
    mu_0 : friction at Θ = 0 [-]
    mu_inf : limit at high temperature [-], < mu_0
    theta_c : characteristic temperature [K], > 0
    """

    mu_0: float = 0.30
    mu_inf: float = 0.10
    theta_c: float = 300.0

    def __post_init__(self) -> None:
        check_range("mu_0", self.mu_0, 0.0, 2.0, low_inclusive=False)
        check_range("mu_inf", self.mu_inf, 0.0, float(self.mu_0), low_inclusive=False)
        check_positive("theta_c", self.theta_c, "K")

    def __call__(self, theta) -> np.ndarray:
        theta = np.maximum(np.asarray(theta, dtype=float), 0.0)
        return self.mu_inf + (self.mu_0 - self.mu_inf) * np.exp(-theta / self.theta_c)

    @property
    def mu_max(self) -> float:
        return float(self.mu_0)

    @property
    def mu_min(self) -> float:
        return float(self.mu_inf)


@dataclass(frozen=True)
class TableFriction:
    """A user table of (Θ [K], μ) pairs, linearly interpolated, held constant outside its range."""

    theta: tuple[float, ...]
    mu: tuple[float, ...]

    def __post_init__(self) -> None:
        t = as_float_array("theta table", self.theta)
        m = as_float_array("mu table", self.mu)
        if t.ndim != 1 or t.shape != m.shape or t.size < 2:
            raise ParameterError(f"friction table: expected two 1-D sequences of equal length ≥ 2, got {t.shape} and {m.shape}")
        if np.any(np.diff(t) <= 0):
            raise ParameterError("friction table: expected strictly increasing temperatures")
        if np.any(np.diff(m) > 0):
            raise ParameterError("friction table: expected μ non-increasing with temperature (thermal softening)")
        check_range("mu table", m, 0.0, 2.0, low_inclusive=False)
        object.__setattr__(self, "theta", tuple(float(x) for x in t))
        object.__setattr__(self, "mu", tuple(float(x) for x in m))

    def __call__(self, theta) -> np.ndarray:
        return np.interp(np.asarray(theta, dtype=float), self.theta, self.mu)

    @property
    def mu_max(self) -> float:
        return self.mu[0]

    @property
    def mu_min(self) -> float:
        return self.mu[-1]


_MODELS = frozenset({ConstantFriction, PiecewiseLinearFriction, ExponentialFriction, TableFriction})


def is_friction_model(friction: object) -> bool:
    """``isinstance(friction, FrictionModel)``, this module's models recognised by their type first (the runtime
    Protocol's check looks the members up on every call, which is slow on the per-table path)."""
    return type(friction) in _MODELS or isinstance(friction, FrictionModel)
