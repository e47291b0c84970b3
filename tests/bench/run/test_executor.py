"""bench.run.executor: tasks start longest first, results come back in task order, workers live for the map."""
from __future__ import annotations

import os
import sys

from bench.run.executor import LocalExecutor, start_order

STARTED: list[int] = []


def _record(task: int) -> int:
    STARTED.append(task)
    return 10 * task


def _pid(task: int) -> int:
    return os.getpid()


def _mf4_support(task: int) -> tuple[bool, bool]:
    from bench.commands.compare import run_case  # noqa: F401  (what a compare task imports)
    from bench.recording.mdf import mdf_available

    return mdf_available(), "asammdf" in sys.modules and sys.modules["asammdf"] is not None


def test_start_order_is_decreasing_cost_with_ties_in_task_order() -> None:
    assert start_order([3, 1, 2], None) == [0, 1, 2]
    assert start_order(["a", "bbb", "cc", "dd"], len) == [1, 2, 3, 0]


def test_tasks_start_in_decreasing_cost_and_results_come_in_task_order() -> None:
    STARTED.clear()
    with LocalExecutor(1, progress=False) as ex:
        assert ex.map(_record, [1, 5, 3, 4], cost=lambda t: t) == [10, 50, 30, 40]
    assert STARTED == [5, 4, 3, 1]


def test_two_workers_serve_every_task_without_a_process_per_task() -> None:
    with LocalExecutor(2, progress=False) as ex:
        pids = ex.map(_pid, list(range(8)), cost=lambda t: -t)
    assert len(set(pids)) <= 2 and os.getpid() not in pids


def test_workers_start_without_python_cans_asammdf_import() -> None:
    # a worker is a lockstep run's process: MCAP only, so it skips the optional MF4 import (about 1 s of CPU)
    with LocalExecutor(2, progress=False) as ex:
        assert ex.map(_mf4_support, [0, 1]) == [(False, False), (False, False)]
