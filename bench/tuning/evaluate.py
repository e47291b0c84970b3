"""One evaluation of a sweep: a candidate parameter set on one scenario, in lockstep, scored from its recording.

:func:`evaluate` is the unit of work the executors ship to worker processes (or Dask workers): a top-level
function of a picklable :class:`EvalTask` returning a :class:`ScenarioScore`. A task carries the candidate's
searched values only (``{"pi.kp": 31.0, ...}``); the worker applies them on top of the controller's defaults
calibrated for the scenario's vehicle (the same defaults ``bench run --controller NAME`` uses), runs the
scenario in lockstep with that controller on the bus (:mod:`bench.baselines`), reads the MCAP recording
back and scores it.

The scores come from :mod:`bench.metrics` when that module is present; until then (and as a fallback) from
:func:`interim_metrics` below -- INTERIM, a small stand-in over :func:`bench.summary.load_trace`, to be
replaced by ``bench.metrics`` once it exists.
"""
from __future__ import annotations

import os
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from plant.errors import BenchError

from .space import with_values

#: the vehicle counts as moving above this radar speed [m/s] (mu error is scored only then)
MOVING_SPEED = 1.0
#: a wheel spin-up spell: true creepage beyond this multiple of the true peak creepage
SPIN_FACTOR = 3.0


@dataclass(frozen=True)
class ScenarioScore:
    """Figures of one run that the objective uses (SI; ratios as fractions).

    Attributes
    ----------
    scenario : scenario name
    utilisation : mean TrueMu / PeakMu over the run [-]
    mean_force : mean tractive force (PlantTruth.CreepForce) [N]
    mu_rms : RMS of MuEstimate - TrueMu while moving [-] (None if never moving)
    spin_spell : longest spell with true creepage > 3 x the true peak creepage [s]
    wall_s : wall time of the run [s] (not compared: equal scores are equal whatever the machine)
    """

    scenario: str
    utilisation: float
    mean_force: float
    mu_rms: float | None
    spin_spell: float
    wall_s: float = field(default=0.0, compare=False)

    def to_dict(self) -> dict[str, float | str | None]:
        return asdict(self)


@dataclass(frozen=True)
class EvalTask:
    """Everything a worker needs: no open files, no live objects; picklable for processes and Dask.

    Attributes
    ----------
    candidate : index of the candidate in the sweep
    scenario : registered scenario name
    values : searched values ``{dotted path: value}`` applied on the calibrated defaults (``None``: none)
    controller : controller name for the controller node (``peak-seeking``; ``oracle`` for the reference)
    duration : simulated seconds (``None``: the scenario's)
    seed : seed of the run's sensor noise
    workdir : directory for the recording (deleted after scoring unless ``keep``)
    keep : keep the MCAP file
    """

    candidate: int
    scenario: str
    values: dict[str, float] | None
    controller: str
    duration: float | None
    seed: int
    workdir: str
    keep: bool = False

    @property
    def path(self) -> Path:
        return Path(self.workdir) / f"c{self.candidate:04d}-{self.scenario}-{self.controller}.mcap"


#: controller name meaning "the node run_scenario builds by itself" (no parameters to pass)
BENCH_DEFAULT = "bench-default"


def _run(task: EvalTask, scenario, codec) -> None:
    """Run ``task`` in lockstep with its controller, recording to ``task.path``."""
    if task.controller == BENCH_DEFAULT and task.values is None:
        from ..lockstep import run_scenario

        run_scenario(scenario, out_path=task.path, seed=task.seed, duration_s=task.duration, codec=codec,
                     extra_metadata={"tuning": {"candidate": task.candidate}})
        return
    try:
        from ..baselines import controller_params, run_with_controller
    except ImportError as err:
        raise BenchError(f"bench tune: controller {task.controller!r} needs the slip controller in the bench's "
                         "controller node (bench.baselines), which is not integrated yet") from err
    params = controller_params(task.controller, scenario.drive, None)
    if task.values:
        params = with_values(params, task.values)
    run_with_controller(scenario, task.controller, out_path=task.path, seed=task.seed, duration_s=task.duration,
                        codec=codec, params=params)


