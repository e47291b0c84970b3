"""The wheelset drive: signs and energy, steady state on a grade, standstill start, accuracy against
solve_ivp, the creep-curve table against the law, the thermal peak, parameter checks."""
from __future__ import annotations


import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.integrate import solve_ivp

from plant.drive import (GRAVITY, Drive, DriveParams, DriveState, RailState, drive_input, drive_output, drive_rhs,
                         running_resistance, step, wheel_forces)
from plant.errors import ParameterError
from plant.drive.peak import creep_curve, creep_peak

DT = 1e-3


@pytest.fixture(scope="module")
def params() -> DriveParams:
    return DriveParams()   # she-thermal, dry rail defaults


def _run(drive: Drive, torque: float, seconds: float, dt: float = DT) -> list:
    return [drive.step(torque, dt) for _ in range(round(seconds / dt))]


def test_torque_sign_accelerates_and_brakes(params):
    start = DriveState(10.0, 20.0, 0.0, 0.0, 0.0)
    up = Drive(params, start)
    _run(up, 20_000.0, 0.5)
    down = Drive(params, start)
    out = _run(down, -20_000.0, 0.5)
    assert up.state.speed > 10.1 and down.state.speed < 9.9
    assert out[-1].creepage < 0 and out[-1].creep_force < 0
    assert up.state.position > down.state.position > 0


def test_energy_balance(params):
    """Work of the axle torque = kinetic energy gained + slip losses + running resistance work (1 %)."""
    drive = Drive(params, DriveState(5.0, 10.0, 0.0, 0.0, 0.0))
    p, s0 = params, drive.state
    work = slip = resist = 0.0
    for _ in range(2000):
        before = drive.state
        out = drive.step(30_000.0, DT)
        after = drive.state
        work += 0.5 * (before.torque * before.omega + after.torque * after.omega) * DT
        slip += out.frictional_power * DT
        resist += float(running_resistance(0.5 * (before.speed + after.speed), p)[0]) * (after.position - before.position)
    s1 = drive.state
    kinetic = 0.5 * p.mass * (s1.speed**2 - s0.speed**2) + 0.5 * p.inertia * (s1.omega**2 - s0.omega**2)
    assert slip > 0
    assert kinetic + slip + resist == pytest.approx(work, rel=1e-2)


def test_steady_state_on_a_grade(params):
    """With the torque that balances grade and running resistance, the speed stays put and the creepage
    is the law's creepage for that force."""
    p, v, grade = params, 15.0, 10.0
    need = float(running_resistance(v, p)[0]) + p.mass * GRAVITY * grade * 1e-3   # [N], whole axle
    rail = RailState(grade=grade)
    xi = np.geomspace(1e-5, 5e-3, 300)
    f = wheel_forces(p, rail, 0.0, xi, v).fx
    xi_ss = float(np.interp(need / 2, f, xi))
    torque = need * p.wheel_radius
    state = DriveState(v, v * (1 + xi_ss) / p.wheel_radius, torque, 0.0, 0.0)
    drive = Drive(p, state, rail)
    out = _run(drive, torque, 3.0)
    assert drive.state.speed == pytest.approx(v, abs=2e-3)
    assert out[-1].creepage == pytest.approx(xi_ss, rel=2e-2)
    assert out[-1].creep_force == pytest.approx(need, rel=1e-3)


def test_standstill_start_at_full_torque_is_bounded(params):
    drive = Drive(params)
    out = _run(drive, 1e6, 2.0)                           # request clipped to max_torque
    xi = np.array([o.creepage for o in out])
    assert np.all(np.isfinite(xi)) and np.all(np.isfinite(drive.state))
    assert drive.state.torque == pytest.approx(params.max_torque)
    assert xi.max() < 0.05 and xi.min() >= -1e-9          # traction creep, well inside the creep curve
    assert np.abs(np.diff(xi[50:])).max() < 1e-3           # no step-to-step chatter once the torque is up
    speeds = [drive.state.speed]
    assert 3.0 < speeds[-1] < 6.0                          # ~2.3 m/s^2 for 2 s


def test_stiff_creep_mode_does_not_limit_the_step(params):
    """Near standstill the creep mode's time constant J v0/(2 k R^2) is far below 1 ms; halving dt ten
    times changes the state after 0.3 s by little: the step is stable and converged at 1 ms."""
    p = params
    k = float(np.diff(wheel_forces(p, RailState(), 0.0, np.array([0.0, 1e-5]), 0.5).fx)[0] / 1e-5)
    assert p.inertia * p.v_reg / (2 * k * p.wheel_radius**2) < 2e-4
    coarse, fine = Drive(p), Drive(p)
    _run(coarse, 40_000.0, 0.3, 1e-3)
    _run(fine, 40_000.0, 0.3, 1e-4)
    assert coarse.state.speed == pytest.approx(fine.state.speed, abs=1e-4)
    assert coarse.state.omega == pytest.approx(fine.state.omega, abs=5e-4)


