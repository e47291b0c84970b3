"""The drive's per-step path is bit-identical to the code it replaced, rebuilt here as the reference: the
creep-curve look-up (``CreepCurve.at`` on per-interval differences), ``step`` (conditionals for min/max, the
NamedTuples made by ``tuple.__new__``) and ``Drive.step`` (no re-validation per step). Exact comparisons (==)
on seeded random inputs, not approximations."""
from __future__ import annotations

import math
from bisect import bisect_right

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from plant.drive import Drive, DriveOutputs, DriveParams, DriveState, RailState, step
from plant.drive.dynamics import GRAVITY, _bulk_step, _law_forces, _torque_target, contact_temperature
from plant.drive.forces import _running_resistance_scalar
from plant.drive.peak import CreepCurve, creep_curve

LAWS = ("she-thermal", "she", "polach", "carter-thermal")


# -- the reference: the per-step code as it was before it was made faster ---------------------------------------
def _reference_blend(lo, hi, i, t, w):
    a = lo[i] + t * (lo[i + 1] - lo[i])
    b = hi[i] + t * (hi[i + 1] - hi[i])
    return a + w * (b - a)


def _reference_at(c: CreepCurve, creepage: float, speed: float):
    xi = c.xi
    i = min(max(bisect_right(xi, creepage) - 1, 0), len(xi) - 2)
    x0, x1 = xi[i], xi[i + 1]
    t = (creepage - x0) / (x1 - x0)
    w = (speed - c.v_lo) / (c.v_hi - c.v_lo)
    lo, hi = c.fx_lo, c.fx_hi
    f0 = lo[i] + w * (hi[i] - lo[i])
    f1 = lo[i + 1] + w * (hi[i + 1] - lo[i + 1])
    mu = _reference_blend(c.mu_lo, c.mu_hi, i, t, w)
    temp = _reference_blend(c.temp_lo, c.temp_hi, i, t, w)
    return f0 + t * (f1 - f0), (f1 - f0) / (x1 - x0), mu, temp


def _reference_evaluate(state, u, p, curve=None):
    v, omega, torque, theta_b = state.speed, state.omega, state.torque, state.theta_bulk
    friction, roughness = float(u[1]), float(u[2])
    radius = p.wheel_radius
    v0 = max(abs(v), p.v_reg)
    slip = omega * radius - v
    xi = slip / v0
    clipped = abs(xi) >= 1.0
    xc = max(-1.0, min(1.0, xi))
    if curve is not None:
        f0, slope, mu, temp = _reference_at(curve, xc, v0)
    else:
        h = 1e-6 + 1e-3 * abs(xc)
        x2 = xc + h if xc + h <= 1.0 else xc - h
        forces = _law_forces(p, p.rail_params(friction, roughness), theta_b, np.array([xc, x2]),
                             np.array([v0, v0]))
        f0, f1 = float(forces.fx[0]), float(forces.fx[1])
        slope = (f1 - f0) / (x2 - xc)
        mu = friction if forces.mu is None else float(forces.mu[0])
        temp = float(contact_temperature(forces, theta_b)[0])
    load = p.wheel_load
    out = DriveOutputs(creepage=xi, creep_force=2.0 * f0, traction_coeff=f0 / load, slope=slope / load, mu=mu,
                       contact_temperature=temp, frictional_power=abs(2.0 * f0 * slip),
                       motor_torque=torque / p.gear_ratio, motor_speed=omega * p.gear_ratio)
    if clipped:
        dxi_dv = dxi_dw = 0.0
    else:
        dxi_dw = radius / v0
        dxi_dv = -(1.0 + (xi if v > 0 else -xi)) / v0 if abs(v) > p.v_reg else -1.0 / v0
    return out, (f0, slope, dxi_dv, dxi_dw)


