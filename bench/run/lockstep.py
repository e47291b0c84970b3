"""The lockstep runner: every node in one process on a simulated clock, frames through python-can buses.

Each node gets its own python-can ``virtual`` :class:`can.BusABC` on one shared channel (real Bus objects;
frames really travel through them), but python-can's virtual bus delivers instantly and has no bus time, so a
:class:`bench.canbus.busmodel.BusModel` decides when each frame is on the wire and when it reaches the receivers.

One instant ``t`` of the discrete-event loop, in this order (deterministic: nodes in the order given):

1. the frame in flight whose end of frame is ``t`` completes: the runner stamps it with ``t`` (simulated
   seconds), sends it through the sender's Bus (``preserve_timestamps=True``) and every other node receives it
   from its own Bus (python-can filters drop identifiers the node does not consume) and ``handle``\\s it;
2. every node with a timer due at ``t`` runs (``advance``): the frames it returns are queued on the bus model;
3. the bus model arbitrates: if the bus is free, the lowest queued identifier starts.

At the end of the duration, frames still queued or in flight are carried to the receivers (no new frames), so
every frame sent is received. The same nodes, seed and duration give the same frames at the same instants.
"""
from __future__ import annotations

import heapq
import itertools
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import can

from bench.canbus.busmodel import BusModel
from bench.canbus.virtual import lockstep_bus
from bench.clock import NS_PER_S, SimClock, to_ns
from bench.nodes.base import Node, NodeStats
from plant.errors import ParameterError

_CHANNELS = itertools.count()


@dataclass(frozen=True)
class LockstepResult:
    """What a lockstep run did.

    Attributes
    ----------
    duration_s : float
        Simulated time of the run [s] (end of the last scheduled instant; the drain after it not included).
    frames : dict[int, int]
        Frames carried by the bus per arbitration ID.
    busy_s : float
        Time the bus carried bits [s].
    nodes : dict[str, NodeStats]
        Per node: frames sent / received per message, bad frames per reason.
    max_latency_s : dict[int, float]
        Worst queueing + transmission delay per arbitration ID [s].
    """

    duration_s: float
    frames: dict[int, int]
    busy_s: float
    nodes: dict[str, NodeStats]
    max_latency_s: dict[int, float] = field(default_factory=dict)

    @property
    def bus_load(self) -> float:
        """Fraction of the run the bus was busy."""
        return self.busy_s / self.duration_s if self.duration_s > 0 else 0.0

    @property
    def total_frames(self) -> int:
        return sum(self.frames.values())


