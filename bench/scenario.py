"""Scenarios: what the driver demands and what the rail offers over time, a registry of named versions.

A :class:`Scenario` is a versioned name (``default-v1``), a duration, a time-ordered tuple of events
(:class:`DemandEvent`, :class:`RailEvent`) that the driver/scenario node turns into ``DriverDemand`` and
``RailCondition`` frames, and the plant parameters (:class:`plant.drive.DriveParams`). Scenarios are found by
name (:func:`get_scenario`, :func:`list_scenarios`); a suite (``dry-start-v1``, ``adhesion-patch-v1``, ...)
registers more with :func:`register_scenario`.

``default-v1`` (60 s): standstill start at full demand on a dry rail (μ = 0.35); from 20 s to 32 s a
low-adhesion patch (leaves, μ = 0.10); dry again from 32 s to the end. 20 s of dry acceleration shows the
controller holding the set point while the speed rises, the patch shows the creep peak collapse and the
recovery, the remaining 28 s the return to high adhesion at speed (thermal μ falls as speed rises).

The suite (all at full demand, she-thermal law, seeds chosen by the caller):

- ``dry-start-v1`` (20 s): standstill start on a dry rail (μ = 0.35): the creep peak moves from 1.7 % to 1.5 %
  as the speed rises.
- ``adhesion-patch-v1`` (30 s): standstill start, dry (0.35) to 10 s, leaves (0.10) from 10 s to 20 s, dry
  again: the peak collapses by a factor 3.5 and comes back; overshoot and recovery time are measured at 10 s.
- ``wet-to-dry-v1`` (30 s): standstill start on a wet rail (0.15), dry (0.35) from 12 s: the peak creepage
  moves up, a controller must follow it up (a falling-only search stays at the wet optimum).
- ``high-speed-v1`` (20 s): from 45 m/s on a dry rail: the contact is hot (Θ ∝ √v0), μ falls steeply beyond
  the peak, so a fixed creepage set point beyond the peak costs the most here.
- ``long-climb-v1`` (90 s): a heavy train (120 t per driven axle) on a 30 ‰ grade from 10 m/s: a long spell at
  moderate speed with the adhesion fully used, so the wheel tread heats up.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Union

from plant.drive import DriveParams, DriveState
from plant.errors import ParameterError, check_positive, check_range

#: ConditionCode value table of the DBC (can_dbc/README.md)
CONDITION_CODES = {"Dry": 0, "Wet": 1, "Leaves": 2, "Oil": 3, "Sanded": 4}


@dataclass(frozen=True)
class DemandEvent:
    """From ``t`` [s] on, the driver demands ``demand`` of full traction (0..1)."""

    t: float
    demand: float

    def __post_init__(self) -> None:
        check_range("t", self.t, 0.0, unit="s")
        check_range("demand", self.demand, 0.0, 1.0)


@dataclass(frozen=True)
class RailEvent:
    """From ``t`` [s] on, the rail offers friction level ``friction`` [-] (the plant's RailState)."""

    t: float
    friction: float
    roughness: float = 0.3
    condition: str = "Dry"
    grade: float = 0.0  #: [‰], positive uphill

    def __post_init__(self) -> None:
        check_range("t", self.t, 0.0, unit="s")
        check_range("friction", self.friction, 0.0, 1.0, low_inclusive=False)
        check_range("roughness", self.roughness, 0.0, 1.0, low_inclusive=False)
        check_range("grade", self.grade, -100.0, 100.0, unit="‰")
        if self.condition not in CONDITION_CODES:
            raise ParameterError(f"condition: expected one of {sorted(CONDITION_CODES)}, got {self.condition!r}")


Event = Union[DemandEvent, RailEvent]


@dataclass(frozen=True)
class Scenario:
    """A named, versioned test case for the bench.

    Attributes
    ----------
    name : str
        ``<name>-v<version>``.
    duration : float
        Default length of a run [s].
    events : tuple of DemandEvent | RailEvent
        Sorted by time; each holds until the next one of its kind.
    drive : DriveParams
        Plant parameters.
    description : str
    initial_speed : float
        Vehicle speed at the start [m/s]; the wheel starts rolling without creep (omega = v / R), cold.
    """

    name: str
    duration: float
    events: tuple[Event, ...]
    drive: DriveParams = field(default_factory=DriveParams)
    description: str = ""
    initial_speed: float = 0.0

    def __post_init__(self) -> None:
        check_positive("duration", self.duration, unit="s")
        check_range("initial_speed", self.initial_speed, 0.0, 100.0, unit="m/s")
        if "-v" not in self.name:
            raise ParameterError(f"name: expected '<name>-v<version>', got {self.name!r}")
        times = [e.t for e in self.events]
        if times != sorted(times):
            raise ParameterError(f"events: expected sorted by time, got times {times}")

    def with_law(self, law: str) -> "Scenario":
        """The same scenario with another creep law (its default parameters, the drive's law_params dropped)."""
        return replace(self, drive=replace(self.drive, law=law, law_params=()))

    def metadata(self) -> dict[str, str]:
        """Flat string description for recordings."""
        return {"scenario": self.name, "duration_s": repr(self.duration), "description": self.description,
                "initial_speed_m_s": repr(self.initial_speed), "events": "; ".join(repr(e) for e in self.events)}

    def initial_state(self) -> DriveState:
        """The plant's state at t = 0: ``initial_speed`` rolling without creep, cold wheel."""
        v = float(self.initial_speed)
        return DriveState(speed=v, omega=v / self.drive.wheel_radius)


_REGISTRY: dict[str, Scenario] = {}


def register_scenario(scenario: Scenario) -> Scenario:
    """Add ``scenario`` to the registry (a name may be registered once)."""
    if scenario.name in _REGISTRY and _REGISTRY[scenario.name] != scenario:
        raise ParameterError(f"scenario {scenario.name!r} is already registered")
    _REGISTRY[scenario.name] = scenario
    return scenario


def get_scenario(name: str) -> Scenario:
    """The registered scenario ``name``; unknown names raise ParameterError listing the known ones."""
    try:
        return _REGISTRY[name]
    except KeyError:
        raise ParameterError(f"scenario: expected one of {list_scenarios()}, got {name!r}") from None


def list_scenarios() -> list[str]:
    """Registered scenario names, sorted."""
    return sorted(_REGISTRY)


def describe_scenarios() -> str:
    """One line per registered scenario: name, duration, initial speed, description."""
    lines = []
    for name in list_scenarios():
        s = _REGISTRY[name]
        lines.append(f"{name:<20} {s.duration:5.0f} s  from {s.initial_speed:4.1f} m/s  {s.description}")
    return "\n".join(lines)


DEFAULT_SCENARIO = register_scenario(Scenario(
    name="default-v1",
    duration=60.0,
    events=(DemandEvent(0.0, 1.0), RailEvent(0.0, 0.35, condition="Dry"),
            RailEvent(20.0, 0.10, condition="Leaves"), RailEvent(32.0, 0.35, condition="Dry")),
    description="standstill start at full demand on dry rail (mu 0.35), low-adhesion patch (leaves, "
                "mu 0.10) from 20 s to 32 s, dry again to the end",
))


#: the comparison suite (module docstring); ``default-v1`` above stays as it was
SUITE = tuple(register_scenario(s) for s in (
    Scenario(name="dry-start-v1", duration=20.0,
             events=(DemandEvent(0.0, 1.0), RailEvent(0.0, 0.35, condition="Dry")),
             description="standstill start at full demand on dry rail (mu 0.35)"),
    Scenario(name="adhesion-patch-v1", duration=30.0,
             events=(DemandEvent(0.0, 1.0), RailEvent(0.0, 0.35, condition="Dry"),
                     RailEvent(10.0, 0.10, condition="Leaves"), RailEvent(20.0, 0.35, condition="Dry")),
             description="standstill start, dry (mu 0.35), leaves (mu 0.10) from 10 s to 20 s, dry again"),
    Scenario(name="wet-to-dry-v1", duration=30.0,
             events=(DemandEvent(0.0, 1.0), RailEvent(0.0, 0.15, condition="Wet"),
                     RailEvent(12.0, 0.35, condition="Dry")),
             description="standstill start on wet rail (mu 0.15), dry (mu 0.35) from 12 s"),
    Scenario(name="high-speed-v1", duration=20.0, initial_speed=45.0,
             events=(DemandEvent(0.0, 1.0), RailEvent(0.0, 0.35, condition="Dry")),
             description="full demand from 45 m/s on dry rail: hot contact, mu falls steeply beyond the peak"),
    Scenario(name="long-climb-v1", duration=90.0, initial_speed=10.0, drive=DriveParams(mass=120e3),
             events=(DemandEvent(0.0, 1.0), RailEvent(0.0, 0.35, condition="Dry", grade=30.0)),
             description="heavy train (120 t per driven axle) on a 30 permille grade from 10 m/s: the wheel heats"),
))