def evaluate(task: EvalTask) -> ScenarioScore:
    """Run ``task`` in lockstep and score its recording (the worker function; deterministic per task)."""
    import time

    from ..codec import Codec
    from ..scenario import get_scenario

    scenario = get_scenario(task.scenario)
    Path(task.workdir).mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()  # wall time is reported, never used in a decision
    _run(task, scenario, Codec.from_dbc(None))
    try:
        score = score_recording(task.path, scenario=task.scenario)
    finally:
        if not task.keep:
            os.unlink(task.path)
    return ScenarioScore(**{**score.to_dict(), "wall_s": time.perf_counter() - start})


def score_recording(path: str | os.PathLike[str], *, scenario: str) -> ScenarioScore:
    """Score a recording (INTERIM: :func:`interim_metrics` until bench.metrics lands)."""
    return interim_metrics(path, scenario=scenario)


def _spell(t: np.ndarray, flag: np.ndarray) -> float:
    """Longest contiguous stretch of ``flag`` [s] on sample times ``t`` (each sample lasts until the next)."""
    if t.size < 2 or not np.any(flag):
        return 0.0
    dt = np.append(np.diff(t), np.diff(t)[-1])
    best = run = 0.0
    for on, d in zip(flag, dt):
        run = run + d if on else 0.0
        best = max(best, run)
    return float(best)


def interim_metrics(path: str | os.PathLike[str], *, scenario: str) -> ScenarioScore:
    """INTERIM scoring (replaced by bench.metrics once it exists) from the decoded channels of a recording.

    On the PlantTruth times (10 ms): utilisation TrueMu / PeakMu where PeakMu > 1e-3, mean CreepForce, RMS of
    the controller's MuEstimate (AdhesionEstimate, interpolated) minus TrueMu while the radar speed exceeds
    1 m/s, longest spell of TrueCreepage > 3 PeakCreepage (PlantTruthPeak interpolated).
    """
    from ..summary import load_trace

    tr = load_trace(path, messages=("PlantTruth", "PlantTruthPeak", "AdhesionEstimate", "VehicleSpeed"))
    truth, peak = tr.get("PlantTruth"), tr.get("PlantTruthPeak")
    if truth is None or peak is None or truth["t"].size < 2 or peak["t"].size < 2:
        raise BenchError(f"{path}: expected PlantTruth and PlantTruthPeak frames to score the run")
    t = truth["t"]
    peak_mu = np.interp(t, peak["t"], peak["PeakMu"])
    peak_xi = np.interp(t, peak["t"], peak["PeakCreepage"])
    valid = peak_mu > 1e-3
    util = float(np.mean(truth["TrueMu"][valid] / peak_mu[valid])) if np.any(valid) else 0.0
    spin = _spell(t, (peak_xi > 0) & (truth["TrueCreepage"] > SPIN_FACTOR * peak_xi))
    mu_rms = None
    est, vs = tr.get("AdhesionEstimate"), tr.get("VehicleSpeed")
    if est is not None and vs is not None and est["t"].size > 1 and vs["t"].size > 1:
        moving = np.interp(t, vs["t"], vs["GroundSpeed"]) > MOVING_SPEED
        if np.any(moving):
            err = np.interp(t, est["t"], est["MuEstimate"])[moving] - truth["TrueMu"][moving]
            mu_rms = float(np.sqrt(np.mean(err ** 2)))
    return ScenarioScore(scenario=scenario, utilisation=util, mean_force=float(np.mean(truth["CreepForce"])),
                         mu_rms=mu_rms, spin_spell=spin)


def calibrated_base(scenario_name: str):
    """The slip controller's defaults calibrated for the vehicle of ``scenario_name`` (plain defaults until
    bench.baselines exists): what a task's values are applied on."""
    from controller.params import SlipControllerParams

    from ..scenario import get_scenario

    try:
        from ..baselines import calibrated_params
    except ImportError:
        return SlipControllerParams()
    return calibrated_params("peak-seeking", get_scenario(scenario_name).drive)
