"""Controllers on the bus and `bench compare`: who reads the plant truth, the JSON schema, the targets."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from bench.canbus.codec import Codec
from bench.cli import main
from bench.commands.compare import COMPARED, KEYS, ORACLE_TOLERANCE, comparison, oracle_excess, targets, \
    torsional_targets
from bench.run.assembly import controller_node
from bench.run.controllers import calibrated_params, controller_params
from bench.run.spec import RunSpec
from bench.run.lockstep import LockstepBench
from bench.run.scenario import get_scenario
from controller.baselines import get_controller, list_controllers
from controller.slip_controller import ControllerInputs
from plant.errors import ParameterError

TRUTH = {"PlantTruth", "PlantTruthPeak"}


@pytest.fixture(scope="module")
def codec() -> Codec:
    return Codec.from_dbc()


def test_only_the_oracle_subscribes_to_plant_truth(codec: Codec) -> None:
    assert set(COMPARED) == set(list_controllers())
    db = codec.database
    truth_ids = {db.get_message_by_name(m).frame_id for m in TRUTH}
    for name in COMPARED:
        node = controller_node(RunSpec(scenario="dry-start-v1", controller=name), codec=codec)
        consumed = set(node._consumed.values())
        assert (consumed & TRUTH) == (TRUTH if name == "oracle" else set()), name
        # the lockstep bench filters each node's bus on what it consumes: no truth frame reaches the others
        with LockstepBench([node]) as bench:
            filters = bench._buses[node.name].filters or []
        ids = {f["can_id"] for f in filters}
        assert (ids & truth_ids) == (truth_ids if name == "oracle" else set()), name


def test_peak_seeking_reads_the_motor_encoder_only_on_a_torsional_drive(codec: Codec) -> None:
    """The controller node consumes DriveTorsion when its controller watches a torsional drive, and hands the
    motor-side speed to the controller's step; on a rigid axle or for a baseline it does not consume it."""
    for scenario, name, consumed in (("stick-slip-v1", "peak-seeking", True), ("default-v2", "peak-seeking", False),
                                     ("stick-slip-v1", "constant-creepage", False)):
        node = controller_node(RunSpec(scenario=scenario, controller=name), codec=codec)
        assert ("DriveTorsion" in node._consumed.values()) is consumed, (scenario, name)
    frame = codec.message("DriveTorsion", {"MotorAngularSpeed": 21.5, "ShaftTorque": 1e4}, counter=0, timestamp=0.01)
    assert node.handle(frame) is False
    node = controller_node(RunSpec(scenario="stick-slip-v1"), codec=codec)
    assert node.handle(frame) and node._pending == {"motor_speed": pytest.approx(21.5)}


def _peak(codec: Codec, xi: float, counter: int):
    return codec.message("PlantTruthPeak", {"PeakMu": 0.3, "PeakCreepage": xi, "WheelBulkTemperature": 0.0,
                                            "PlantState": 0}, counter=counter, timestamp=0.01 * (counter + 1))


def test_oracle_takes_its_setpoint_from_plant_truth_peak(codec: Codec) -> None:
    oracle = controller_node(RunSpec(scenario="dry-start-v1", controller="oracle"), codec=codec)
    assert oracle.handle(_peak(codec, 0.0123, 0))
    assert oracle.controller.state.setpoint == pytest.approx(0.0123, abs=1e-5)
    other = controller_node(RunSpec(scenario="dry-start-v1", controller="peak-seeking"), codec=codec)
    before = other.controller.state.setpoint
    assert not other.handle(_peak(codec, 0.0123, 0))  # ignored: not consumed
    assert other.controller.state.setpoint == before


def _truth(codec: Codec, xi: float, counter: int):
    return codec.message("PlantTruth", {"TrueCreepage": xi, "CreepForce": 6e4, "TrueMu": 0.3,
                                        "ContactTemperature": 20.0}, counter=counter, timestamp=0.01 * (counter + 1))


