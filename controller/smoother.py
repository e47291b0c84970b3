"""Offline Rauch-Tung-Striebel smoother on the adhesion filter's model, for recorded sequences.

filterpy's ``KalmanFilter.rts_smoother`` predicts with ``F x`` only (no input term), so it cannot smooth a
model driven by the measured torque; this RTS pass uses the priors stored by the forward filter, which
carries the input and the missing-measurement steps exactly. On a model without input it gives filterpy's
numbers (tests/controller/test_estimator.py checks that).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from plant.errors import ShapeError

from .estimator import MU, EstimatorInputs, FilterMatrices, creepage, filter_matrices, initial_state, predict, update
from .params import EstimatorParams, WheelsetModel


@dataclass(frozen=True)
class SmoothResult:
    """Filtered and smoothed sequences, n steps.

    x_filtered, x_smoothed : (n, m); P_filtered, P_smoothed : (n, m, m), m the filter states (4, or 5 with
    the acceleration-bias state);
    mu : smoothed traction coefficient (n,) [-]; creepage : smoothed creepage (n,) [-].
    """

    x_filtered: np.ndarray
    P_filtered: np.ndarray
    x_smoothed: np.ndarray
    P_smoothed: np.ndarray
    mu: np.ndarray
    creepage: np.ndarray


def rts(xs: np.ndarray, ps: np.ndarray, xs_prior: np.ndarray, ps_prior: np.ndarray, f: np.ndarray
        ) -> tuple[np.ndarray, np.ndarray]:
    """RTS backward pass.

    Parameters
    ----------
    xs, ps : filtered (posterior) states (n, d) and covariances (n, d, d)
    xs_prior, ps_prior : priors of the same steps (n, d), (n, d, d): ``xs_prior[k]`` predicted from step k-1
    f : transition matrix (d, d), or (n, d, d) one per step (``f[k]`` maps step k to k+1)

    Returns
    -------
    smoothed states (n, d) and covariances (n, d, d)
    """
    n = len(xs)
    fs = np.broadcast_to(f, (n,) + np.shape(f)[-2:])
    xs_s, ps_s = np.array(xs, dtype=float), np.array(ps, dtype=float)
    for k in range(n - 2, -1, -1):
        gain = np.linalg.solve(ps_prior[k + 1].T, (ps[k] @ fs[k].T).T).T
        xs_s[k] = xs[k] + gain @ (xs_s[k + 1] - xs_prior[k + 1])
        ps_s[k] = ps[k] + gain @ (ps_s[k + 1] - ps_prior[k + 1]) @ gain.T
    return xs_s, ps_s


def smooth_sequence(torque: np.ndarray, omega: np.ndarray, speed: np.ndarray, model: WheelsetModel,
                    est: EstimatorParams) -> SmoothResult:
    """Filter then smooth a recorded sequence at the filter rate ``est.dt``.

    Parameters
    ----------
    torque : axle torque feedback per step (n,) [N m] (NaN: the last value held); as online
        (:func:`controller.estimator.step`), the torque of step k drives the prediction from k-1 to k
    omega : wheel speed per step (n,) [rad/s], NaN where no frame arrived
    speed : ground speed per step (n,) [m/s], NaN where no frame arrived; the first finite omega and speed
        set the prior (steps before both are known are filtered from that prior)
    """
    torque, omega, speed = (np.asarray(a, dtype=float) for a in (torque, omega, speed))
    if not torque.shape == omega.shape == speed.shape or torque.ndim != 1:
        raise ShapeError(f"torque, omega, speed: expected equal 1-D shapes, got {torque.shape}, "
                         f"{omega.shape}, {speed.shape}")
    if not (np.isfinite(omega).any() and np.isfinite(speed).any()):
        raise ShapeError("omega, speed: expected at least one finite sample of each")
    mats: FilterMatrices = filter_matrices(model, est)
    x, p = initial_state(model, est, omega=float(omega[np.isfinite(omega)][0]),
                         speed=float(speed[np.isfinite(speed)][0]))
    n, m = len(torque), x.size  # m: 4 states, 5 with the acceleration-bias state
    xs, ps = np.empty((n, m)), np.empty((n, m, m))
    xp, pp = np.empty((n, m)), np.empty((n, m, m))
    held = 0.0
    for k in range(n):
        held = torque[k] if np.isfinite(torque[k]) else held
        if k:
            x, p = predict(x, p, held, mats)
        xp[k], pp[k] = x, p
        inp = EstimatorInputs(torque=held, omega=omega[k] if np.isfinite(omega[k]) else None,
                              speed=speed[k] if np.isfinite(speed[k]) else None)
        x, p = update(x, p, inp, model, est)
        xs[k], ps[k] = x, p
    x_s, p_s = rts(xs, ps, xp, pp, mats.F)
    xi = np.array([creepage(x_s[k], p_s[k], model)[0] for k in range(n)])
    return SmoothResult(x_filtered=xs, P_filtered=ps, x_smoothed=x_s, P_smoothed=p_s, mu=x_s[:, MU], creepage=xi)
