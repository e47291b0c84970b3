"""The log package's error: a log file that cannot be read, converted, recovered or does not fit the DBC."""
from __future__ import annotations

from plant.errors import BenchError


class LogError(BenchError, ValueError):
    """A CAN log cannot be read or written; the message names the file and what was expected."""
