"""Kalker's creepage coefficients C11, C22, C23 (Kalker 1990, Table E.3).

Linear in the axis ratio g, and in ν by quadratic interpolation of 1/C through ν = 0, 0.25, 0.5 (as
CONTACT does). Valid for 0.1 ≤ a/b ≤ 10 and 0 ≤ ν ≤ 0.5; outside, :class:`plant.errors.ParameterError`.
"""
from __future__ import annotations

from functools import lru_cache
from typing import NamedTuple

import numpy as np

from .errors import broadcast, check_range

# rows g = 0.1 … 1.0; columns ν = 0, 0.25, 0.5
_G = np.round(np.arange(1, 11) * 0.1, 1)
_A_LT_B = {  # a < b, g = a/b
    "c11": [[2.51, 3.31, 4.85], [2.59, 3.37, 4.81], [2.68, 3.44, 4.80], [2.78, 3.53, 4.82], [2.88, 3.62, 4.83],
            [2.98, 3.72, 4.91], [3.09, 3.81, 4.97], [3.19, 3.91, 5.05], [3.29, 4.01, 5.12], [3.40, 4.12, 5.20]],
    "c22": [[2.51, 2.52, 2.53], [2.59, 2.63, 2.66], [2.68, 2.75, 2.81], [2.78, 2.88, 2.98], [2.88, 3.01, 3.14],
            [2.98, 3.14, 3.31], [3.09, 3.28, 3.48], [3.19, 3.41, 3.65], [3.29, 3.54, 3.82], [3.40, 3.67, 3.98]],
    "c23": [[.334, .473, .731], [.483, .603, .809], [.607, .715, .889], [.720, .823, .977], [.827, .929, 1.07],
            [.930, 1.03, 1.18], [1.03, 1.14, 1.29], [1.13, 1.25, 1.40], [1.23, 1.36, 1.51], [1.33, 1.47, 1.63]],
}
_A_GT_B = {  # a > b, g = b/a
    "c11": [[10.7, 11.7, 12.9], [6.96, 7.78, 8.82], [5.57, 6.34, 7.34], [4.84, 5.57, 6.57], [4.37, 5.10, 6.11],
            [4.06, 4.78, 5.80], [3.82, 4.54, 5.58], [3.65, 4.36, 5.42], [3.51, 4.22, 5.30], [3.40, 4.12, 5.20]],
    "c22": [[10.7, 12.8, 16.0], [6.96, 8.14, 9.79], [5.57, 6.40, 7.51], [4.84, 5.48, 6.31], [4.37, 4.90, 5.56],
            [4.06, 4.50, 5.04], [3.82, 4.21, 4.67], [3.65, 3.99, 4.39], [3.51, 3.81, 4.16], [3.40, 3.67, 3.98]],
    "c23": [[12.2, 14.6, 18.0], [5.72, 6.63, 7.89], [3.79, 4.32, 5.01], [2.88, 3.24, 3.70], [2.35, 2.62, 2.96],
            [2.01, 2.23, 2.50], [1.76, 1.95, 2.18], [1.58, 1.75, 1.94], [1.44, 1.59, 1.77], [1.33, 1.47, 1.63]],
}
_NU = np.array([0.0, 0.25, 0.5])


class KalkerCoefficients(NamedTuple):
    """C11 (longitudinal), C22 (lateral), C23 (lateral force from spin), dimensionless."""

    c11: np.ndarray
    c22: np.ndarray
    c23: np.ndarray


def _nu_weights(nu: np.ndarray) -> np.ndarray:
    """Lagrange weights for quadratic interpolation through ν = 0, 0.25, 0.5; shape nu.shape + (3,)."""
    x0, x1, x2 = _NU
    w0 = (nu - x1) * (nu - x2) / ((x0 - x1) * (x0 - x2))
    w1 = (nu - x0) * (nu - x2) / ((x1 - x0) * (x1 - x2))
    w2 = (nu - x0) * (nu - x1) / ((x2 - x0) * (x2 - x1))
    return np.stack([w0, w1, w2], axis=-1)


def _interpolate(table: list, g: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """C linear in g within each ν column, then 1/C quadratic in ν."""
    c = np.asarray(table)                                                    # (10, 3)
    idx = np.clip(np.searchsorted(_G, g, side="right") - 1, 0, len(_G) - 2)
    t = ((g - _G[idx]) / (_G[idx + 1] - _G[idx]))[..., None]
    c_g = c[idx] * (1.0 - t) + c[idx + 1] * t                               # g.shape + (3,)
    return 1.0 / np.sum(weights / c_g, axis=-1)


def kalker_coefficients(aspect, poisson) -> KalkerCoefficients:
    """C11, C22, C23 for the axis ratio ``aspect`` = a/b (0.1…10) and Poisson's ratio (0…0.5).

    One number each (a float or a 0-d array): memoised per pair of values (every creep-curve table of a drive
    asks for its one contact's), the arrays read-only; arrays: computed.

    >>> round(float(kalker_coefficients(0.5, 0.28).c11), 3)
    3.733
    """
    if np.ndim(aspect) == 0 and np.ndim(poisson) == 0:
        return _scalar_coefficients(float(aspect), float(poisson))
    return _coefficients(aspect, poisson)


@lru_cache(maxsize=64)
def _scalar_coefficients(aspect: float, poisson: float) -> KalkerCoefficients:
    coefficients = _coefficients(aspect, poisson)
    for c in coefficients:
        c.flags.writeable = False
    return coefficients


def _coefficients(aspect, poisson) -> KalkerCoefficients:
    aspect = check_range("aspect_ratio a/b", aspect, 0.1 - 1e-12, 10.0 + 1e-12)
    nu = check_range("poisson", poisson, 0.0, 0.5)
    aspect, nu = broadcast(aspect_ratio=aspect, poisson=nu)
    weights = _nu_weights(nu)
    lt = aspect <= 1.0
    g = np.clip(np.where(lt, aspect, 1.0 / aspect), 0.1, 1.0)
    out = []
    for key in ("c11", "c22", "c23"):
        out.append(np.where(lt, _interpolate(_A_LT_B[key], g, weights), _interpolate(_A_GT_B[key], g, weights)))
    return KalkerCoefficients(*out)
