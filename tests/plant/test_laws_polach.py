"""Polach (2005): initial slope, falling friction, kA/kS, spin limit, validation."""
import numpy as np
import pytest

from plant.contact import EllipticContact
from plant.errors import ParameterError
from plant.kalker import kalker_coefficients
from plant.laws import get_law
from plant.laws.polach import polach_forces, polach_friction

C = EllipticContact.from_curvatures(100e3, 1.015, 0.4215)
KALKER = kalker_coefficients(C.aspect, 0.28)


def test_friction_law():
    w = np.array([0.0, 1.0, 1e3])
    np.testing.assert_allclose(polach_friction(w, mu0=0.5, a_ratio=0.4, b_decay=0.6),
                               [0.5, 0.5 * (0.6 * np.exp(-0.6) + 0.4), 0.2], rtol=1e-12)


@pytest.mark.parametrize("k_a, k_s", [(1.0, 1.0), (1.0, 0.4), (0.3, 0.1)])
def test_initial_slope_is_mean_of_ka_ks_times_kalker(k_a, k_s):
    xi = 1e-8
    f = polach_forces(C, xi, speed=10.0, k_a=k_a, k_s=k_s)
    kalker = 82e9 * float(C.a * C.b) * float(KALKER.c11)
    assert float(f.fx) / xi == pytest.approx(0.5 * (k_a + k_s) * kalker, rel=1e-5)


def test_falls_at_high_creepage_and_speed():
    xi = np.array([0.005, 0.02, 0.1])
    slow = polach_forces(C, xi, speed=5.0)
    fast = polach_forces(C, xi, speed=40.0)
    assert np.all(fast.fx < slow.fx)
    assert fast.fx[2] < fast.fx[1]                      # past the adhesion peak
    np.testing.assert_allclose(fast.mu, polach_friction(40.0 * xi, mu0=0.55, a_ratio=0.4, b_decay=0.6))


def test_small_pure_spin_tends_to_kalker():
    phi = 1e-4
    f = polach_forces(C, 0.0, 0.0, phi, speed=10.0)
    assert float(f.fx) == 0.0
    assert float(f.fy) == pytest.approx(82e9 * float(C.a * C.b) ** 1.5 * float(KALKER.c23) * phi, rel=2e-3)


def test_resultant_limited_with_spin():
    f = polach_forces(C, 0.01, 0.01, 2.0, speed=10.0)
    assert float(np.hypot(f.fx, f.fy)) <= float(f.mu * f.normal_load) * (1 + 1e-12)


def test_ks_above_ka_refused():
    with pytest.raises(ParameterError, match="kS"):
        get_law("polach")(C, 0.01, speed=10.0, params={"kA": 0.3, "kS": 0.5})
