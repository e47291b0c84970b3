"""The environment of the bench's helper processes (the recorder process, the plot process)."""
from __future__ import annotations

import os
from pathlib import Path

#: the directory holding the bench package
PACKAGE_ROOT = str(Path(__file__).resolve().parents[1])


def child_environment() -> dict[str, str]:
    """``os.environ`` with :data:`PACKAGE_ROOT` first on ``PYTHONPATH``: a child started with ``sys.executable``
    imports this very bench, installed or run from a checkout."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([PACKAGE_ROOT, *filter(None, [env.get("PYTHONPATH")])])
    return env
