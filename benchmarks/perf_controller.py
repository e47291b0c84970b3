"""Cost of one controller step (5 ms of control) for every registered controller, best of N.

    .venv/bin/python benchmarks/perf_controller.py [--steps N] [--repeat N] [--controller NAME ...]

Each controller is driven by the same seeded, synthetic stream of frames (no plant, no CAN: only the
controller's own step is timed): a train accelerating from 1 m/s, the wheel at a creepage that sweeps
0.2 ... 3 % (so the peak-seeking controller engages, seeks and recovers), noisy torque feedback, and a few
missing frames (predict-only steps, two sensor timeouts). The stream is built before the timing; each repeat
builds a fresh controller and runs all the steps; the best repeat is reported in microseconds per step, with
the modes visited (the DBC's ControllerState values).
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from controller.baselines import get_controller, list_controllers  # noqa: E402
from controller.slip_controller import ControllerInputs  # noqa: E402


def synthetic_inputs(steps: int, *, seed: int = 0, dt: float = 0.005, radius: float = 0.5,
                     max_torque: float = 40e3) -> list[ControllerInputs]:
    """Seeded frames for ``steps`` controller steps (see module doc)."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(steps):
        t = k * dt
        v = 1.0 + 0.4 * t
        xi = 0.016 + 0.014 * np.sin(2 * np.pi * t / 3.0)
        omega = v * (1.0 + xi) / radius + rng.normal(0.0, 0.01)
        torque = 30e3 + 3e3 * np.sin(2 * np.pi * t / 1.7) + rng.normal(0.0, 300.0)
        speed = v + rng.normal(0.0, 0.02)
        gap = k % 4000
        wheel = None if (rng.random() < 0.03 or 1000 <= gap < 1020) else float(omega)
        radar = None if (rng.random() < 0.05 or 2500 <= gap < 2560) else float(speed)
        feedback = None if rng.random() < 0.03 else float(torque)
        out.append(ControllerInputs(wheel_speed=wheel, motor_torque=feedback, ground_speed=radar,
                                    demand=max_torque))
    return out


def time_controller(name: str, inputs: list[ControllerInputs], repeat: int) -> tuple[float, set[int]]:
    """Best wall time per step [s] over ``repeat`` runs of ``inputs``, and the modes visited."""
    spec = get_controller(name)
    best = float("inf")
    for _ in range(max(1, repeat)):
        ctrl = spec.make(spec.default_params())
        step = ctrl.step
        start = time.perf_counter()
        for i in inputs:
            step(i)
        best = min(best, time.perf_counter() - start)
    ctrl = spec.make(spec.default_params())
    modes = {int(ctrl.step(i).mode) for i in inputs}
    return best / len(inputs), modes


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=4000, help="controller steps per run (4000 = 20 simulated s)")
    ap.add_argument("--repeat", type=int, default=5, help="runs per controller; the best is reported")
    ap.add_argument("--controller", nargs="*", default=None, help="controllers (default: all registered)")
    args = ap.parse_args(argv)
    inputs = synthetic_inputs(args.steps)
    for name in args.controller or list_controllers():
        per_step, modes = time_controller(name, inputs, args.repeat)
        print(f"{name:18s} {1e6 * per_step:8.1f} us per step (best of {args.repeat} x {args.steps} steps; "
              f"{1e3 * per_step / 0.005:.1f} ms per simulated s); modes {sorted(modes)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
