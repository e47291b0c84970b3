"""PI design: margins at the design points, the default gains, the result object."""
from __future__ import annotations

import json

import numpy as np
import pytest

from controller.design import DEFAULT_POINTS, design_pi, evaluate, loop_tf
from controller.params import PIGains, WheelsetModel
from plant.errors import ParameterError

MODEL = WheelsetModel()


@pytest.fixture(scope="module")
def result():
    return design_pi(MODEL, kp_grid=(10.0, 15.0, 22.0, 33.0), ki_ratios=(0.25, 0.5), wb_ratios=(2.0, 4.0))


def test_margins_at_every_design_point(result) -> None:
    print(result)
    assert result.meets_targets
    for point in result.points:
        assert point.stable and point.gain_margin >= 6.0 and point.phase_margin >= 45.0


def test_default_gains_meet_the_targets() -> None:
    for v, s in DEFAULT_POINTS:
        p = evaluate(MODEL, PIGains(), v, s, dt=0.005)
        assert p.stable and p.gain_margin >= 6.0 and p.phase_margin >= 45.0, p


def test_margins_agree_with_closed_loop_poles() -> None:
    """Scaling the loop by just under its gain margin keeps it stable; just over destabilises it."""
    g = PIGains()
    p = evaluate(MODEL, g, 10.0, 0.0, dt=0.005)
    loop = loop_tf(MODEL, g, 10.0, 0.0, dt=0.005)
    k = 10 ** (p.gain_margin / 20)
    for factor, stable in ((0.95, True), (1.05, False)):
        closed = (loop * (k * factor)).feedback(1)
        assert bool(np.all(np.abs(closed.poles()) < 1.0)) is stable


def test_result_serialises(result) -> None:
    data = json.loads(result.to_json())
    assert data["gains"]["kp"] == result.gains.kp
    assert len(data["points"]) == len(DEFAULT_POINTS)
    assert "targets" in str(result)


def test_impossible_targets_raise() -> None:
    with pytest.raises(ParameterError, match="no PI"):
        design_pi(MODEL, points=((3.0, -5.0),), kp_grid=(10.0, 50.0))
