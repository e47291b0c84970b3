"""The controller's fast paths give filterpy's and numpy's numbers bit for bit (recordings stay byte-identical)."""
from __future__ import annotations

import dataclasses
import pickle

import numpy as np
import pytest
from filterpy.kalman import predict as kf_predict
from filterpy.kalman import update as kf_update
from hypothesis import given, settings
from hypothesis import strategies as st

import controller.estimator as estimator_module
import controller.slip_controller as slip_module
from controller.estimator import (SPEED, DitherSlopeState, EstimatorInputs, clip_scalar, creepage, dither_slope,
                                  dither_slope_init, dither_slope_step, filter_matrices, initial_state, omega_row,
                                  plain_predict, predict, small_inv, scalar_update, speed_row)
from controller.estimator import step as estimator_step
from controller.frozen import build
from controller.params import EstimatorParams, SlipControllerParams, WheelsetModel, sign
from controller.slip_controller import (ControllerInputs, ControllerOutputs, ControllerState, SlipController,
                                        _outputs)

finite = st.floats(-1e6, 1e6, allow_nan=False)
edge = st.sampled_from([0.0, -0.0, 1.0, -1.0, np.inf, -np.inf, np.nan, 5e-324])


def _bits(a) -> bytes:
    return np.asarray(a, dtype=float).tobytes()


@settings(max_examples=200, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.sampled_from([4, 5]), row=st.sampled_from(["omega", "speed"]),
       scale=st.floats(-8.0, 3.0), z=finite, log_r=st.floats(-8.0, 1.0))
def test_scalar_update_is_filterpys_update_bit_for_bit(seed, n, row, scale, z, log_r) -> None:
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(n, n))
    p = a @ a.T * 10.0 ** scale
    x = rng.normal(size=n) * 30.0
    est = EstimatorParams(accel_bias_noise=1e-6 if n == 5 else 0.0)
    h = omega_row(est) if row == "omega" else speed_row(SlipControllerParams().model, est)
    r = 10.0 ** log_r
    x_ref, p_ref = kf_update(x, p, np.array([z]), r, h)
    x_new, p_new = scalar_update(x, p, z, r, h)
    assert x_new.shape == x_ref.shape and p_new.shape == p_ref.shape
    assert _bits(x_new) == _bits(x_ref) and _bits(p_new) == _bits(p_ref)


@settings(max_examples=100, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.sampled_from([4, 5]), scale=st.floats(-8.0, 3.0), u=finite)
def test_plain_predict_is_filterpys_predict_bit_for_bit(seed, n, scale, u) -> None:
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(n, n))
    p = a @ a.T * 10.0 ** scale
    f, q, b = np.eye(n) + 1e-3 * rng.normal(size=(n, n)), np.diag(rng.random(n)) * 1e-4, rng.normal(size=n)
    x = rng.normal(size=n) * 30.0
    x_ref, p_ref = kf_predict(x, p, F=f, Q=q, u=u, B=b)
    x_new, p_new = plain_predict(x, p, f, q, u, b)
    assert _bits(x_new) == _bits(x_ref) and _bits(p_new) == _bits(p_ref)


@given(s=st.one_of(finite, edge))
def test_small_inv_of_a_1x1_is_lapacks(s) -> None:
    m = np.array([[s]])
    with np.errstate(all="ignore"):
        try:
            ref = np.linalg.inv(m)
        except np.linalg.LinAlgError:                    # singular: LAPACK refuses, the division gives inf
            assert s == 0.0 and np.isinf(small_inv(m)[0, 0])
            return
        assert _bits(small_inv(m)) == _bits(ref)


def test_small_inv_of_larger_matrices_is_numpys() -> None:
    m = np.array([[4.0, 1.0], [2.0, 3.0]])
    assert _bits(small_inv(m)) == _bits(np.linalg.inv(m))


@given(x=st.one_of(finite, edge), low=st.one_of(finite, edge.filter(lambda v: v == v)),
       high=st.one_of(finite, edge.filter(lambda v: v == v)))
def test_clip_scalar_is_numpys_clip_bit_for_bit(x, low, high) -> None:
    assert _bits(clip_scalar(x, low, high)) == _bits(float(np.clip(x, low, high)))


