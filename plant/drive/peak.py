"""The peak of the creep curve at an operating point: the adhesion the rail can give right now.

Used for the plant-truth channel (``PlantTruthPeak``) and by an oracle controller. Vectorised over speeds:
one law call on a logarithmic creepage grid, a second on a fine grid around each coarse maximum, then a
parabola through the three best fine points.
"""
from __future__ import annotations

from bisect import bisect_right
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..errors import check_range
from .forces import contact_temperature, wheel_forces
from .params import DriveParams
from .state import RailState

_COARSE = np.geomspace(1e-4, 0.3, 40)  # traction creepages [-]; ratio 1.23 between neighbours


@dataclass(frozen=True)
class CreepPeak:
    """Peak of the traction coefficient F/N over creepage, at given speeds.

    Attributes
    ----------
    traction_coeff : peak F/N [-], shape of ``speed``
    creepage : creepage at the peak [-], shape of ``speed``; the grid end 0.3 where the curve never falls
        (constant μ: the law saturates towards μ)
    """

    traction_coeff: np.ndarray
    creepage: np.ndarray


def creep_peak(speed, theta_bulk: float, rail: RailState, params: DriveParams, *, fine_points: int = 17) -> CreepPeak:
    """Peak traction coefficient and its creepage at rolling speed(s) ``speed`` [m/s] and bulk rise [K].

    Parameters
    ----------
    speed : rolling speed v [m/s], scalar or shape (n,); raised to ``params.v_reg`` like the drive does
    theta_bulk : wheel bulk temperature rise [K], one value
    rail : friction level and roughness (:class:`plant.drive.RailState`)
    params : the drive's parameters (law, contact, v_reg)
    fine_points : points of the refinement grid between the coarse neighbours of the maximum, >= 5

    Returns
    -------
    CreepPeak with arrays of the shape of ``speed``. The coarse-then-fine search finds the creepage to
    about 1 % of itself (fine spacing 2.6 %, then a parabola), the peak value to ~1e-5 relative.
    """
    check_range("fine_points", fine_points, 5, 1000)
    v = np.asarray(check_range("speed", speed), dtype=float)
    shape = v.shape
    v = np.maximum(np.abs(v.reshape(-1, 1)), params.v_reg)                  # (n, 1)
    load = params.wheel_load
    coarse = wheel_forces(params, rail, theta_bulk, _COARSE[None, :], v).fx / load   # (n, 40)
    j = np.clip(np.argmax(coarse, axis=1), 1, _COARSE.size - 2)
    lo, hi = np.log(_COARSE[j - 1]), np.log(_COARSE[j + 1])
    t = np.linspace(0.0, 1.0, int(fine_points))
    xi = np.exp(lo[:, None] + (hi - lo)[:, None] * t[None, :])              # (n, fine)
    fine = wheel_forces(params, rail, theta_bulk, xi, v).fx / load
    k = np.clip(np.argmax(fine, axis=1), 1, int(fine_points) - 2)
    rows = np.arange(k.size)
    f0, f1, f2 = fine[rows, k - 1], fine[rows, k], fine[rows, k + 1]
    curvature = f0 - 2.0 * f1 + f2
    with np.errstate(divide="ignore", invalid="ignore"):
        shift = np.where(curvature < 0.0, 0.5 * (f0 - f2) / curvature, 0.0)  # vertex, in fine steps
    shift = np.clip(shift, -1.0, 1.0)
    log_step = (hi - lo) / (int(fine_points) - 1)
    peak_xi = np.exp(np.log(xi[rows, k]) + shift * log_step)
    peak = f1 - 0.25 * (f0 - f2) * shift
    return CreepPeak(peak.reshape(shape), peak_xi.reshape(shape))


