"""The report of ``bench run``: where the recording goes (first), its plot, its summary (the lockstep command
draws its plot in a :class:`bench.analysis.plot_process.PlotProcess`, ``--realtime`` through :func:`print_run`)."""
from __future__ import annotations

from pathlib import Path

from bench.analysis.plots import plot_run
from bench.analysis.summary import Trace


def announce_recording(path: Path) -> None:
    """Print where the run's recording goes, at once (flushed): ``bench run`` says it before the simulation."""
    print(f"recording {path}", flush=True)


def print_run(path: Path, trace: Trace, summary: str, *, title: str, wheel_radius: float, plot: bool) -> None:
    """Plot the recording at ``path`` beside itself as PNG (``plot``) and print the run's summary: the report of
    ``bench run``, lockstep or ``--realtime``, after :func:`announce_recording` (``trace`` from
    :func:`bench.analysis.summary.load_trace`, ``wheel_radius`` [m])."""
    if plot:
        png = path.with_suffix(".png")
        plot_run(trace, png, title=title, wheel_radius=wheel_radius)
        print(f"plot      {png}")
    print(summary)