def test_the_filterpy_shell_with_the_small_inverse_agrees_with_the_pure_step() -> None:
    """The shell sets ``kf.inv = small_inv``; it still tracks the pure step (as with filterpy's default)."""
    from controller.estimator import AdhesionEstimator

    params = SlipControllerParams()
    model, est = params.model, params.estimator
    shell = AdhesionEstimator(model, est, omega=20.0, speed=9.9)
    assert shell._kf.inv is small_inv
    x, p = initial_state(model, est, omega=20.0, speed=9.9)
    mats = filter_matrices(model, est)
    rng = np.random.default_rng(3)
    for k in range(400):
        inputs = EstimatorInputs(torque=30e3 + rng.normal(0, 500.0), omega=20.0 + 0.02 * k + rng.normal(0, 0.01),
                                 speed=None if k % 7 else 9.9 + 0.01 * k)
        shell.step(inputs)
        x, p = estimator_step(x, p, inputs, mats, model, est)
    np.testing.assert_allclose(shell.x, x, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(shell.P, p, rtol=1e-9, atol=1e-15)


@pytest.mark.parametrize("setpoint", [None, 0.012])
def test_step_outputs_are_those_of_its_state(setpoint) -> None:
    """The step hands its own creepage and slope numbers to the outputs: they equal those recomputed from the
    new state (through every mode, with dropouts, a timeout and a macro-slip)."""
    ctrl = SlipController()
    modes = set()
    for inputs in _inputs_through_every_mode(np.random.default_rng(11), setpoint=setpoint):
        out = ctrl.step(inputs)
        modes.add(out.mode)
        assert out == _outputs(ctrl.state, ctrl.params)
    assert len(modes) >= 4


def _inputs_through_every_mode(rng, *, setpoint=None, steps=3000):
    """Frames of a wheel whose creepage ramps and spins (a macro-slip), with dropouts and a sensor timeout."""
    for k in range(steps):
        v = 2.0 + 0.01 * k
        xi = 0.08 if 1200 <= k < 1300 else 0.005 + 0.02 * (k % 600) / 600
        gap = 400 <= k < 440
        yield ControllerInputs(wheel_speed=None if gap or rng.random() < 0.03 else v * (1 + xi) / 0.5,
                               motor_torque=None if rng.random() < 0.03 else 30e3 + rng.normal(0, 300.0),
                               ground_speed=None if rng.random() < 0.05 else v + rng.normal(0, 0.02),
                               demand=40e3, setpoint=setpoint)


def _values(cls, rng):
    """A value for every field of ``cls`` (floats, ints, arrays and None, by the field's default)."""
    out = {}
    for f in dataclasses.fields(cls):
        default = f.default
        out[f.name] = (rng.normal(size=3) if default is dataclasses.MISSING and f.name == "history"
                       else float(rng.normal()) if isinstance(default, float) or default is dataclasses.MISSING
                       else int(rng.integers(5)) if isinstance(default, int) else None)
    return out


@pytest.mark.parametrize("cls", [ControllerState, ControllerOutputs, DitherSlopeState, EstimatorInputs])
def test_build_gives_the_constructors_instance(cls) -> None:
    rng = np.random.default_rng(5)
    for _ in range(20):
        values = _values(cls, rng)
        ref, fast = cls(**values), build(cls, dict(values))
        assert type(fast) is cls and list(vars(fast)) == list(vars(ref)) == [f.name for f in dataclasses.fields(cls)]
        assert all(getattr(fast, k) is getattr(ref, k) for k in values)
        assert pickle.dumps(fast) == pickle.dumps(ref)
        with pytest.raises(dataclasses.FrozenInstanceError):
            fast.__setattr__(dataclasses.fields(cls)[0].name, 1.0)


@given(x=st.one_of(finite, edge, st.floats(allow_nan=True, allow_infinity=True)))
def test_sign_is_numpys_sign_bit_for_bit(x) -> None:
    assert _bits(sign(x)) == _bits(float(np.sign(x))) and type(sign(x)) is float


def test_the_filter_matrices_carry_the_measurement_rows_read_only() -> None:
    for est in (EstimatorParams(), EstimatorParams(accel_bias_noise=1e-6)):
        model = WheelsetModel(vehicle_mass=50e3)
        mats = filter_matrices(model, est)
        assert _bits(mats.H_omega) == _bits(omega_row(est)) and _bits(mats.H_speed) == _bits(speed_row(model, est))
        assert not mats.H_omega.flags.writeable and not mats.H_speed.flags.writeable
        assert mats.H_omega.shape == omega_row(est).shape and mats.H_speed.shape == speed_row(model, est).shape


def test_predict_leaves_its_inputs_alone() -> None:
    model = WheelsetModel(davis_a=600.0, davis_b=10.0, davis_c=1.0)
    est = EstimatorParams()
    x, p = initial_state(model, est, omega=20.0, speed=9.9)
    x0, p0 = x.copy(), p.copy()
    mats = filter_matrices(model, est)
    x1, _ = predict(x, p, 30e3, mats, model=model)
    x_plain, _ = plain_predict(x, p, mats.F, mats.Q, 30e3, mats.B)
    assert _bits(x) == _bits(x0) and _bits(p) == _bits(p0)
    assert x1[SPEED] == x_plain[SPEED] - model.resistance_accel(9.9) * mats.dt    # the resistance, in place


def _reference_dither_slope_step(state, z, xi, mu, est, *, active=True):
    """The slope estimator's step as it was written before its fast paths (numpy's exp and the full slope)."""
    if not active:
        return DitherSlopeState(history=state.history, num=state.num, den=state.den, err=state.err)
    lag = state.history.shape[0]
    old = state.history[state.head]
    history = state.history.copy()
    history[state.head] = (z, xi, mu)
    head, count = (state.head + 1) % lag, state.count + 1
    if count <= lag:
        return DitherSlopeState(history=history, head=head, count=count, num=state.num, den=state.den,
                                err=state.err)
    dz, dxi, dmu = z - old[0], xi - old[1], mu - old[2]
    lam = float(np.exp(-est.dt / est.slope_tau))
    w0 = est.slope_prior_weight
    s_prev = clip_scalar(float(state.num / (state.den + w0)), -est.slope_limit, est.slope_limit)
    e = dmu - s_prev * dxi
    return DitherSlopeState(history=history, head=head, count=count, num=lam * state.num + dz * dmu,
                            den=lam * state.den + dz * dxi, err=lam * lam * state.err + (dz * e) ** 2)


def _reference_dither_slope(state, est):
    lag = state.history.shape[0]
    w0 = est.slope_prior_weight
    den = state.den + w0
    std = np.sqrt(state.err * lag + (w0 * est.slope_prior_std) ** 2) / abs(den)
    return float(state.num / den), float(std)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), lag=st.integers(1, 50), tau=st.floats(0.01, 5.0))
