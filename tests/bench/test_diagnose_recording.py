"""Creep characteristics reconstructed from lockstep recordings, checked against the plant's truth channels.

Three 8 s creepage sweeps (0.2 .. 10 %, bench.diagnose.sweep) from standstill, seed 1: plain SHE on a smooth
rail (no effect), SHE with roughness 0.3 (k_slope = 0.3: reduced initial slope) and she-thermal with a strong
fall of mu (dmu = -0.25 at friction 0.30, over 150 K). The reconstruction never reads PlantTruth; the tests
read it to check. Measured (this machine, seed 1): creepage RMS error 1.5e-3 / 1.6e-3 / 1.9e-3 and mu RMS
error 1.3e-3 / 1.2e-3 / 5.0e-3 (null / rough / thermal), 75-116 rows kept of 161. The bounds below (3e-3 and
1e-2) sit at a half of the 0.02 scatter of F/N that the diagnosis assumes for measured data.

Known limit: the creepage error (about 1e-3, the 1 % radar averaged by the smoother) is a large force error on
the steep linear part of the curve, so the diagnosis of a reconstruction also names ``creepage_offset`` (and
on the null case a mild ``reduced_initial_slope``); the tests require the hidden effect to be named and no
falling-friction effect where none is hidden.
"""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import can
import numpy as np
import pytest

from bench.diagnose.recording import (ReconstructionOptions, interval_torque, read_recording,
                                      read_recording_table, read_samples)
from bench.diagnose.sweep import CREEP_SWEEP_SCENARIO, CreepSweep, run_sweep
from bench.logs import read_log
from bench.scenario import DemandEvent, RailEvent
from bench.summary import load_trace
from plant.drive import DriveParams
from plant.errors import ParameterError

TRUTH_IDS = (1024, 1040)  # PlantTruth, PlantTruthPeak

CASES = {
    "null": CREEP_SWEEP_SCENARIO,
    "rough": replace(CREEP_SWEEP_SCENARIO, name="creep-sweep-rough-v1",
                     events=(DemandEvent(0.0, 1.0), RailEvent(0.0, 0.35, roughness=0.3))),
    "thermal": replace(CREEP_SWEEP_SCENARIO, name="creep-sweep-thermal-v1",
                       drive=DriveParams(law="she-thermal", max_torque=60e3,
                                         law_params={"dmu": -0.25, "dtheta": 150.0})),
}


@pytest.fixture(scope="module")
def recordings(tmp_path_factory) -> dict[str, Path]:
    out = tmp_path_factory.mktemp("sweeps")
    paths = {}
    for name, scenario in CASES.items():
        paths[name] = out / f"{name}.mcap"
        run_sweep(scenario, out_path=paths[name], seed=1)
    return paths


@pytest.fixture(scope="module")
def reconstructions(recordings):
    return {name: read_recording(path) for name, path in recordings.items()}


def _truth_errors(path: Path, rec):
    truth = load_trace(path, ("PlantTruth",))["PlantTruth"]
    xi = np.interp(rec.time_s, truth["t"], truth["TrueCreepage"])
    mu = np.interp(rec.time_s, truth["t"], truth["TrueMu"])
    return rec, rec.table.creepage - xi, rec.table.traction_coeff - mu, xi, mu


@pytest.mark.parametrize("case", list(CASES))
def test_reconstruction_matches_the_truth_channels(recordings, reconstructions, case):
    rec, e_xi, e_mu, xi, _ = _truth_errors(recordings[case], reconstructions[case])
    assert len(rec.table) >= 60
    assert np.sqrt(np.mean(e_xi ** 2)) < 3e-3
    assert np.sqrt(np.mean(e_mu ** 2)) < 1e-2
    assert abs(np.mean(e_mu)) < 3e-3
    # the sweep reached both ends of the creep curve
    assert xi.min() < 0.006 and xi.max() > 0.04


def test_rows_dropped_by_reason_and_counted(recordings, reconstructions):
    rec = reconstructions["null"]
    samples = read_samples(recordings["null"])
    stride = int(round(ReconstructionOptions().period / samples.dt))
    rows = len(range(0, samples.t.size, stride))
    dropped = rec.table.dropped
    assert len(rec.table) + rec.table.n_dropped == rows
    assert dropped["standstill"] > 0 and dropped["warmup"] > 0  # the run starts at rest
    assert np.all(rec.table.speed_mps >= ReconstructionOptions().min_speed)
    assert np.all(rec.creepage_std <= ReconstructionOptions().max_creepage_std)


