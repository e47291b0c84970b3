"""The command line loads a command's module only when that command runs: ``bench --help`` lists every
command from :data:`bench.cli.COMMANDS` without importing one, and the real-time node processes skip
python-can's MF4 support (asammdf)."""
from __future__ import annotations

import argparse
import ast
import json
import os
import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest

from bench import commands
from bench.cli import COMMANDS, build_parser, command_of, main, skip_mf4_support

ROOT = Path(__file__).resolve().parents[2]


def _summaries(parser: argparse.ArgumentParser) -> dict[str, str]:
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return {choice.dest: choice.help for choice in sub._choices_actions}


def _declared_summaries() -> dict[str, str]:
    """Per command module, the ``help=`` of the parser its ``add_subparser`` adds, read from its source (an
    ``add_parser(NAME, help=...)`` or ``add_node_command(subparsers, NAME, help=...)`` call), without importing
    it: importing all of them costs seconds."""
    found: dict[str, str] = {}
    for info in pkgutil.iter_modules(commands.__path__):
        tree = ast.parse((Path(commands.__path__[0]) / f"{info.name}.py").read_text())
        adders = [f for f in tree.body if isinstance(f, ast.FunctionDef) and f.name == "add_subparser"]
        for call in (n for f in adders for n in ast.walk(f) if isinstance(n, ast.Call)):
            name = getattr(call.func, "attr", getattr(call.func, "id", ""))
            names = [a.value for a in call.args if isinstance(a, ast.Constant) and isinstance(a.value, str)]
            helps = [k.value.value for k in call.keywords if k.arg == "help" and isinstance(k.value, ast.Constant)]
            if name in ("add_parser", "add_node_command") and names == [info.name] and helps:
                found[info.name] = helps[0]
    return found


def test_the_table_lists_every_command_with_its_modules_own_summary():
    assert _declared_summaries() == COMMANDS == _summaries(build_parser([]))
    # a command's whole parser, from its module, under the same summary
    assert _summaries(build_parser(["busload"]))["busload"] == COMMANDS["busload"]


def test_the_command_is_the_first_argument_that_is_not_an_option():
    assert command_of(["--debug", "run", "--help"]) == "run"
    assert command_of(["-h"]) is None and command_of([]) is None


def test_a_commands_help_shows_its_own_options(capsys: pytest.CaptureFixture):
    with pytest.raises(SystemExit) as stop:
        main(["plant", "--help"])
    assert stop.value.code == 0 and "--print-events" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        main(["nope"])
    assert "invalid choice: 'nope'" in capsys.readouterr().err


def test_mf4_support_is_kept_where_python_can_is_already_imported():
    import can  # noqa: F401  (as in every test process)

    assert not skip_mf4_support(["plant"]) and sys.modules.get("asammdf", True) is not None


_PROBE = """
import contextlib, io, json, sys
from bench.cli import main, skip_mf4_support
out = io.StringIO()
with contextlib.redirect_stdout(out), contextlib.suppress(SystemExit):
    main(["--help"])
loaded = sorted(m for m in sys.modules if m.startswith("bench.commands.") or m.split(".")[0] in ("scipy", "can"))
skipped = skip_mf4_support(["record", "--help"])
import can.io.mf4
import bench.commands.plant, bench.commands.record
print(json.dumps({"help": out.getvalue(), "loaded": loaded, "skipped": skipped,
                  "mf4": can.io.mf4.asammdf is not None,
                  "heavy": sorted(m for m in ("filterpy", "scipy.stats", "matplotlib") if m in sys.modules)}))
"""


def test_bench_help_imports_no_command_and_a_node_process_no_asammdf():
    """One fresh interpreter (about 1.5 s of CPU): ``bench --help`` lists every command and summary having
    imported no command module, no scipy and no python-can; a node command then makes python-can's MF4 support
    absent (MF4Writer refuses, as without the ``mdf`` extra), and the plant's and the recorder's commands load
    neither filterpy (scipy.stats) nor matplotlib."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    done = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True, env=env, timeout=120)
    assert done.returncode == 0, done.stderr
    probe = json.loads(done.stdout)
    assert probe["loaded"] == [] and probe["skipped"] and not probe["mf4"] and probe["heavy"] == []
    for name, summary in COMMANDS.items():
        assert name in probe["help"] and summary.split()[0] in probe["help"], name


def test_the_controller_process_imports_filterpy_before_its_first_cycle():
    from filterpy.kalman import predict

    from bench.canbus.codec import Codec
    from bench.realtime.bench_nodes import process_group
    from bench.run.spec import RunSpec
    from controller import estimator

    process_group(RunSpec(), "controller", codec=Codec.from_dbc())
    assert estimator.kf_predict is predict


_NO_MF4_PROBE = """
import json, sys
sys.modules["asammdf"] = None  # as skip_mf4_support leaves it
from bench.cli import NO_MF4_COMMANDS, build_parser
build_parser(sorted(NO_MF4_COMMANDS))
print(json.dumps(sorted(m for m in ("bench.recording.convert", "bench.replay") if m in sys.modules)))
"""


def test_the_commands_that_skip_mf4_support_load_nothing_that_reads_or_writes_logs_of_other_formats():
    """The commands of NO_MF4_COMMANDS (bench run among them) import, with asammdf absent, neither the log
    conversion nor the replay (the modules that read or write logs of other formats): a command that starts to
    need MF4 shows here before a user finds .mf4 unsupported."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    done = subprocess.run([sys.executable, "-c", _NO_MF4_PROBE], capture_output=True, text=True, env=env,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout) == []
