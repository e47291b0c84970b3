"""Fixtures for the bench tests: a real python-can-remote server on 127.0.0.1."""
from __future__ import annotations

from pathlib import Path
from typing import Iterator

import pytest

from bench.realtime.remote_server import LOCALHOST, RemoteServer


@pytest.fixture
def remote_server(tmp_path: Path, request: pytest.FixtureRequest) -> Iterator[RemoteServer]:
    """A started ``python -m can_remote --interface virtual`` bound to 127.0.0.1 on a free port.

    Its channel is unique to the test; its log goes to ``tmp_path/can_remote.log``. Stopped after the test.
    """
    server = RemoteServer(interface="virtual", channel=f"pytest-{request.node.name}", host=LOCALHOST,
                          log=tmp_path / "can_remote.log")
    with server:
        yield server
    assert not server.running
