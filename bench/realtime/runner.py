"""``run_realtime``: plant, controller and recorder as three OS processes on one bus, in phase, for a while.

The offer to ``bench run --realtime``: it calls :func:`run_realtime` and prints :meth:`RealtimeResult.summary`.
"""
from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from plant.errors import ParameterError, check_positive

from .node_cli import BusConfig
from .node_loop import NodeReport
from .processes import NodeProcess, bench_command, stop_all
from .remote_server import RemoteServer

#: seconds between the go line and the common start: time for every node to read it
START_MARGIN = 0.2


@dataclass(frozen=True)
class RealtimeResult:
    """What a real-time run did.

    Attributes
    ----------
    recording : pathlib.Path
        The MCAP file the recorder wrote.
    nodes : dict[str, NodeReport]
        Per process ("plant", "controller", "recorder"): jitter, frames sent and received per ID.
    bus : str
        Interface and channel used.
    """

    recording: Path
    nodes: dict[str, NodeReport]
    bus: str

    @property
    def sent(self) -> dict[int, int]:
        """Frames put on the bus per arbitration ID, by every node together."""
        total: dict[int, int] = {}
        for report in self.nodes.values():
            for ident, n in report.sent.items():
                total[ident] = total.get(ident, 0) + n
        return dict(sorted(total.items()))

    @property
    def lost(self) -> dict[int, int]:
        """Per arbitration ID, frames sent that the recorder did not receive (IDs with losses only)."""
        recorded = self.nodes["recorder"].received
        return {i: n - recorded.get(i, 0) for i, n in self.sent.items() if n != recorded.get(i, 0)}

    def summary(self) -> str:
        lines = [f"recording {self.recording}", f"bus       {self.bus}"]
        lines += [report.summary() for report in self.nodes.values()]
        lost = self.lost
        lines.append(f"frames    {sum(self.sent.values())} sent, "
                     f"{sum(self.nodes['recorder'].received.values())} recorded"
                     + (f", lost per ID {({hex(i): n for i, n in lost.items()})}" if lost else ", none lost"))
        return "\n".join(lines)


def run_realtime(*, duration: float, out: Path, scenario: str | None = None, seed: int = 0, law: str | None = None,
                 dbc: Path | None = None, bus: BusConfig | None = None, workdir: Path | None = None,
                 ready_timeout: float = 60.0, sleep: Callable[[float], None] = time.sleep) -> RealtimeResult:
    """Run the bench in real time: three node processes for ``duration`` [s] of wall time.

    Parameters
    ----------
    duration : float
        Wall-clock seconds from the common start, > 0.
    out : pathlib.Path
        Recording file (``.mcap``; parent directories are created).
    scenario, seed, law, dbc
        Passed to every node (``bench plant/controller/record`` options); the scenario's own by default.
    bus : BusConfig, optional
        The bus; by default a python-can-remote server on 127.0.0.1 (``--interface virtual``) is started for
        the run and stopped after it.
    workdir : pathlib.Path, optional
        Where the nodes' reports and logs go (a temporary directory, removed, by default).
    ready_timeout : float
        Seconds each node has to start and connect.
    sleep : callable
        Waits out the run (injected for tests of the sequencing).

    Returns
    -------
    RealtimeResult
    """
    check_positive("duration", duration, unit="s")
    out = Path(out)
    if out.suffix != ".mcap":
        raise ParameterError(f"out: expected a .mcap file, got {str(out)!r}")
    with tempfile.TemporaryDirectory(prefix="bench-realtime-") as tmp:
        work = Path(workdir) if workdir is not None else Path(tmp)
        work.mkdir(parents=True, exist_ok=True)
        if bus is not None:
            return _run(bus, duration, out, scenario, seed, law, dbc, work, ready_timeout, sleep)
        with RemoteServer(log=work / "can_remote.log") as server:
            return _run(BusConfig("remote", server.url), duration, out, scenario, seed, law, dbc, work,
                        ready_timeout, sleep)


def _run(bus: BusConfig, duration: float, out: Path, scenario: str | None, seed: int, law: str | None,
         dbc: Path | None, work: Path, ready_timeout: float, sleep: Callable[[float], None]) -> RealtimeResult:
    common = [*bus.argv(), "--seed", str(seed)]
    common += [] if scenario is None else ["--scenario", scenario]
    common += [] if law is None else ["--law", law]
    common += [] if dbc is None else ["--dbc", str(dbc)]
    timed = ["--duration", repr(float(duration))]
    recorder = NodeProcess("recorder", bench_command("record", *common, "--out", str(out.parent),
                                                     "--name", out.name), work)
    controller = NodeProcess("controller", bench_command("controller", *common, *timed), work)
    plant = NodeProcess("plant", bench_command("plant", *common, *timed), work)
    nodes = [recorder, controller, plant]
    try:
        for node in nodes:
            node.start(wait_go=True)
        for node in nodes:
            node.wait_ready(ready_timeout)
        start = time.perf_counter() + START_MARGIN
        for node in nodes:
            node.go(start)
        sleep(max(0.0, start + duration - time.perf_counter()))
        for node in (plant, controller):  # they stop on their own at the duration
            if node.wait(timeout=30.0) != 0:
                raise OSError(f"node {node.name} failed (exit code {node.returncode}): {node.log_tail()}")
        if recorder.stop(timeout=30.0) != 0:
            raise OSError(f"node recorder failed (exit code {recorder.returncode}): {recorder.log_tail()}")
    finally:
        stop_all(list(reversed(nodes)))
    return RealtimeResult(recording=out, nodes={n.name: n.report() for n in nodes},
                          bus=f"{bus.interface} {bus.channel}")