def test_speed_groups_are_bins_of_the_group_width(reconstructions):
    table = reconstructions["null"].table
    width = ReconstructionOptions().group_width
    assert table.group_keys.size >= 3
    assert np.array_equal(table.group, np.floor(table.speed_mps / width).astype(int))
    assert np.all(table.normal_load_N == DriveParams().wheel_load)


def test_the_truth_channels_are_not_read(recordings, reconstructions, tmp_path):
    """A python-can log without the PlantTruth frames gives the same table (with the load given)."""
    log = tmp_path / "no_truth.log"
    with can.Logger(str(log)) as writer:
        for msg in read_log(recordings["rough"]):
            if msg.arbitration_id not in TRUTH_IDS:
                writer.on_message_received(msg)
    full = reconstructions["rough"].table
    stripped = read_recording_table(log, load=DriveParams().wheel_load)
    assert len(stripped) == len(full)
    np.testing.assert_allclose(stripped.creepage, full.creepage, atol=1e-6)
    np.testing.assert_allclose(stripped.traction_coeff, full.traction_coeff, atol=1e-6)


def test_a_log_without_metadata_needs_the_load(recordings, tmp_path):
    log = tmp_path / "plain.log"
    with can.Logger(str(log)) as writer:
        for msg in read_log(recordings["null"]):
            writer.on_message_received(msg)
    with pytest.raises(ParameterError, match="--load"):
        read_recording_table(log)


def test_hidden_effects_show_in_the_points(reconstructions):
    """Independent of the diagnosis: roughness lowers the force at small creepage, thermal friction at large."""
    tables = {name: rec.table for name, rec in reconstructions.items()}

    def mean_mu(name, low, high):
        t = tables[name]
        m = (t.creepage >= low) & (t.creepage < high)
        assert m.sum() >= 3
        return float(np.mean(t.traction_coeff[m]))

    # smooth SHE (k = 1) is saturated beyond ~0.4 %; k = 0.3 reaches 80 % of mu only near 1 %
    assert mean_mu("rough", 0.002, 0.006) < mean_mu("null", 0.002, 0.006) - 0.04
    # she-thermal: Theta ~ sqrt(v) xi F reaches ~100 K at 3 %+ creepage: mu drops by > 0.05
    assert mean_mu("thermal", 0.03, 0.2) < mean_mu("null", 0.03, 0.2) - 0.05
    assert abs(mean_mu("null", 0.03, 0.2) - 0.35) < 0.01  # smooth SHE saturates at the rail's friction


def test_interval_torque_is_the_trapezoid_with_missing_readings_held():
    torque = np.array([np.nan, 10.0, np.nan, 30.0])
    np.testing.assert_allclose(interval_torque(torque), [10.0, 10.0, 10.0, 20.0])


def test_sweep_setpoint_is_a_log_triangle():
    sweep = CreepSweep(low=0.002, high=0.1, period=2.0)
    assert sweep.setpoint(0.0) == pytest.approx(0.002)
    assert sweep.setpoint(1.0) == pytest.approx(0.1)
    assert sweep.setpoint(0.5) == pytest.approx(np.sqrt(0.002 * 0.1))
    assert sweep.setpoint(2.5) == pytest.approx(sweep.setpoint(0.5))
    with pytest.raises(ParameterError):
        CreepSweep(low=0.1, high=0.01)


@pytest.mark.parametrize("case, hidden", [("rough", "reduced_initial_slope"), ("thermal", "thermal_friction")])
def test_diagnose_names_the_hidden_effect(reconstructions, case, hidden):
    from bench.diagnose.select import diagnose

    d = diagnose(reconstructions[case].table)
    named = {v.name for v in d.verdicts if v.present}
    assert hidden in named
    if case == "rough":
        assert "thermal_friction" not in named and "slip_velocity_friction" not in named
        assert 0.15 < d.selected.fit.values["k_slope"] < 0.45  # the rail's roughness is 0.3


def test_diagnose_of_the_null_case_names_no_falling_friction(reconstructions):
    from bench.diagnose.select import diagnose

    d = diagnose(reconstructions["null"].table)
    named = {v.name for v in d.verdicts if v.present}
    assert not named & {"thermal_friction", "slip_velocity_friction"}
    assert d.selected.fit.values["mu"] == pytest.approx(0.35, abs=0.01)


def test_bench_diagnose_reads_a_recording(recordings, capsys):
    from bench.cli import main

    assert main(["diagnose", str(recordings["thermal"])]) == 0
    out = capsys.readouterr().out
    assert "thermal_friction" in out and "PRESENT" in out
