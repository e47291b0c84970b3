"""python-can ``virtual`` buses for the lockstep bench: a single-thread receive queue, and a transmit-only bus.

python-can's :class:`can.interfaces.virtual.VirtualBus` copies every frame sent on a channel into the receive
queue of every other bus on it (a :class:`queue.Queue`: a lock and two conditions per put and get, made for
threads the lockstep bench does not have).

- :class:`LockstepVirtualBus` is a ``VirtualBus`` whose receive queue is a :class:`queue.SimpleQueue` (the C
  queue of the standard library, unbounded, also thread-safe): each put and get is a C call. Its ``send`` is
  python-can's but for the copy per receiver: ``copy.deepcopy(msg)`` of a :class:`can.Message` is its class's
  ``__deepcopy__`` with a fresh memo, called here without the generic dispatch (the same copy). Its ``recv``
  with ``timeout=0`` (the lockstep runner's poll) is python-can's ``BusABC.recv`` for that timeout without its
  clock arithmetic: one look at the queue, python-can's own filter check, the same log record; other timeouts
  go to python-can's ``recv`` unchanged.
- :class:`TransmitOnlyVirtualBus` is a ``VirtualBus`` on the same channel whose own receive queue is taken off
  the channel, for a node that consumes and observes nothing (the driver/scenario node): its :meth:`send`
  reaches every other bus exactly as before, nobody's frames are copied to it, and :meth:`recv` finds nothing.
"""
from __future__ import annotations

import queue
import time
from copy import deepcopy
from functools import partial
from typing import Any

import can
from can.bus import LOG, BusABC
from can.interfaces.virtual import VirtualBus, channels, channels_lock


class LockstepVirtualBus(VirtualBus):
    """A :class:`~can.interfaces.virtual.VirtualBus` receiving into a :class:`queue.SimpleQueue`.

    Parameters are those of ``VirtualBus``; ``rx_queue_size`` is refused (the queue is unbounded).
    """

    def __init__(self, channel: Any = "channel-0", **kwargs: Any) -> None:
        if kwargs.get("rx_queue_size"):
            raise can.CanInterfaceNotImplementedError("a lockstep virtual bus has an unbounded receive queue")
        super().__init__(channel=channel, **kwargs)
        fast: queue.SimpleQueue[can.Message] = queue.SimpleQueue()
        with channels_lock:  # python-can's lock over its channel table: the queue is swapped in place
            self.channel[self.channel.index(self.queue)] = fast
            self.queue = fast  # type: ignore[assignment]

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        # VirtualBus.send, the copy made by the message's __deepcopy__ directly (what copy.deepcopy calls)
        if not self._open:
            self._check_if_open()  # raises
        timestamp = msg.timestamp if self.preserve_timestamps else time.time()
        own, channel_id, own_too = self.queue, self.channel_id, self.receive_own_messages
        # copy.deepcopy(msg) finds no copier for a message class in its table of built-in types and calls its
        # __deepcopy__ with a fresh memo
        copier = msg.__deepcopy__ if isinstance(msg, can.Message) else partial(deepcopy, msg)
        all_sent = True
        for bus_queue in self.channel:
            if bus_queue is own and not own_too:
                continue
            msg_copy = copier({})
            msg_copy.timestamp = timestamp
            msg_copy.channel = channel_id
            msg_copy.is_rx = bus_queue is not own
            try:
                bus_queue.put(msg_copy, block=True, timeout=timeout)
            except queue.Full:
                all_sent = False
        if not all_sent:
            raise can.CanOperationError("Could not send message to one or more recipients")

    def recv(self, timeout: float | None = None) -> can.Message | None:
        if timeout != 0:
            return super().recv(timeout)
        # BusABC.recv(timeout=0): one message off the queue, returned if it passes the filters, else None (its
        # time left is then 0 - elapsed <= 0); a can.Message is always true (__bool__)
        if not self._open:
            self._check_if_open()  # raises
        try:
            msg = self.queue.get(block=False)
        except queue.Empty:
            return None
        if self._matches_filters(msg):
            if LOG.isEnabledFor(self.RECV_LOGGING_LEVEL):
                LOG.log(self.RECV_LOGGING_LEVEL, "Received: %s", msg)
            return msg
        return None


class TransmitOnlyVirtualBus(LockstepVirtualBus):
    """A :class:`LockstepVirtualBus` that transmits on ``channel`` and receives nothing.

    Parameters are those of ``VirtualBus`` (``receive_own_messages`` is refused: there is no receive queue).
    """

    def __init__(self, channel: Any = "channel-0", **kwargs: Any) -> None:
        if kwargs.get("receive_own_messages"):
            raise can.CanInterfaceNotImplementedError("a transmit-only bus cannot receive its own messages")
        super().__init__(channel=channel, **kwargs)
        with channels_lock:  # python-can's lock over its channel table: the queue leaves the channel's list
            self.channel.remove(self.queue)

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        # the channel's list is dropped by python-can when its last receiver leaves and made anew by the next
        # one: send to the current list
        self.channel = channels.get(self.channel_id, self.channel)
        super().send(msg, timeout)

    def shutdown(self) -> None:
        # not VirtualBus.shutdown: this bus's queue is on no channel list to remove it from
        BusABC.shutdown(self)
        self._open = False


def lockstep_bus(channel: str, *, receives: bool, can_filters: list[dict[str, Any]] | None) -> can.BusABC:
    """One node's bus on ``channel``: a :class:`LockstepVirtualBus` keeping the frames' timestamps, filtered by
    ``can_filters``, or a :class:`TransmitOnlyVirtualBus` when the node ``receives`` nothing."""
    cls = LockstepVirtualBus if receives else TransmitOnlyVirtualBus
    return cls(channel=channel, preserve_timestamps=True, receive_own_messages=False, can_filters=can_filters)
