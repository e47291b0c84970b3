"""Where independent runs execute (``bench compare``'s cases, ``bench tune``'s evaluations): local processes
(default) or a Dask distributed cluster, one interface.

Both executors offer ``map(fn, tasks, cost=...) -> list`` with the results in the order of ``tasks`` whatever
order the workers finish in, so a sweep gives the same results on either (the runs themselves are
deterministic: lockstep runs on a simulated clock with seeded noise). ``fn`` must be a top-level (picklable)
function and the tasks picklable values. With ``cost`` (an estimate of a task's run time, e.g. its simulated
duration) the tasks start in decreasing cost, so the longest runs do not start last and leave the other
workers idle at the end. A worker is a process that lives for the whole ``map`` (and the executor's life):
it imports the bench once, not once per task.

* :class:`LocalExecutor` -- ``workers`` processes of a :class:`concurrent.futures.ProcessPoolExecutor`
  (``spawn`` start method: clean interpreters, no inherited threads or buses), or the calling process itself
  when ``workers == 1``. A tqdm progress bar on stderr counts finished evaluations. The workers start without
  python-can's optional asammdf (:func:`_start_worker`): the runs record MCAP, never MF4.
* :class:`DaskExecutor` -- ``distributed.Client(address)`` on a running scheduler (``tcp://host:8786``); the
  same tasks go to its workers, so a user who outgrows one machine starts ``dask scheduler`` and
  ``dask worker tcp://...`` on more machines (each with this project installed) and passes ``--dask ADDRESS``.
  The scheduler's address is the only network the executor touches.

Use :func:`make_executor` to pick one from command-line options; both are context managers.
"""
from __future__ import annotations

import multiprocessing
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Callable, Protocol, Sequence, TypeVar

from plant.errors import BenchError, ParameterError

T = TypeVar("T")
R = TypeVar("R")


class Executor(Protocol):
    """What the search needs from an executor."""

    #: how many evaluations run at the same time (informational; results never depend on it)
    workers: int

    def map(self, fn: Callable[[T], R], tasks: Sequence[T], *, desc: str = "",
            cost: Callable[[T], float] | None = None) -> list[R]:
        """``[fn(t) for t in tasks]``, evaluated by the executor's workers (started in decreasing ``cost(t)``
        when given); an evaluation's error is raised."""

    def close(self) -> None:
        """Release the workers (idempotent)."""


def start_order(tasks: Sequence[T], cost: Callable[[T], float] | None) -> list[int]:
    """Indices of ``tasks`` in the order to start them: decreasing ``cost``, ties in task order (task order
    without ``cost``)."""
    if cost is None:
        return list(range(len(tasks)))
    costs = [float(cost(t)) for t in tasks]
    return sorted(range(len(tasks)), key=lambda i: -costs[i])


def _start_worker() -> None:
    """A local worker's first step, before it imports the bench: python-can's optional import of asammdf
    (``can.io.mf4``: pandas, canmatrix, about 1 s of CPU per worker) made to fail, as
    :func:`bench.cli.skip_mf4_support` does for the node processes. The tasks are lockstep runs, which record
    MCAP and never read or write MF4."""
    if "can" not in sys.modules:
        sys.modules.setdefault("asammdf", None)  # type: ignore[arg-type]


def _bar(total: int, desc: str, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, desc=desc or "evaluations", unit="run", file=sys.stderr, disable=not enabled,
                leave=False)


class _Closing:
    def __enter__(self):
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()  # type: ignore[attr-defined]


class LocalExecutor(_Closing):
    """Evaluations on local processes.

    Parameters
    ----------
    workers : number of worker processes, >= 1 (1: run in the calling process)
    progress : show a tqdm progress bar on stderr
    """

    def __init__(self, workers: int = 2, *, progress: bool = True) -> None:
        if not isinstance(workers, int) or workers < 1:
            raise ParameterError(f"workers: expected an integer >= 1, got {workers!r}")
        self.workers = workers
        self.progress = progress
        self._pool: ProcessPoolExecutor | None = None

    def _get_pool(self) -> ProcessPoolExecutor:
        if self._pool is None:
            self._pool = ProcessPoolExecutor(max_workers=self.workers, initializer=_start_worker,
                                             mp_context=multiprocessing.get_context("spawn"))
        return self._pool

    def map(self, fn: Callable[[T], R], tasks: Sequence[T], *, desc: str = "",
            cost: Callable[[T], float] | None = None) -> list[R]:
        tasks = list(tasks)
        results: list[R | None] = [None] * len(tasks)
        order = start_order(tasks, cost)
        with _bar(len(tasks), desc, self.progress) as bar:
            if self.workers == 1:
                for i in order:
                    results[i] = fn(tasks[i])
                    bar.update(1)
            else:
                pool = self._get_pool()
                futures = {pool.submit(fn, tasks[i]): i for i in order}
                for future in as_completed(futures):
                    results[futures[future]] = future.result()
                    bar.update(1)
        return results  # type: ignore[return-value]

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None


class DaskExecutor(_Closing):
    """Evaluations on a Dask distributed cluster.

    Parameters
    ----------
    address : scheduler address, e.g. ``tcp://127.0.0.1:8786``
    progress : show a tqdm progress bar on stderr
    timeout : seconds to wait for the scheduler when connecting
    """

    def __init__(self, address: str, *, progress: bool = True, timeout: float = 10.0) -> None:
        try:
            import distributed
        except ImportError as err:
            raise BenchError("--dask: dask.distributed is not installed; install the project's 'dask' extra "
                             "(pip install 'adhesion-bench[dask]')") from err
        try:
            self._client = distributed.Client(address, timeout=timeout, set_as_default=False)
        except (OSError, TimeoutError) as err:
            raise BenchError(f"--dask: cannot reach a Dask scheduler at {address!r} ({err})") from err
        self.address = address
        self.progress = progress

    @property
    def workers(self) -> int:
        info = self._client.scheduler_info()
        return max(1, sum(w.get("nthreads", 1) for w in info.get("workers", {}).values()))

    def map(self, fn: Callable[[T], R], tasks: Sequence[T], *, desc: str = "",
            cost: Callable[[T], float] | None = None) -> list[R]:
        import distributed

        tasks = list(tasks)
        if not tasks:
            return []
        order = start_order(tasks, cost)
        futures: list[object] = [None] * len(tasks)
        for rank, i in enumerate(order):  # the scheduler runs higher priorities first
            futures[i] = self._client.submit(fn, tasks[i], pure=False, priority=len(tasks) - rank)
        with _bar(len(tasks), desc, self.progress) as bar:
            for _ in distributed.as_completed(futures, loop=self._client.loop):
                bar.update(1)
        return self._client.gather(futures)

    def close(self) -> None:
        if self._client is not None:
            self._client.close()
            self._client = None


def make_executor(*, workers: int = 2, dask: str | None = None, progress: bool = True) -> LocalExecutor | DaskExecutor:
    """The executor the options ask for: Dask when ``dask`` is an address, else local processes."""
    if dask:
        return DaskExecutor(dask, progress=progress)
    return LocalExecutor(workers, progress=progress)
