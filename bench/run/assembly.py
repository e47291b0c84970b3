"""The one assembly: the nodes of a run built from its :class:`bench.run.spec.RunSpec`, in every mode.

Lockstep (:func:`run_lockstep`), the real-time processes (:mod:`bench.realtime.bench_nodes` groups the nodes of
:func:`process_nodes`) and the fault matrix (:mod:`bench.faults.matrix`) all build their driver, controller and
plant here:

- the driver/scenario node plays the resolved scenario's events;
- the controller node runs the spec's controller with :meth:`RunSpec.params` (calibrated for the plant's
  vehicle by :func:`bench.run.controllers.calibrated_params`, overlaid with the spec's parameters);
- the plant node integrates the resolved drive from the scenario's initial state, its sensor noise seeded with
  the spec's seed;
- a node with faults in the spec is seen through a :class:`bench.faults.injection.FaultyNode` seeded with
  :func:`fault_seed`.
"""
from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass

from bench.canbus.codec import Codec
from bench.faults.injection import FaultyNode
from bench.nodes.base import Node
from bench.nodes.controller_node import ControllerConfig, ControllerNode
from bench.nodes.driver import DriverNode
from bench.nodes.plant_node import PlantNode
from bench.nodes.recorder_node import RecorderNode
from bench.recording import McapRecorder
from bench.recording.atomic import OutputClaim
from bench.recording.process import RecorderProcess
from bench.recording.timebase import TimeBase
from bench.run.lockstep import LockstepBench, LockstepResult
from bench.run.manifest import run_metadata
from bench.run.scenario import RailEvent
from bench.run.spec import FAULT_TARGETS, RunSpec
from plant.drive import RailState
from plant.errors import ParameterError


def driver_node(spec: RunSpec, *, codec: Codec) -> DriverNode:
    """The driver/scenario node of ``spec``."""
    return DriverNode(spec.resolved_scenario(), codec=codec)


def controller_node(spec: RunSpec, *, codec: Codec) -> ControllerNode:
    """The controller node of ``spec`` (its controller with :meth:`RunSpec.params`)."""
    if spec.controller is None:
        raise ParameterError("controller: the spec names none (the caller's own node runs the loop)")
    return ControllerNode(ControllerConfig(), codec=codec, controller=spec.controller,
                          controller_params=spec.params())


def plant_node(spec: RunSpec, *, codec: Codec) -> PlantNode:
    """The plant node of ``spec``: its drive from the scenario's initial state, noise seeded with its seed."""
    plan = spec.rail_plan()
    scenario = plan.scenario
    first = next((e for e in scenario.events if isinstance(e, RailEvent)), None)
    rail = {} if first is None or not first.from_library else {"rail": RailState(friction=first.friction, roughness=first.roughness,
                                                       grade=first.grade)}
    return PlantNode(scenario.drive, codec=codec, seed=spec.seed, state=scenario.initial_state(),
                     conditions=plan.drives(), **rail)


def fault_seed(spec: RunSpec, node: str) -> int:
    """Seed of the fault filter on node ``node``'s frames: ``fault_seed`` + 1, 2, 3 for Driver, Controller,
    Plant (distinct draws per node)."""
    return spec.fault_seed + 1 + FAULT_TARGETS.index(node)


def with_faults(node: Node, spec: RunSpec) -> Node | FaultyNode:
    """``node`` behind a fault filter when the spec has faults on it, else ``node``."""
    faults = spec.faults_of(node.name)
    return FaultyNode(node, faults, seed=fault_seed(spec, node.name)) if faults else node


def lockstep_nodes(spec: RunSpec, *, codec: Codec, controller: Node | None = None) -> list[Node]:
    """Driver, controller (``controller``: the caller's own node instead) and plant, in the order they run at a
    shared instant, each behind its faults."""
    nodes = [driver_node(spec, codec=codec), controller or controller_node(spec, codec=codec),
             plant_node(spec, codec=codec)]
    return [with_faults(node, spec) for node in nodes]


#: the nodes of each real-time process, in the order they run
PROCESSES = {"plant": ("Driver", "Plant"), "controller": ("Controller",)}


def process_nodes(spec: RunSpec, process: str, *, codec: Codec) -> list[Node]:
    """The nodes of the real-time process ``process`` (``plant``: driver then plant; ``controller``)."""
    build = {"Driver": driver_node, "Controller": controller_node, "Plant": plant_node}
    try:
        names = PROCESSES[process]
    except KeyError:
        raise ParameterError(f"process: expected one of {', '.join(PROCESSES)}, got {process!r}") from None
    return [build[name](spec, codec=codec) for name in names]


