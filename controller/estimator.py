"""Kalman estimator of the adhesion in use, the creepage and the local slope of the creep curve.

Design
------
**Adhesion filter** (linear Kalman filter, filterpy). State ``x = [omega, v, mu, mu_dot]``, shape (4,):
wheel angular speed [rad/s], vehicle speed [m/s], traction coefficient in use mu = Fx/N [-] and its rate
[1/s]. The measured axle torque T (motor torque feedback, already lagged by the motor) is the *input*::

    J domega/dt = T - mu N R          (wheel dynamics, the brief's equation)
    M dv/dt     = mu N - R_run(v)     (vehicle: the nominal running resistance of the model, a known input
                                       at the speed estimate; grade and resistance errors: process noise)
    d mu_dot/dt = w,  E[w w] = mu_jerk (adhesion changes as an integrated random walk)

With ``EstimatorParams.accel_bias_noise`` > 0 a fifth state b [m/s^2], a random walk, is the vehicle's
unmodelled deceleration (grade, resistance and mass errors): M dv/dt = mu N - R_run(v) - M b. The white
``accel_noise`` can then be small (a heavy train's speed is smooth), so the radar is averaged for seconds,
without the creepage bias a grade would otherwise give (the model's v running ahead of the train).

Treating mu as a state (instead of mu(xi) through a creep law) keeps the model linear, so a plain
``KalmanFilter`` is exact, needs no creep-law knowledge (the law in the plant is unknown and temperature
dependent), and the same matrices give an exact RTS smoother offline (:mod:`controller.smoother`).
The model is discretised with the matrix exponential (zero-order hold on T) and Van Loan's method for Q.
Wheel speed (every step) and ground speed (radar, slower and noisier) update at their own rates; a step in
which a frame is missing or late is a predict-only step. The filter runs on the wheel-speed and torque
frames' own time base (both arrive one period late); the radar's further latency ``radar_lag`` is
modelled in its measurement row, v(t - lag) ~ v - lag (N/M) mu (linear in the state). The creepage xi = (omega R - v)/max(v, v_reg) is
a function of the state; its variance follows from the gradient (first-order propagation).

**Slope estimate** (:func:`dither_slope_step`, an instrumental-variable estimator on the (xi, mu) pairs of
the adhesion filter). The slip controller dithers its creepage setpoint with a square wave; the slope
s = dmu/dxi is the ratio of exponentially weighted sums (forgetting time ``slope_tau``) of dz dmu and dz dxi
over half-period differences, the known dither dz being the instrument, so the noise of the creepage estimate
and the loop's reaction to it do not bias it. A weak prior (``slope_prior_weight``, ``slope_prior_std``)
regularises the ratio while the sums are empty.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.linalg import expm

from .frozen import build
from .params import EstimatorParams, WheelsetModel

OMEGA, SPEED, MU, MU_DOT, ACCEL_BIAS = range(5)


def import_filterpy() -> None:
    """Import filterpy's Kalman filter now (:func:`kf_predict` becomes filterpy's ``predict``, no wrapper left).

    filterpy.kalman imports its extended filter, which imports scipy.stats: about 2 s of CPU that every
    process importing this module would pay at start-up, the real-time plant and recorder processes included
    (they import it only through the controller calibration of the run spec). So it is imported on first use;
    a real-time controller process calls this while it builds its node, before its first cycle.
    """
    global kf_predict
    from filterpy.kalman import predict

    kf_predict = predict


def kf_predict(x, P, F, Q, u, B):  # noqa: N803 (filterpy's names)
    """filterpy's ``filterpy.kalman.predict``, imported at the first call (:func:`import_filterpy`)."""
    import_filterpy()
    return kf_predict(x, P, F=F, Q=Q, u=u, B=B)


@dataclass(frozen=True)
class FilterMatrices:
    """Discrete model of the adhesion filter: x_{k+1} = F x_k + B T_k + w_k, w ~ N(0, Q).

    F : (n, n), B : (n,) [per N m], Q : (n, n), dt [s]; n = :func:`state_size` (4 or 5).
    H_omega, H_speed : the measurement rows (1, n) of :func:`omega_row` and :func:`speed_row`, read-only
    (:func:`filter_matrices` sets them, so the update need not build them on every step; None: built)
    """

    F: np.ndarray
    B: np.ndarray
    Q: np.ndarray
    dt: float
    H_omega: np.ndarray | None = None
    H_speed: np.ndarray | None = None