@pytest.mark.parametrize("v0", [0.0, 8.0])
def test_step_matches_solve_ivp(params, v0):
    """The exact-law step at 1 ms against Radau at rtol 1e-8 over 0.25 s of a full-torque transient.

    Tolerances: a tenth of the sensors' resolutions (radar 1 mm/s, encoder 4.8e-3 rad/s), so the
    integrator's error is invisible to the controller."""
    p, u = params, drive_input(40_000.0)
    x0 = DriveState(v0, v0 / p.wheel_radius, 0.0, 0.0, 0.0)
    sol = solve_ivp(drive_rhs, (0.0, 0.25), list(x0), method="Radau", args=(u, p), rtol=1e-8,
                    atol=[1e-9, 1e-9, 1e-6, 1e-9, 1e-9])
    assert sol.status == 0
    s = x0
    for _ in range(250):
        s, _ = step(s, u, DT, p)
    assert s.speed == pytest.approx(sol.y[0, -1], abs=1e-4)
    assert s.omega == pytest.approx(sol.y[1, -1], abs=5e-4)
    assert s.torque == pytest.approx(sol.y[2, -1], rel=1e-6)


def test_table_shell_agrees_with_the_exact_step(params):
    p, u = params, drive_input(35_000.0)
    shell = Drive(p, DriveState(3.0, 6.0, 0.0, 0.0, 0.0))
    s = shell.state
    for _ in range(300):
        s, exact = step(s, u, DT, p)
        table = shell.step(35_000.0, DT)
    assert shell.state.speed == pytest.approx(s.speed, abs=1e-4)
    assert table.traction_coeff == pytest.approx(exact.traction_coeff, abs=2e-4)
    assert table.contact_temperature == pytest.approx(exact.contact_temperature, rel=1e-2, abs=0.1)


def test_outputs_and_rhs_follow_python_control_conventions(params):
    x = DriveState(10.0, 20.1, 20_000.0, 0.0, 5.0)
    u = drive_input(20_000.0)
    y = drive_output(0.0, np.asarray(x), u, params)
    assert y.shape == (9,)
    dx = drive_rhs(0.0, np.asarray(x), u, params)
    assert dx.shape == (5,) and dx[4] == 10.0 and dx[2] == 0.0
    # the wheel decelerates when the creep force torque exceeds the axle torque (xi = 1 % here)
    assert dx[1] == pytest.approx((x.torque - y[1] * params.wheel_radius) / params.inertia)


def test_friction_level_and_roughness_set_the_law_parameters(params):
    rp = params.rail_params(0.15, 0.25)
    assert rp["mu_ref"] == 0.15 and rp["k_slope"] == 0.25
    assert rp["dmu"] == pytest.approx(-0.18 * 0.15 / params.reference_friction)
    low = creep_peak(10.0, 0.0, RailState(friction=0.1), params)
    assert float(low.traction_coeff) < 0.1


def test_default_dry_peak_and_its_fall_with_speed(params):
    """docs/physics.md §10: dry peak 0.3-0.45 at 0.5-2 % creepage; the thermal law's peak falls with speed."""
    speeds = np.array([2.0, 10.0, 30.0, 50.0])
    peak = creep_peak(speeds, 0.0, RailState(), params)
    assert np.all((peak.traction_coeff > 0.3) & (peak.traction_coeff < 0.45))
    assert np.all((peak.creepage > 0.005) & (peak.creepage < 0.02))
    assert np.all(np.diff(peak.traction_coeff) < 0)
    # the peak is a maximum of the law's own curve (independent dense check)
    xi = np.geomspace(1e-4, 0.2, 3000)
    dense = wheel_forces(params, RailState(), 0.0, xi, 10.0).fx / params.wheel_load
    assert float(peak.traction_coeff[1]) == pytest.approx(dense.max(), abs=1e-5)
    assert float(peak.creepage[1]) == pytest.approx(xi[np.argmax(dense)], rel=0.02)
    curve = creep_curve(params, RailState(), 0.0, 10.0)
    table_peak, table_xi = curve.peak(10.0, params.wheel_load)
    assert table_peak == pytest.approx(float(peak.traction_coeff[1]), abs=2e-4)
    assert table_xi == pytest.approx(float(peak.creepage[1]), rel=0.05)


