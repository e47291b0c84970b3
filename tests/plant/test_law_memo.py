"""The per-table shortcuts of the creep laws give what the unmemoised code gives: Kalker's coefficients for
one contact (memoised per value pair, read-only), the thermal laws' μ(Θ) model (one frozen model per value
set) and the friction-model test (the models' types first, then the runtime Protocol)."""
from __future__ import annotations

import numpy as np
import pytest

from plant.friction import (ConstantFriction, ExponentialFriction, FrictionModel, PiecewiseLinearFriction,
                            TableFriction, is_friction_model)
from plant.kalker import _coefficients, kalker_coefficients
from plant.laws.she import piecewise_friction


def test_memoised_kalker_coefficients_are_the_computed_ones():
    rng = np.random.default_rng(3)
    for aspect, nu in zip(rng.uniform(0.1, 10.0, 200).tolist(), rng.uniform(0.0, 0.5, 200).tolist()):
        for a in (aspect, np.float64(aspect), np.asarray(aspect)):
            got = kalker_coefficients(a, nu)
            want = _coefficients(aspect, nu)
            assert all(g.tobytes() == w.tobytes() and g.shape == w.shape == () for g, w in zip(got, want))
            assert not got.c11.flags.writeable
    arrays = kalker_coefficients(np.array([0.5, 2.0]), 0.28)       # arrays: computed, writeable as before
    assert arrays.c11.flags.writeable and arrays.c11.shape == (2,)
    with pytest.raises(ValueError):
        kalker_coefficients(20.0, 0.28)
    with pytest.raises(ValueError):                                  # refused again, not cached
        kalker_coefficients(20.0, 0.28)


def test_piecewise_friction_is_one_model_per_value_set():
    params = {"mu_ref": 0.35, "dmu": -0.21, "theta_ref": 0.0, "dtheta": 400.0}
    model = piecewise_friction(params)
    assert model == PiecewiseLinearFriction(0.35, -0.21, 0.0, 400.0)
    assert piecewise_friction(dict(params)) is model
    theta = np.linspace(-10.0, 900.0, 101)
    assert np.array_equal(model(theta), PiecewiseLinearFriction(0.35, -0.21, 0.0, 400.0)(theta))
    assert type(piecewise_friction({**params, "theta_ref": 0}).theta_ref) is int     # typed: 0 is not 0.0
    with pytest.raises(ValueError):
        piecewise_friction({**params, "dmu": -0.5})


class _Duck:
    """A friction model by its members only (the Protocol's structural test)."""

    mu_max = mu_min = 0.3

    def __call__(self, theta):
        return np.full(np.shape(theta), 0.3)


@pytest.mark.parametrize("value", [ConstantFriction(), PiecewiseLinearFriction(), ExponentialFriction(),
                                   TableFriction((0.0, 100.0), (0.3, 0.2)), _Duck(), 0.3, 1, np.float64(0.2),
                                   np.array(0.3), None, "mu"])
def test_friction_model_test_is_the_protocol_isinstance(value):
    assert is_friction_model(value) == isinstance(value, FrictionModel)
