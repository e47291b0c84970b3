"""CAN logs: MCAP in python-can's log ecosystem, conversion between formats, statistics, recovery.

:class:`McapWriter` / :class:`McapReader` make ``.mcap`` a python-can log format (entry points);
:func:`read_log` reads any format; :func:`convert` rewrites a log in another format; :func:`log_info` gives
per-message statistics, E2E errors and the bus load; :func:`recover` finishes the file of a killed writer.
"""
from __future__ import annotations

from .errors import LogError
from .pycan_io import McapReader, McapWriter, read_log, readable_suffixes

__all__ = ["LogError", "McapReader", "McapWriter", "read_log", "readable_suffixes"]
