"""The run plot drawn in a process of its own, so that ``bench run`` does not wait for matplotlib.

Started before the run, the child imports numpy and matplotlib (about 0.3 s of CPU) while the simulation runs on
the other core; after the run it receives the trace (pickled through its stdin), draws the PNG with
:func:`bench.analysis.plots.plot_run` and exits, while the command computes the metrics. The PNG is the one
:func:`~bench.analysis.plots.plot_run` draws in-process: same function, same trace (a pickled numpy array is
the array), same matplotlib. Example::

    with PlotProcess() as plotter:      # the child starts importing
        ...                             # the run
        plotter.submit(trace, "run.png", title="default-v2", wheel_radius=0.625)
        ...                             # the metrics
        plotter.wait()                  # the PNG is written (or PlotError)

The child is ``python -m bench.analysis.plot_child``; it reads one pickled request, or nothing (end of input:
the command stopped before the run ended, no PNG), and reports an error as one line on its stderr.
"""
from __future__ import annotations

import os
import pickle
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

from bench.child_env import child_environment
from plant.errors import BenchError

if TYPE_CHECKING:
    from bench.analysis.summary import Trace

#: seconds to wait for the child to draw once it has the trace (a 120 s run draws in about 0.5 s)
DRAW_TIMEOUT_S = 120.0


class PlotError(BenchError, RuntimeError):
    """The plot process failed to write the PNG."""


class PlotProcess:
    """A child process that draws one run plot; a context manager (leaving it stops a child that was not
    waited for)."""

    def __init__(self) -> None:
        self._stderr = tempfile.TemporaryFile()  # a file, not a pipe: a long traceback cannot block the child
        self._process = subprocess.Popen([sys.executable, "-m", "bench.analysis.plot_child"],
                                         stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=self._stderr,
                                         env=child_environment())
        self._png: Path | None = None

    def submit(self, trace: Trace, png: str | os.PathLike[str], *, title: str, wheel_radius: float) -> None:
        """Hand the trace to the child, which draws ``png`` (returns once the child has it)."""
        self._png = Path(png)
        request = (trace, os.fspath(png), title, float(wheel_radius))
        try:
            self._process.stdin.write(pickle.dumps(request, protocol=pickle.HIGHEST_PROTOCOL))
            self._process.stdin.close()
        except OSError as err:  # the child died before it read the trace: its stderr says why
            raise self._failure(f"{type(err).__name__}: {err}") from err

    def wait(self) -> Path:
        """Wait for the child to finish the PNG; returns its path.

        Raises
        ------
        PlotError
            The child failed (its error line) or did not finish within :data:`DRAW_TIMEOUT_S`.
        """
        if self._png is None:
            raise PlotError("plot process: nothing submitted to draw")
        try:
            code = self._process.wait(timeout=DRAW_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            self.close()
            raise PlotError(f"{self._png}: the plot process did not finish within {DRAW_TIMEOUT_S:g} s") from None
        if code != 0:
            raise self._failure(f"exit status {code}")
        self.close()
        return self._png

    def _failure(self, detail: str) -> PlotError:
        """The error of a failed child: the last line of its stderr (else ``detail``); the child stopped."""
        self._stop()
        self._stderr.seek(0)
        lines = [ln for ln in self._stderr.read().decode(errors="replace").splitlines() if ln.strip()]
        self.close()
        return PlotError(f"{self._png}: the plot process failed ({lines[-1] if lines else detail})")

    def _stop(self) -> None:
        if self._process.poll() is None:
            self._process.kill()
        self._process.wait()
        if not self._process.stdin.closed:
            self._process.stdin.close()

    def close(self) -> None:
        """Stop the child if it still runs and release its pipe and stderr file (idempotent)."""
        self._stop()
        self._stderr.close()

    def __enter__(self) -> PlotProcess:
        return self

    def __exit__(self, *exc: Any) -> None:
        if exc[0] is not None or self._png is None:
            self.close()
