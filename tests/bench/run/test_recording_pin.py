"""A pin on what short lockstep runs record, so that a refactoring which claims to change nothing proves it.

The fingerprint is the sha256 of everything a recording says except the package versions (which change with
the environment, not with the bench): every message of every channel with its log time, and every metadata
record; the messages alone are pinned as well, so that a change of the manifest shows as metadata only. A
change of a pinned value must be deliberate, in a commit of its own that says why the recordings change (new
physics, a controller change, a new metadata record), never a side effect of a refactoring.
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest

from bench.recording import Recording
from bench.run.assembly import run_lockstep
from bench.run.spec import RunSpec


def fingerprint(path: Path, *, metadata: bool = True) -> str:
    """sha256 of the recording's messages (topic, log time, payload) and, with ``metadata``, its metadata
    without ``versions``."""
    recording = Recording(path)
    digest = hashlib.sha256()
    for message in recording.messages():
        digest.update(json.dumps([message.topic, message.log_time_ns, message.values], sort_keys=True).encode())
    if metadata:
        records = {k: v for k, v in recording.metadata().items() if k != "versions"}
        digest.update(json.dumps(records, sort_keys=True).encode())
    return digest.hexdigest()


PINNED = {
    # scenario, controller, duration [s]: fingerprint
    ("default-v2", "peak-seeking", 1.5):
        "d52d99364348e6bf17338948a06f3f72f23dd9cdb90e79fca2609ef5fb288c6d",
    ("high-speed-v2", "constant-creepage", 1.0):
        "3108a3d0c00469c12aca68bcef480ab4aadbae87be919517dddefad2d034cfad",
}


#: the messages alone (the same runs)
PINNED_MESSAGES = {
    ("default-v2", "peak-seeking", 1.5): "667e8251c77ee8d429ffc40b79231fe9b3fb041eaeb7ab44fc0699a1dc047021",
    ("high-speed-v2", "constant-creepage", 1.0): "ff2eddd1e4fc79242ba6e3096dca46b2e526c7c699d5726fd1e97eccd38d055c",
}


@pytest.mark.parametrize("scenario, controller, duration", sorted(PINNED))
def test_short_lockstep_runs_record_exactly_what_they_recorded_before(tmp_path: Path, scenario: str,
                                                                       controller: str, duration: float) -> None:
    run = run_lockstep(RunSpec(scenario=scenario, controller=controller, seed=3, duration_s=duration),
                       out_path=tmp_path / "pin.mcap")
    assert fingerprint(Path(run.path), metadata=False) == PINNED_MESSAGES[(scenario, controller, duration)]
    assert fingerprint(Path(run.path)) == PINNED[(scenario, controller, duration)]
