"""Issue 16's targets on stick-slip-v1 (seed 0, its full 6 s): closed-loop lockstep runs of the whole bench
through the torsional drive, read back from their recordings (about 40 s of CPU: marked ``claims``).

* peak-seeking keeps the shaft torque's oscillation RMS <= 10 % of its mean, no spell above 10 % longer than
  0.5 s, and >= 0.95 of the oracle's force (the targets of ``bench compare``, bench/data/compare_targets.toml);
* a set point fixed beyond the peak (the constant-creepage loop at 8 %) oscillates: RMS over three times that;
* the torsional watch (controller/torsional_damping.py) is what holds a peak search whose bounds are mis-set
  beyond the peak (8.5-9 %): with it the run meets the oscillation targets, with it disabled (the same run
  otherwise) or tuned off the mode (25 Hz instead of 60.3 Hz) it misses the RMS target;
* where the search keeps the drive below the watch's level, the watch costs no force: peak-seeking keeps at
  least 0.99 of what it keeps with the watch off (88.90 against 91.94 kN while the adhesion filter took the
  drive's centre-of-inertia speed, which hid a burst from the loop, controller/torsional_damping.py).
"""
from __future__ import annotations

from pathlib import Path

import pytest

from bench.analysis.metrics import MetricsResult, metrics_from_recording
from bench.commands.compare import TARGETS
from bench.run.assembly import run_lockstep
from bench.run.spec import RunSpec

pytestmark = pytest.mark.claims

#: the peak search's bounds mis-set beyond Dry's peak (3.4 % at 5 m/s; the mode's damping turns negative
#: between 5 and 8 %, docs/drivetrain.md)
PINNED = {"peak": {"setpoint_min": 0.085, "setpoint_max": 0.09, "setpoint_init": 0.085, "mu_scaling": False}}
CASES = {
    "peak-seeking": {"controller": "peak-seeking"},
    "oracle": {"controller": "oracle"},
    "fixed-beyond": {"controller": "constant-creepage", "controller_params": {"setpoint": 0.08}},
    "unwatched": {"controller": "peak-seeking", "controller_params": {"torsion": {"enabled": False}}},
    "pinned": {"controller": "peak-seeking", "controller_params": PINNED},
    "pinned-unwatched": {"controller": "peak-seeking", "controller_params": {**PINNED, "torsion": {"enabled": False}}},
    "pinned-off-mode": {"controller": "peak-seeking",
                        "controller_params": {**PINNED, "torsion": {"mode_frequency": 25.0}}},
}


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, MetricsResult]:
    out = Path(tmp_path_factory.mktemp("stick-slip"))
    return {name: metrics_from_recording(run_lockstep(RunSpec(scenario="stick-slip-v1", seed=0, **case),
                                                      out_path=out / f"{name}.mcap").path)
            for name, case in CASES.items()}


def _meets(m: MetricsResult) -> bool:
    return m.torsional_rms_ratio <= TARGETS["torsional_rms_ratio"] and m.torsional_spell_s <= TARGETS["torsional_spell_s"]


def test_peak_seeking_meets_the_torsional_targets(runs: dict[str, MetricsResult]) -> None:
    ps, oracle = runs["peak-seeking"], runs["oracle"]
    assert runs["peak-seeking"].duration_s == pytest.approx(6.0, abs=0.02)
    assert _meets(ps)
    assert ps.mean_tractive_force_N >= TARGETS["torsional_force_ratio"] * oracle.mean_tractive_force_N


def test_a_set_point_fixed_beyond_the_peak_oscillates(runs: dict[str, MetricsResult]) -> None:
    assert runs["fixed-beyond"].torsional_rms_ratio > 3 * TARGETS["torsional_rms_ratio"]


def test_the_watch_holds_a_search_mis_set_beyond_the_peak(runs: dict[str, MetricsResult]) -> None:
    watched, unwatched, off_mode = runs["pinned"], runs["pinned-unwatched"], runs["pinned-off-mode"]
    assert _meets(watched)
    for mutated in (unwatched, off_mode):
        assert mutated.torsional_rms_ratio > TARGETS["torsional_rms_ratio"]
    assert unwatched.mean_tractive_force_N < watched.mean_tractive_force_N


def test_the_watch_costs_no_force_where_the_drive_stays_quiet(runs: dict[str, MetricsResult]) -> None:
    assert runs["peak-seeking"].mean_tractive_force_N >= 0.99 * runs["unwatched"].mean_tractive_force_N
