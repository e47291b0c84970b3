"""Faults in the real-time multi-process mode: fault specs in a node process's loop, a controller process killed
with SIGKILL and a new one joining, ``bench run --realtime`` through the CLI.

The fail-safe is judged from the recording alone (bench.analysis.failsafe). Wall time: about 25 s on two shared
cores for the processes of three runs (most of it interpreter start-up); the rest runs in-process.
"""
from __future__ import annotations

import re
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bench.analysis.failsafe import MESSAGES, command_losses
from bench.analysis.summary import load_trace
from bench.canbus.codec import Codec
from bench.canbus.dbc import cycle_time_s
from bench.cli import main
from bench.commands.run_realtime import bus_from_args
from bench.faults import Fault, FaultFilter
from bench.faults.spec import dump_faults, fault_to_dict, load_faults, parse_fault
from bench.realtime.bench_nodes import FaultyGroup, process_group
from bench.realtime.node_process import BusConfig
from bench.realtime.remote_server import RemoteServer
from bench.realtime.run_events import LAUNCHER
from bench.realtime.runner import NodeEvent, run_realtime
from bench.recording import Recording
from bench.recording.schemas import EVENTS_TOPIC
from bench.recording.recover import recover
from bench.run.scenario import DEFAULT_SCENARIO, PART_DEMAND
from bench.run.assembly import fault_seed
from bench.run.spec import RunSpec
from plant.errors import BenchError, ParameterError

CODEC = Codec.from_dbc()
IDS = {m.name: m.frame_id for m in CODEC.database.messages}
CYCLE = cycle_time_s(CODEC.database.get_message_by_name("TractionCommand"))  # [s]
TIMEOUT = 3 * CYCLE  # the plant's command timeout [s]
TAU = DEFAULT_SCENARIO.drive.torque_lag


# -- fault specs (in-process) -----------------------------------------------------------------------------------
def test_fault_text_forms():
    assert parse_fault("drop:0.2") == Fault("drop", probability=0.2)
    assert parse_fault("burst:0.05,burst=6") == Fault("burst", probability=0.05, burst=6)
    assert parse_fault("delay:0.002,jitter=0.006,messages=TractionCommand") == \
        Fault("delay", ("TractionCommand",), delay=0.002, jitter=0.006)
    assert parse_fault("stop,start=1,end=1.5") == Fault("stop", start=1.0, end=1.5)
    assert parse_fault("corrupt,p=0.3,messages=WheelSpeed+VehicleSpeed") == \
        Fault("corrupt", ("WheelSpeed", "VehicleSpeed"), probability=0.3)


@pytest.mark.parametrize("text, word", [("babble:1", "kind"), ("freeze:0.5", "takes no value"),
                                        ("drop:lots", "number"), ("drop:1.5", "probability"),
                                        ("drop,colour=red", "key=value"), ("stop,start=2,end=1", "end")])
def test_bad_fault_texts_name_the_problem(text: str, word: str):
    with pytest.raises(ParameterError, match=word):
        parse_fault(text)


faults_st = st.builds(
    lambda kind, msgs, start, length, p, burst, delay: Fault(kind, msgs, start=start, probability=p,
                                                             end=None if length is None else start + length,
                                                             burst=burst, delay=delay),
    st.sampled_from(["drop", "burst", "delay", "duplicate", "reorder", "corrupt", "freeze", "stop"]),
    st.lists(st.sampled_from(sorted(IDS)), max_size=3, unique=True).map(tuple),
    st.floats(0, 5), st.none() | st.floats(0.01, 5), st.floats(0, 1), st.integers(1, 20), st.floats(0, 1))


@settings(max_examples=30, deadline=None)
@given(faults=st.lists(faults_st, max_size=4))
def test_fault_json_round_trips(tmp_path_factory, faults):
    path = dump_faults(faults, tmp_path_factory.mktemp("faults") / "f.json")
    assert load_faults(path) == tuple(faults)
    assert all(isinstance(fault_to_dict(f)["messages"], list) for f in faults)


