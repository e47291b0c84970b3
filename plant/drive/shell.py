"""The thin stateful shell of the drive: :class:`Drive` holds the state, the rail and a creep-curve table."""
from __future__ import annotations

from .dynamics import _advance, _bulk_step, _evaluate, refuse_step
from .params import DriveParams
from .peak import creep_curve
from .state import DRY_RAIL, DriveOutputs, DriveState, RailState
from .torsion import TorsionalState, torsional_outputs, torsional_step


class Drive:
    """Thin stateful shell around :func:`step` (rigid axle) or :func:`plant.drive.torsion.torsional_step`
    (``params.torsion`` set): holds the state, the rail and a cached creep curve.

    The law is evaluated on a table (:func:`plant.drive.peak.creep_curve`) rebuilt only when the rolling speed
    leaves its speed bracket (5 %), the bulk temperature moves by more than ``theta_tol`` or the rail
    changes; each step then costs a table look-up instead of a law call.

    Parameters
    ----------
    params : DriveParams
    state : initial state (default: at rest, cold); the rigid drive's 5 numbers also start a torsional drive
        (:meth:`plant.drive.torsion.TorsionalState.of`)
    rail : initial rail condition
    theta_tol : bulk temperature change that triggers a new table [K]
    heating_interval : the bulk temperature (τ of minutes) is advanced with the mean power of this
        interval [s] instead of every step
    """

    def __init__(self, params: DriveParams, state: DriveState = DriveState(), rail: RailState = DRY_RAIL, *,
                 theta_tol: float = 0.1, heating_interval: float = 0.1) -> None:
        self.params = params
        self.state = DriveState(*(float(c) for c in state)) if params.torsion is None \
            else TorsionalState.of(state, params)
        self.rail = rail
        self.theta_tol = float(theta_tol)
        self.outputs: DriveOutputs | None = None
        self._curve = None
        self.curve_builds = 0
        self.heating_interval = float(heating_interval)
        self._energy = self._heat_time = 0.0

    def use(self, params: DriveParams) -> None:
        """Integrate from now on with ``params`` (another rail condition's creep law and parameters); the
        creep-curve table is rebuilt when they differ."""
        if params != self.params:
            self.params = params
            self._curve = None

    def curve(self):
        """The creep curve table at the current operating point (rebuilt if it no longer covers it)."""
        return self._covering()[0]

    def _covering(self):
        """(the creep curve table covering the current operating point, rebuilt if it did not; the rolling
        speed max(|v|, v_reg) [m/s])."""
        state, v_reg = self.state, self.params.v_reg
        speed = abs(state.speed)
        v0 = v_reg if v_reg > speed else speed          # max(|v|, v_reg)
        c = self._curve
        if c is None or not c.covers(v0, state.theta_bulk, self.rail, theta_tol=self.theta_tol):
            c = self._curve = creep_curve(self.params, self.rail, state.theta_bulk, v0)
            self.curve_builds += 1
        return c, v0

    def step(self, torque_request: float, dt: float) -> DriveOutputs:
        """Advance by ``dt`` [s] under ``torque_request`` [N m]; returns the outputs at the entering state."""
        if not dt > 0.0:
            refuse_step(dt)
        rail, request, params = self.rail, float(torque_request), self.params
        u = (request, rail.friction, rail.roughness, rail.grade)
        if params.torsion is None:
            state, out = _advance(self.state, u, request, rail.grade, dt, params, self._covering()[0], False)
        else:
            state, out = torsional_step(self.state, u, dt, params, curve=self.curve(), heat=False)
        self._energy += out.frictional_power * dt
        self._heat_time += dt
        if self._heat_time >= self.heating_interval - 1e-12:
            theta = _bulk_step(state.theta_bulk, self._energy / self._heat_time, state.speed, out, self._heat_time,
                               params)
            state = state._replace(theta_bulk=theta)
            self._energy = self._heat_time = 0.0
        self.state, self.outputs = state, out
        return out

    def evaluate(self) -> DriveOutputs:
        """The outputs at the current state, those the next :meth:`step` returns (no step taken)."""
        rail, params = self.rail, self.params
        u = (0.0, rail.friction, rail.roughness, rail.grade)
        if params.torsion is None:
            return _evaluate(self.state, u, params, self.curve())[0]
        return torsional_outputs(self.state, u, params, self.curve())

    def peak(self) -> tuple[float, float]:
        """(peak F/N [-], creepage at the peak [-]) at the current operating point, from the cached table."""
        curve, v0 = self._covering()
        return curve.peak(v0, self.params.wheel_load)