@dataclass(frozen=True)
class EstimatorInputs:
    """What arrived during one controller step; ``None`` for a frame that is missing or late.

    torque : axle-referred motor torque feedback [N m] (``None``: the last value is held by the caller)
    omega : wheel angular speed [rad/s]
    speed : ground speed from the radar [m/s]
    """

    torque: float
    omega: float | None = None
    speed: float | None = None


def state_size(est: EstimatorParams) -> int:
    """Length of the state: 4, or 5 with the acceleration-bias state (``est.accel_bias_noise`` > 0)."""
    return 5 if est.accel_bias_noise > 0.0 else 4


def filter_matrices(model: WheelsetModel, est: EstimatorParams) -> FilterMatrices:
    """Discretise the continuous adhesion model (ZOH on the torque, Van Loan for the process noise)."""
    j, r, n, m = model.inertia, model.wheel_radius, model.axle_load, model.vehicle_mass
    k = state_size(est)
    a = np.zeros((k, k))
    a[OMEGA, MU] = -n * r / j
    a[SPEED, MU] = n / m
    a[MU, MU_DOT] = 1.0
    b = np.zeros(k)
    b[OMEGA] = 1.0 / j
    qc = np.diag([(est.sigma_torque / j) ** 2 * est.dt, est.accel_noise, 0.0, est.mu_jerk, est.accel_bias_noise][:k])
    if k == 5:
        a[SPEED, ACCEL_BIAS] = -1.0
    dt = est.dt
    van_loan = np.zeros((2 * k, 2 * k))
    van_loan[:k, :k] = -a
    van_loan[:k, k:] = qc
    van_loan[k:, k:] = a.T
    em = expm(van_loan * dt)
    f = em[k:, k:].T
    q = f @ em[:k, k:]
    q = 0.5 * (q + q.T)
    aug = np.zeros((k + 1, k + 1))
    aug[:k, :k] = a
    aug[:k, k] = b
    bd = expm(aug * dt)[:k, k]
    return FilterMatrices(F=f, B=bd, Q=q, dt=dt, H_omega=_read_only(omega_row(est)),
                          H_speed=_read_only(speed_row(model, est)))