def _reference_step(state, u, dt, p, *, curve=None, heat=True):
    s = state if isinstance(state, DriveState) else DriveState(*(float(c) for c in state))
    t_req, grade = float(u[0]), float(u[3])
    out, (force, slope, dxi_dv, dxi_dw) = _reference_evaluate(s, u, p, curve)
    target = max(-p.max_torque, min(p.max_torque, t_req))
    decay = math.exp(-dt / p.torque_lag)
    torque_new = target + (s.torque - target) * decay
    torque_mean = target + (s.torque - target) * (1.0 - decay) * p.torque_lag / dt
    m, inertia, radius = p.mass, p.inertia, p.wheel_radius
    resistance, dresistance = _running_resistance_scalar(s.speed, p)
    f_v = (2.0 * force - resistance - p.mass * GRAVITY * grade * 1e-3) / p.mass
    f_w = (torque_mean - 2.0 * force * p.wheel_radius) / p.inertia
    a11 = (2.0 * slope * dxi_dv - dresistance) / m
    a12 = 2.0 * slope * dxi_dw / m
    a21 = -2.0 * radius * slope * dxi_dv / inertia
    a22 = -2.0 * radius * slope * dxi_dw / inertia
    m11, m12, m21, m22 = 1.0 - dt * a11, -dt * a12, -dt * a21, 1.0 - dt * a22
    det = m11 * m22 - m12 * m21
    if det < 0.1:
        m11, m12, m21, m22, det = 1.0, 0.0, 0.0, 1.0, 1.0
    dv = dt * (f_v * m22 - m12 * f_w) / det
    dw = dt * (m11 * f_w - m21 * f_v) / det
    v_new = s.speed + dv
    theta_new = s.theta_bulk
    if heat:
        theta_new = _bulk_step(s.theta_bulk, out.frictional_power, s.speed, out, dt, p)
    new = DriveState(v_new, s.omega + dw, torque_new, theta_new, s.position + 0.5 * (s.speed + v_new) * dt)
    return new, out


class _ReferenceDrive(Drive):
    """The Drive shell as it was: the curve's cover test and one validated :func:`step` per step."""

    def curve(self):
        v0 = max(abs(self.state.speed), self.params.v_reg)
        c = self._curve
        if c is None or not c.covers(v0, self.state.theta_bulk, self.rail, theta_tol=self.theta_tol):
            c = self._curve = creep_curve(self.params, self.rail, self.state.theta_bulk, v0)
            self.curve_builds += 1
        return c

    def step(self, torque_request, dt):
        rail = self.rail
        u = (float(torque_request), rail.friction, rail.roughness, rail.grade)
        state, out = _reference_step(self.state, u, dt, self.params, curve=self.curve(), heat=False)
        self._energy += out.frictional_power * dt
        self._heat_time += dt
        if self._heat_time >= self.heating_interval - 1e-12:
            theta = _bulk_step(state.theta_bulk, self._energy / self._heat_time, state.speed, out, self._heat_time,
                               self.params)
            state = state._replace(theta_bulk=theta)
            self._energy = self._heat_time = 0.0
        self.state, self.outputs = state, out
        return out


# -- the tests ---------------------------------------------------------------------------------------------------
def _curve(law: str, rng: np.random.Generator) -> tuple[DriveParams, CreepCurve]:
    p = DriveParams(law=law)
    rail = RailState(friction=float(rng.uniform(0.05, 0.5)), roughness=float(rng.uniform(0.1, 1.0)))
    return p, creep_curve(p, rail, float(rng.uniform(0.0, 80.0)), float(rng.uniform(0.0, 60.0)))


@pytest.mark.parametrize("law", LAWS)
def test_curve_look_up_is_the_reference(law):
    rng = np.random.default_rng(7)
    for _ in range(4):
        _, c = _curve(law, rng)
        grid = np.asarray(c.xi)
        creepages = np.concatenate([rng.uniform(-1.1, 1.1, 300), rng.normal(0.0, 0.02, 300), grid,
                                    grid[:-1] + np.diff(grid) * rng.uniform(0, 1, grid.size - 1), [-1.0, 1.0, 0.0, -0.0]])
        speeds = rng.uniform(c.v_lo - 0.1 * (c.v_hi - c.v_lo), c.v_hi + 0.1 * (c.v_hi - c.v_lo), creepages.size)
        speeds[::7] = c.v_lo
        speeds[1::7] = c.v_hi
        for x, v in zip(creepages.tolist(), speeds.tolist()):
            assert c.at(x, v) == _reference_at(c, x, v)