def test_a_faulty_group_filters_what_the_process_sends_on_the_node_time():
    """The controller group ticked on a simulated 5 ms clock: every TractionCommand dropped before 0.1 s,
    nothing at all sent in [0.2, 0.3), untouched otherwise; the counts say so."""
    faults = (Fault("drop", ("TractionCommand",), end=0.1), Fault("stop", start=0.2, end=0.3))
    group = FaultyGroup(process_group(RunSpec(), "controller", codec=CODEC), faults, seed=1)
    sent: list[tuple[float, int]] = []
    for k in range(80):
        t = k * CYCLE
        sent += [(t, f.arbitration_id) for f in group.tick(t)]
    commands = np.array([t for t, i in sent if i == IDS["TractionCommand"]])
    assert commands.min() >= 0.1 - 1e-9
    assert not any(0.2 - 1e-9 <= t < 0.3 - 1e-9 for t, _ in sent)
    assert len(commands) == 80 - 20 - 20  # one per cycle outside the two windows
    assert group.fault_counts["drop"] == 20 and group.fault_counts["stop"] == 20 + 10  # + AdhesionEstimate
    with pytest.raises(ParameterError, match="unknown messages"):
        FaultyGroup(process_group(RunSpec(), "controller", codec=CODEC), (Fault("drop", ("Nonsense",)),))


def test_run_options_are_checked_before_anything_starts(tmp_path: Path):
    with pytest.raises(ParameterError, match="node"):
        NodeEvent(1.0, "recorder", "stop")
    assert NodeEvent(1.0, "recorder", "kill").node == "recorder"  # to see what a recorder crash loses
    with pytest.raises(ParameterError, match="action"):
        NodeEvent(1.0, "plant", "pause")
    with pytest.raises(ParameterError, match="after the run"):
        run_realtime(RunSpec(duration_s=1.0), out=tmp_path / "x.mcap", events=[NodeEvent(2.0, "plant", "kill")])
    with pytest.raises(ParameterError, match="faults"):
        RunSpec(duration_s=1.0, faults=[("recorder", Fault("stop"))])
    assert bus_from_args("virtual", None) is None
    assert bus_from_args("remote", "ws://127.0.0.1:1/") == BusConfig("remote", "ws://127.0.0.1:1/")
    for interface, channel in [("remote", None), ("virtual", "bench")]:
        with pytest.raises(ParameterError, match="--channel|--interface"):
            bus_from_args(interface, channel)