class LockstepBench:
    """Run nodes in lockstep.

    Parameters
    ----------
    nodes : sequence of Node
        The nodes; their names must be distinct. Order decides who runs first at a shared instant.
    bus_model : BusModel, optional
        Bus timing (500 kbit/s, exact stuffed lengths by default).
    channel : str, optional
        python-can virtual channel name; a fresh private one by default so that benches in one process
        never hear each other.
    on_delivery : callable, optional
        ``on_delivery(transmission)`` for every frame carried (after the receivers handled it).
    """

    def __init__(self, nodes: Sequence[Node], *, bus_model: BusModel | None = None, channel: str | None = None,
                 on_delivery: Callable[..., None] | None = None) -> None:
        names = [n.name for n in nodes]
        if len(set(names)) != len(names):
            raise ParameterError(f"nodes: expected distinct names, got {names}")
        self.nodes = list(nodes)
        self.bus_model = bus_model or BusModel()
        self.channel = channel or f"lockstep-{next(_CHANNELS)}"
        #: channel name received frames carry (and recordings show)
        self.label = channel or "lockstep"
        self.clock = SimClock()
        self._on_delivery = on_delivery
        self._buses: dict[str, can.BusABC] = {}
        self._latency: dict[int, int] = {}
        #: (node index, node, its bus) of the nodes that receive: a frame is read from each of their buses
        self._receivers: list[tuple[int, Node, can.BusABC]] = []
        for i, node in enumerate(self.nodes):
            ids = sorted(getattr(node, "_consumed", {}))
            filters = [{"can_id": i, "can_mask": 0x7FF, "extended": False} for i in ids] or None
            observes = getattr(node, "receives_all", False) or type(node)._observe is not Node._observe
            if observes:
                filters = None
            bus = self._buses[node.name] = lockstep_bus(self.channel, receives=bool(ids) or observes,
                                                        can_filters=filters)
            if bool(ids) or observes:
                self._receivers.append((i, node, bus))
        #: per sender: its bus's send, and (index, recv, handle, next_due_ns) of every other receiving node
        self._routes = {node.name: (self._buses[node.name].send,
                                    [(i, bus.recv, n.handle, n.next_due_ns) for i, n, bus in self._receivers
                                     if n.name != node.name]) for node in self.nodes}

    def close(self) -> None:
        """Shut the buses down (idempotent)."""
        for bus in self._buses.values():
            bus.shutdown()
        self._buses.clear()

    def __enter__(self) -> LockstepBench:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _deliver(self, tx, due: list[int | None], heap: list[tuple[int, int]]) -> None:
        """Carry ``tx`` through the sender's bus to every receiving node; a node that consumed the frame may have
        new timers: its due time is re-read (``due``) and pushed on ``heap``."""
        frame = tx.frame
        frame.timestamp = tx.end_ns / NS_PER_S
        send, receivers = self._routes[tx.sender]
        send(frame)
        label = self.label
        for i, recv, handle, next_due_ns in receivers:
            received = recv(timeout=0)
            if received is not None:
                received.channel = label  # not the private virtual channel name: recordings stay identical
                if handle(received):
                    d = next_due_ns()
                    if d != due[i]:
                        due[i] = d
                        if d is not None:
                            heapq.heappush(heap, (d, i))
        lat = tx.end_ns - tx.queued_ns  # tx.latency_ns
        ident = frame.arbitration_id
        if lat > self._latency.get(ident, -1):
            self._latency[ident] = lat
        if self._on_delivery is not None:
            self._on_delivery(tx)

    def run(self, duration_s: float, *, progress: Callable[[float], None] | None = None,
            progress_every_s: float = 0.5) -> LockstepResult:
        """Run for ``duration_s`` simulated seconds, then drain the bus and call every node's ``finish``.

        ``progress(t)`` is called with the simulated time [s] every ``progress_every_s`` of simulated time.
        Each node's next due time is kept in a heap (re-read after it ran or consumed a frame), so an instant
        costs the nodes due then, not a poll of every node.
        """
        end_ns = to_ns(duration_s)
        if end_ns <= 0:
            raise ParameterError(f"duration_s: expected > 0 s, got {duration_s!r}")
        bus = self.bus_model
        for node in self.nodes:
            node.start(0)
        progress_step = max(1, to_ns(progress_every_s))
        next_progress = progress_step
        due: list[int | None] = [n.next_due_ns() for n in self.nodes]
        heap = [(d, i) for i, d in enumerate(due) if d is not None]
        heapq.heapify(heap)
        clock = self.clock
        now = clock.now_ns
        heappop = heapq.heappop
        while True:
            # the next instant: the earlier of the first node due by end_ns and the bus model's next event
            while heap and heap[0][0] != due[heap[0][1]]:  # an entry superseded by its node's later due time
                heappop(heap)
            t_bus = bus.next_event_ns()
            t = heap[0][0] if heap and heap[0][0] <= end_ns else None
            if t is None or (t_bus is not None and t_bus <= t):
                if t_bus is None:
                    break
                t = t_bus
            if t < now:
                t = now
            clock.advance_to(t)
            now = t
            # the nodes due now, fixed before the delivery (as if polled at the instant's start)
            ready = _pop_ready(heap, due, t) if heap and heap[0][0] <= t <= end_ns else None
            if t_bus is not None and t_bus <= t:
                tx = bus.complete(t)
                if tx is not None:
                    self._deliver(tx, due, heap)
            if ready:
                self._advance(ready, t, due, heap)
            bus.arbitrate(t)
            if progress is not None and t >= next_progress:
                progress(min(t, end_ns) / NS_PER_S)
                next_progress += progress_step
        for node in self.nodes:
            node.finish()
        if progress is not None:
            progress(end_ns / NS_PER_S)
        return LockstepResult(
            duration_s=end_ns / NS_PER_S, frames=dict(sorted(bus.frames.items())), busy_s=bus.busy_ns / NS_PER_S,
            nodes={n.name: n.stats for n in self.nodes},
            max_latency_s={k: v / NS_PER_S for k, v in sorted(self._latency.items())})

    def _advance(self, ready: list[int], t: int, due: list[int | None], heap: list[tuple[int, int]]) -> None:
        """Run the nodes ``ready`` at ``t`` [ns] (in node order, each once), queue their frames on the bus model
        and push their next due times on ``heap``."""
        submit = self.bus_model.submit
        for i in (ready if len(ready) == 1 else sorted(set(ready))):
            node = self.nodes[i]
            for frame in node.advance(t):
                submit(frame, sender=node.name, now_ns=t)
            d = due[i] = node.next_due_ns()
            if d is not None:
                heapq.heappush(heap, (d, i))


def _pop_ready(heap: list[tuple[int, int]], due: list[int | None], t: int) -> list[int]:
    """Pop from ``heap`` the nodes due at or before ``t`` [ns] whose entry is current; their indices."""
    ready = []
    while heap and heap[0][0] <= t:
        d, i = heapq.heappop(heap)
        if d == due[i]:
            ready.append(i)
    return ready
