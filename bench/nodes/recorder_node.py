"""The recorder node: every frame on the bus, as received, into an MCAP file (bench/recording)."""
from __future__ import annotations

from collections import Counter

import can

from ..codec import Codec
from ..recording import McapRecorder
from .base import Node


class RecorderNode(Node):
    """Listens to every identifier and writes each frame, good or bad, to ``recorder`` (lossless raw channel).

    It consumes nothing itself (no decoding here: the recorder decodes for its channels), so
    :attr:`recorded` counts frames per arbitration ID. :meth:`finish` finishes the MCAP file.
    """

    receives_all = True

    def __init__(self, recorder: McapRecorder, *, codec: Codec, name: str = "Recorder") -> None:
        super().__init__(name, codec=codec)
        self.recorder = recorder
        self.recorded: Counter[int] = Counter()

    def _observe(self, frame: can.Message) -> None:
        self.recorder.record(frame)
        self.recorded[frame.arbitration_id] += 1

    def finish(self) -> None:
        self.recorder.finish()
