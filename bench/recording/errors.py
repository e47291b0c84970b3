"""The recording package's error: a bad, truncated or unfinished MCAP file, or a bad recording input."""
from __future__ import annotations

from plant.errors import BenchError


class RecordingError(BenchError, ValueError):
    """An MCAP recording cannot be written or read; the message names the file and what was expected."""