@dataclass(frozen=True)
class ScenarioRun:
    """A run in lockstep: the bus/node statistics, the recording written and the spec it ran."""

    result: LockstepResult
    path: str
    spec: RunSpec

    @property
    def scenario(self) -> str:
        return self.spec.scenario

    @property
    def seed(self) -> int:
        return self.spec.seed

    @property
    def law(self) -> str:
        """Versioned name of the plant's creep law."""
        return self.spec.drive_params.creep_law.full_name

    @property
    def bad_frames(self) -> int:
        return sum(s.bad_total for s in self.result.nodes.values())


#: shortest run [simulated s] for which run_lockstep writes the recording in a child process by default (the
#: child's start, ~1 s of imports, overlaps the run; shorter runs would wait for it)
RECORDER_PROCESS_MIN_S = 5.0


#: environment variable: "0" keeps run_lockstep's default recorder in the bench's process (e.g. in a test worker
#: whose sibling workers already use the cores: the child's ~0.8 s of imports per run is then pure cost)
RECORDER_PROCESS_ENV = "BENCH_RECORDER_PROCESS"


def _recorder_process_pays(duration_s: float, codec: Codec) -> bool:
    return (duration_s >= RECORDER_PROCESS_MIN_S and codec.source is not None and codec.dbc_map is None
            and multiprocessing.parent_process() is None and (os.cpu_count() or 1) >= 2
            and os.environ.get(RECORDER_PROCESS_ENV, "") != "0")


def run_lockstep(spec: RunSpec, *, out_path, codec: Codec | None = None,
                 progress: Callable[[float], None] | None = None,
                 extra_metadata: Mapping[str, Mapping[str, object]] | None = None,
                 controller: Node | None = None, recorder_process: bool | None = None,
                 live=None) -> ScenarioRun:
    """Run ``spec`` in lockstep (driver, controller, plant and recorder nodes), recording every frame to
    ``out_path`` (MCAP) with the manifest (:func:`bench.run.manifest.run_metadata`, mode ``lockstep``) and
    ``extra_metadata``'s records; the same spec gives a byte-identical file.

    ``controller`` replaces the spec's controller node (a spec with ``controller`` None), e.g. one that sweeps
    its set point (:mod:`bench.diagnose.sweep`). ``recorder_process`` writes the MCAP file in a child process
    (:class:`bench.recording.process.RecorderProcess`: the same bytes, on the other core); None (default) does
    so for runs of at least :data:`RECORDER_PROCESS_MIN_S` simulated seconds started from a main process (not
    from a worker of a pool, whose siblings already use the cores) with a codec loaded from a file, unless the
    environment variable :data:`RECORDER_PROCESS_ENV` is ``"0"``.
    ``live`` (a :class:`bench.recording.live.LiveServer`) serves the recording's channels while it is written
    (in-process recorder then: the server and its pacing live with the run).
    """
    if (controller is None) != (spec.controller is not None):
        raise ParameterError("controller: give a controller node exactly when the spec names no controller")
    dbc_file = spec.dbc_path()
    codec = codec or Codec.from_dbc(dbc_file, dbc_map=spec.dbc_map_path())
    duration = spec.run_duration
    metadata = run_metadata(spec, mode="lockstep", extra=extra_metadata)
    time_base = TimeBase(spec.start_time_ns, "simulated")  # log times: the spec's start + simulated time
    # the DBC file is attached byte for byte (not cantools' regeneration): the spec's, else the one the codec
    # was loaded from; the recorder decodes through the nodes' codec, whose memo holds the frames the receivers
    # just decoded
    if recorder_process is None:
        recorder_process = live is None and _recorder_process_pays(duration, codec)
    if recorder_process and live is not None:
        raise ParameterError("recorder_process: the live view serves from the in-process recorder")
    if recorder_process:
        if codec.source is None or codec.dbc_map is not None:
            raise ParameterError("recorder_process: the recorder process loads the DBC from a file, without a name "
                                 "map; the codec has none or a map (record in this process)")
        recorder = RecorderProcess(out_path, codec.source, attach=dbc_file or codec.source, codec_decode=True,
                                   metadata=metadata, time_base=time_base)
    else:
        recorder = McapRecorder(out_path, codec.database, dbc_file=dbc_file or codec.source, metadata=metadata,
                                decode=lambda message, data: codec.raw_signals(message.frame_id, data), live=live,
                                time_base=time_base)
    nodes = lockstep_nodes(spec, codec=codec, controller=controller)
    recorder_node = RecorderNode(recorder, codec=codec, watched=tuple(nodes))  # + their timeouts and bad frames
    for node in nodes:
        node.events = recorder_node.event  # the one event sink: /events of the recording (and the live view)
    nodes.append(recorder_node)
    try:
        with LockstepBench(nodes) as bench:
            result = bench.run(duration, progress=progress)
    finally:
        recorder.finish()
    path = out_path.final if isinstance(out_path, OutputClaim) else out_path
    return ScenarioRun(result=result, path=str(path), spec=spec)