def test_oracle_loop_acts_on_the_true_creepage(codec: Codec) -> None:
    """Same measurements (filter creepage ~1.2 %), the oracle told a true creepage above / below its set point:
    it cuts the torque / keeps it at the demand."""
    drive = get_scenario("dry-start-v1").drive
    r, v = drive.wheel_radius, 20.0
    meas = ControllerInputs(demand=40e3, wheel_speed=v * 1.012 / r, motor_torque=3e4, ground_speed=v)
    torques = {}
    for told in (None, 0.030, 0.005):
        oracle = get_controller("oracle").make(calibrated_params("oracle", drive))
        oracle.observe_truth_peak(0.012)
        for _ in range(200):                               # engage on the filter's creepage (1.2 %)
            oracle.step(meas)
        if told is not None:
            oracle.observe_truth(told)
        torques[told] = [oracle.step(meas).torque_request for _ in range(20)][-1]
    assert torques[0.030] < torques[None] - 1e3            # true creepage beyond the set point: less torque
    assert torques[0.005] >= torques[None] and torques[0.005] > torques[0.030] + 5e3   # below it: more
    node = controller_node(RunSpec(scenario="dry-start-v1", controller="oracle"), codec=codec)
    assert node.handle(_truth(codec, 0.0234, 0))
    assert node.controller.true_creepage == pytest.approx(0.0234, abs=1e-5)


def test_oracle_excess_is_the_worst_force_ratio_over_the_oracle() -> None:
    doc = {"scenarios": {"a": {"oracle": {"force_ratio_to_oracle": 1.0}, "x": {"force_ratio_to_oracle": 0.99}},
                         "b": {"oracle": {"force_ratio_to_oracle": 1.0}, "x": {"force_ratio_to_oracle": 1.004},
                               "y": {"force_ratio_to_oracle": None}}}}
    assert oracle_excess(doc) == pytest.approx(0.004)
    assert oracle_excess({"scenarios": {"a": {"oracle": {"force_ratio_to_oracle": 1.0}}}}) is None


def test_controllers_are_calibrated_for_the_scenario_vehicle() -> None:
    climb = get_scenario("long-climb-v1").drive
    for name in COMPARED:
        p = calibrated_params(name, climb)
        assert p.model.vehicle_mass == climb.mass and p.max_torque == climb.max_torque
        assert p.model.axle_load == 2 * climb.wheel_load


def test_peak_seeking_watches_a_torsional_drive_it_can_see() -> None:
    """The torsional watch is calibrated from the run's shaft (free mode, rotor share); none on a rigid axle or
    for a mode at or above the controller's 100 Hz Nyquist rate."""
    from dataclasses import replace

    from plant.drive.shaft import TorsionParams

    shaft = get_scenario("stick-slip-v1").drive
    watch = calibrated_params("peak-seeking", shaft).torsion
    assert watch.mode_frequency == pytest.approx(60.34, abs=0.01) and watch.rotor_share == pytest.approx(0.8)
    assert calibrated_params("peak-seeking", replace(shaft, torsion=None)).torsion is None
    stiff = replace(shaft, torsion=TorsionParams(32.0, 2.3e9, 0.01))
    assert calibrated_params("peak-seeking", stiff).torsion is None


def test_a_partial_params_file_keeps_the_scenario_vehicle(tmp_path: Path) -> None:
    """Only the given keys change: the rest stays calibrated for the run's vehicle, not the plain defaults."""
    drive = get_scenario("long-climb-v1").drive
    path = tmp_path / "partial.json"
    path.write_text(json.dumps({"pi": {"kp": 30.0}}))
    loaded = controller_params("peak-seeking", drive, path)
    calibrated = calibrated_params("peak-seeking", drive)
    assert loaded.pi.kp == 30.0 != calibrated.pi.kp
    assert loaded.model == calibrated.model and loaded.model.vehicle_mass == drive.mass
    assert loaded.estimator == calibrated.estimator and loaded.max_torque == calibrated.max_torque
    path.write_text(json.dumps({"pi": {"kq": 30.0}}))
    with pytest.raises(ParameterError, match="kq"):
        controller_params("peak-seeking", drive, path)


