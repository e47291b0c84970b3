"""MCAP recording of the bench's CAN traffic, ready for Foxglove (JSON channels with JSON schemas).

Write with :class:`McapRecorder` (a python-can Listener), read back with :class:`Recording`,
:func:`read_frames` and :func:`read_messages`; a file whose writer was killed is recovered up to its last
flush with ``allow_incomplete=True``, and :func:`repair` rewrites it as a finished, indexed file.

Channels: ``/can/raw`` (every frame, lossless), ``/can/<MessageName>`` (decoded signals per DBC message),
``/plant/truth`` (plant ground truth). Attachment: the DBC file. Metadata: whatever the caller passes
(scenario, seed, creep law and parameters, :func:`package_versions`).

Example::

    db = load_dbc()                                   # any cantools Database
    with McapRecorder("logs/run.mcap", db, dbc_file=DEFAULT_DBC,
                      metadata={"run": {"scenario": "default-v1", "seed": 1}, "versions": package_versions()},
                      flush=FlushPolicy(log_period=1.0)) as rec:   # real time: clock_period=1, clock=time.monotonic
        rec.record(frame)                             # or can.Notifier(bus, [rec])
        rec.record_truth(t, {"TrueMu": 0.31})         # full-precision truth, if the caller has it
    for f in read_frames("logs/run.mcap"):            # allow_incomplete=True for a killed writer's file
        f.message, f.log_time_ns, f.sender, f.name
    Recording("logs/run.mcap").messages("/can/WheelSpeed")   # RecordedMessage(topic, log_time_ns, values)

A sender or DBC name of ``""`` reads back as ``None`` (Foxglove needs one type per field, so "unknown" is the
empty string in the file).
"""
from __future__ import annotations

from .errors import RecordingError
from .flush import FlushPolicy, log_time_ns
from .metadata import metadata_record, package_versions, parse_metadata_value
from .reader import Recording, RecordedFrame, RecordedMessage, Scan, read_frames, read_messages, scan
from .repair import RepairResult, repair
from .schemas import RAW_TOPIC, TRUTH_MESSAGES, TRUTH_TOPIC, decoded_topic
from .writer import McapRecorder, RecorderStats

__all__ = [
    "FlushPolicy", "McapRecorder", "RAW_TOPIC", "RecordedFrame", "RecordedMessage", "RecorderStats",
    "Recording", "RecordingError", "RepairResult", "Scan", "TRUTH_MESSAGES", "TRUTH_TOPIC", "decoded_topic",
    "log_time_ns", "metadata_record", "package_versions", "parse_metadata_value", "read_frames", "read_messages",
    "repair", "scan",
]
