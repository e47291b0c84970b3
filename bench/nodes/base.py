"""The node base class: generic receive checks and periodic transmission; subclasses add the physics.

Public methods do the generic work and call private hooks for the specific (DESIGN.md habit 4, python-can's
``recv()`` / ``_recv_internal()``):

- :meth:`Node.handle` takes a received :class:`can.Message`, ignores identifiers the node does not consume,
  decodes it with the codec, checks the E2E CRC and the alive counter, then the content
  (:meth:`Node._plausible`; bad frames are counted per reason and discarded) and hands the signals of good
  frames to :meth:`Node._on_frame`;
- :meth:`Node.advance` (or :meth:`Node.tick` with float seconds, the real-time loop's calling convention) runs
  the node's timers due by then -- internal work registered with :meth:`Node._every` (e.g. the plant's 1 ms
  step) and the periodic transmission of each cyclic message at its DBC ``GenMsgCycleTime`` -- and returns the
  frames to transmit, encoded with alive counter and CRC.

Supervision (fail-safe): every consumed message with a ``GenMsgCycleTime`` is supervised with a timeout of
``timeout_factor`` (3 by default) times its cycle time. :meth:`Node.fresh` says whether a good frame of it
arrived within that time; the fresh -> stale transitions are counted in ``stats.timeouts`` and announced to
:meth:`Node._on_timeout`, the return of frames to :meth:`Node._on_recover` (checked at every :meth:`advance`
and every good frame). Subclasses decide the safe reaction (the plant drops its torque, the controller holds
torque down).

Events (:mod:`bench.nodes.events`): the timeouts and their end, each discarded frame with its reason, and what
subclasses report (:meth:`Node._event`: the controller's state changes) go to :attr:`Node.events` when set.

A node holds no reference to any other node and no bus: whoever runs it moves frames between ``advance`` and
``handle``. Times are integer nanoseconds of the runner's clock (simulated in lockstep).
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

import can

from bench.canbus.codec import Codec, FrameError
from bench.canbus.dbc import cycle_time_s
from bench.canbus.e2e import AliveCounters, ReceiveChecker
from bench.clock import NS_PER_S, EventQueue, PeriodicTimer, to_ns
from bench.nodes.events import EventSink, Level, NodeEvent
from plant.errors import ParameterError, check_positive, check_range

#: default supervision timeout in multiples of a message's cycle time
DEFAULT_TIMEOUT_FACTOR = 3.0


@dataclass
class NodeStats:
    """What a node sent and received, per message name; bad frames per reason."""

    sent: Counter[str] = field(default_factory=Counter)
    received: Counter[str] = field(default_factory=Counter)
    bad: Counter[str] = field(default_factory=Counter)
    #: fresh -> stale transitions of supervised consumed messages, per message name
    timeouts: Counter[str] = field(default_factory=Counter)

    @property
    def bad_total(self) -> int:
        return sum(self.bad.values())


def supervision_metadata(nodes) -> dict[str, dict[str, dict[str, int]]]:
    """The metadata record ``supervision`` of a recording: per node, timeouts per consumed message and bad
    frames (discarded) per reason."""
    return {n.name: {"timeouts": dict(n.stats.timeouts), "bad": dict(n.stats.bad)} for n in nodes}


class Node:
    """Base of every bench node.

    Parameters
    ----------
    name : str
        Node name (the DBC's node name is a good choice: ``Plant``, ``Controller``...).
    codec : bench.canbus.codec.Codec
        Encoder/decoder of the bench DBC.
    cyclic : sequence of str
        Messages this node transmits periodically at their ``GenMsgCycleTime``; their signals come from
        :meth:`_signals`.
    consumes : sequence of str
        Messages this node takes from the bus; others are ignored by :meth:`handle` (not counted as bad).
    timeout_factor : float
        Supervision timeout of each consumed cyclic message, in multiples of its ``GenMsgCycleTime`` (> 1).
    """

    def __init__(self, name: str, *, codec: Codec, cyclic: Sequence[str] = (),
                 consumes: Sequence[str] = (), timeout_factor: float = DEFAULT_TIMEOUT_FACTOR) -> None:
        self.name = name
        self.codec = codec
        self.stats = NodeStats()
        #: where the node's events go (:mod:`bench.nodes.events`); None: not reported
        self.events: EventSink | None = None
        self._outbox: list[can.Message] = []
        self._counters = AliveCounters()
        self._timers: list[tuple[PeriodicTimer, Callable[[int], None]]] = []
        self._oneshots: EventQueue[Callable[[int], None]] = EventQueue()
        self._started = False
        self._now_ns = 0
        #: next_due_ns() as of the last advance (None: to be computed; timers change only in advance, start,
        #: _every and _at, which reset it)
        self._due: tuple[int | None] | None = None
        db = codec.database
        self._consumed: dict[int, str] = {}
        for msg_name in consumes:
            self._consumed[db.get_message_by_name(msg_name).frame_id] = msg_name
        self.checker = ReceiveChecker()
        #: whether the class hooks every received frame (overrides :meth:`_observe`: not called otherwise)
        self._observes = type(self)._observe is not Node._observe
        check_range("timeout_factor", timeout_factor, 1.0, 1000.0, low_inclusive=False)
        self.timeout_factor = float(timeout_factor)
        #: supervised message -> timeout [ns]; last good frame [ns]; whether it was fresh at the last check
        self._timeout_ns: dict[str, int] = {}
        self._last_rx_ns: dict[str, int] = {}
        self._fresh_state: dict[str, bool] = {}
        #: message -> signal -> (minimum, maximum) of the DBC, filled by saturated()
        self._ranges: dict[str, dict[str, tuple[float | None, float | None]]] = {}
        #: no fresh supervised message can be stale at or before this instant [ns] (a lower bound of the
        #: earliest last good frame + timeout; -1: to be computed)
        self._quiet_until_ns = -1
        for msg_name in consumes:
            cycle = cycle_time_s(db.get_message_by_name(msg_name))
            if cycle is not None:
                self.supervise(msg_name, timeout_factor * cycle)
        self._send_cyclic(*cyclic)

    # -- supervision -----------------------------------------------------------------------------------
    def supervise(self, msg_name: str, timeout_s: float) -> None:
        """Supervise the consumed message ``msg_name`` with a timeout of ``timeout_s`` [s] (replaces the
        default ``timeout_factor`` x cycle time)."""
        if msg_name not in self._consumed.values():
            raise ParameterError(f"supervise: {msg_name!r} is not consumed by {self.name} "
                                 f"(consumed: {sorted(self._consumed.values())})")
        check_positive("timeout_s", timeout_s, unit="s")
        self._timeout_ns[msg_name] = to_ns(timeout_s)
        self._fresh_state.setdefault(msg_name, False)
        self._quiet_until_ns = -1

    def timeout_s(self, msg_name: str) -> float:
        """Supervision timeout of ``msg_name`` [s]."""
        return self._timeout_ns[msg_name] / NS_PER_S

    def fresh(self, msg_name: str, now_ns: int) -> bool:
        """Whether a good frame of the supervised ``msg_name`` arrived at most its timeout before ``now_ns``
        (False before the first one)."""
        last = self._last_rx_ns.get(msg_name)
        return last is not None and now_ns - last <= self._timeout_ns[msg_name]

    def last_received_ns(self, msg_name: str) -> int | None:
        """Arrival of the last good frame of ``msg_name`` [ns], None before the first."""
        return self._last_rx_ns.get(msg_name)

    def _supervise(self, now_ns: int) -> None:
        if now_ns <= self._quiet_until_ns:
            return
        quiet = None
        for msg_name, was_fresh in self._fresh_state.items():
            if not was_fresh:
                continue
            if self.fresh(msg_name, now_ns):
                until = self._last_rx_ns[msg_name] + self._timeout_ns[msg_name]
                quiet = until if quiet is None or until < quiet else quiet
            else:
                self._fresh_state[msg_name] = False
                self.stats.timeouts[msg_name] += 1
                self._event(now_ns, Level.WARNING, f"input timeout: no good {msg_name} for "
                                                   f"{self._timeout_ns[msg_name] / 1e6:g} ms")
                self._on_timeout(msg_name, now_ns)
        self._quiet_until_ns = now_ns if quiet is None else quiet

    # -- scheduling ------------------------------------------------------------------------------------
    def _send_cyclic(self, *names: str) -> None:
        """Transmit each message of ``names`` at its DBC ``GenMsgCycleTime`` from the start on (subclasses
        that must run internal work first at a shared instant register that with :meth:`_every` before)."""
        db = self.codec.database
        for msg_name in names:
            cycle = cycle_time_s(db.get_message_by_name(msg_name))
            if cycle is None:
                raise ParameterError(f"cyclic: message {msg_name} has no GenMsgCycleTime in the DBC")
            self._every(cycle, self._make_sender(msg_name))

    def _make_sender(self, msg_name: str) -> Callable[[int], None]:
        def send(now_ns: int) -> None:
            self.send(msg_name, self._signals(msg_name, now_ns))
        return send

    def _every(self, period_s: float, callback: Callable[[int], None]) -> None:
        """Register ``callback(now_ns)`` to run every ``period_s`` [s] from the start (registration order is
        the order of execution at a shared instant)."""
        self._timers.append((PeriodicTimer(to_ns(period_s)), callback))
        self._due = None

    def _at(self, t_s: float, callback: Callable[[int], None]) -> None:
        """Register ``callback(now_ns)`` to run once at ``t_s`` [s] of the node's time (before the periodic
        timers of the same instant)."""
        self._oneshots.push(to_ns(t_s), callback)
        self._due = None

    def start(self, now_ns: int = 0) -> None:
        """Arm the timers: the first firing of each is at ``now_ns``."""
        for timer, _ in self._timers:
            timer.next_ns = int(now_ns)
        self._now_ns = int(now_ns)
        self._started = True
        self._due = None
        self._on_start(now_ns)

    def next_due_ns(self) -> int | None:
        """Earliest instant a timer of this node fires [ns], None if it has none."""
        cached = self._due
        if cached is not None:
            return cached[0]
        due = None
        for timer, _ in self._timers:
            if due is None or timer.next_ns < due:
                due = timer.next_ns
        once = self._oneshots.peek_time()
        if once is not None:
            due = once if due is None else min(due, once)
        self._due = (due,)
        return due

    def advance(self, now_ns: int) -> list[can.Message]:
        """Run everything due at or before ``now_ns`` [ns]; return the frames to transmit, oldest first."""
        if not self._started:
            self.start(now_ns)
        self._now_ns = now_ns
        self._due = None
        if now_ns > self._quiet_until_ns:  # (else no supervised message can have gone stale)
            self._supervise(now_ns)
        if self._oneshots:
            for callback in self._oneshots.pop_due(now_ns):
                callback(now_ns)
        for timer, callback in self._timers:
            if now_ns >= timer.next_ns and timer.fire(now_ns):
                callback(now_ns)
        out, self._outbox = self._outbox, []
        self._due = None  # the timers moved (a callback may have asked for the due time half-way)
        return out

    def tick(self, t: float) -> list[can.Message]:
        """:meth:`advance` with the time in float seconds (the real-time loop's convention)."""
        return self.advance(to_ns(t))

    # -- transmission ----------------------------------------------------------------------------------
    def saturated(self, msg_name: str, signals: Mapping[str, float]) -> dict[str, float]:
        """``signals`` of message ``msg_name``, each saturated to its DBC range [minimum, maximum] (a NaN becomes
        the minimum): what a sender does with a physical value beyond what the frame can carry."""
        ranges = self._ranges.get(msg_name)
        if ranges is None:
            message = self.codec.database.get_message_by_name(msg_name)
            ranges = self._ranges[msg_name] = {s.name: (s.minimum, s.maximum) for s in message.signals}
        out = {}
        for name, x in signals.items():  # each within [low, high] (None: unbounded); a NaN: low (0.0 if None)
            low, high = ranges[name]
            x = float(x)
            if x != x:
                x = 0.0 if low is None else float(low)
            elif low is not None and x < low:
                x = float(low)
            elif high is not None and x > high:
                x = float(high)
            out[name] = x
        return out

    def send(self, msg_name: str, signals: Mapping[str, float]) -> None:
        """Encode ``msg_name`` with the next alive counter and the CRC and queue it for transmission."""
        counter = self._counters.next(msg_name)
        frame = self.codec.message(msg_name, signals, counter=counter, timestamp=self._now_ns / NS_PER_S)
        self.stats.sent[msg_name] += 1
        self._outbox.append(frame)

    # -- reception -------------------------------------------------------------------------------------
    def handle(self, frame: can.Message) -> bool:
        """Take one received frame: True if it was consumed, False if ignored or discarded as bad."""
        if self._observes:
            self._observe(frame)
        msg_name = self._consumed.get(frame.arbitration_id)
        if msg_name is None:
            return False
        try:
            decoded = self.codec.payload(frame)  # (memoised, shared by the receivers: signals read-only)
        except FrameError:
            return self._discard(msg_name, "undecodable", frame)
        verdict = self.checker.check(decoded)
        if not verdict.accepted:
            return self._discard(msg_name, verdict.status.value, frame)
        t_ns = to_ns(frame.timestamp)
        signals = decoded.signals
        if not self._plausible(msg_name, signals, t_ns, decoded.counter):
            return self._discard(msg_name, "implausible", frame)
        self.stats.received[msg_name] += 1
        if msg_name in self._timeout_ns:
            self._last_rx_ns[msg_name] = t_ns
            if not self._fresh_state[msg_name]:
                self._fresh_state[msg_name] = True
                self._quiet_until_ns = min(self._quiet_until_ns, t_ns + self._timeout_ns[msg_name])
                if self.stats.timeouts[msg_name]:
                    self._event(t_ns, Level.INFO, f"input back: good {msg_name} after a timeout")
                self._on_recover(msg_name, t_ns)
        self._on_frame(msg_name, signals, t_ns)
        return True

    def _discard(self, msg_name: str, reason: str, frame: can.Message) -> bool:
        """Count and report a bad frame of ``msg_name`` discarded for ``reason``; returns False (not consumed)."""
        self.stats.bad[reason] += 1
        self._event(to_ns(frame.timestamp), Level.WARNING, f"discarded {msg_name}: {reason}")
        return False

    def _event(self, t_ns: int, level: Level, message: str) -> None:
        """Report an event of this node at ``t_ns`` [ns] to :attr:`events` (nothing when it is None)."""
        if self.events is not None:
            self.events(NodeEvent(int(t_ns), level, self.name, message))

    # -- hooks -----------------------------------------------------------------------------------------
    def _on_start(self, now_ns: int) -> None:
        """Hook: the node starts at ``now_ns``."""

    def _on_timeout(self, msg_name: str, now_ns: int) -> None:
        """Hook: the supervised ``msg_name`` went stale (no good frame for its timeout) at ``now_ns``."""

    def _on_recover(self, msg_name: str, t_ns: int) -> None:
        """Hook: a good frame of the supervised ``msg_name`` arrived at ``t_ns`` while it was stale (or for
        the first time)."""

    def _observe(self, frame: can.Message) -> None:
        """Hook: every frame received, before any check (the recorder writes it here; called only when a
        subclass overrides it)."""

    def _plausible(self, msg_name: str, signals: Mapping[str, float], t_ns: int, counter: int) -> bool:
        """Hook: whether the content of a frame that passed the E2E checks (alive ``counter``) is physically
        possible (False: it is discarded, counted as ``implausible``, as if it had not arrived); True by
        default."""
        return True

    def _on_frame(self, msg_name: str, signals: Mapping[str, float], t_ns: int) -> None:
        """Hook: a good frame of a consumed message (signals in physical units: a read-only mapping, shared by
        the receivers of the same bytes), received at ``t_ns``."""

    def _signals(self, msg_name: str, now_ns: int) -> Mapping[str, float]:
        """Hook: the signals (without CRC and Counter) of the cyclic message ``msg_name`` at ``now_ns``."""
        raise NotImplementedError(f"{type(self).__name__} sends {msg_name} but does not define _signals")

    def finish(self) -> None:
        """Hook: the run is over (the recorder closes its file)."""

