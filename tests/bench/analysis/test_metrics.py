"""bench.analysis.metrics on a constructed recording whose figures are known analytically.

The synthetic run (10 ms truth samples, 10 s, 10 m/s): utilisation 0.8 for 5 s on a rail with PeakMu 0.30;
at 5 s a RailCondition drops the friction to 0.10 (PeakMu 0.10), utilisation is 0.5 for 1 s and 0.95 after,
so the recovery time (u >= 0.9 held for 0.5 s) is 1.0 s and the mean utilisation (5 * 0.8 + 1 * 0.5 + 4 *
0.95) / 10 = 0.83. The creepage is 1 % against an optimum of 1.5 %, after the drop 2 % (4x the optimum
0.5 %) for 0.7 s: the longest spin spell is 0.7 s, the overshoot 4 - 1 = 3. The mu estimate is off by 0.01
(RMS 0.01), the torque request alternates +-1000 N m around 20 kN m every sample (ripple 1000 N m).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bench.analysis.metrics import MetricsResult, compute_metrics, longest_run, metrics_from_recording, recovery_time
from bench.analysis.summary import load_trace
from plant.errors import ParameterError
from bench.canbus.codec import Codec
from bench.recording import McapRecorder

N = 210e3  # axle load of the default drive, 2 x 105 kN
DT = 0.01


def _util(t: float) -> float:
    return 0.8 if t < 5.0 else 0.5 if t < 6.0 else 0.95


def _synthetic(path: Path) -> None:
    codec = Codec.from_dbc()
    counters: dict[str, int] = {}

    def frame(name: str, signals: dict, t: float):
        c = counters.get(name, 0)
        counters[name] = (c + 1) % 16
        return codec.message(name, signals, counter=c, timestamp=t)

    with McapRecorder(path, codec.database, metadata={"run": {"scenario": "synthetic-v1"}}) as rec:
        rec.record(frame("RailCondition", {"FrictionCoefficient": 0.30, "RoughnessFactor": 0.3,
                                           "ConditionCode": 0, "Grade": 0.0}, 0.0))
        for k in range(1000):
            t = k * DT
            if k == 500:
                rec.record(frame("RailCondition", {"FrictionCoefficient": 0.10, "RoughnessFactor": 0.3,
                                                   "ConditionCode": 2, "Grade": 0.0}, t))
            peak_mu, xi_opt = (0.30, 0.015) if t < 5.0 else (0.10, 0.005)
            xi = 0.01 if t < 5.0 else 0.02 if t < 5.7 - 1e-9 else 0.005
            mu = _util(t) * peak_mu
            rec.record(frame("PlantTruth", {"TrueCreepage": xi, "CreepForce": mu * N, "TrueMu": mu,
                                            "ContactTemperature": 10.0}, t))
            rec.record(frame("PlantTruthPeak", {"PeakMu": peak_mu, "PeakCreepage": xi_opt,
                                                "WheelBulkTemperature": 1.0, "PlantState": 0}, t))
            rec.record(frame("AdhesionEstimate", {"MuEstimate": mu + 0.01, "CreepageEstimate": xi,
                                                  "SlopeEstimate": 0.0, "CreepageSetpoint": 0.01,
                                                  "ControllerState": 2}, t))
            rec.record(frame("TractionCommand", {"TorqueRequest": 20e3 + (1000.0 if k % 2 else -1000.0),
                                                 "Mode": 1}, t))
            if k % 2 == 0:
                rec.record(frame("VehicleSpeed", {"GroundSpeed": 10.0}, t))


@pytest.fixture(scope="module")
def metrics(tmp_path_factory: pytest.TempPathFactory) -> MetricsResult:
    path = tmp_path_factory.mktemp("metrics") / "synthetic.mcap"
    _synthetic(path)
    return metrics_from_recording(path, normal_load=N)


def test_a_trace_handed_in_gives_the_metrics_read_from_the_file(tmp_path: Path, metrics: MetricsResult) -> None:
    """bench run hands the trace it loaded for the plot (every message) instead of reading the file again."""
    path = tmp_path / "synthetic.mcap"
    _synthetic(path)
    assert metrics_from_recording(path, normal_load=N, trace=load_trace(path)).to_dict() == metrics.to_dict()
    with pytest.raises(ParameterError, match="PlantTruth"):  # the trace given is the one used
        metrics_from_recording(path, normal_load=N, trace={})


def test_utilisation_and_force_are_the_constructed_ones(metrics: MetricsResult) -> None:
    assert metrics.samples == 1000
    assert metrics.utilisation == pytest.approx(0.83, abs=2e-3)  # CreepForce quantised to 125 N
    expected_force = np.mean([_util(k * DT) * (0.30 if k < 500 else 0.10) * N for k in range(1000)])
    assert metrics.mean_tractive_force_N == pytest.approx(expected_force, abs=125.0)


def test_drop_recovery_and_overshoot(metrics: MetricsResult) -> None:
    assert len(metrics.drops) == 1
    drop = metrics.drops[0]
    assert drop.t == pytest.approx(5.0)
    assert (drop.friction_before, drop.friction_after) == pytest.approx((0.30, 0.10), abs=1e-4)
    assert metrics.recovery_time_s == pytest.approx(1.0, abs=DT / 2)
    assert metrics.overshoot == pytest.approx(3.0, abs=0.02)


def test_spin_spell_creepage_error_and_ratio(metrics: MetricsResult) -> None:
    assert metrics.longest_spin_s == pytest.approx(0.7, abs=DT / 2)
    assert metrics.max_creepage_over_optimum == pytest.approx(4.0, abs=0.02)
    err = np.array([0.01 - 0.015] * 500 + [0.015] * 70 + [0.0] * 430)
    assert metrics.creepage_error_rms == pytest.approx(float(np.sqrt(np.mean(err ** 2))), rel=2e-3)


def test_estimator_error_ripple_and_slope_note(metrics: MetricsResult) -> None:
    assert metrics.mu_rms_error == pytest.approx(0.01, abs=1e-3)
    assert metrics.torque_ripple_Nm == pytest.approx(1000.0, rel=0.06)
    assert metrics.slope_rms_error is None and "not available" in metrics.slope_note


def test_result_is_printable_and_json(metrics: MetricsResult) -> None:
    import json

    d = json.loads(metrics.to_json())
    assert d["recovery_time_s"] == pytest.approx(1.0, abs=DT / 2) and d["scenario"] == "synthetic-v1"
    assert d["drops"][0]["friction_after"] == pytest.approx(0.10, abs=1e-4)
    text = str(metrics)
    assert "utilisation" in text and f"{100 * metrics.utilisation:.1f} %" in text and "recovery 1.00 s" in text


def test_missing_truth_is_a_project_error() -> None:
    from plant.errors import ParameterError

    with pytest.raises(ParameterError, match="PlantTruth"):
        compute_metrics({"VehicleSpeed": {"t": np.zeros(3), "GroundSpeed": np.zeros(3)}}, normal_load=N)
    with pytest.raises(ParameterError, match="normal_load"):
        compute_metrics({}, normal_load=0.0)


@settings(max_examples=50, deadline=None)
@given(step=st.integers(1, 400), hold=st.integers(1, 50))
def test_recovery_time_of_a_step_is_its_delay(step: int, hold: int) -> None:
    t = np.arange(500) * DT
    util = np.where(np.arange(500) >= step, 0.95, 0.4)
    rec = recovery_time(t, util, 0.0, 10.0, level=0.9, hold=hold * DT)
    if step + hold < 500:
        assert rec == pytest.approx(step * DT)
    else:
        assert rec is None


@given(st.lists(st.booleans(), max_size=60))
def test_longest_run_matches_a_split(mask: list[bool]) -> None:
    runs = "".join("1" if m else "0" for m in mask).split("0")
    assert longest_run(np.array(mask, dtype=bool)) == max((len(r) for r in runs), default=0)


@pytest.mark.parametrize("xi", [0.004, 0.012, 0.03])
def test_true_slope_is_the_laws(xi: float) -> None:
    """The slope the metrics compute is the law's own derivative (a fine central difference) below, near and
    beyond the peak (1.21 %) of a hot, rough, thermal rail; away from the peak it also equals the slope the
    plant's drive reports (from its creep-curve table, coarse where the curvature is large: near the peak the
    table's slope differs, 0.59 against 0.09 at 1.2 %, so it is not the reference there)."""
    from bench.analysis.metrics import true_slope
    from bench.run.scenario import HIGH_SPEED_DRIVE as drive_params
    from plant.drive import Drive, DriveState, RailState, wheel_forces

    v, theta, rail = 50.0, 30.0, RailState(friction=0.30, roughness=0.3)
    ours = true_slope(drive_params, np.array([0.0]), np.array([0.30]), np.array([0.3]), np.array([1.0]),
                      np.array([xi]), np.array([v]), np.array([theta]))[0]
    h = 1e-6
    f = wheel_forces(drive_params, rail, theta, np.array([xi - h, xi + h]), v).fx / drive_params.wheel_load
    assert ours == pytest.approx((f[1] - f[0]) / (2 * h), rel=0.02, abs=0.05)
    if abs(xi - 0.012) > 0.005:
        drive = Drive(drive_params, DriveState(speed=v, omega=v * (1 + xi) / drive_params.wheel_radius,
                                               theta_bulk=theta), rail)
        assert ours == pytest.approx(drive.step(0.0, 1e-4).slope, rel=0.02)