def test_bad_parameters_are_refused(params):
    with pytest.raises(ParameterError, match="wheel_radius"):
        DriveParams(law=params.law, wheel_radius=-0.5)
    with pytest.raises(ParameterError, match="unknown creep law"):
        DriveParams(law="no-such-law")
    with pytest.raises(ParameterError, match="unknown parameter"):
        DriveParams(law=params.law, law_params={"nonsense": 1.0})
    with pytest.raises(ParameterError, match="friction"):
        RailState(friction=-0.1)
    with pytest.raises(ParameterError, match="dt"):
        step(DriveState(), drive_input(0.0), 0.0, params)


def test_runs_as_a_python_control_system(params):
    """control.nlsys with params={"drive": p} integrates the same dynamics as the fixed step."""
    import control as ct
    sys = ct.nlsys(drive_rhs, drive_output, states=5, inputs=4, outputs=9, params={"drive": params})
    t = np.linspace(0.0, 0.05, 51)
    u = np.tile(drive_input(40_000.0)[:, None], (1, t.size))
    x0 = DriveState(5.0, 10.0, 0.0, 0.0, 0.0)
    res = ct.input_output_response(sys, t, u, X0=list(x0), solve_ivp_method="Radau")
    s = x0
    for _ in range(50):
        s, _ = step(s, drive_input(40_000.0), DT, params)
    assert res.states[0, -1] == pytest.approx(s.speed, abs=1e-4)
    assert res.states[1, -1] == pytest.approx(s.omega, abs=5e-4)
    assert res.outputs[0, -1] > 0                        # traction creepage


@pytest.mark.parametrize("law, key", [("carter", "mu"), ("polach", "mu0"), ("she", "mu")])
def test_other_laws_take_the_rail_friction(law, key):
    """Line-contact and Polach laws run in the drive; the friction level lands in their own parameter."""
    p = DriveParams(law=law)
    assert p.rail_params(0.2, 0.3)[key] == 0.2
    drive = Drive(p, rail=RailState(friction=0.2))
    out = _run(drive, 30_000.0, 0.5)
    assert all(np.isfinite(o.creepage) for o in out) and drive.state.speed > 0.1
    assert 0.0 < out[-1].traction_coeff <= 0.2 + 1e-9


def test_wheel_heats_during_macro_slip(params):
    """Full torque on a wet rail: the wheel slips, the frictional power heats the tread (plant.heating)."""
    drive = Drive(params, rail=RailState(friction=0.08))
    out = _run(drive, 40_000.0, 2.0)
    assert out[-1].creepage > 0.5                        # macro slip: the request exceeds the adhesion
    h = params.heating
    # each tread gets at most its share of its own contact's energy (no losses, no cap): an upper bound
    energy_bound = h.partition * sum(0.5 * o.frictional_power for o in out) * DT / h.heat_capacity
    assert 0.1 < drive.state.theta_bulk < energy_bound
    assert out[-1].contact_temperature > drive.state.theta_bulk


@given(xi=st.floats(-0.2, 0.2), speed=st.floats(0.0, 60.0), theta_b=st.floats(0.0, 100.0))
@settings(max_examples=25, deadline=None)
def test_creep_curve_table_matches_the_law(xi, speed, theta_b):
    """The per-step table (linear in creepage on a 9.4 % log grid, linear between 5 % speed nodes) agrees
    with the law. Measured over 150 random points (seed 0, log-spread creepages): max |ΔF/N| 3.0e-4,
    |Δμ| 6.2e-5, |ΔΘ|/Θ 7.0e-4; asserted with about 3x margin."""
    p = DriveParams()
    rail = RailState()
    v0 = max(speed, p.v_reg)
    curve = creep_curve(p, rail, theta_b, v0)
    assert curve.covers(v0, theta_b, rail)
    force, _, mu, temp = curve.at(xi, v0)
    exact = wheel_forces(p, rail, theta_b, np.array([xi]), np.array([v0]))
    assert force / p.wheel_load == pytest.approx(float(exact.fx[0]) / p.wheel_load, abs=1e-3)
    assert mu == pytest.approx(float(exact.mu[0]), abs=2e-4)
    assert temp == pytest.approx(float(exact.temperature_rise[0]), rel=2e-3, abs=0.05)


def test_params_pickle_after_use_for_spawned_processes():
    import pickle
    p = DriveParams()
    Drive(p).step(1000.0, DT)                            # fills the cached contact, law and resolver
    q = pickle.loads(pickle.dumps(p))
    assert q == p and q.rail_params(0.3, 0.3) == p.rail_params(0.3, 0.3)
