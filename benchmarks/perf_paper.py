"""Time of `bench paper`: computing each figure, and the whole command with rendering (target: under ~60 s).

    .venv/bin/python benchmarks/perf_paper.py
"""
from __future__ import annotations

import tempfile
import time

from bench.paper import FIGURES, Grids, write_paper


def main() -> None:
    for grids, label in ((Grids(), "paper grids"), (Grids.coarse(), "test grids")):
        total = 0.0
        for name, make in FIGURES.items():
            start = time.perf_counter()
            make(grids=grids)
            dt = time.perf_counter() - start
            total += dt
            print(f"{label:12s} {name:14s} {dt:6.2f} s")
        print(f"{label:12s} {'compute':14s} {total:6.2f} s")
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        write_paper(out, progress=False)
        print(f"{'paper grids':12s} {'write_paper':14s} {time.perf_counter() - start:6.2f} s (compute + PNG + CSV + text)")


if __name__ == "__main__":
    main()
