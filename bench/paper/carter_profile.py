"""Carter's closed-form distributions along the line contact: tangential traction and local creep.

With κ = |ξ|/ξ_sat, ξ_sat = μ a/R = 2(1−ν) μ p0/G, the adhesion zone of length 2a' (a'/a = 1 − κ) sits at
the leading edge x = −a (material enters there), centred on x_c = −a + a'. The traction is the full-sliding
ellipse minus the adhesion-zone ellipse (Johnson 1985, §8.2)::

    q(x) = μ p0 √(1 − x²/a²) − μ p0 (a'/a) √(1 − (x − x_c)²/a'²)   (second term only where |x − x_c| < a')

and the local creep w = slip velocity / v0 = ξ + du/dx, from the Hilbert transforms of the two ellipses, is
0 in the adhesion zone and, behind it (x > x_c + a'),

    w(x) = ξ + (ξ_sat/a) (x_c + √((x − x_c)² − a'²)),

which rises from 0 at the end of the adhesion zone to 2 ξ_sat √κ at the trailing edge (full sliding:
w = ξ + ξ_sat x/a). Signs follow the creepage, as in :class:`plant.line_local.LineLocalSolution`.
"""
from __future__ import annotations

import numpy as np

from plant.contact import LineContact
from plant.errors import as_float_array, check_range


def carter_profile(contact: LineContact, creepage: float, mu: float, x: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Traction q(x) [Pa] and local creep w(x) [-] of Carter's solution at positions ``x`` [m].

    Parameters
    ----------
    contact : a single line contact (scalar N' and a)
    creepage : ξ [-], sign of the result
    mu : constant coefficient of friction [-], > 0
    x : (n,) positions in −a ≤ x ≤ a [m], leading edge at −a

    Returns
    -------
    traction, creep : (n,) arrays
    """
    xi = float(check_range("creepage", creepage, -1.0, 1.0))
    mu = float(check_range("mu", mu, 0.0, 2.0, low_inclusive=False))
    a, p0 = float(contact.a), float(contact.max_pressure)
    m = contact.material
    x = as_float_array("x", x)
    check_range("x", x, -a * (1.0 + 1e-12), a * (1.0 + 1e-12), unit="m")
    xi_sat = 2.0 * (1.0 - m.poisson) * mu * p0 / m.shear_modulus
    kappa = min(abs(xi) / xi_sat, 1.0)
    stick = a * (1.0 - kappa)                                    # a'
    centre = -a + stick                                          # x_c
    full = np.sqrt(np.clip(1.0 - (x / a) ** 2, 0.0, None))
    d = x - centre
    inside = np.abs(d) < stick
    correction = np.zeros_like(x)
    if stick > 0.0:
        correction[inside] = (stick / a) * np.sqrt(1.0 - (d[inside] / stick) ** 2)
    traction = mu * p0 * (full - correction)
    behind = d >= stick
    creep = np.zeros_like(x)
    creep[behind] = abs(xi) + (xi_sat / a) * (centre + np.sqrt(d[behind] ** 2 - stick**2))
    sign = 1.0 if xi >= 0.0 else -1.0
    return sign * traction, sign * np.maximum(creep, 0.0)