def test_the_drive_comes_back_from_the_recording_metadata() -> None:
    """drive_from_metadata inverts drive_metadata + law_metadata (as strings, the way MCAP stores them): the same
    fields and the same resolved law parameters on every rail."""
    from bench.recording.metadata import metadata_record
    from bench.run.manifest import drive_from_metadata, drive_metadata, law_metadata
    from bench.run.scenario import HIGH_SPEED_DRIVE

    meta = {"drive": metadata_record("drive", drive_metadata(HIGH_SPEED_DRIVE)),
            "creep_law": metadata_record("creep_law", law_metadata(HIGH_SPEED_DRIVE))}
    back = drive_from_metadata(meta)
    for name in ("wheel_radius", "inertia", "mass", "wheel_load", "max_torque", "law", "reference_friction",
                 "material", "davis_a"):
        assert getattr(back, name) == getattr(HIGH_SPEED_DRIVE, name)
    for friction, roughness in ((0.30, 0.3), (0.10, 1.0)):
        assert back.rail_params(friction, roughness) == HIGH_SPEED_DRIVE.rail_params(friction, roughness)
    assert drive_from_metadata({"drive": meta["drive"]}) is None
    unknown_law = {**meta, "creep_law": {**meta["creep_law"], "name": "future-law-v9"}}
    no_inertia = {**meta, "drive": {k: v for k, v in meta["drive"].items() if k != "inertia"}}
    assert drive_from_metadata(unknown_law) is None and drive_from_metadata(no_inertia) is None


