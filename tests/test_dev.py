"""dev.py, the first command a new user runs: its install shows pip's progress instead of minutes of silence."""
from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _dev():
    spec = importlib.util.spec_from_file_location("dev", ROOT / "dev.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_project_install_shows_pips_progress() -> None:
    dev = _dev()
    commands = dev.install_commands(Path("/venv/bin/python"))
    project = next(c for c in commands if f"{ROOT}[test]" in c)
    assert "-q" not in project and "--quiet" not in project  # pip's lines: collecting, downloading, installing
    assert project[project.index("--progress-bar") + 1] == "on"
    assert all(c[:4] == ["/venv/bin/python", "-m", "pip", "install"] for c in commands)


def test_the_suite_runs_on_one_worker_per_core_unless_told_otherwise() -> None:
    dev = _dev()
    assert dev.pytest_command("py", ["-q"]) == ["py", "-m", "pytest", "-n", "auto", "--dist", "loadgroup",
                                                "--no-loadscope-reorder", "-q"]
    for own in (["-n", "0"], ["-n3"], ["--numprocesses=2"], ["-p", "no:xdist"]):
        assert dev.pytest_command("py", ["-q", *own]) == ["py", "-m", "pytest", "-q", *own]
