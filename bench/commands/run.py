"""``bench run``: run a scenario (lockstep by default), record it to MCAP, plot it, print a summary."""
from __future__ import annotations

import argparse
import contextlib
import datetime
import sys
import time
from dataclasses import replace
from pathlib import Path

from bench.analysis.metrics import metrics_from_recording
from bench.analysis.plot_process import PlotProcess
from bench.analysis.summary import load_trace, summarize
from bench.argtypes import duration_value, seed_value
from bench.canbus.codec import Codec
from bench.commands.live_option import add_foxglove_option, live_server
from bench.commands.options import add_dbc_option
from bench.commands.node_common import add_controller_options, spec_from_args
from bench.commands.options import add_law_options
from bench.commands.run_realtime import run_realtime_command
from bench.commands.run_report import announce_recording
from bench.recording.atomic import claim_fresh, claim_output
from bench.recording.timebase import DEFAULT_START, parse_start_time
from bench.run.assembly import run_lockstep
from bench.run.scenario import DEFAULT_SCENARIO, describe_scenarios, list_scenarios
from plant.errors import ParameterError


def start_time_value(text: str) -> int:
    """argparse ``type`` of ``--start-time``: an ISO 8601 instant with its zone as ns since the Unix epoch."""
    try:
        return parse_start_time(text)
    except ParameterError as err:
        raise argparse.ArgumentTypeError(str(err).removeprefix("--start-time: ")) from None


def add_subparser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "run", help="run a scenario: plant, controller, driver and recorder on a CAN bus",
        description="Run a scenario in lockstep (one process, simulated clock, python-can virtual buses with a "
                    "bus timing model); write logs/<date>-<scenario>.mcap and a PNG beside it; print a summary.")
    p.add_argument("--scenario", default=DEFAULT_SCENARIO.name,
                   help=f"scenario name (default {DEFAULT_SCENARIO.name}; known: {', '.join(list_scenarios())})")
    p.add_argument("--duration", type=duration_value, default=None, metavar="S",
                   help="simulated seconds (default: the scenario's duration)")
    p.add_argument("--seed", type=seed_value, default=0, help="seed of every random draw (sensor noise), default 0")
    p.add_argument("--list-scenarios", action="store_true", help="list the registered scenarios and exit")
    add_controller_options(p)
    add_law_options(p)
    p.add_argument("--out", type=Path, default=Path("logs"), metavar="DIR", help="output directory (logs/)")
    p.add_argument("--name", default=None, metavar="FILE.mcap",
                   help="the recording's file name in DIR (default <date>-<scenario>.mcap, -2, -3... when taken; "
                        "--realtime: <date>-<scenario>-realtime.mcap); "
                        "an existing file is never overwritten")
    add_dbc_option(p, name_map=True)
    p.add_argument("--interface", default="virtual",
                   help="python-can interface (lockstep: virtual only; --realtime: remote, socketcan... with "
                        "--channel, default a private python-can-remote server on 127.0.0.1)")
    p.add_argument("--channel", default=None,
                   help="python-can channel (lockstep: a private virtual channel; --realtime with --interface "
                        "remote: ws://127.0.0.1:PORT/)")
    p.add_argument("--realtime", action="store_true",
                   help="real-time multi-process mode: plant, controller and recorder as OS processes paced by the "
                        "wall clock (--duration in wall seconds); prints the per-node jitter and deadline misses")
    add_foxglove_option(p, pacing="lockstep")
    p.add_argument("--start-time", type=start_time_value, default=None, metavar="ISO8601",
                   help=f"wall-clock instant of simulated time 0 in the recording's log times, with its time zone "
                        f"(default {DEFAULT_START}, fixed so that a seed gives the same file; lockstep only: "
                        f"--realtime records the wall clock)")
    p.add_argument("--no-plot", action="store_true", help="skip the PNG")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if getattr(args, "list_scenarios", False):
        print(describe_scenarios())
        return 0
    if args.duration is not None and not args.duration > 0:
        raise ParameterError(f"--duration: expected > 0 s, got {args.duration!r}")
    # a bad DBC or map is refused before anything runs or is written
    db = Codec.from_dbc(args.dbc, dbc_map=args.dbc_map).database
    spec = spec_from_args(args)
    if args.start_time is not None:
        if args.realtime:
            raise ParameterError("--start-time: lockstep only (a --realtime recording's log times are the wall "
                                 "clock)")
        spec = replace(spec, start_time_ns=args.start_time)
    if args.realtime:
        return run_realtime_command(args, spec)
    if args.interface != "virtual":
        raise ParameterError(f"--interface: the lockstep mode runs on python-can's virtual interface, got "
                             f"{args.interface!r} (other interfaces need --realtime)")
    scenario = spec.resolved_scenario()
    duration = spec.run_duration
    date = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")  # wall clock in the file NAME only
    claim = (claim_output(args.out / args.name) if args.name  # an existing file is refused
             else claim_fresh(args.out, f"{date}-{scenario.name}", ".mcap"))  # a second run in the same second: -2
    path = claim.final
    announce_recording(path)
    from tqdm import tqdm

    bar = tqdm(total=duration, unit="sim s", file=sys.stderr, disable=args.no_progress,
               bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} sim s [{elapsed}<{remaining}]")
    last = [0.0]

    def progress(t: float) -> None:
        bar.update(t - last[0])
        last[0] = t

    start = time.perf_counter()
    plotter = None if args.no_plot else PlotProcess()  # its imports overlap the run
    try:
        with live_server(args, pace=True) as live:
            done = run_lockstep(spec, out_path=claim, progress=progress, live=live)
    except BaseException:
        claim.discard()  # nothing half-written stays behind, and only this run's own file is removed
        if plotter is not None:
            plotter.close()
        raise
    finally:
        bar.close()
    wall = time.perf_counter() - start
    with plotter or contextlib.nullcontext():
        trace = load_trace(path)
        result = done.result
        db_names = {}
        for ident, n in result.frames.items():
            db_names[db.get_message_by_frame_id(ident).name] = n
        summary = summarize(trace, scenario=scenario.name, seed=args.seed, law=done.law, duration_s=duration,
                            frames=db_names, bus_load=result.bus_load, bad_frames=done.bad_frames, wall_s=wall)
        title = f"{scenario.name}  seed {args.seed}  {done.law}"
        if plotter is not None:  # drawn in the plot process while the metrics are computed here
            plotter.submit(trace, path.with_suffix(".png"), title=title, wheel_radius=scenario.drive.wheel_radius)
        metrics = metrics_from_recording(path, trace=trace)
        if plotter is not None:
            print(f"plot      {plotter.wait()}")
    print(summary)
    print(metrics)
    return 0
