"""Time per operating point of the local-temperature reference laws ``line-local`` and ``strip-local``.

Run: ``.venv/bin/python benchmarks/perf_local.py [--repeat N]``. For each law, a set of operating points
(partial slip, the knee, full sliding; constant and falling μ, 30 m/s) is evaluated one point per call
through the law, best of N repeats per point; prints ms per point and the machine. Targets: line-local
≤ 2 ms, strip-local ≤ 10 ms per operating point.
"""
from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

from plant.contact import EllipticContact, LineContact
from plant.laws import get_law

POINTS = [0.0005, 0.002, 0.004, 0.0333, 0.1]   # creepages
FRICTIONS = {"constant mu": {"dmu": 0.0}, "mu(Theta) 0.18/400 K": {}, "steep 0.18/30 K": {"dtheta": 30.0}}


def _machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return f"{cpu}, {os.cpu_count()} cores, load {load:.2f}, Python {platform.python_version()}, numpy {np.__version__}"


def _best_ms(call, repeat: int) -> float:
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        call()
        best = min(best, time.perf_counter() - start)
    return best * 1e3


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7, help="best of N per point (default 7)")
    args = parser.parse_args(argv)
    print(_machine())
    laws = {
        "line-local": LineContact(np.pi * 5.879e-3 * 770.5e6 / 2.0, 5.879e-3),
        "strip-local": EllipticContact(100e3, 5.879e-3, 10.540e-3),
    }
    for name, contact in laws.items():
        law = get_law(name)
        law(contact, 0.01, speed=30.0)                       # build the cached grids outside the timing
        for label, params in FRICTIONS.items():
            times = [_best_ms(lambda xi=xi: law(contact, xi, speed=30.0, params=params), args.repeat)
                     for xi in POINTS]
            cells = " ".join(f"{t:6.2f}" for t in times)
            print(f"{name:<12} {label:<22} ms/point at xi = {POINTS}: {cells}   worst {max(times):.2f}")


if __name__ == "__main__":
    main()
