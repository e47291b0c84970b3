"""The bench's nodes (bench/nodes/) grouped into the three real-time processes, and their shared options.

- *plant* process: the plant and the driver/scenario node (the world the controller drives: the scenario's
  ``DriverDemand`` and ``RailCondition`` come from there); frames one of them sends reach the other inside the
  process (a CAN controller's own-message reception), everything reaches the bus;
- *controller* process: the controller node;
- *recorder* process: the recorder node, every frame into an MCAP file, finished when the process stops.
"""
from __future__ import annotations

import argparse
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

import can

from ..codec import Codec
from ..dbc import add_dbc_option
from ..nodes.base import Node
from ..scenario import DEFAULT_SCENARIO, Scenario, get_scenario, list_scenarios


@dataclass
class NodeGroup:
    """Several nodes in one process, seen by the real-time loop as one.

    ``handle`` gives a frame to every node; ``tick`` runs each node in order and hands the frames one returns to
    the others of the group before returning them all for the bus; ``close`` calls every node's ``finish``.
    """

    nodes: Sequence[Node]

    def handle(self, message: can.Message) -> None:
        for node in self.nodes:
            node.handle(message)

    def tick(self, t: float) -> list[can.Message]:
        out: list[can.Message] = []
        for node in self.nodes:
            frames = node.tick(t)
            for frame in frames:
                for other in self.nodes:
                    if other is not node:
                        other.handle(frame)
            out.extend(frames)
        return out

    @property
    def bad(self) -> Counter[str]:
        """Frames the nodes discarded, per reason (their ``stats.bad`` summed)."""
        return sum((node.stats.bad for node in self.nodes), Counter())

    def close(self) -> None:
        for node in self.nodes:
            node.finish()


def add_scenario_arguments(parser: argparse.ArgumentParser) -> None:
    """``--scenario``, ``--seed``, ``--law`` and ``--dbc``: what every bench node process must agree on."""
    group = parser.add_argument_group("scenario (give every node of one run the same)")
    group.add_argument("--scenario", default=DEFAULT_SCENARIO.name,
                       help=f"scenario name (default {DEFAULT_SCENARIO.name}; known: {', '.join(list_scenarios())})")
    group.add_argument("--seed", type=int, default=0, help="seed of the plant's sensor noise (default 0)")
    group.add_argument("--law", default=None, help="creep law name (default: the scenario's)")
    add_dbc_option(parser)


def scenario_from_args(args: argparse.Namespace) -> Scenario:
    """The scenario named by :func:`add_scenario_arguments`' options, with ``--law`` applied."""
    scenario = get_scenario(args.scenario)
    return scenario if args.law is None else scenario.with_law(args.law)


def plant_group(scenario: Scenario, *, codec: Codec, seed: int) -> NodeGroup:
    """The plant process's nodes: driver then plant (the lockstep order)."""
    from ..nodes.driver import DriverNode
    from ..nodes.plant_node import PlantNode

    return NodeGroup([DriverNode(scenario, codec=codec), PlantNode(scenario.drive, codec=codec, seed=seed)])


def controller_group(scenario: Scenario, *, codec: Codec) -> NodeGroup:
    """The controller process's node, calibrated for the scenario's vehicle as in the lockstep bench."""
    from controller.creep_pi import CreepPIParams

    from ..nodes.controller_node import ControllerConfig, ControllerNode

    d = scenario.drive
    config = ControllerConfig(pi=CreepPIParams(wheel_radius=d.wheel_radius, max_torque=d.max_torque),
                              inertia=d.inertia, normal_load=2.0 * d.wheel_load)
    return NodeGroup([ControllerNode(config, codec=codec)])


def recorder_group(scenario: Scenario, *, codec: Codec, path: Path, seed: int, dbc_file: Path | None,
                   period: float) -> NodeGroup:
    """The recorder process's node, writing ``path`` (MCAP) with the run's metadata (mode ``realtime``)."""
    from ..lockstep import law_metadata
    from ..nodes.recorder_node import RecorderNode
    from ..recording import McapRecorder, package_versions

    metadata = {
        "run": {"scenario": scenario.name, "seed": int(seed), "mode": "realtime", "recorder_period_s": period},
        "scenario": scenario.metadata(),
        "creep_law": law_metadata(scenario.drive),
        "versions": package_versions(),
    }
    recorder = McapRecorder(path, codec.database, dbc_file=dbc_file, metadata=metadata)
    return NodeGroup([RecorderNode(recorder, codec=codec)])


def add_node_command(subparsers: argparse._SubParsersAction, command: str, *, help: str, description: str,
                     period: float, func: Callable[[argparse.Namespace], int]) -> argparse.ArgumentParser:
    """Add a node subcommand with the bus, pacing and scenario options; returns its parser for more options."""
    from .node_cli import add_node_arguments

    parser = subparsers.add_parser(command, help=help, description=description)
    add_node_arguments(parser, period=period)
    add_scenario_arguments(parser)
    parser.set_defaults(func=func)
    return parser


def run_bench_node(args: argparse.Namespace, *, name: str, build: Callable[[Scenario, Codec], NodeGroup],
                   drain_quiet: float | None = None) -> int:
    """Run the node group ``build(scenario, codec)`` as the command's one real-time node."""
    from .node_cli import run_node_command

    scenario = scenario_from_args(args)
    codec = Codec.from_dbc(args.dbc)
    return run_node_command(args, name=name, drain_quiet=drain_quiet, make_node=lambda: build(scenario, codec))
