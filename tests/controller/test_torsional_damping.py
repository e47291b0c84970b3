"""The torsional watch of the slip controller: band-pass, amplitude in shaft torque, back-off, and no change
on a rigid axle."""
from __future__ import annotations

import math

import numpy as np
import pytest

from controller.estimator import filter_matrices
from controller.params import SlipControllerParams, params_from_dict, params_to_dict
from controller.slip_controller import ControllerInputs, initial_controller_state, step
from controller.torsional_damping import (DampingState, TorsionDampingParams, band_pass, centre_speed,
                                          damping_step, torque_per_twist_rate)
from plant.errors import ParameterError

DT = 0.005


def _gain(f: float, p: TorsionDampingParams) -> complex:
    """Frequency response of the band-pass at ``f`` [Hz]."""
    bp = band_pass(p.mode_frequency, p.quality, DT)
    z = np.exp(-2j * np.pi * f * DT)
    return bp.b0 * (1 - z ** 2) / (1 + bp.a1 * z + bp.a2 * z ** 2)


def test_band_pass_passes_the_mode_and_rejects_the_slow_and_the_high() -> None:
    p = TorsionDampingParams()
    assert abs(_gain(p.mode_frequency, p) - 1.0) < 1e-12          # unit gain, zero phase at the mode
    assert abs(_gain(0.0, p)) < 1e-12 and abs(_gain(5.0, p)) < 0.05 and abs(_gain(99.0, p)) < 0.1
    assert abs(_gain(52.7, p)) == pytest.approx(2 ** -0.5, abs=0.01) == abs(_gain(67.4, p))   # -3 dB edges


def _run(amplitude: float, torque: float, p: TorsionDampingParams, steps: int = 200) -> DampingState:
    """The watch fed a twist-rate sinusoid of ``amplitude`` [rad/s] at the mode, on a slow common speed ramp."""
    state = DampingState()
    w0 = 2 * math.pi * p.mode_frequency
    for k in range(steps):
        wheel = 10.0 + 0.5 * k * DT
        state = damping_step(state, wheel, wheel + amplitude * math.sin(w0 * k * DT), torque, p, inertia=1000.0,
                             dt=DT)
    return state


def test_the_ratio_is_the_shaft_torque_rms_over_the_torque() -> None:
    """A twist-rate amplitude A gives a shaft-torque RMS of J_eff w0 A / sqrt(2) (the free mode)."""
    p = TorsionDampingParams()
    amplitude = 0.05
    state = _run(amplitude, 40e3, p)
    expected = torque_per_twist_rate(p, 1000.0) * amplitude / math.sqrt(2) / 40e3
    assert state.ratio == pytest.approx(expected, rel=0.05)
    assert torque_per_twist_rate(p, 1000.0) == pytest.approx(0.8 * 0.2 * 1000.0 * 2 * math.pi * 60.3)


def test_an_oscillation_above_the_level_backs_the_set_point_off_and_a_quiet_drive_recovers() -> None:
    p = TorsionDampingParams()
    loud = _run(0.1, 40e3, p)                     # ratio ~ 0.1 > level 0.05
    assert loud.ratio > p.level and loud.factor == p.factor_min   # 1 s: e^(-4 t) went below the floor
    assert 1.0 > _run(0.1, 40e3, p, steps=40).factor > math.exp(-p.backoff_rate * 40 * DT)
    assert _run(0.01, 40e3, p).factor == 1.0      # ~1 %: below the level, nothing happens
    assert _run(0.1, 40e3, TorsionDampingParams(enabled=False)).factor == 1.0
    quiet = loud
    for _ in range(100):                          # the mode gone: the factor climbs back at recover_rate
        quiet = damping_step(quiet, 10.0, 10.0, 40e3, p, inertia=1000.0, dt=DT)
    assert quiet.ratio < p.release * p.level and loud.factor < quiet.factor < loud.factor + 100 * DT * p.recover_rate
    later = quiet
    for _ in range(100):
        later = damping_step(later, 10.0, 10.0, 40e3, p, inertia=1000.0, dt=DT)
    assert later.factor == pytest.approx(quiet.factor + 100 * DT * p.recover_rate)


def test_missing_speeds_hold_the_filter() -> None:
    p = TorsionDampingParams()
    state = _run(0.05, 40e3, p, steps=50)
    held = damping_step(state, None, 10.0, 40e3, p, inertia=1000.0, dt=DT)
    assert held[:3] == state[:3]


def test_centre_speed_weights_the_rotor_by_its_share() -> None:
    assert centre_speed(10.0, 11.0, TorsionDampingParams(rotor_share=0.8)) == pytest.approx(10.8)


def test_bad_parameters_are_refused_in_one_line() -> None:
    with pytest.raises(ParameterError, match="rotor_share"):
        TorsionDampingParams(rotor_share=1.0)
    with pytest.raises(ParameterError, match="torsion.mode_frequency.*Nyquist rate 100 Hz"):
        SlipControllerParams(torsion=TorsionDampingParams(mode_frequency=120.0))


def test_params_round_trip_and_a_rigid_file_has_no_torsion() -> None:
    with_watch = SlipControllerParams(torsion=TorsionDampingParams(level=0.07))
    assert params_from_dict(SlipControllerParams, params_to_dict(with_watch)) == with_watch
    rigid = params_to_dict(SlipControllerParams())
    assert "torsion" not in rigid and params_from_dict(SlipControllerParams, rigid).torsion is None


def _trace(params: SlipControllerParams, motor: bool, amplitude: float = 0.2) -> list:
    """200 steps of the pure controller on synthetic frames; with ``motor`` the motor-side encoder too, the
    twist rate a sinusoid of ``amplitude`` [rad/s] at the mode."""
    rng = np.random.default_rng(5)
    state, outs = initial_controller_state(params), []
    mats = filter_matrices(params.model, params.estimator)
    for k in range(200):
        v = 5.0 + 0.01 * k
        omega = v * 1.06 / 0.5 + rng.normal(0, 3e-3)
        twist = amplitude * math.sin(2 * math.pi * 60.3 * k * DT)
        inputs = ControllerInputs(wheel_speed=omega, motor_torque=30e3, ground_speed=v if k % 4 == 0 else None,
                                  demand=40e3, motor_speed=omega + twist if motor else None)
        state, out = step(state, inputs, params, mats)
        outs.append(out)
    return outs


def test_the_watch_changes_nothing_without_a_motor_speed_and_acts_with_one() -> None:
    rigid = SlipControllerParams()
    watched = SlipControllerParams(torsion=TorsionDampingParams())
    assert _trace(watched, motor=False) == _trace(rigid, motor=False)        # bit-identical on a rigid axle
    assert _trace(watched, motor=True) != _trace(rigid, motor=False)


def test_a_drive_oscillating_below_the_level_leaves_the_controller_as_it_was() -> None:
    """Twist rate 0.01 rad/s at the mode: ratio 1.4 %, below the level. The filter keeps the wheel encoder (the
    centre-of-inertia speed, off by default, would hide the wheelset's slip in a burst from the loop: on
    stick-slip-v1 it cost 3 kN of force at seed 0 and the oscillation targets at seed 3), so the watch changes
    nothing, bit for bit, until it backs off."""
    watched = SlipControllerParams(torsion=TorsionDampingParams())
    assert _trace(watched, motor=True, amplitude=0.01) == _trace(SlipControllerParams(), motor=False)
    centred = SlipControllerParams(torsion=TorsionDampingParams(centre_speed=True))
    assert _trace(centred, motor=True, amplitude=0.01) != _trace(SlipControllerParams(), motor=False)