def _states(rng: np.random.Generator, n: int, v_reg: float) -> list[DriveState]:
    speeds = np.concatenate([rng.uniform(-5.0, 60.0, n), [0.0, -0.0, v_reg, -v_reg, 0.5 * v_reg, 1e-9]])
    out = []
    for v in speeds.tolist():
        v0 = max(abs(v), v_reg)
        xi = float(rng.choice([rng.normal(0.0, 0.02), rng.uniform(-1.5, 1.5), 0.0, 1.0, -1.0]))
        out.append(DriveState(v, (v + xi * v0) / 0.5, float(rng.uniform(-45e3, 45e3)), float(rng.uniform(0, 60)),
                              float(rng.uniform(-10, 1e3))))
    return out


@pytest.mark.parametrize("law", LAWS)
def test_step_is_the_reference(law):
    rng = np.random.default_rng(11)
    p = DriveParams(law=law, mass=float(rng.uniform(2e4, 1.5e5)))
    for s in _states(rng, 60, p.v_reg):
        rail = RailState(friction=float(rng.uniform(0.05, 0.5)), roughness=float(rng.uniform(0.1, 1.0)),
                         grade=float(rng.uniform(-30, 30)))
        u = (float(rng.choice([rng.uniform(-6e4, 6e4), 4e4, -4e4, 0.0])), rail.friction, rail.roughness, rail.grade)
        dt = float(rng.choice([1e-3, 1e-4, 0.02]))
        v0 = max(abs(s.speed), p.v_reg)
        c = creep_curve(p, rail, s.theta_bulk, v0)
        for curve in (c, None):
            for heat in (False, True):
                assert step(s, u, dt, p, curve=curve, heat=heat) == \
                    _reference_step(s, u, dt, p, curve=curve, heat=heat)
        assert step(tuple(s), np.array(u), dt, p, curve=c) == _reference_step(tuple(s), np.array(u), dt, p, curve=c)


def test_torque_target_is_the_clip_of_min_and_max():
    p = DriveParams()
    for request in (-1e9, -4e4, -39999.99, -0.0, 0.0, 1.0, 4e4, 4e4 + 1e-11, 1e9, math.inf, -math.inf, math.nan):
        got, want = _torque_target(request, p), max(-p.max_torque, min(p.max_torque, request))
        assert got == want and math.copysign(1.0, got) == math.copysign(1.0, want)


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), law=st.sampled_from(LAWS), speed=st.floats(0.0, 40.0),
       mass=st.floats(2e4, 1.5e5))
def test_drive_trajectory_is_the_reference(seed, law, speed, mass):
    """Whole runs: every step's outputs and state, the rebuilds of the curve, the rail and parameters
    changed on the way (a Drive and the reference shell fed the same requests)."""
    rng = np.random.default_rng(seed)
    p = DriveParams(law=law, mass=mass)
    other = DriveParams(law="she", mass=mass)
    start = DriveState(speed, speed / 0.5 * 1.01, 0.0, float(rng.uniform(0, 30)), 0.0)
    fast, ref = Drive(p, start), _ReferenceDrive(p, start)
    for k in range(400):
        if k % 100 == 50:
            rail = RailState(friction=float(rng.uniform(0.05, 0.4)), roughness=float(rng.uniform(0.1, 1.0)),
                             grade=float(rng.uniform(-20, 20)))
            fast.rail = ref.rail = rail
        if k == 300:
            fast.use(other)
            ref.use(other)
        request = float(rng.uniform(-5e4, 5e4)) if k % 37 else 0.0
        assert fast.step(request, 1e-3) == ref.step(request, 1e-3)
        assert fast.state == ref.state
        assert fast.peak() == ref.peak()
    assert fast.curve_builds == ref.curve_builds


@pytest.mark.parametrize("torsional", [False, True], ids=["rigid", "torsional"])
def test_evaluate_is_what_the_next_step_reports(torsional):
    """Drive.evaluate (the plant node's outputs before its first step) gives the outputs of a step, bit for bit,
    and builds the table the step then uses."""
    from plant.drive import load_torsion
    rng = np.random.default_rng(5)
    p = DriveParams(mass=1.2e5, torsion=load_torsion("torsional-v1") if torsional else None)
    for s in _states(rng, 20, p.v_reg):
        rail = RailState(friction=float(rng.uniform(0.05, 0.5)), grade=float(rng.uniform(-20, 20)))
        drive = Drive(p, s, rail=rail)
        outputs = drive.evaluate()
        assert outputs == Drive(p, s, rail=rail).step(float(rng.uniform(-4e4, 4e4)), 1e-3)
        assert drive.step(0.0, 1e-3) == outputs and drive.curve_builds == 1
