"""MCAP recording of the bench's CAN traffic, ready for Foxglove (JSON channels with JSON schemas).

Write with :class:`McapRecorder` (a python-can Listener), read back with :class:`Recording`,
:func:`read_frames` and :func:`read_messages`; a file whose writer was killed is recovered up to its last
flush with ``allow_incomplete=True``.

Channels: ``/can/raw`` (every frame, lossless), ``/can/<MessageName>`` (decoded signals per DBC message),
``/plant/truth`` (plant ground truth). Attachment: the DBC file. Metadata: whatever the caller passes
(scenario, seed, creep law and parameters, :func:`package_versions`).
"""
from __future__ import annotations

from .errors import RecordingError
from .flush import FlushPolicy, log_time_ns
from .metadata import metadata_record, package_versions, parse_metadata_value
from .reader import Recording, RecordedFrame, RecordedMessage, read_frames, read_messages
from .schemas import RAW_TOPIC, TRUTH_MESSAGES, TRUTH_TOPIC, decoded_topic
from .writer import McapRecorder, RecorderStats

__all__ = [
    "FlushPolicy", "McapRecorder", "RAW_TOPIC", "RecordedFrame", "RecordedMessage", "RecorderStats",
    "Recording", "RecordingError", "TRUTH_MESSAGES", "TRUTH_TOPIC", "decoded_topic", "log_time_ns",
    "metadata_record", "package_versions", "parse_metadata_value", "read_frames", "read_messages",
]