def test_the_dither_slope_estimator_is_its_reference_bit_for_bit(seed, lag, tau) -> None:
    rng = np.random.default_rng(seed)
    est = EstimatorParams(slope_tau=tau)
    fast = ref = dither_slope_init(lag)
    for k in range(400):
        z = 0.002 * (1 if (k // lag) % 2 else -1)
        xi, mu = float(0.02 + z + rng.normal(0, 1e-3)), float(0.3 + 5 * z + rng.normal(0, 1e-3))
        active = rng.random() > 0.02
        fast = dither_slope_step(fast, z, xi, mu, est, active=active)
        ref = _reference_dither_slope_step(ref, z, xi, mu, est, active=active)
        assert (fast.head, fast.count) == (ref.head, ref.count) and _bits(fast.history) == _bits(ref.history)
        assert _bits([fast.num, fast.den, fast.err]) == _bits([ref.num, ref.den, ref.err])
        assert _bits(dither_slope(fast, est)) == _bits(_reference_dither_slope(ref, est))


def test_the_step_builds_its_instances_with_every_field_in_order(monkeypatch) -> None:
    """:func:`controller.frozen.build` trusts its callers to name every field in order: the step's states,
    slope states, estimator inputs and outputs have the constructor's attributes (so they pickle alike)."""
    built = {ControllerState: [], ControllerOutputs: [], DitherSlopeState: [], EstimatorInputs: []}

    def recorded(cls, fields):
        built[cls].append(list(fields))
        return build(cls, fields)

    for module in (estimator_module, slip_module):
        monkeypatch.setattr(module, "build", recorded)
    ctrl = SlipController()
    modes = {ctrl.step(inputs).mode for inputs in _inputs_through_every_mode(np.random.default_rng(2))}
    assert len(modes) >= 4
    for cls, orders in built.items():
        assert orders and all(order == [f.name for f in dataclasses.fields(cls)] for order in orders), cls


def _reference_creepage(x, p, model):
    """:func:`controller.estimator.creepage` as it was written before its fast path (numpy's scalars)."""
    omega, v = float(x[0]), float(x[1])
    r = model.wheel_radius
    if abs(v) > model.v_reg:
        xi = (omega * r - v) / abs(v)
        g = (r / abs(v), -omega * r / (v * abs(v)))
    else:
        xi = (omega * r - v) / model.v_reg
        g = (r / model.v_reg, -1.0 / model.v_reg)
    var = g[0] * g[0] * p[0, 0] + 2.0 * g[0] * g[1] * p[0, 1] + g[1] * g[1] * p[1, 1]
    return xi, float(var)


@settings(max_examples=300, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.sampled_from([4, 5]), v=st.one_of(finite, edge),
       scale=st.floats(-12.0, 4.0))
def test_creepage_is_its_reference_bit_for_bit(seed, n, v, scale) -> None:
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(n, n))
    p = a @ a.T * 10.0 ** scale
    x = rng.normal(size=n) * 30.0
    x[1] = v
    model = WheelsetModel()
    with np.errstate(all="ignore"):
        assert _bits(creepage(x, p, model)) == _bits(_reference_creepage(x, p, model))


@given(x=st.one_of(finite, edge), low=st.one_of(finite, edge), high=st.one_of(finite, edge))
def test_clip_scalar_is_min_of_max_bit_for_bit(x, low, high) -> None:
    """The creepage loop bounds with clip_scalar where it took min(max(x, low), high): the same object."""
    assert clip_scalar(x, low, high) is min(max(x, low), high)
