"""The run plot: speed, creepage, true and estimated adhesion, torque and contact temperature over time."""
from __future__ import annotations

import os
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # the plot process (bench.analysis.plot_process) imports neither python-can nor mcap
    from bench.analysis.summary import Trace

_EMPTY = np.zeros(0)


def _series(trace: Trace, message: str, signal: str) -> tuple[np.ndarray, np.ndarray]:
    cols = trace.get(message, {})
    return cols.get("t", _EMPTY), cols.get(signal, _EMPTY)


def plot_run(trace: Trace, path: str | os.PathLike[str], *, title: str = "", wheel_radius: float = 0.5) -> None:
    """Write a five-panel PNG of the run to ``path`` (a :class:`matplotlib.figure.Figure` rendered by Agg; no
    pyplot, no global backend; fixed margins, not ``tight_layout``, which draws the figure a second time). The legends sit in the upper left corner of each panel (matplotlib's
    ``loc="best"`` scans every plotted point of the panel, seconds for a long run).

    Parameters
    ----------
    trace : Trace
        From :func:`bench.analysis.summary.load_trace`.
    path : path of the PNG
    title : figure title
    wheel_radius : float
        To show the wheel's circumferential speed beside the ground speed [m].
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 12))
    axes = fig.subplots(5, 1, sharex=True)
    ax = axes[0]
    ax.plot(*_series(trace, "VehicleSpeed", "GroundSpeed"), label="ground speed (radar)")
    t, w = _series(trace, "WheelSpeed", "WheelAngularSpeed")
    ax.plot(t, w * wheel_radius, label="wheel speed ωR", alpha=0.7)
    ax.set_ylabel("speed [m/s]")
    ax = axes[1]
    t, xi = _series(trace, "PlantTruth", "TrueCreepage")
    ax.plot(t, 100 * xi, label="true creepage")
    t, xe = _series(trace, "AdhesionEstimate", "CreepageEstimate")
    ax.plot(t, 100 * xe, label="measured by controller", alpha=0.7)
    t, xs = _series(trace, "AdhesionEstimate", "CreepageSetpoint")
    ax.plot(t, 100 * xs, "--", label="set point")
    t, xp = _series(trace, "PlantTruthPeak", "PeakCreepage")
    ax.plot(t, 100 * xp, ":", label="creepage at peak")
    ax.set_ylabel("creepage [%]")
    ax = axes[2]
    ax.plot(*_series(trace, "PlantTruth", "TrueMu"), label="true adhesion in use F/N")
    ax.plot(*_series(trace, "AdhesionEstimate", "MuEstimate"), label="estimated", alpha=0.7)
    ax.plot(*_series(trace, "PlantTruthPeak", "PeakMu"), "--", label="peak of creep curve")
    ax.set_ylabel("μ [-]")
    ax = axes[3]
    t, tq = _series(trace, "TractionCommand", "TorqueRequest")
    ax.plot(t, tq / 1e3, label="request")
    t, tm = _series(trace, "MotorFeedback", "MotorTorque")
    ax.plot(t, tm / 1e3, label="motor feedback", alpha=0.7)
    ax.set_ylabel("axle torque [kN m]")
    ax = axes[4]
    ax.plot(*_series(trace, "PlantTruth", "ContactTemperature"), label="contact (mean)")
    ax.plot(*_series(trace, "PlantTruthPeak", "WheelBulkTemperature"), label="wheel bulk")
    ax.set_ylabel("temperature rise [K]")
    ax.set_xlabel("time [s]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", fontsize="small")
    fig.suptitle(title)
    # fixed margins for the fixed figure size: tight_layout would draw the whole figure once more to measure it
    fig.subplots_adjust(left=0.09, right=0.98, bottom=0.045, top=0.96, hspace=0.08)
    fig.savefig(os.fspath(path), dpi=90)