_SPEED_RATIO = 1.05   # neighbouring speed nodes of a CreepCurve
_XI_POS = np.concatenate([[0.0], np.geomspace(1e-5, 1.0, 129)])   # 9.4 % spacing above 1e-5
_XI_GRID = np.concatenate([-_XI_POS[:0:-1], _XI_POS])             # (259,), symmetric, sorted


@dataclass(frozen=True)
class CreepCurve:
    """The creep curve of one wheel tabulated at two neighbouring rolling speeds, for the per-step path.

    The law is called once (shape (2, 259)) on a symmetric creepage grid (0, then 1e-5 … 1 at 9.4 %
    spacing) at the speed nodes ``v_lo`` < ``v_hi`` (ratio 1.05, nodes v_reg · 1.05^k) that bracket the
    speed; :meth:`at` interpolates linearly in creepage and in speed, in plain Python (a few µs). The
    speed blend is second-order accurate: with Θ ∝ √v0 its error in the temperature is ~1e-4 relative.

    Attributes
    ----------
    v_lo, v_hi : speed nodes [m/s]
    theta_bulk, friction, roughness : the operating point the curve was made for [K], [-], [-]
    xi : creepage grid, fx_lo/fx_hi : force of one wheel [N], mu_*/temp_* : μ [-] and Θ [K] (tuples)
    """

    v_lo: float
    v_hi: float
    theta_bulk: float
    friction: float
    roughness: float
    xi: tuple[float, ...]
    fx_lo: tuple[float, ...]
    fx_hi: tuple[float, ...]
    mu_lo: tuple[float, ...]
    mu_hi: tuple[float, ...]
    temp_lo: tuple[float, ...]
    temp_hi: tuple[float, ...]

    def covers(self, speed: float, theta_bulk: float, rail: RailState, *, theta_tol: float = 0.1) -> bool:
        """Whether the curve serves rolling speed ``speed`` (already raised to v_reg), bulk rise and rail."""
        return (self.v_lo <= speed <= self.v_hi and abs(theta_bulk - self.theta_bulk) <= theta_tol
                and rail.friction == self.friction and rail.roughness == self.roughness)

    def at(self, creepage: float, speed: float) -> tuple[float, float, float, float]:
        """(force of one wheel [N], dF/dξ [N], μ [-], Θ [K]) at ``creepage`` (in [-1, 1]) and ``speed``: linear
        in creepage between the grid points around it and in speed between the rows (:meth:`_segments`)."""
        x0, dx, f_lo, df_lo, f_lo1, df_lo1, mu_lo, dmu_lo, mu_hi, dmu_hi, t_lo, dt_lo, t_hi, dt_hi = \
            self._segments[bisect_right(self.xi, creepage)]
        t = (creepage - x0) / dx
        w = (speed - self.v_lo) / self._speed_span
        f0 = f_lo + w * df_lo
        f1 = f_lo1 + w * df_lo1
        mu_a, mu_b = mu_lo + t * dmu_lo, mu_hi + t * dmu_hi
        temp_a, temp_b = t_lo + t * dt_lo, t_hi + t * dt_hi
        return f0 + t * (f1 - f0), (f1 - f0) / dx, mu_a + w * (mu_b - mu_a), temp_a + w * (temp_b - temp_a)

    @cached_property
    def _speed_span(self) -> float:
        return self.v_hi - self.v_lo

    @cached_property
    def _segments(self) -> tuple[tuple[float, ...], ...]:
        """Per grid interval [ξ_i, ξ_i+1] what :meth:`at` needs, the differences taken once (the same floats
        as taken per call): (ξ_i, ξ_i+1 − ξ_i; the force at ξ_i on the low row and the high row's excess
        over it, the same at ξ_i+1; μ on each row at ξ_i and its rise to ξ_i+1; the same for Θ).

        Indexed by ``bisect_right(xi, ξ)``: entry k is the interval starting at grid point k − 1, the first
        and the last interval repeated at both ends (a creepage below or at the grid's ends takes those)."""
        xi = np.asarray(self.xi)
        fx_lo, fx_hi = np.asarray(self.fx_lo), np.asarray(self.fx_hi)
        rows = (np.asarray(r) for r in (self.mu_lo, self.mu_hi, self.temp_lo, self.temp_hi))
        rises = [(r[:-1], np.diff(r)) for r in rows]
        columns = (xi[:-1], np.diff(xi), fx_lo[:-1], (fx_hi - fx_lo)[:-1], fx_lo[1:], (fx_hi - fx_lo)[1:],
                   *(a for pair in rises for a in pair))
        segments = list(zip(*(c.tolist() for c in columns)))
        return (segments[0], *segments, segments[-1])

    def peak(self, speed: float, wheel_load: float) -> tuple[float, float]:
        """(peak F/N [-], creepage at the peak [-]) on the traction side at ``speed``: the peaks of the two
        speed rows (parabola in log ξ through each row's best three grid points), blended linearly in speed
        (agrees with :func:`creep_peak` to ~1e-4 in F/N and ~1 % in creepage)."""
        (f_lo, x_lo), (f_hi, x_hi) = self._row_peaks
        w = (speed - self.v_lo) / (self.v_hi - self.v_lo)
        return (f_lo + w * (f_hi - f_lo)) / wheel_load, x_lo + w * (x_hi - x_lo)

    @cached_property
    def _row_peaks(self) -> tuple[tuple[float, float], tuple[float, float]]:
        n0 = len(self.xi) // 2 + 1                                   # first positive creepage
        log_step = float(np.log(self.xi[n0 + 1] / self.xi[n0]))
        return _row_peak(self.fx_lo[n0:], self.xi[n0:], log_step), _row_peak(self.fx_hi[n0:], self.xi[n0:], log_step)