def test_slope_error_of_a_peak_seeking_run_and_none_for_a_baseline(tmp_path: Path) -> None:
    """Short lockstep runs at speed (high-speed-v2, 3 s): the peak-seeking controller's slope estimate is scored
    against the true curve's slope over the samples with the loop engaged, seeds 0-2: measured 2.20, 4.91, 4.46
    (2.20, 4.95, 4.25 before the probe's gate and the steady climb rule, 1.25, 6.58, 4.48 before the
    rail-condition library). That is about the RMS of the true slope itself over
    those samples (then 1.30, 6.57, 4.79; correlation of
    estimate and truth -0.10, 0.12, 0.07): in 3 s near the flat top the dither estimate says "near zero" and
    little more, so the bound holds the figure, not a tracking quality. Scoring the samples before the loop
    engages (true slope ~30 on the linear part) gives 13.7-15.0. The constant-creepage baseline estimates no
    slope (None)."""
    from bench.run.assembly import run_lockstep
    from bench.run.spec import RunSpec

    def measured(name: str, seed: int) -> MetricsResult:
        path = tmp_path / f"{name}-{seed}.mcap"
        run_lockstep(RunSpec(scenario="high-speed-v2", controller=name, duration_s=3.0, seed=seed), out_path=path)
        return metrics_from_recording(path)

    errors = [measured("peak-seeking", seed).slope_rms_error for seed in (0, 1, 2)]
    assert all(e is not None for e in errors), errors
    assert 0.5 < min(errors) and max(errors) < 8.0 and float(np.mean(errors)) < 5.0, errors
    cc = measured("constant-creepage", 0)
    assert cc.slope_rms_error is None and "estimates no slope" in cc.slope_note


def test_a_missing_recovery_reads_n_a_without_a_unit(metrics: MetricsResult) -> None:
    import dataclasses

    drops = tuple(dataclasses.replace(d, recovery_time_s=None) for d in metrics.drops)
    text = str(dataclasses.replace(metrics, recovery_time_s=None, drops=drops))
    assert "n/a s " not in text and not text.endswith("n/a s") and "recovery time         n/a (worst drop)" in text
    assert "recovery n/a" in text


def test_torsional_oscillation_of_a_synthetic_shaft_torque() -> None:
    """A 60 Hz oscillation of 5 % (RMS) on a 20 kN m mean, growing to 20 % amplitude after 1 s: the ratio is the
    band's RMS, the spell the time the moving RMS stays above 10 %; a 5 Hz swing (outside the band) is ignored."""
    from bench.analysis.torsional import torsional_oscillation

    period, mean = 0.005, 20e3
    t = np.arange(0.0, 2.0, period)
    steady = mean * (1 + 0.05 * np.sqrt(2) * np.sin(2 * np.pi * 60 * t) + 0.3 * np.sin(2 * np.pi * 5 * t))
    osc = torsional_oscillation(steady, period, 60.0)
    assert osc.rms_ratio == pytest.approx(0.05, rel=0.02) and osc.spell_s == 0.0
    assert osc.band_hz == (30.0, 90.0)
    grown = mean * (1 + np.where(t < 1.0, 0.02, 0.2) * np.sin(2 * np.pi * 60 * t))
    spell = torsional_oscillation(grown, period, 60.0).spell_s
    assert 0.9 < spell <= 1.05                     # the second half, within a window's smear
    with pytest.raises(ParameterError, match="mode_hz"):
        torsional_oscillation(steady, period, 120.0)
