#!/usr/bin/env python3
"""Set up the project's own virtual environment and run a job in it.

    python3 dev.py run [ARGS...]    set up, then `bench run ARGS...` (the main job)
    python3 dev.py test [ARGS...]   set up, then the test suite (pytest ARGS...), one pytest-xdist worker per
                                    core unless ARGS choose (-n N, or -n 0 for one process)
    python3 dev.py bench ARGS...    set up, then any `bench` subcommand

Only Python 3.11+ is needed: the script creates `.venv/` beside itself, installs the project with its test
extra into it (again only when pyproject.toml changed) and runs the job there.
"""
from __future__ import annotations

import hashlib
import subprocess
import sys
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parent
VENV = ROOT / ".venv"
STAMP = VENV / ".installed-pyproject"


def _python() -> Path:
    return VENV / ("Scripts/python.exe" if sys.platform == "win32" else "bin/python")


def setup() -> Path:
    if sys.version_info < (3, 11):
        sys.exit(f"error: Python 3.11+ is needed, this is {sys.version.split()[0]}")
    if not _python().exists():
        print(f"creating {VENV}", flush=True)
        venv.EnvBuilder(with_pip=True).create(VENV)
    digest = hashlib.sha256((ROOT / "pyproject.toml").read_bytes()).hexdigest()
    if not STAMP.exists() or STAMP.read_text() != digest:
        print("installing the project and its test extra into .venv (a few minutes the first time; pip's own "
              "output follows)", flush=True)
        for cmd in install_commands(_python()):
            subprocess.run(cmd, check=True)
        STAMP.write_text(digest)
    return _python()


def install_commands(python: Path) -> list[list[str]]:
    """The pip commands of an install: pip itself upgraded quietly, then the project with its test extra
    showing pip's progress (each package as it is collected, downloaded and installed)."""
    pip = [str(python), "-m", "pip", "install", "--disable-pip-version-check"]
    return [[*pip, "-q", "--upgrade", "pip"], [*pip, "--progress-bar", "on", "-e", f"{ROOT}[test]"]]


def pytest_command(python: str, args: list[str]) -> list[str]:
    """The pytest command of ``dev.py test ARGS``: one xdist worker per core (``-n auto``), the tests of a file,
    and every real-time test, kept on one worker (``--dist loadgroup``, groups in tests/conftest.py), the
    groups in the suite's order (the longest first), unless ``ARGS`` set the workers themselves
    (``-n``/``--numprocesses``/``-p no:xdist``)."""
    chosen = any(a in {"-n", "--numprocesses", "no:xdist", "-pno:xdist"} or a.startswith(("-n", "--numprocesses="))
                 for a in args)
    workers = [] if chosen else ["-n", "auto", "--dist", "loadgroup", "--no-loadscope-reorder"]
    return [python, "-m", "pytest", *workers, *args]


def main(argv: list[str]) -> int:
    if not argv or argv[0] not in {"run", "test", "bench"}:
        print(__doc__)
        return 2
    job, rest = argv[0], argv[1:]
    python = str(setup())
    if job == "test":
        cmd = pytest_command(python, rest)
    elif job == "run":
        cmd = [python, "-m", "bench", "run", *rest]
    else:
        cmd = [python, "-m", "bench", *rest]
    return subprocess.call(cmd, cwd=ROOT)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
