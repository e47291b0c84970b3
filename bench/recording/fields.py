"""A CAN frame as the plain tuple the recorder reads: what crosses the pipe to the recorder process.

:func:`frame_fields` takes from a :class:`can.Message` every field that
:meth:`bench.recording.writer.McapRecorder.record` reads, plus the sender, so that
:meth:`~bench.recording.writer.McapRecorder.record_fields` records the frame without a message object
(the child of :mod:`bench.recording.process` receives millions of them); :func:`message_from_fields` gives the
message back.
"""
from __future__ import annotations

from typing import Any

import can

#: positions in a fields tuple
TIMESTAMP, CHANNEL, DATA, SENDER = 0, 5, 7, 12


def frame_fields(msg: can.Message, sender: str | None = None) -> tuple[Any, ...]:
    """The fields of ``msg`` that :meth:`McapRecorder.record` reads and ``sender`` (None: unknown), as a
    picklable tuple: (timestamp, arbitration_id, is_extended_id, is_remote_frame, is_error_frame, channel,
    dlc, data (bytes), is_fd, is_rx, bitrate_switch, error_state_indicator, sender)."""
    return (msg.timestamp, msg.arbitration_id, msg.is_extended_id, msg.is_remote_frame, msg.is_error_frame,
            msg.channel, msg.dlc, bytes(msg.data), msg.is_fd, msg.is_rx, msg.bitrate_switch,
            msg.error_state_indicator, sender)


def message_from_fields(fields: tuple[Any, ...]) -> can.Message:
    """The :class:`can.Message` :func:`frame_fields` was taken from (every recorded field equal)."""
    (timestamp, ident, extended, remote, error, channel, dlc, data, fd, rx, brs, esi) = fields[:SENDER]
    return can.Message(timestamp=timestamp, arbitration_id=ident, is_extended_id=extended, is_remote_frame=remote,
                       is_error_frame=error, channel=channel, dlc=dlc, data=data, is_fd=fd, is_rx=rx,
                       bitrate_switch=brs, error_state_indicator=esi, check=False)


def fields_sender(fields: tuple[Any, ...]) -> str | None:
    """The sender recorded with ``fields``."""
    return fields[SENDER]


def header_key(fields: tuple[Any, ...]) -> tuple[Any, ...]:
    """Everything of ``fields`` but the timestamp and the data bytes, with the channel's type and the data
    length: frames of equal keys give the same ``/can/raw`` JSON but for their data (and decode alike)."""
    return fields[1:DATA] + fields[DATA + 1:] + (type(fields[CHANNEL]), len(fields[DATA]))