def _row_peak(f: tuple[float, ...], xi: tuple[float, ...], log_step: float) -> tuple[float, float]:
    """Peak (force, creepage) of one tabulated row on a logarithmic grid, parabola through the best three."""
    k = min(max(max(range(len(f)), key=f.__getitem__), 1), len(f) - 2)
    f0, f1, f2 = f[k - 1], f[k], f[k + 1]
    curvature = f0 - 2.0 * f1 + f2
    shift = min(1.0, max(-1.0, 0.5 * (f0 - f2) / curvature)) if curvature < 0.0 else 0.0
    return f1 - 0.25 * (f0 - f2) * shift, xi[k] * float(np.exp(shift * log_step))


def creep_curve(params: DriveParams, rail: RailState, theta_bulk: float, speed: float) -> CreepCurve:
    """Tabulate the creep curve around rolling speed ``speed`` [m/s] (raised to v_reg) with one law call."""
    v0 = max(abs(float(speed)), params.v_reg)
    k = int(np.floor(np.log(v0 / params.v_reg) / np.log(_SPEED_RATIO) + 1e-12))
    v_lo = params.v_reg * _SPEED_RATIO**k
    v_hi = v_lo * _SPEED_RATIO
    if v0 > v_hi:   # rounding at a node
        v_lo, v_hi = v_hi, v_hi * _SPEED_RATIO
    speeds = np.array([[v_lo], [v_hi]])
    forces = wheel_forces(params, rail, theta_bulk, _XI_GRID[None, :], speeds)
    shape = forces.fx.shape
    mu = np.full(shape, rail.friction) if forces.mu is None else np.broadcast_to(forces.mu, shape)
    temp = contact_temperature(forces, theta_bulk)
    rows = lambda arr: (tuple(arr[0].tolist()), tuple(arr[1].tolist()))  # noqa: E731
    (fl, fh), (ml, mh), (tl, th) = rows(forces.fx), rows(mu), rows(temp)
    return CreepCurve(v_lo, v_hi, float(theta_bulk), rail.friction, rail.roughness, tuple(_XI_GRID.tolist()),
                      fl, fh, ml, mh, tl, th)