def test_comparison_ratios_and_targets() -> None:
    m = {"utilisation": 0.9, "mu_rms_error": 0.01, "max_creepage_over_optimum": 1.2, "recovery_time_s": None}
    metrics = {s: {"peak-seeking": {**m, "mean_tractive_force_N": f_ps},
                   "best-fixed": {**m, "mean_tractive_force_N": f_bf},
                   "oracle": {**m, "mean_tractive_force_N": 100.0}}
               for s, f_ps, f_bf in (("wet-start-v1", 98.0, 90.0), ("oil-spot-v1", 96.0, 94.0),
                                     ("dry-high-speed-v3", 99.0, 96.0))}
    doc = comparison(metrics)
    assert doc["scenarios"]["wet-start-v1"]["peak-seeking"]["force_ratio_to_oracle"] == pytest.approx(0.98)
    assert doc["scenarios"]["oil-spot-v1"]["oracle"]["force_ratio_to_oracle"] == 1.0
    spins = {s: {"peak-seeking": 0.6 if s == "oil-spot-v1" else 0.0} for s in metrics}
    found = targets(doc, spins)
    verdicts = [t.passed for t in found if not t.info]
    # worst ratio 0.96 (oil spot) < 0.97 MISS; suite means 97.67 / 93.33 - 1 = 4.6 % >= 4 % PASS; mu PASS;
    # spin 0.6 s MISS; nobody above the oracle PASS
    assert verdicts == [False, True, True, False, True]
    assert "oil-spot-v1" in found[0].what and found[0].value == pytest.approx(0.96)
    assert found[1].value == pytest.approx((98 + 96 + 99) / (90 + 94 + 96) - 1)
    bound = [t for t in found if t.info]                 # what the suite-mean target could reach at most
    assert len(bound) == 1 and bound[0].value == pytest.approx(300.0 / 280.0 - 1) and str(bound[0]).startswith("INFO")
    metrics["oil-spot-v1"]["best-fixed"]["mean_tractive_force_N"] = 100.0 * (1 + 2 * ORACLE_TOLERANCE)
    assert targets(comparison(metrics), spins)[-1].passed is False


def test_torsional_targets_only_where_a_torsional_drive_ran() -> None:
    """Issue 16's targets: the worst torsional RMS ratio, spell and force ratio over the torsional scenarios."""
    m = {"utilisation": 0.9, "mu_rms_error": 0.01, "max_creepage_over_optimum": 1.2, "recovery_time_s": None}
    metrics = {"stick-slip-v1": {"peak-seeking": {**m, "mean_tractive_force_N": 96.0, "torsional_rms_ratio": 0.04,
                                                  "torsional_spell_s": 0.6},
                                 "oracle": {**m, "mean_tractive_force_N": 100.0, "torsional_rms_ratio": 0.02,
                                            "torsional_spell_s": 0.0}},
               "wet-start-v1": {"peak-seeking": {**m, "mean_tractive_force_N": 90.0},
                                "oracle": {**m, "mean_tractive_force_N": 100.0}}}
    found = torsional_targets(comparison(metrics))
    assert [(t.value, t.passed) for t in found] == [(0.04, True), (0.6, False), (pytest.approx(0.96), True)]
    assert found[0].what in {t.what for t in targets(comparison(metrics), {})}
    del metrics["stick-slip-v1"]
    assert torsional_targets(comparison(metrics)) == []


