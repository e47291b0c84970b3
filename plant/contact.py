"""Hertz contact: the elliptical contact of wheel and rail, and the line contact of a cylinder on a plane.

Coordinates: x is the rolling direction, y lateral. ``a`` is always the semi-axis along x, ``b`` along y.
Both bodies are of the same material (:class:`plant.materials.Steel`), so E* = G/(1−ν).
Everything broadcasts: loads, curvatures and semi-axes may be arrays.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.special import ellipe, ellipk

from .errors import ConvergenceError, broadcast, check_positive
from .materials import STEEL, Steel

_E2_MIN, _E2_MAX = 1e-14, 1.0 - 1e-14


def _curvature_ratio(e2: np.ndarray) -> np.ndarray:
    """Ratio (larger / smaller) of the relative curvatures that gives an ellipse of eccentricity² ``e2``.

    Johnson, Contact Mechanics, eq. (4.39): B/A = ((a/b)² E(e) − K(e)) / (K(e) − E(e)), a ≥ b.
    """
    k, e = ellipk(e2), ellipe(e2)
    return (e / (1.0 - e2) - k) / (k - e)


def _solve_eccentricity(ratio: np.ndarray, iterations: int = 80) -> np.ndarray:
    """Solve ``_curvature_ratio(e2) == ratio`` for e² by bisection on log(1 − e²), vectorised.

    The ratio rises monotonically from 1 (circle) to ∞ (e → 1); bisection on t = −log(1 − e²) keeps full
    relative precision for very slender ellipses. 80 halvings of [0, 35] give |Δt| < 3e-23.
    """
    lo = np.zeros_like(ratio)
    hi = np.full_like(ratio, -np.log(_E2_MIN))
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        e2 = np.clip(-np.expm1(-mid), _E2_MIN, _E2_MAX)
        above = _curvature_ratio(e2) > ratio
        hi = np.where(above, mid, hi)
        lo = np.where(above, lo, mid)
    e2 = -np.expm1(-0.5 * (lo + hi))
    checked = e2 > 1e-6  # below, K − E cancels and the circle limit e² → 0 is exact enough
    residual = np.abs(_curvature_ratio(np.clip(e2, _E2_MIN, _E2_MAX)) - ratio)
    if np.any(checked & (residual > 1e-7 * ratio)):
        raise ConvergenceError("Hertz eccentricity did not converge; curvature ratio outside 1..1e12?")
    return e2


@dataclass(frozen=True)
class EllipticContact:
    """A Hertzian ellipse: normal load and semi-axes.

    Attributes
    ----------
    normal_load : N [N], > 0
    a : semi-axis in the rolling direction [m], > 0
    b : lateral semi-axis [m], > 0
    material : elastic and thermal constants of both bodies
    """

    normal_load: np.ndarray
    a: np.ndarray
    b: np.ndarray
    material: Steel = field(default=STEEL)

    def __post_init__(self) -> None:
        n = check_positive("normal_load", self.normal_load, "N")
        a = check_positive("semi_axis_a", self.a, "m")
        b = check_positive("semi_axis_b", self.b, "m")
        n, a, b = broadcast(normal_load=n, semi_axis_a=a, semi_axis_b=b)
        object.__setattr__(self, "normal_load", n)
        object.__setattr__(self, "a", a)
        object.__setattr__(self, "b", b)

    @classmethod
    def from_curvatures(cls, normal_load, curvature_x, curvature_y, material: Steel = STEEL) -> "EllipticContact":
        """Solve Hertz's problem for the ellipse.

        Parameters
        ----------
        normal_load : N [N]
        curvature_x, curvature_y : A, B [1/m], half the relative principal curvatures along x and y
            (gap z = A x² + B y²).
        """
        n = check_positive("normal_load", normal_load, "N")
        cx = check_positive("curvature_x", curvature_x, "1/m")
        cy = check_positive("curvature_y", curvature_y, "1/m")
        n, cx, cy = broadcast(normal_load=n, curvature_x=cx, curvature_y=cy)
        small, big = np.minimum(cx, cy), np.maximum(cx, cy)
        e2 = _solve_eccentricity(big / small)
        k, e = ellipk(e2), ellipe(e2)
        # A_small = 3N (K − E) / (2π E* e² major³)  (Johnson 4.37 with p0 = 3N/(2π ab))
        with np.errstate(divide="ignore", invalid="ignore"):
            factor = np.where(e2 > 1e-6, (k - e) / e2, np.pi / 4.0)  # limit e → 0: (K − E)/e² → π/4
        major = np.cbrt(3.0 * n * factor / (2.0 * np.pi * material.contact_modulus * small))
        minor = major * np.sqrt(1.0 - e2)
        # the shorter axis lies along the larger curvature
        a = np.where(cx >= cy, minor, major)
        b = np.where(cx >= cy, major, minor)
        return cls(n, a, b, material)

    @property
    def max_pressure(self) -> np.ndarray:
        """p0 = 3N/(2πab) [Pa]."""
        return 3.0 * self.normal_load / (2.0 * np.pi * self.a * self.b)

    @property
    def area(self) -> np.ndarray:
        """πab [m²]."""
        return np.pi * self.a * self.b

    @property
    def aspect(self) -> np.ndarray:
        """a/b [-]."""
        return self.a / self.b


@dataclass(frozen=True)
class LineContact:
    """A 2D contact: cylinder on a plane (or two cylinders), per unit width.

    Attributes
    ----------
    load_per_width : N' [N/m], > 0
    a : half-width in the rolling direction [m], > 0
    material : elastic and thermal constants of both bodies
    """

    load_per_width: np.ndarray
    a: np.ndarray
    material: Steel = field(default=STEEL)

    def __post_init__(self) -> None:
        n = check_positive("load_per_width", self.load_per_width, "N/m")
        a = check_positive("half_width", self.a, "m")
        n, a = broadcast(load_per_width=n, half_width=a)
        object.__setattr__(self, "load_per_width", n)
        object.__setattr__(self, "a", a)

    @classmethod
    def from_radius(cls, load_per_width, radius, material: Steel = STEEL) -> "LineContact":
        """Half-width from N' = π a² G / (4 R (1−ν)) for a cylinder of radius R [m] on a plane."""
        n = check_positive("load_per_width", load_per_width, "N/m")
        r = check_positive("radius", radius, "m")
        a = np.sqrt(4.0 * r * (1.0 - material.poisson) * n / (np.pi * material.shear_modulus))
        return cls(n, a, material)

    @property
    def radius(self) -> np.ndarray:
        """The equivalent radius R [m] that gives this half-width under this load."""
        return np.pi * self.a**2 * self.material.shear_modulus / (4.0 * (1.0 - self.material.poisson) * self.load_per_width)

    @property
    def max_pressure(self) -> np.ndarray:
        """p0 = 2N'/(πa) [Pa]."""
        return 2.0 * self.load_per_width / (np.pi * self.a)
