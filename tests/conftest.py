"""Suite-wide test settings.

- The hypothesis profile: ``bench``, derandomized, by default; ``HYPOTHESIS_PROFILE=explore`` draws fresh
  examples and keeps failures in the example database (tests/hypothesis_profiles.py).
- How the suite splits over pytest-xdist workers (``python3 dev.py test`` runs one per core with
  ``--dist loadgroup``): the tests of one file stay on one worker, so a module's fixture (a lockstep run, a
  diagnosis sweep) is computed once; the claim tests share the session's closed-loop suite, so they form one
  group; every test of the real-time mode is in one group, so no two run at once and each judges its own run's
  lateness beside one other worker, not beside another real-time run. The longest groups start first.
- In a worker, lockstep runs record in the worker's own process (``BENCH_RECORDER_PROCESS=0``,
  bench/run/assembly.py): the other worker already uses the other core, so a recorder child would only add its
  imports; the recorder process has its own tests (tests/bench/recording/test_recording_process.py).
"""
from __future__ import annotations

import os

import pytest
from hypothesis_profiles import load_profile

load_profile()

#: the directory of the real-time mode's tests (real processes on a python-can-remote server)
REALTIME_TESTS = "tests/bench/realtime/"
#: a fixture whose tests must share one worker: the claim tests' closed-loop suite (tests/bench/analysis/conftest.py)
SHARED_SESSION_FIXTURES = frozenset({"suite_metrics"})


def pytest_configure(config: pytest.Config) -> None:
    if "PYTEST_XDIST_WORKER" in os.environ:
        os.environ.setdefault("BENCH_RECORDER_PROCESS", "0")


def _file(item: pytest.Item) -> str:
    return item.nodeid.split("::", 1)[0]


def xdist_groups(items: list[pytest.Item]) -> list[str]:
    """The pytest-xdist group of each test: ``realtime``, ``claims`` (every test of a file where one uses a
    shared session fixture) or the test's file."""
    claims_files = {_file(i) for i in items if SHARED_SESSION_FIXTURES & set(getattr(i, "fixturenames", ()))}

    def group(item: pytest.Item) -> str:
        if (item.get_closest_marker("realtime") is not None or "remote_server" in getattr(item, "fixturenames", ())
                or item.nodeid.startswith(REALTIME_TESTS)):
            return "realtime"
        return "claims" if _file(item) in claims_files else _file(item)

    return [group(i) for i in items]


#: the groups that start first, the longest first (the claim tests' closed-loop suite takes minutes of CPU; the
#: real-time tests minutes of wall time, mostly waiting): the rest fills in around them (``dev.py test`` keeps
#: this order: ``--no-loadscope-reorder``)
FIRST_GROUPS = ("claims", "realtime")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    groups = xdist_groups(items)
    for item, group in zip(items, groups):
        item.add_marker(pytest.mark.xdist_group(group))
    rank = {g: i for i, g in enumerate(FIRST_GROUPS)}
    order = sorted(range(len(items)), key=lambda i: rank.get(groups[i], len(rank)))
    items[:] = [items[i] for i in order]