def test_compare_json_has_exactly_the_schema(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "cmp.json"
    assert main(["compare", "--scenarios", "dry-start-v1", "--duration", "0.3", "--out", str(tmp_path),
                 "--json", str(out), "--no-progress"]) == 0
    doc = json.loads(out.read_text())
    assert list(doc) == ["scenarios"] and list(doc["scenarios"]) == ["dry-start-v1"]
    per = doc["scenarios"]["dry-start-v1"]
    assert sorted(per) == sorted(COMPARED)
    for name, figures in per.items():
        assert sorted(figures) == sorted(KEYS), name
        assert figures["mean_tractive_force_N"] > 0
    assert per["oracle"]["force_ratio_to_oracle"] == 1.0
    printed = capsys.readouterr().out
    verdicts = [line.split()[0] for line in printed.splitlines() if "(target " in line]
    assert len(verdicts) == 5 and set(verdicts) <= {"PASS", "MISS", "n/a"}, printed
    # one scenario ran: the worst force ratio is its own, the suite mean is over it alone
    assert any("(worst: dry-start-v1)" in line for line in printed.splitlines() if "(target " in line), printed
    assert (tmp_path / "dry-start-v1.png").stat().st_size > 0
    assert (tmp_path / "force_ratio_to_oracle.png").stat().st_size > 0


def test_compare_on_a_dask_local_cluster_gives_the_local_figures(tmp_path: Path,
                                                                 capsys: pytest.CaptureFixture[str]) -> None:
    """The same cases on 2 local worker processes and on a Dask LocalCluster (127.0.0.1, no dashboard) give the
    same JSON, and each says where it ran and its wall against its CPU time."""
    distributed = pytest.importorskip("distributed")
    argv = ["compare", "--scenarios", "dry-start-v1", "wet-to-dry-v1", "--controllers", "peak-seeking", "oracle",
            "--duration", "0.3", "--no-plot", "--no-progress"]
    assert main([*argv, "--out", str(tmp_path / "local"), "--json", str(tmp_path / "local.json")]) == 0
    local = capsys.readouterr().out
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, protocol="tcp://",
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        assert main([*argv, "--out", str(tmp_path / "dask"), "--json", str(tmp_path / "dask.json"),
                     "--dask", cluster.scheduler_address]) == 0
    on_dask = capsys.readouterr().out
    assert json.loads((tmp_path / "dask.json").read_text()) == json.loads((tmp_path / "local.json").read_text())
    assert "runs: 4 (1.2 s simulated) on 2 local process(es) in " in local and " s CPU in the workers (" in local
    assert f"runs: 4 (1.2 s simulated) on Dask at {cluster.scheduler_address} in " in on_dask


def test_compare_on_another_plant_law(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """--law/--param put every run on that plant (recorded in each recording's creep_law metadata) and say so;
    an unknown law parameter is refused before anything runs, naming it."""
    from bench.recording import Recording

    assert main(["compare", "--scenarios", "high-speed-v2", "--controllers", "peak-seeking", "oracle",
                 "--duration", "0.3", "--law", "polach", "--param", "B=0.3", "--out", str(tmp_path),
                 "--no-plot", "--no-progress"]) == 0
    assert "plant: --law polach B=0.3" in capsys.readouterr().out
    for name in ("peak-seeking", "oracle"):
        law = Recording(tmp_path / f"high-speed-v2--{name}.mcap").metadata()["creep_law"]
        assert law["name"] == "polach-v1" and json.loads(law["params"])["B"] == 0.3
    assert main(["compare", "--scenarios", "high-speed-v2", "--param", "nope=1", "--out", str(tmp_path / "x")]) == 1
    assert "nope" in capsys.readouterr().err and not (tmp_path / "x").exists()


def test_compare_rejects_unknown_names(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["compare", "--scenarios", "nope-v1"]) == 1
    assert main(["compare", "--controllers", "magic"]) == 1
    err = capsys.readouterr().err
    assert "nope-v1" in err and "magic" in err


def test_the_thermal_plant_leaves_a_fixed_set_point_little_to_lose_at_speed() -> None:
    """Why the high-speed target (>= 5 % over constant creepage) is out of reach (docs/controllers.md):
    on high-speed-v2's plant a set point fixed at the 5 m/s peak keeps > 98 % of the peak force at 50 m/s with
    the hot tread, while under Polach's slip-velocity friction it keeps < 85 %."""
    import numpy as np

    from bench.run.scenario import HIGH_SPEED_DRIVE, HOT_TREAD_K
    from plant.drive import DriveParams, RailState, wheel_forces
    from plant.drive.peak import creep_peak

    def share_at_speed(drive: DriveParams, rail: RailState, theta: float) -> float:
        fixed = float(creep_peak(5.0, 0.0, rail, drive).creepage)
        fx = wheel_forces(drive, rail, theta, np.array([[fixed]]), np.array([[50.0]])).fx[0, 0] / drive.wheel_load
        return float(fx) / float(creep_peak(50.0, theta, rail, drive).traction_coeff)

    thermal = share_at_speed(HIGH_SPEED_DRIVE, RailState(friction=0.30, roughness=0.3), HOT_TREAD_K)
    polach = share_at_speed(DriveParams(mass=HIGH_SPEED_DRIVE.mass, law="polach"),
                            RailState(friction=0.35, roughness=0.3), 0.0)
    assert 0.98 < thermal < 1.0 and polach < 0.85
