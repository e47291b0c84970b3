"""Law ``line-local``: the exact line contact with μ following the local temperature (Nielsen's problem).

The reference solver of :mod:`plant.line_local` behind the creep-law calling convention. It loops in
Python over the operating points of the broadcast arrays (≈ 0.5–2 ms each): use it for reference curves
and for checking the mean-temperature laws, not inside a fast simulation loop.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from ..contact import EllipticContact, LineContact
from ..errors import ParameterError, broadcast
from ..friction import PiecewiseLinearFriction
from ..line_local import DEFAULT_CELLS, LineLocalSolution, solve_line_contact
from .base import CreepForces, CreepLaw, ParamSpec, register

FRICTION_PARAMS = (
    ParamSpec("mu_ref", 0.30, "-", 1e-3, 2.0, "friction at and below theta_ref"),
    ParamSpec("dmu", -0.18, "-", -2.0, 0.0, "change of mu over the ramp (0: constant mu = mu_ref)"),
    ParamSpec("theta_ref", 0.0, "K", 0.0, 2000.0, "temperature rise where the ramp starts"),
    ParamSpec("dtheta", 400.0, "K", 1e-3, 5000.0, "length of the ramp"),
    ParamSpec("theta_bulk", 0.0, "K", 0.0, 2000.0, "bulk temperature of the surfaces on entry"),
)
CELLS_PARAM = ParamSpec("n_cells", float(DEFAULT_CELLS), "-", 16.0, 2000.0, "cells along the rolling direction")


def friction_from(params: dict[str, float]) -> PiecewiseLinearFriction:
    """The piecewise-linear μ(Θ) of the laws' parameters (refuses dmu ≤ −mu_ref)."""
    return PiecewiseLinearFriction(params["mu_ref"], params["dmu"], params["theta_ref"], params["dtheta"])


def longitudinal_only(name: str, eta: np.ndarray, phi: np.ndarray) -> None:
    """Refuse lateral creepage and spin, which the local-temperature solvers do not model."""
    if np.any(eta != 0.0) or np.any(phi != 0.0):
        raise ParameterError(f"law {name}: handles longitudinal creepage only; expected lateral_creepage = 0 "
                             f"and spin = 0, got max |eta| {float(np.max(np.abs(eta))):g}, "
                             f"max |phi| {float(np.max(np.abs(phi))):g} 1/m")


def pointwise(solve: Callable[..., object], arrays: dict[str, np.ndarray],
              fields: tuple[str, ...]) -> tuple[list[object], dict[str, np.ndarray]]:
    """Call ``solve(**point)`` for every point of the broadcast ``arrays``; gather ``fields`` into arrays."""
    names = list(arrays)
    grids = broadcast(**arrays)
    shape = grids[0].shape
    out = {f: np.empty(shape) for f in fields}
    solutions = []
    for idx in np.ndindex(shape):
        sol = solve(**{k: float(g[idx]) for k, g in zip(names, grids)})
        solutions.append(sol)
        for f in fields:
            out[f][idx] = getattr(sol, f)
    return solutions, out


def profiles(solution: LineLocalSolution) -> dict[str, object]:
    """The distributions of one line solution, for CreepForces.extra."""
    return {"x": solution.x, "traction": solution.traction, "creep": solution.creep,
            "slip_velocity": solution.slip_velocity, "temperature": solution.temperature, "mu": solution.mu,
            "pressure": solution.pressure, "stick_ratio": solution.stick_ratio,
            "iterations": solution.iterations}


def _line_local(contact: EllipticContact | LineContact, xi, eta, phi, v0, params) -> CreepForces:
    longitudinal_only("line-local", eta, phi)
    friction = friction_from(params)
    bulk, n = params["theta_bulk"], int(params["n_cells"])

    def solve(load, half_width, creepage, speed):
        return solve_line_contact(load, half_width, creepage, speed=speed, friction=friction,
                                  theta_bulk=bulk, material=contact.material, n_cells=n)

    sols, out = pointwise(solve, {"load": contact.load_per_width, "half_width": contact.a, "creepage": xi,
                                  "speed": v0},
                          ("force", "load_per_width", "mean_temperature", "max_temperature", "mean_mu",
                           "stick_ratio"))
    extra: dict[str, object] = {"stick_ratio": out["stick_ratio"]}
    if len(sols) == 1:
        extra.update(profiles(sols[0]))
    return CreepForces(fx=out["force"], fy=np.zeros_like(out["force"]), normal_load=out["load_per_width"],
                       temperature_rise=bulk + out["mean_temperature"],
                       max_temperature_rise=bulk + out["max_temperature"], mu=out["mean_mu"], extra=extra)


LINE_LOCAL = register(CreepLaw(
    name="line-local", version=1, contact_kind="line", params=FRICTION_PARAMS + (CELLS_PARAM,),
    function=_line_local, thermal=True,
    description="Exact 2D rolling contact (Kalker discretisation) with mu(Theta) at the local moving-source "
                "temperature; reference solver, loops over points"))
