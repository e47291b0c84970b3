"""The slip controller's watch on the drive's torsional mode: detect the oscillation, back the set point off.

A torsional drive (motor rotor, shaft, wheelset; docs/drivetrain.md) breaks into self-excited oscillation of
its shaft mode where the creep curve falls steeply beyond the adhesion peak (:mod:`controller.torsion`). The
scheme followed here is the re-adhesion control that reads the torsional vibration of the drive itself in the
motor-side speed signal and lowers the creep set point while it lasts, back toward the rising branch of the
curve where the contact damps the mode: torsional vibration detection in the slip control of three-phase
locomotives (M. Buscher, R. Pfeiffer, H.-J. Schwartz, "Radschlupfregelung für Drehstromlokomotiven",
Elektrische Bahnen 91 (1993) 163-178; described in D. Frylmark, S. Johnsson, "Automatic Slip Control for
Railway Vehicles", master's thesis LiTH-ISY-EX-3402, Linköping University, 2003: cited from the literature on
re-adhesion control, their texts were not at hand here), the detection of the wheelset's torsional
oscillation from the traction motor's signals of V. Dybala, T. Fridrichovský, J. Kalivoda, Vehicles 6(2) (2024)
814-831, doi:10.3390/vehicles6020039 (its introduction read), and the re-adhesion control from the traction
motor's behaviour of Y. Zhao, B. Liang, Vehicle System Dynamics 51(8) (2013) 1173-1185,
doi:10.1080/00423114.2013.788194 (title page only). None of their filters or thresholds were read: the band,
window, level and rates below are this bench's choices (docs/drivetrain.md, "The controller watches the mode",
measures them).

Per controller step (pure :func:`damping_step`, state :class:`DampingState`):

1. the twist rate r = ω_m − ω_w [rad/s], the motor-side encoder (``DriveTorsion.MotorAngularSpeed``,
   axle-referred) minus the wheel encoder: the rigid motion of the drive cancels, the shaft mode remains;
2. a second-order band-pass (resonator, unit gain and zero phase at the mode ``mode_frequency``, quality
   ``quality``) and an exponential mean square over ``window`` s;
3. the oscillation as shaft torque: in the free mode k φ = J_eff ω0² φ and |φ̇| = ω0 |φ|, so the band's RMS
   r_rms gives T_rms = J_eff ω0 r_rms with J_eff = J_m J_w / J (J_m = ``rotor_share`` J, J the model's
   inertia); its ratio to the measured torque |T_fb| (at least ``torque_floor``) is the quantity that
   ``bench compare``'s ``torsional_rms_ratio`` measures from the bench-only shaft torque;
4. the answer: while the ratio exceeds ``level`` the factor g on the creepage set point falls at
   ``backoff_rate`` (g ← g e^(−rate dt), down to ``factor_min``); once it is below ``release`` x level, g
   returns to 1 at ``recover_rate`` [1/s]. The PI holds g x the searched set point; the search itself is
   untouched, so g = 1 (no oscillation, or a rigid axle) leaves the controller as it was, bit for bit.

The adhesion filter keeps the wheel encoder by default. With both encoders, :func:`centre_speed` can give it
the speed of the drive's centre of inertia instead, ω_w + (J_m/J)(ω_m − ω_w) (``centre_speed``): its momentum
obeys J dω_c/dt = T − T_s + T_s − 2 F R = T − 2 F R, exactly the filter's rigid model, and the shaft mode
(zero momentum) is absent from it. That is why it is not the default: the slip loop then no longer sees the
wheelset's slip in a burst of stick-slip, only the watch does. On stick-slip-v1 with the search pinned beyond
the peak (8.5-9 %) and no back-off, the centre speed left the drive in stick-slip for 5.1 of the 6 s (shaft
torque RMS 213 % of its mean), the wheel speed 30 % in bursts of 0.2-0.3 s: there the filter reads the
wheelset's swing (creepage estimate 2-10 %, mu 0-0.9 in one burst), the loop leaves PeakSeeking for Adhesion
and the wheel re-adheres. With the centre speed every burst of a correctly bounded search that overshoots the
peak lasts until the back-off ends it, and the back-off costs force for seconds (its recovery at
``recover_rate`` is slow, and the search climbs on meanwhile): peak-seeking on stick-slip-v1 kept 88.90 kN
(seed 0) and missed the oscillation targets on seed 3 (RMS 41 %, a 1.6 s spell), against 91.94 kN (seed 0)
and an RMS of 2.5 % (seed 3) with the wheel speed (docs/drivetrain.md, "On stick-slip-v1").
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

from plant.errors import ParameterError, check_range


@dataclass(frozen=True)
class TorsionDampingParams:
    """The torsional-oscillation watch of the slip controller (module docstring).

    Parameters
    ----------
    mode_frequency : free shaft mode f0 [Hz] of the nominal drive (the bench calibrates it from the run's
        drivetrain, :func:`plant.drive.torsion.free_mode_frequency`; 60.3 Hz for torsional-v1)
    rotor_share : J_m / J, the rotor's part of the axle-referred inertia [-] (0.8 for torsional-v1)
    quality : Q of the band-pass around f0 [-]; 2: the band (-3 dB) 53-67 Hz for 60.3 Hz at the 5 ms step
        (the unstable mode beyond the peak is the free mode; the rail moves it only where it damps it)
    window : time constant of the mean square [s]; 0.05 s: three periods of a 60 Hz mode
    level : oscillation RMS over the measured torque above which the set point backs off [-]; 0.05, half the
        10 % the issue sets as the target for the whole run (a choice, no source)
    release : the factor recovers once the ratio is below release x level [-]
    backoff_rate : fall rate of the set point factor while oscillating [1/s]; 4 1/s outruns the growth of the
        mode beyond the peak (+2.5 ... +4.3 1/s on Polach's dry curve at 5-10 m/s, docs/drivetrain.md)
    recover_rate : rise rate of the factor back to 1 [1/s]
    factor_min : the lowest set point factor [-]
    torque_floor : smallest torque the ratio is taken to [N m] (near zero torque there is no mean to compare)
    centre_speed : the adhesion filter takes the drive's centre-of-inertia speed instead of the wheel
        encoder's; off by default: it hides the wheelset's slip in a burst from the loop (module docstring)
    enabled : False: the watch runs (for the record) but never backs off, and the filter takes the wheel speed
    """

    mode_frequency: float = 60.3
    rotor_share: float = 0.8
    quality: float = 2.0
    window: float = 0.05
    level: float = 0.05
    release: float = 0.5
    backoff_rate: float = 4.0
    recover_rate: float = 0.1
    factor_min: float = 0.5
    torque_floor: float = 1000.0
    centre_speed: bool = False
    enabled: bool = True

    def __post_init__(self) -> None:
        for name, low, high, unit in (("mode_frequency", 1.0, 1e4, "Hz"), ("rotor_share", 0.01, 0.99, ""),
                                      ("quality", 0.5, 50.0, ""), ("window", 1e-3, 10.0, "s"),
                                      ("level", 1e-4, 10.0, ""), ("release", 0.0, 1.0, ""),
                                      ("backoff_rate", 0.0, 1e3, "1/s"), ("recover_rate", 0.0, 1e3, "1/s"),
                                      ("factor_min", 0.05, 1.0, ""), ("torque_floor", 1.0, 1e7, "N m")):
            check_range(name, getattr(self, name), low, high, unit=unit)

    def check_step(self, dt: float) -> None:
        """Raise ParameterError unless the mode lies below the controller's Nyquist rate 1/(2 ``dt``) [Hz]."""
        if not self.mode_frequency < 0.5 / dt:
            raise ParameterError(f"torsion.mode_frequency: expected below the controller's Nyquist rate "
                                 f"{0.5 / dt:g} Hz (step {dt:g} s), got {self.mode_frequency!r}")


class DampingState(NamedTuple):
    """The band-pass's two delay states [rad/s], the mean square of its output [rad^2/s^2], the set point
    factor g [-] and the last oscillation ratio [-]."""

    z1: float = 0.0
    z2: float = 0.0
    mean_square: float = 0.0
    factor: float = 1.0
    ratio: float = 0.0


class BandPass(NamedTuple):
    """Normalised biquad coefficients (b0, b2 = -b0, a1, a2; b1 = 0) of the resonator band-pass."""

    b0: float
    a1: float
    a2: float


def band_pass(frequency: float, quality: float, dt: float) -> BandPass:
    """The band-pass of unit gain and zero phase at ``frequency`` [Hz], quality ``quality`` [-], sampled every
    ``dt`` [s] (the bilinear-transform resonator of R. Bristow-Johnson's Audio EQ Cookbook, "BPF, constant 0 dB
    peak gain")."""
    w0 = 2.0 * math.pi * frequency * dt
    alpha = math.sin(w0) / (2.0 * quality)
    a0 = 1.0 + alpha
    return BandPass(alpha / a0, -2.0 * math.cos(w0) / a0, (1.0 - alpha) / a0)


def torque_per_twist_rate(params: TorsionDampingParams, inertia: float) -> float:
    """J_eff ω0 [N m per rad/s]: the shaft torque amplitude per unit twist-rate amplitude in the free mode, for
    a drive of axle-referred ``inertia`` J [kg m^2]."""
    share = params.rotor_share
    return share * (1.0 - share) * inertia * 2.0 * math.pi * params.mode_frequency


def centre_speed(wheel_speed: float, motor_speed: float, params: TorsionDampingParams) -> float:
    """The drive's centre-of-inertia speed ω_w + (J_m/J)(ω_m − ω_w) [rad/s] from the wheel and the
    axle-referred motor speed [rad/s]."""
    return wheel_speed + params.rotor_share * (motor_speed - wheel_speed)


def damping_step(state: DampingState, wheel_speed: float | None, motor_speed: float | None, torque: float,
                 params: TorsionDampingParams, *, inertia: float, dt: float) -> DampingState:
    """One controller step of the watch (module docstring): the twist rate ``motor_speed`` − ``wheel_speed``
    [rad/s] through the band-pass, its mean square, the ratio to the measured ``torque`` [N m] and the set
    point factor. ``inertia``: J of the controller's model [kg m^2]; ``dt``: the step [s]. Without one of the
    speeds (a frame missing) the filter holds and the factor follows the last ratio."""
    z1, z2, ms = state.z1, state.z2, state.mean_square
    if wheel_speed is not None and motor_speed is not None:
        bp = band_pass(params.mode_frequency, params.quality, dt)
        x = motor_speed - wheel_speed
        y = bp.b0 * x + z1
        z1, z2 = -bp.a1 * y + z2, -bp.b0 * x - bp.a2 * y
        ms += (1.0 - math.exp(-dt / params.window)) * (y * y - ms)
    ratio = torque_per_twist_rate(params, inertia) * math.sqrt(ms) / max(abs(torque), params.torque_floor)
    factor = state.factor
    if params.enabled and ratio > params.level:
        factor = max(params.factor_min, factor * math.exp(-params.backoff_rate * dt))
    elif ratio < params.release * params.level:
        factor = min(1.0, factor + params.recover_rate * dt)
    return DampingState(z1, z2, ms, factor, ratio)


__all__ = ["BandPass", "DampingState", "TorsionDampingParams", "band_pass", "centre_speed", "damping_step",
           "torque_per_twist_rate"]
