"""Friction models μ(Θ): shapes, bounds, monotonicity, validation."""
import numpy as np
import pytest
from hypothesis import given, strategies as st

from plant.errors import ParameterError
from plant.friction import ConstantFriction, ExponentialFriction, PiecewiseLinearFriction, TableFriction

MODELS = [ConstantFriction(0.3), PiecewiseLinearFriction(0.3, -0.18, 10.0, 30.0),
          ExponentialFriction(0.3, 0.1, 200.0), TableFriction((0.0, 100.0, 300.0), (0.35, 0.3, 0.15))]


@pytest.mark.parametrize("model", MODELS, ids=lambda m: type(m).__name__)
@given(st.lists(st.floats(0.0, 2000.0), min_size=2, max_size=20))
def test_non_increasing_and_bounded(model, thetas):
    t = np.sort(np.array(thetas))
    mu = model(t)
    assert mu.shape == t.shape
    assert np.all(np.diff(mu) <= 1e-15)
    assert np.all((mu <= model.mu_max + 1e-15) & (mu >= model.mu_min - 1e-15))


def test_piecewise_values():
    m = PiecewiseLinearFriction(0.3, -0.18, 10.0, 30.0)
    np.testing.assert_allclose(m(np.array([0.0, 10.0, 25.0, 40.0, 100.0])), [0.3, 0.3, 0.21, 0.12, 0.12])


def test_bad_parameters():
    with pytest.raises(ParameterError, match="dmu"):
        PiecewiseLinearFriction(0.3, -0.4)
    with pytest.raises(ParameterError, match="non-increasing"):
        TableFriction((0.0, 1.0), (0.2, 0.3))
