"""The lockstep runner's loop and the bus model's arbitration against their reference versions (the code they
replaced, rebuilt here) on random node sets: the same instants, deliveries, advances and results."""
from __future__ import annotations

import heapq

import can
from hypothesis import given, settings
from hypothesis import strategies as st

from bench.canbus.busmodel import BusModel, Transmission
from bench.canbus.codec import Codec
from bench.clock import NS_PER_S, to_ns
from bench.nodes.base import Node
from bench.run.lockstep import LockstepBench, _pop_ready

CODEC = Codec.from_dbc()
CYCLIC = ["TractionCommand", "WheelSpeed", "VehicleSpeed", "DriverDemand", "AdhesionEstimate", "PlantTruth"]


class _ReferenceBusModel(BusModel):
    """The arbitration before the times table and the named-tuple transmission."""

    def arbitrate(self, now_ns: int) -> Transmission | None:
        if self._current is not None or not self._pending:
            return None
        start = max(now_ns, self._free_ns)
        if start > now_ns:
            return None
        ident, _, queued, frame, sender = heapq.heappop(self._pending)
        bits = self.bits(frame)
        total_ns = self._bit_time_ns(bits)
        end = start + self.wire_ns(frame, bits)
        self._free_ns = start + total_ns
        self.busy_ns += total_ns
        self.frames[ident] += 1
        self._current = Transmission(frame, sender, queued, start, end, bits)
        return self._current


def _next_instant(heap, due, t_bus, end_ns):
    while heap and heap[0][0] != due[heap[0][1]]:
        heapq.heappop(heap)
    t_nodes = heap[0][0] if heap and heap[0][0] <= end_ns else None
    if t_nodes is None:
        return t_bus
    return t_nodes if t_bus is None or t_nodes < t_bus else t_bus


class _ReferenceBench(LockstepBench):
    """The runner's loop before it was written out in ``run``: an instant through the helper, every step
    called at every instant."""

    def run(self, duration_s: float, **_ignored):
        end_ns = to_ns(duration_s)
        bus = self.bus_model
        for node in self.nodes:
            node.start(0)
        due = [n.next_due_ns() for n in self.nodes]
        heap = [(d, i) for i, d in enumerate(due) if d is not None]
        heapq.heapify(heap)
        while (t := _next_instant(heap, due, bus.next_event_ns(), end_ns)) is not None:
            t = max(t, self.clock.now_ns)
            self.clock.advance_to(t)
            ready = _pop_ready(heap, due, t) if t <= end_ns else []
            tx = bus.complete(t)
            if tx is not None:
                self._deliver(tx, due, heap)
            if ready:
                self._advance(ready, t, due, heap)
            bus.arbitrate(t)
        for node in self.nodes:
            node.finish()
        return (end_ns / NS_PER_S, dict(sorted(bus.frames.items())), bus.busy_ns / NS_PER_S,
                {n.name: n.stats for n in self.nodes},
                {k: v / NS_PER_S for k, v in sorted(self._latency.items())})


class _Logged(Node):
    """A node sending its cyclic messages, running a timer of its own that sends an event frame now and then,
    consuming some messages; it logs what it did and when."""

    def __init__(self, name, log, *, cyclic, consumes, period_s, event_every):
        super().__init__(name, codec=CODEC, cyclic=cyclic, consumes=consumes)
        self.log, self._n, self._event_every = log, 0, event_every
        self._every(period_s, self._tick)

    def _tick(self, now_ns):
        self._n += 1
        self.log.append((self.name, "tick", now_ns))
        if self._n % self._event_every == 0:
            self.send("RailCondition", {"FrictionCoefficient": 0.3, "RoughnessFactor": 1.0, "ConditionCode": 1,
                                        "Grade": 0.0})

    def _signals(self, msg_name, now_ns):
        e2e = CODEC.e2e(msg_name).names
        message = CODEC.database.get_message_by_name(msg_name)
        return {s.name: s.minimum + (s.maximum - s.minimum) * ((now_ns // 1000) % 7) / 7
                for s in message.signals if s.name not in e2e and not s.choices} | \
            {s.name: min(s.choices) for s in message.signals if s.choices}

    def _on_frame(self, msg_name, signals, t_ns):
        self.log.append((self.name, msg_name, t_ns, tuple(signals.items())))


class _Listener(Node):
    def __init__(self, log):
        super().__init__("Listener", codec=CODEC)
        self.log = log

    def _observe(self, frame: can.Message) -> None:
        self.log.append(("Listener", frame.arbitration_id, frame.timestamp, bytes(frame.data), frame.channel))


_NODE = st.fixed_dictionaries({
    "cyclic": st.lists(st.sampled_from(CYCLIC), unique=True, max_size=3),
    "consumes": st.lists(st.sampled_from(CYCLIC + ["RailCondition"]), unique=True, max_size=4),
    "period_s": st.sampled_from([0.0007, 0.001, 0.003, 0.0101]),
    "event_every": st.integers(1, 40)})


def _run(bench_class, bus_class, specs, listener, duration_s):
    log: list = []
    nodes = [_Logged(f"n{i}", log, **spec) for i, spec in enumerate(specs)]
    if listener:
        nodes.append(_Listener(log))
    delivered: list = []
    with bench_class(nodes, bus_model=bus_class(), on_delivery=lambda tx: delivered.append(
            (tx.sender, tx.queued_ns, tx.start_ns, tx.end_ns, tx.bits, tx.frame.arbitration_id))) as bench:
        result = bench.run(duration_s)
    if isinstance(result, tuple):
        outcome = result
    else:
        outcome = (result.duration_s, result.frames, result.busy_s, result.nodes, result.max_latency_s)
    return outcome, log, delivered, bench.clock.now_ns


@settings(max_examples=40, deadline=None)
@given(specs=st.lists(_NODE, min_size=1, max_size=4), listener=st.booleans(),
       duration_s=st.sampled_from([0.0049, 0.02, 0.0613]))
def test_the_loop_visits_the_instants_of_the_reference_loop(specs, listener, duration_s) -> None:
    got = _run(LockstepBench, BusModel, specs, listener, duration_s)
    expected = _run(_ReferenceBench, _ReferenceBusModel, specs, listener, duration_s)
    assert got == expected