def test_node_command_rejects_a_bad_fault_in_one_line(capsys):
    code = main(["plant", "--interface", "remote", "--channel", "ws://127.0.0.1:9/", "--fault", "drop:2"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1 and err[-1].startswith("error: ") and "probability" in err[-1]


# -- real processes ---------------------------------------------------------------------------------------------
# Every window below is derived from what this run measured, never from a hope about scheduling: the nodes' own
# clocks give their release lateness and execution times (JitterReport) and, per identifier, the largest delay
# from a frame's release by its sender to its reception (NodeReport.latency: the sender's lateness, the
# transport through the remote server and the receiver's own lag). On an idle machine these are a few ms; beside
# two CPU hogs, tens to hundreds of ms, and the windows widen with them.
def _losses(path: Path):
    return command_losses(load_trace(path, messages=MESSAGES), CODEC.database, tau=TAU)


def _latency(run, node: str, name: str) -> float:
    """Largest delay [s] from release to reception of ``name`` at ``node`` in this run."""
    return run.nodes[node].latency[IDS[name]]


def _gap(run, node: str = "plant") -> float:
    """Longest a node may go between two cycles it runs [s]: its period, its worst lateness and its longest
    execution (after an overrun the loop runs the latest release passed)."""
    j = run.nodes[node].jitter
    return j.period + j.max + j.max_exec


def _safe_window(run) -> tuple[float, float]:
    """Bounds of ``time_to_safe`` [s] (the drop of the applied torque, read from MotorFeedback's decay, after
    the last command's recorder stamp): the plant applies zero from the cycle before the first one that finds
    the command older than its timeout, so no sooner than the timeout less one plant gap and the recorder's
    delay on that command's stamp; no later than the timeout after the plant received it, plus a plant gap (the
    sensor's sample may be one gap old) and the recorder's delay on the feedback; plus the feedback noise
    (40 N m on >= 1 kN: tau * ln(1.04) < 0.5 ms)."""
    low = TIMEOUT - _gap(run) - _latency(run, "recorder", "TractionCommand") - 5e-4
    high = TIMEOUT + _latency(run, "plant", "TractionCommand") + _gap(run) + \
        _latency(run, "recorder", "MotorFeedback") + 5e-4
    return low, high


def _report_bound(run) -> float:
    """Latest the first CommandTimeout report may be stamped after the last command [s]: the timeout after the
    plant received the command, a plant gap to notice it, one PlantTruthPeak period (10 ms) and a gap to send
    it, and the recorder's delay on it."""
    return TIMEOUT + _latency(run, "plant", "TractionCommand") + 2 * _gap(run) + 0.010 + \
        _latency(run, "recorder", "PlantTruthPeak")


def _assert_safe_state(run, loss):
    """The plant dropped its torque within the window, said CommandTimeout, and stayed there until commands
    came back; returns ``loss``. The decay is timed when the torque before the loss was steady and above 1 kN
    (bench.analysis.failsafe); the report and the zero torque afterwards are judged on every loss."""
    assert loss.safe_reported is not None, loss
    if loss.torque_dropped is not None:
        low, high = _safe_window(run)
        assert low <= loss.time_to_safe <= high, (loss, low, high)
    assert TIMEOUT - _latency(run, "recorder", "TractionCommand") <= loss.time_to_report <= _report_bound(run), \
        (loss, _report_bound(run))
    path = run.recording
    trace = load_trace(path, messages=MESSAGES)
    peak, fb = trace["PlantTruthPeak"], trace["MotorFeedback"]
    # reports stamped before the next command could have been released (its stamp less the recorder's delay)
    # were made before the plant had it
    returned = np.inf if loss.next_command is None else \
        loss.next_command - _latency(run, "recorder", "TractionCommand")
    # once the plant has had every command released before the loss (a late one may resume Running for a
    # timeout: seen beside two CPU hogs), reports say CommandTimeout until commands return
    held = (peak["t"] >= loss.last_command + _report_bound(run)) & (peak["t"] < returned)
    assert np.all(peak["PlantState"][held] == 1), "CommandTimeout until commands return"
    # zero torque applied: the lag decays towards 0 (under 1 % of the torque before, e^-5, after 5 tau from the
    # report, plus a plant gap and the recorder's delay) and stays there, within the sensor's 40 N m noise
    drop = loss.safe_reported if loss.torque_dropped is None else loss.torque_dropped
    late = (fb["t"] > drop + 5 * TAU + _gap(run) + _latency(run, "recorder", "MotorFeedback")) & (fb["t"] < returned)
    assert np.all(np.abs(fb["MotorTorque"][late]) < 0.01 * abs(loss.torque_before) + 200.0)
    return loss


KILL, RESTART = 1.0, 1.4  # s
DROP_END, STOP = 0.4, (2.1, 2.4)  # s
DURATION = 2.8  # s


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory):
    """One run (the interpreters' start-up is most of the wall time): 60 % demand from standstill (part-demand-v1:
    the torque is the demand's, steady, whatever the slip controller's search does); the controller
    process has faults from a JSON file (30 % of TractionCommand dropped before 0.4 s, nothing sent in
    [2.1, 2.4): a sender that stops and comes back); it is SIGKILLed at 1.0 s (torque at the demand) and a new
    controller process (with the same faults) joins at 1.4 s."""
    tmp = tmp_path_factory.mktemp("realtime-faults")
    faults = (Fault("drop", ("TractionCommand",), probability=0.3, end=DROP_END),
              Fault("stop", start=STOP[0], end=STOP[1]))
    with RemoteServer(log=tmp / "can_remote.log") as server:
        spec = RunSpec(scenario=PART_DEMAND.name, seed=2, duration_s=DURATION,
                       faults=[("Controller", f) for f in faults], fault_seed=7)
        return run_realtime(spec, out=tmp / "run.mcap", bus=BusConfig("remote", server.url), workdir=tmp / "work",
                            events=[NodeEvent(KILL, "controller", "kill"),
                                    NodeEvent(RESTART, "controller", "start")])


def _loss_spanning(run, losses, t0: float, t1: float):
    """The command loss from the last command released at or before ``t0`` [s of the run] (stamped at most the
    recorder's delay later) to the first one released at or after ``t1`` (stamped no earlier), if any."""
    late = _latency(run, "recorder", "TractionCommand")
    spanning = [loss for loss in losses if loss.last_command <= t0 + late
                and (loss.next_command is None or loss.next_command >= t1)]
    assert spanning, (t0, t1, losses)
    if len(spanning) > 1:  # seen beside two CPU hogs: a recorder delay of 0.7 s
        pytest.skip(f"the recorder's delay on commands ({late:.3f} s) blurs its stamps across [{t0:.3f}, "
                    f"{t1:.3f}] s: {len(spanning)} gaps could be the one under way, the recording cannot say which")
    return spanning[0]


def _require_the_new_controller_ran(run, until: float) -> None:
    """Skip, saying why, when the machine gave the new controller process no cycle before ``until`` [s]: the
    situation under test never arose (seen with a load average of 16 on two cores: the spare told to go at
    1.4 s ran its first cycle after the end of the run)."""
    fresh = run.nodes["controller#2"].jitter
    if fresh.cycles == 0 or fresh.joined * fresh.period >= until:
        pytest.skip(f"the new controller process ran {fresh.cycles} cycles, the first after "
                    f"{fresh.joined * fresh.period:.2f} s: starved by the machine, nothing to judge before {until} s")


def _require_a_loop_that_can_hold_traction(run, loss) -> None:
    """Skip, saying why, a traction claim this run cannot support: no traction before the loss (under 1 kN m:
    nothing to come back to) or a plant whose gaps exceed the controller's 15 ms sensor timeout (the controller
    then holds torque down for stale sensors, which is its fail-safe, not a fault)."""
    if abs(loss.torque_before) < 1000.0:
        pytest.skip(f"no traction before the loss ({loss.torque_before:.0f} N m): nothing to come back to")
    if _gap(run) > TIMEOUT:
        pytest.skip(f"the plant's gap reached {1e3 * _gap(run):.0f} ms > the controller's 15 ms sensor timeout: "
                    "the loop could not hold traction on this machine")


def _command_frames(run) -> list:
    return [f for f in Recording(run.recording).frames() if f.message.arbitration_id == IDS["TractionCommand"]]


def _since_start(recording: Recording, frame) -> float:
    """The frame's time since the run's common start [s] (log times are ns since the Unix epoch)."""
    return (frame.log_time_ns - recording.start_ns) / 1e9


def _command_times(run) -> np.ndarray:
    rec = Recording(run.recording)
    return np.array([_since_start(rec, f) for f in _command_frames(run)])


@pytest.mark.realtime
def test_a_killed_controller_puts_the_plant_in_its_safe_state_within_3_cycles(run):
    killed_at, started_at = (record.done for record in run.events)
    assert run.killed == ("controller",) and killed_at >= KILL
    loss = _loss_spanning(run, _losses(run.recording), killed_at, started_at)
    # the last command came from the process before it died; nothing came until the new one started (if the
    # machine let it start before the end)
    assert loss.next_command is None or loss.next_command >= started_at
    _assert_safe_state(run, loss)


@pytest.mark.realtime
def test_a_new_controller_process_brings_traction_back(run):
    killed_at, started_at = (record.done for record in run.events)
    _require_the_new_controller_ran(run, STOP[0])
    loss = _loss_spanning(run, _losses(run.recording), killed_at, started_at)
    fresh = run.nodes["controller#2"]
    assert fresh.jitter.cycles > 0 and fresh.sent[IDS["TractionCommand"]] > 0
    # everything the new process sent reached the recorder (TCP): every command after the gap is its own
    commands = _command_times(run)
    assert np.count_nonzero(commands >= loss.next_command) == fresh.sent[IDS["TractionCommand"]]
    # the plant accepts the new commands (the first may be discarded: a new alive counter sequence, refused as
    # "repeated" when it starts on the dead process's last counter, else accepted or a jump; the other discarded
    # frames are the counter jumps of the random drops and of the stop window, which is "repeated" too when the
    # frames made and dropped in it are one short of a multiple of 16 -- how many the machine let the loop make):
    # the plant sees the commands the recorder saw, so it refuses as "repeated" exactly the recorded commands
    # whose counter equals the one before. Running is reported within two of the new controller's gaps (the
    # second command), the plant's delay on it, a plant gap and a report period (10 ms) and a gap after it, and
    # the recorder's delay on the report
    bad = run.nodes["plant"].bad
    assert set(bad) <= {"wrong_sequence", "repeated"}, bad
    counters = np.array([_counter(f) for f in _command_frames(run)])
    repeats = np.flatnonzero(counters[1:] == counters[:-1]) + 1
    assert bad.get("repeated", 0) == repeats.size, (bad, [round(float(commands[i]), 3) for i in repeats])
    back = 2 * _gap(run, "controller#2") + _latency(run, "plant", "TractionCommand") + 2 * _gap(run) + 0.010 + \
        _latency(run, "recorder", "PlantTruthPeak")
    assert loss.resumed is not None and loss.resumed - loss.next_command <= back, (loss, back)
    # ... and the new controller, starting from its safe hold, drives the torque back to half the level before,
    # before the stop window -- if this run gave the loop what it needs: traction before the kill, and a plant
    # that sent its speeds within the controller's sensor timeout (else it holds torque down, rightly)
    _require_a_loop_that_can_hold_traction(run, loss)
    assert loss.torque_resumed is not None and loss.torque_resumed < STOP[0]


def _counter(frame) -> int:
    """The alive counter of a recorded frame."""
    return CODEC.decode(frame.message).counter


def _unwrapped_counters(frames) -> np.ndarray:
    """The alive counters of one sender's frames, unwrapped (0..15 -> 0, 1, ...): a dropped frame leaves a gap,
    a skipped release none (no frame was made)."""
    counters = np.array([_counter(f) for f in frames])
    steps = np.diff(counters) % 16
    return np.concatenate([[counters[0]], counters[0] + np.cumsum(steps)]) if counters.size else counters


@pytest.mark.realtime
def test_faults_applied_in_the_controller_process(run):
    # drops before 0.4 s (p = 0.3, fault seed 7): the filter's draws are seeded, one per TractionCommand the
    # first controller made, so the recording must hold exactly the commands those draws keep, in order --
    # however many releases the machine let it run (the alive counters number the commands made; a skipped
    # release made none)
    rec = Recording(run.recording)
    early = [f for f in _command_frames(run) if _since_start(rec, f) < DROP_END]
    made = _unwrapped_counters(early)
    # the controller process's filter draws with the run's fault seed 7 for the Controller (bench.run.assembly)
    replay = FaultFilter((Fault("drop", ("TractionCommand",), probability=0.3, end=DROP_END),), codec=CODEC,
                         seed=fault_seed(RunSpec(fault_seed=7), "Controller"))
    kept = [k for k in range(int(made[-1]) + 1)
            if replay.process([CODEC.message("TractionCommand", {"TorqueRequest": 0.0, "Mode": 1},
                                             counter=k % 16)], 0)]
    assert made.size >= 2 and list(made) == kept, (list(made), kept)
    # the stop window, applied by the new instance: nothing it released within it (a frame released just before
    # 2.1 s is stamped up to the recorder's delay later)
    _require_the_new_controller_ran(run, STOP[0])
    fresh = run.nodes["controller#2"]
    for name in ("TractionCommand", "AdhesionEstimate"):
        t = np.array([_since_start(rec, f) for f in rec.frames() if f.message.arbitration_id == IDS[name]])
        inside = (t > STOP[0] + _latency(run, "recorder", name)) & (t < STOP[1])
        assert not np.any(inside), (name, t[inside])
    # 60 commands and 30 estimates due in the window, each counted once whether run late or skipped over
    assert fresh.faults["stop"] >= 60 + 30 - fresh.jitter.skipped
    assert "drop" not in fresh.faults  # it joined after the drop window


@pytest.mark.realtime
def test_the_plant_reacts_to_a_stopped_sender_and_recovers(run):
    _require_the_new_controller_ran(run, STOP[0])
    losses = _losses(run.recording)
    loss = _assert_safe_state(run, _loss_spanning(run, losses, STOP[0], STOP[1]))
    # the first command after the window: released at 2.4 s or the new controller's next cycle, stamped up to
    # the recorder's delay later
    assert STOP[1] <= loss.next_command <= STOP[1] + _gap(run, "controller#2") + \
        _latency(run, "recorder", "TractionCommand")
    # the same controller process goes on: the plant is back to Running at once, traction quickly
    back = _gap(run, "controller#2") + _latency(run, "plant", "TractionCommand") + 2 * _gap(run) + 0.010 + \
        _latency(run, "recorder", "PlantTruthPeak")
    assert loss.resumed - loss.next_command <= back, (loss, back)
    # any other gap (random drops, real-time stalls): where the plant's torque dropped, it dropped in time
    low, high = _safe_window(run)
    for other in losses:
        assert other.time_to_safe is None or other.time_to_safe <= high, (other, high)
    _require_a_loop_that_can_hold_traction(run, loss)
    assert loss.torque_resumed is not None and loss.torque_resumed - loss.next_command < 0.3 + _gap(run)


@pytest.mark.realtime
def test_bench_run_realtime_through_the_cli(tmp_path: Path, capsys):
    code = main(["run", "--realtime", "--duration", "1.0", "--out", str(tmp_path), "--no-progress", "--seed", "5"])
    out = capsys.readouterr().out
    assert code == 0, out
    mcaps, pngs = list(tmp_path.glob("*-realtime.mcap")), list(tmp_path.glob("*-realtime.png"))
    assert len(mcaps) == 1 and len(pngs) == 1 and pngs[0].stat().st_size > 10_000
    recording = Recording(mcaps[0])
    assert recording.complete and recording.metadata()["run"]["mode"] == "realtime"
    # one jitter line per node process with the deadline misses, the frame totals and the lockstep summary
    for node in ("plant", "controller", "recorder"):
        assert re.search(rf"^{node}: \d+ cycles of [\d.]+ ms: jitter p50 \d+ us, p99 \d+ us, max \d+ us; .*"
                         r"\d+ deadline misses", out, re.M), node
    assert "none lost" in out and "frames per message" in out and "mean tractive force" in out
    counts = Counter(f.message.arbitration_id for f in recording.frames())
    line = re.search(r"^frames    (\d+) sent, (\d+) recorded", out, re.M)
    assert int(line.group(1)) == int(line.group(2)) == sum(counts.values())
    # 1 s of 5 ms commands, short by at most the controller's skipped releases (from its report line)
    line = re.search(r"^controller: .* (\d+) skipped(?:, started (\d+) releases late)?", out, re.M)
    missed = int(line.group(1)) + int(line.group(2) or 0)
    assert 200 - missed - 1 <= counts[IDS["TractionCommand"]] <= 201


@pytest.mark.realtime
def test_a_killed_recorder_is_named_and_the_others_finish(tmp_path: Path):
    """The recorder SIGKILLed half-way: the plant and controller finish their run and report, the result names
    the recorder and points to ``bench log recover``, whose output holds only frames from before the kill."""
    out = tmp_path / "run.mcap"
    result = run_realtime(RunSpec(seed=1, duration_s=2.0), out=out, workdir=tmp_path / "work",
                          events=[NodeEvent(1.5, "recorder", "kill")])  # after its first flush (1 s of log time)
    assert result.killed == ("recorder",) and result.recording_partial and set(result.nodes) == {"plant", "controller"}
    assert all(r.jitter.cycles > 0 for r in result.nodes.values())
    summary = result.summary()
    assert f"bench log recover {out}" in summary and "plant:" in summary and "controller:" in summary
    with pytest.raises(BenchError, match="recorder"):
        result.lost
    recovered = recover(out, tmp_path / "recovered.mcap")  # raises if the recorder had flushed nothing
    killed_at = result.events[0].done
    back = Recording(tmp_path / "recovered.mcap")
    times = [_since_start(back, f) for f in back.frames()]
    assert recovered.frames == len(times) and (not times or max(times) <= killed_at)


def _events(run) -> list[tuple[float, str, str]]:
    """The run's /events as (time since the common start [s], node, message), in log-time order."""
    rec = Recording(run.recording)
    return [((m.log_time_ns - rec.start_ns) / 1e9, m.values["name"], m.values["message"])
            for m in rec.messages(EVENTS_TOPIC)]


@pytest.mark.realtime
def test_the_recording_holds_the_runs_events_on_its_clock(run):
    """The recorder process records the launcher's events (phases, kill, start) and the plant's and the
    controllers' (discards, timeouts, fault windows, state changes) on /events, at times of the run's clock."""
    events = _events(run)
    launcher = [(t, text) for t, node, text in events if node == LAUNCHER]
    phases = [(t, text.split(":")[1].split()[0]) for t, text in launcher if text.startswith("phase: ")]
    assert [word for _t, word in phases] == ["starting", "running", "draining"]
    (starting, _), (running, _), (draining, _) = phases
    assert starting < 0.0 and running == 0.0 and draining >= DURATION  # the common start is the clock's 0
    killed_at, started_at = (record.done for record in run.events)
    done = {text.split()[0] + " " + text.split()[1]: t for t, text in launcher if " planned at " in text}
    assert done == {"controller killed": pytest.approx(killed_at, abs=1e-9),
                    "controller started": pytest.approx(started_at, abs=1e-9)}
    # every discard the plant counted is on /events, with its reason
    plant = Counter(text.rsplit(": ", 1)[1] for _t, node, text in events
                    if node == "Plant" and text.startswith("discarded "))
    assert plant == Counter(run.nodes["plant"].bad)
    # the killed controller said nothing after it died, the new one nothing before it was told to go
    controller = [t for t, node, _text in events if node == "Controller"]
    assert controller and not any(killed_at < t < started_at for t in controller)
    # the first controller's drop window opens at its first command and closes at its first release from 0.4 s
    drop = [t for t, node, text in events if node == "Controller" and text.startswith("injected fault drop")]
    assert len(drop) == 2 and drop[0] < DROP_END <= drop[1] <= killed_at
    # the plant noticed the dead controller's silence within its command timeout of the last command
    loss = _loss_spanning(run, _losses(run.recording), killed_at, started_at)
    timeouts = [t for t, node, text in events
                if node == "Plant" and text.startswith("input timeout: no good TractionCommand")]
    low = loss.last_command + TIMEOUT - _latency(run, "recorder", "TractionCommand")
    high = loss.last_command + TIMEOUT + _latency(run, "plant", "TractionCommand") + _gap(run)
    assert any(low <= t <= high for t in timeouts), (timeouts, low, high)
    # the new controller's stop window, from its first release at or after each bound
    _require_the_new_controller_ran(run, STOP[0])
    stop = [t for t, node, text in events if node == "Controller" and text.startswith("injected fault stop")]
    gap = _gap(run, "controller#2")
    assert len(stop) == 2 and STOP[0] <= stop[0] <= STOP[0] + gap and STOP[1] <= stop[1] <= STOP[1] + gap, stop
