"""The plot process's child (``python -m bench.analysis.plot_child``, started by
:class:`bench.analysis.plot_process.PlotProcess`): its imports are what it does during the run; then it reads one
pickled request ``(trace, png, title, wheel_radius)`` from stdin and draws it with
:func:`bench.analysis.plots.plot_run`. Exit 0 (also when stdin ends without a request), or the error as one line
on stderr and exit 1; without the interpreter's teardown (the parent waits for the exit)."""
from __future__ import annotations

import os
import pickle
import sys

# matplotlib's figure, the Agg canvas and PIL's PNG plugin: imported while the run goes on, not after it
from matplotlib.backends import backend_agg  # noqa: F401
from matplotlib.figure import Figure  # noqa: F401
from PIL import PngImagePlugin  # noqa: F401

from bench.analysis.plots import plot_run


def serve() -> int:
    """Read one request from stdin and draw it; the exit status."""
    data = sys.stdin.buffer.read()
    if not data:
        return 0
    try:
        trace, png, title, wheel_radius = pickle.loads(data)
        plot_run(trace, png, title=title, wheel_radius=wheel_radius)
    except Exception as err:  # reported to the parent, which names the PNG
        print(f"{type(err).__name__}: {err}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    status = serve()
    sys.stderr.flush()
    os._exit(status)  # the PNG is written and closed: skip the teardown (~0.1 s) the parent would wait for
