"""Simulated time for the lockstep bench: integer nanoseconds, an event queue and periodic timers.

Library code never reads the wall clock (DESIGN.md habit 5): the lockstep runner owns a :class:`SimClock` and
moves it forward event by event; the real-time mode can drive the same nodes from ``time.monotonic``. Times are
integer nanoseconds so that periods of 1, 5, 10 and 20 ms add up without rounding drift and MCAP log times
(integer ns) are exact.
"""
from __future__ import annotations

import heapq
from dataclasses import dataclass, field
from typing import Generic, TypeVar

from plant.errors import ParameterError

NS_PER_S = 1_000_000_000

T = TypeVar("T")


def to_ns(seconds: float) -> int:
    """Seconds (float) -> integer nanoseconds, rounded to the nearest ns."""
    return int(round(float(seconds) * NS_PER_S))


class SimClock:
    """A monotone simulated clock in integer nanoseconds, starting at ``start_ns``.

    Call the instance (or :meth:`now`) for float seconds: it is a drop-in ``time_fn``.
    """

    def __init__(self, start_ns: int = 0) -> None:
        self._now_ns = int(start_ns)

    @property
    def now_ns(self) -> int:
        """Current simulated time [ns]."""
        return self._now_ns

    def now(self) -> float:
        """Current simulated time [s]."""
        return self._now_ns / NS_PER_S

    __call__ = now

    def advance_to(self, t_ns: int) -> None:
        """Move the clock to ``t_ns``; time never runs backwards."""
        if t_ns < self._now_ns:
            raise ParameterError(f"t_ns: expected >= {self._now_ns} ns (the current time), got {t_ns}")
        self._now_ns = int(t_ns)


@dataclass
class EventQueue(Generic[T]):
    """Items ordered by time [ns], ties broken by insertion order (deterministic)."""

    _heap: list[tuple[int, int, T]] = field(default_factory=list)
    _seq: int = 0

    def push(self, t_ns: int, item: T) -> None:
        heapq.heappush(self._heap, (int(t_ns), self._seq, item))
        self._seq += 1

    def peek_time(self) -> int | None:
        """Time of the earliest item [ns], or None when empty."""
        return self._heap[0][0] if self._heap else None

    def pop_due(self, now_ns: int) -> list[T]:
        """Remove and return every item due at or before ``now_ns``, earliest first."""
        out: list[T] = []
        heap = self._heap
        while heap and heap[0][0] <= now_ns:
            out.append(heapq.heappop(heap)[2])
        return out

    def __len__(self) -> int:
        return len(self._heap)


class PeriodicTimer:
    """A timer firing at ``phase_ns + k * period_ns`` (k = 0, 1, ...).

    Parameters
    ----------
    period_ns : int
        Period [ns], > 0.
    phase_ns : int, optional
        Time of the first firing [ns].
    """

    __slots__ = ("period_ns", "next_ns")

    def __init__(self, period_ns: int, *, phase_ns: int = 0) -> None:
        if period_ns <= 0:
            raise ParameterError(f"period_ns: expected > 0 ns, got {period_ns}")
        self.period_ns = int(period_ns)
        self.next_ns = int(phase_ns)

    def fire(self, now_ns: int) -> int:
        """Number of firings due at or before ``now_ns`` (0, 1 or more after a stall); re-arms the timer."""
        if now_ns < self.next_ns:
            return 0
        n = (now_ns - self.next_ns) // self.period_ns + 1
        self.next_ns += n * self.period_ns
        return n