def _read_only(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


def initial_state(model: WheelsetModel, est: EstimatorParams, *, omega: float, speed: float
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Prior (x (n,), P (n, n)) from the first wheel speed and ground speed, mu = ``est.initial_mu``
    (the acceleration bias, when modelled: 0 +- ``est.accel_bias_std``)."""
    k = state_size(est)
    x = np.array([omega, speed, est.initial_mu, 0.0, 0.0][:k])
    p = np.diag([est.sigma_omega ** 2, radar_variance(speed, est), est.initial_mu_std ** 2,
                 est.initial_mu_rate_std ** 2, est.accel_bias_std ** 2][:k])
    return x, p


def reseed(x: np.ndarray, p: np.ndarray, model: WheelsetModel, est: EstimatorParams, *, torque: float
           ) -> tuple[np.ndarray, np.ndarray]:
    """Re-initialise the filter after a sensor fault, so the first fresh measurements take over.

    The wheel speed and vehicle speed keep their (possibly drifted) means as a fallback but get variances
    so large (``est.reseed_std_omega``, ``est.reseed_std_speed``) that the next wheel-speed and ground-speed
    updates replace them; mu is re-seeded quasi-statically from the measured torque, mu = T/(N R) clipped to
    [0, 1] (the wheel's acceleration is small next to it once the torque has been held), with the prior
    std ``est.initial_mu_std``; mu_dot restarts at 0 with std ``est.initial_mu_rate_std``. Cross-covariances are dropped.

    Parameters
    ----------
    x : (n,) state, p : (n, n) covariance before the fault's end (the acceleration bias, a slow grade and
        resistance error, keeps its mean and variance)
    torque : axle torque feedback now [N m]
    """
    mu = float(np.clip(torque / model.adhesion_torque_per_mu, 0.0, 1.0))
    k = state_size(est)
    bias, bias_var = (float(x[ACCEL_BIAS]), float(p[ACCEL_BIAS, ACCEL_BIAS])) if k == 5 else (0.0, 0.0)
    x = np.array([float(x[OMEGA]), float(x[SPEED]), mu, 0.0, bias][:k])     # the bias (grade) carries over
    return x, np.diag([est.reseed_std_omega ** 2, est.reseed_std_speed ** 2, est.initial_mu_std ** 2,
                       est.initial_mu_rate_std ** 2, bias_var][:k])


def radar_variance(speed: float, est: EstimatorParams) -> float:
    """Measurement variance of the ground speed [m^2/s^2]: (sigma_v + sigma_v_rel |v|)^2."""
    return (est.sigma_v + est.sigma_v_rel * abs(speed)) ** 2


def predict(x: np.ndarray, p: np.ndarray, torque: float, mats: FilterMatrices, *,
            model: WheelsetModel | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Pure predict over one step with the torque ``torque`` [N m] held: returns the prior (x, P).

    With ``model``, the nominal running resistance at the speed estimate (:meth:`WheelsetModel.resistance_accel`)
    is a known deceleration held over the step (nothing else depends on v, so it moves v by -a dt only).
    """
    decel = model.resistance_accel(float(x[SPEED])) if model is not None else 0.0
    x, p = plain_predict(x, p, mats.F, mats.Q, float(torque), mats.B)
    if decel:
        x[SPEED] -= decel * mats.dt             # plain_predict's x is a new array
    return x, p


def plain_predict(x: np.ndarray, p: np.ndarray, f: np.ndarray, q: np.ndarray, u: float, b: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray]:
    """filterpy's ``predict(x, P, F=f, Q=q, u=u, B=b)`` (fading memory 1): the same numpy operations in the
    same order, x = F x + B u and P = F P F' + Q, without its generic checks (its factor alpha² = 1 multiplies
    exactly), so the result is bit for bit filterpy's (tested) and the step needs no filterpy import. The products
    are the arrays' ``dot`` methods: numpy's C ``PyArray_MatrixProduct2``, which ``numpy.dot`` calls after its
    ``__array_function__`` dispatch (~0.5 us each)."""
    return f.dot(x) + b.dot(u), f.dot(p).dot(f.T) + q


def update(x: np.ndarray, p: np.ndarray, inputs: EstimatorInputs, model: WheelsetModel, est: EstimatorParams, *,
           mats: FilterMatrices | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Pure measurement update with whichever of wheel speed / ground speed arrived (none: unchanged); the
    measurement rows are those of ``mats`` when it has them (the same numbers)."""
    if inputs.omega is not None:
        h = mats.H_omega if mats is not None and mats.H_omega is not None else omega_row(est)
        x, p = scalar_update(x, p, float(inputs.omega), est.sigma_omega ** 2, h)
    if inputs.speed is not None:
        h = mats.H_speed if mats is not None and mats.H_speed is not None else speed_row(model, est)
        x, p = scalar_update(x, p, float(inputs.speed), radar_variance(inputs.speed, est), h)
    return x, p


def scalar_update(x: np.ndarray, p: np.ndarray, z: float, r: float, h: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray]:
    """filterpy's ``update(x, P, np.array([z]), r, h)`` for one scalar measurement, without its overhead.

    The same numpy operations in the same order (Joseph form P = (I - K H) P (I - K H)' + K r K'), so the
    result is bit for bit filterpy's (tested); only the generic shape handling goes, and filterpy's
    ``linalg.inv`` of the 1x1 innovation covariance becomes ``1.0 / S`` (LAPACK's 1x1 inverse is that one
    correctly rounded division), the innovation's variance and its inverse are numpy scalars instead of 1x1
    arrays (the same roundings; ``dot`` takes either as the same scalar), and the products are the arrays'
    ``dot`` methods (:func:`plain_predict`). ~10 us instead of ~60 us.

    Parameters
    ----------
    x : (n,) state, p : (n, n) covariance, z : measurement, r : its variance, h : (1, n) measurement row
    """
    y = z - h.dot(x)
    ht = h.T
    s = h.dot(p).dot(ht)[0, 0] + r      # a numpy float64: the (1, 1) array's number, numpy's rounding
    k = p.dot(ht).dot(1.0 / s)          # the same daxpy as with the (1, 1) array (numpy's scalar path)
    x = x + k.dot(y)
    i_kh = _identity(x.shape[0]) - k.dot(h)
    return x, i_kh.dot(p).dot(i_kh.T) + (k * r).dot(k.T)


@lru_cache(maxsize=8)
def _identity(n: int) -> np.ndarray:
    """``numpy.eye(n)``, read-only (built once)."""
    return _read_only(np.eye(n))


def omega_row(est: EstimatorParams) -> np.ndarray:
    """Measurement row (1, n) of the wheel speed."""
    h = np.zeros((1, state_size(est)))
    h[0, OMEGA] = 1.0
    return h


def speed_row(model: WheelsetModel, est: EstimatorParams) -> np.ndarray:
    """Measurement row (1, n) of the ground speed: v(t - lag) ~ v - lag (N/M) mu, the radar's extra latency."""
    h = np.zeros((1, state_size(est)))
    h[0, SPEED], h[0, MU] = 1.0, -est.radar_lag * model.axle_load / model.vehicle_mass
    return h


def step(x: np.ndarray, p: np.ndarray, inputs: EstimatorInputs, mats: FilterMatrices, model: WheelsetModel,
         est: EstimatorParams) -> tuple[np.ndarray, np.ndarray]:
    """One filter step: predict with the torque (and the model's running resistance), then update with the
    measurements that arrived."""
    x, p = predict(x, p, inputs.torque, mats, model=model)
    return update(x, p, inputs, model, est, mats=mats)


def small_inv(s: np.ndarray) -> np.ndarray:
    """Inverse of a square matrix ``s`` (m, m): ``1.0 / s`` when m = 1 (what LAPACK's inverse computes for
    it, without its ~15 us of overhead), else ``numpy.linalg.inv`` (filterpy's ``KalmanFilter.inv``)."""
    return 1.0 / s if s.shape == (1, 1) else np.linalg.inv(s)


def clip_scalar(x: float, low: float, high: float) -> float:
    """``numpy.clip`` of one float, without numpy's ~4 us: max with ``low`` first, then min with ``high``
    (``low > high`` gives ``high``), NaN passes through, and a zero equal to a bound keeps its own sign --
    numpy's results, tested bit for bit."""
    x = low if x < low else x
    return high if x > high else x


def creepage(x: np.ndarray, p: np.ndarray, model: WheelsetModel) -> tuple[float, float]:
    """Creepage xi = (omega R - v)/max(|v|, v_reg) [-] of the state and its variance (first order), in Python
    floats (the elements' values: the same IEEE operations as on numpy's scalars)."""
    omega, v = x.item(OMEGA), x.item(SPEED)
    r = model.wheel_radius
    if abs(v) > model.v_reg:
        xi = (omega * r - v) / abs(v)
        g = (r / abs(v), -omega * r / (v * abs(v)))
    else:
        xi = (omega * r - v) / model.v_reg
        g = (r / model.v_reg, -1.0 / model.v_reg)
    var = (g[0] * g[0] * p.item(OMEGA, OMEGA) + 2.0 * g[0] * g[1] * p.item(OMEGA, SPEED)
           + g[1] * g[1] * p.item(SPEED, SPEED))
    return xi, var


class AdhesionEstimator:
    """Thin stateful shell over filterpy's ``KalmanFilter`` with the same model as the pure functions.

    Parameters
    ----------
    model, est : the controller's wheelset model and the filter's noise parameters
    omega, speed : first wheel speed [rad/s] and ground speed [m/s], for the prior
    """

    def __init__(self, model: WheelsetModel, est: EstimatorParams, *, omega: float, speed: float) -> None:
        self.model, self.est = model, est
        mats = filter_matrices(model, est)
        k = state_size(est)
        from filterpy.kalman import KalmanFilter  # on first use (import_filterpy)

        kf = KalmanFilter(dim_x=k, dim_z=1, dim_u=1)
        kf.F, kf.Q, kf.B = mats.F, mats.Q, mats.B.reshape(k, 1)
        kf.inv = small_inv                      # the innovation covariance is 1x1: one division, same bits
        x, p = initial_state(model, est, omega=omega, speed=speed)
        kf.x, kf.P = x.reshape(k, 1), p
        self._kf = kf

    @property
    def x(self) -> np.ndarray:
        """State estimate, shape (n,) (:func:`state_size`)."""
        return self._kf.x.reshape(-1).copy()

    @property
    def P(self) -> np.ndarray:  # noqa: N802 (the Kalman habit)
        """State covariance, shape (n, n)."""
        return self._kf.P.copy()

    def step(self, inputs: EstimatorInputs) -> None:
        """Predict with the torque, update with the measurements that arrived."""
        kf = self._kf
        decel = self.model.resistance_accel(float(kf.x[SPEED, 0]))
        kf.predict(u=np.array([[inputs.torque]]))
        kf.x[SPEED, 0] -= decel * self.est.dt
        if inputs.omega is not None:
            kf.update(np.array([[inputs.omega]]), R=self.est.sigma_omega ** 2, H=omega_row(self.est))
        if inputs.speed is not None:
            kf.update(np.array([[inputs.speed]]), R=radar_variance(inputs.speed, self.est),
                      H=speed_row(self.model, self.est))

    def creepage(self) -> tuple[float, float]:
        """Creepage estimate [-] and its variance."""
        return creepage(self.x, self.P, self.model)


# --- dither slope estimator (instrumental variable) -----------------------------------------------------

@dataclass(frozen=True)
class DitherSlopeState:
    """Instrumental-variable slope estimate from the setpoint dither.

    history : (m, 3) ring of the last m steps' (instrument z, creepage xi, mu); ``head`` indexes the oldest
    count : steps pushed so far (the differences start once the ring is full)
    num, den : exponentially weighted sums of dz dmu and dz dxi [-]
    err : exponentially weighted (weights squared) sum of dz^2 e^2, e = dmu - s dxi, for the spread
    """

    history: np.ndarray
    head: int = 0
    count: int = 0
    num: float = 0.0
    den: float = 0.0
    err: float = 0.0


def dither_lag_steps(dither_period: float, dt: float) -> int:
    """Difference lag m: half a dither period in steps (the instrument's difference is then +-2 z)."""
    return max(1, int(round(0.5 * dither_period / dt)))


def dither_slope_init(lag: int) -> DitherSlopeState:
    """Empty estimator with a ring of ``lag`` steps (:func:`dither_lag_steps`)."""
    return DitherSlopeState(history=np.zeros((lag, 3)))


def dither_slope_step(state: DitherSlopeState, z: float, xi: float, mu: float, est: EstimatorParams, *,
                      active: bool = True) -> DitherSlopeState:
    """Push one step and, when ``active`` (the loop tracks its dithered setpoint), update the sums.

    An inactive step empties the ring: differences are taken only across m consecutive active steps, never
    across a mode change, a saturated torque or a recovery (where xi did not follow the dither).

    The regression dmu = s dxi over the lag-m differences (m = half a dither period, which removes the slow
    drift of the operating point) uses the dither dz as instrument: the creepage estimate's noise, and the
    torque reaction of the loop to that noise, are uncorrelated with the known dither, so
    s = sum(w dz dmu) / sum(w dz dxi) has no errors-in-variables bias (a plain regression of mu on the noisy
    xi is biased negative, the loop turning "xi up" into "mu down"). Weights w = exp(-age/slope_tau).

    Parameters
    ----------
    z : dither component of the creepage reference this step [-] (setpoint times the signed dither)
    xi, mu : creepage and traction coefficient estimates [-]
    """
    if not active:
        return build(DitherSlopeState, {"history": state.history, "head": 0, "count": 0, "num": state.num,
                                        "den": state.den, "err": state.err})
    lag = state.history.shape[0]
    old = state.history[state.head]                 # a view: the state's ring is never written
    history = state.history.copy()
    history[state.head] = (z, xi, mu)
    head, count = (state.head + 1) % lag, state.count + 1
    if count <= lag:
        return build(DitherSlopeState, {"history": history, "head": head, "count": count, "num": state.num,
                                        "den": state.den, "err": state.err})
    dz, dxi, dmu = z - old[0], xi - old[1], mu - old[2]
    lam = _forgetting(est.dt, est.slope_tau)
    s_prev = clip_scalar(_slope_mean(state, est), -est.slope_limit, est.slope_limit)
    e = dmu - s_prev * dxi
    return build(DitherSlopeState, {"history": history, "head": head, "count": count,
                                    "num": lam * state.num + dz * dmu, "den": lam * state.den + dz * dxi,
                                    "err": lam * lam * state.err + (dz * e) ** 2})


@lru_cache(maxsize=16)
def _forgetting(dt: float, tau: float) -> float:
    """The slope sums' factor per step, exp(-dt / tau) (numpy's, computed once)."""
    return float(np.exp(-dt / tau))


def dither_ring_range(state: DitherSlopeState) -> float:
    """Range (max - min) of the creepage estimate over the ring's last m steps [-] (half a dither period of
    consecutive active steps); inf until the ring is full."""
    if state.count < state.history.shape[0]:
        return math.inf
    xi = state.history[:, 1]
    return float(xi.max() - xi.min())


def dither_slope(state: DitherSlopeState, est: EstimatorParams) -> tuple[float, float]:
    """(slope dmu/dxi [-], its standard deviation [-]) of the dither estimator.

    A prior, slope 0 +- ``est.slope_prior_std`` with the weight ``est.slope_prior_weight`` in the units of
    sum(dz dxi), regularises the ratio while the sums are empty. The spread is the IV sandwich
    sqrt(sum w^2 dz^2 e^2) / |sum w dz dxi|, inflated by sqrt(m) for the overlapping lag-m differences.
    """
    w0 = est.slope_prior_weight
    std = np.sqrt(state.err * state.history.shape[0] + (w0 * est.slope_prior_std) ** 2) / abs(state.den + w0)
    return _slope_mean(state, est), float(std)


def _slope_mean(state: DitherSlopeState, est: EstimatorParams) -> float:
    """The slope estimate dmu/dxi [-] of :func:`dither_slope` (without its spread)."""
    return float(state.num / (state.den + est.slope_prior_weight))
