"""The run plot drawn in its own process (bench.analysis.plot_process): the same PNG as in-process, failures as
one PlotError naming the PNG, and a child that is never handed a trace leaves nothing behind."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from bench.analysis.plot_process import PlotError, PlotProcess
from bench.analysis.plots import plot_run


def _trace(seed: int) -> dict[str, dict[str, np.ndarray]]:
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, 3.0, 0.002)
    columns = {"VehicleSpeed": ["GroundSpeed"], "WheelSpeed": ["WheelAngularSpeed"],
               "PlantTruth": ["TrueCreepage", "TrueMu", "ContactTemperature"],
               "AdhesionEstimate": ["CreepageEstimate", "CreepageSetpoint", "MuEstimate"],
               "PlantTruthPeak": ["PeakCreepage", "PeakMu", "WheelBulkTemperature"],
               "TractionCommand": ["TorqueRequest"], "MotorFeedback": ["MotorTorque"]}
    return {name: {"t": t, **{s: np.cumsum(rng.normal(size=t.size)) for s in signals}}
            for name, signals in columns.items()}


def test_the_process_draws_the_png_plot_run_draws_in_process(tmp_path: Path) -> None:
    trace = _trace(1)
    plot_run(trace, tmp_path / "here.png", title="t  seed 1", wheel_radius=0.6)
    with PlotProcess() as plotter:
        plotter.submit(trace, tmp_path / "there.png", title="t  seed 1", wheel_radius=0.6)
        assert plotter.wait() == tmp_path / "there.png"
    assert (tmp_path / "there.png").read_bytes() == (tmp_path / "here.png").read_bytes()


def test_a_failure_in_the_child_is_one_plot_error_naming_the_png_and_the_cause(tmp_path: Path) -> None:
    png = tmp_path / "no-such-dir" / "run.png"
    with PlotProcess() as plotter:
        plotter.submit(_trace(2), png, title="", wheel_radius=0.6)
        with pytest.raises(PlotError, match=r"run\.png: the plot process failed \(FileNotFoundError: "):
            plotter.wait()
    assert not png.parent.exists()


def test_a_child_never_handed_a_trace_is_stopped_without_a_png(tmp_path: Path) -> None:
    plotter = PlotProcess()
    with plotter:
        pass  # the command stopped before its run ended
    assert plotter._process.returncode is not None
    with pytest.raises(PlotError, match="nothing submitted"):
        plotter.wait()
    assert list(tmp_path.iterdir()) == []
