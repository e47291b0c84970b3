"""The controller comparison's claims (README, docs/controllers.md), asserted on closed-loop runs of the whole
library suite (conftest.py: every controller of ``bench compare`` on every scenario of its default suite, seed
0, at the lengths of SUITE_RUNS).

:data:`EXPECTED` is the ONE table of what the runs give (``benchmarks/claims_table.py`` prints it): per scenario
the controllers from the most mean tractive force to the least, and each one's force over the oracle's. A change
of the suite, of a scenario or of a controller that moves a ratio by more than :data:`RATIO_TOLERANCE` or swaps
two controllers must update it here, explicitly. Measured on this tree (2026-12-25).

What the runs say: the rail conditions of the library tell the controllers apart. The peak search, in
log-creepage from 2.5 % (controller.params.PeakSeekingParams), keeps 0.968-0.994 of the oracle's force in every
scenario and is the best non-oracle controller in all seven: on the wet start, wet-to-dry and sanding the peak
lies at 7-18 % creepage, where the fixed set points keep 0.74-0.87 and creep-speed (a fixed slip SPEED, a high
creepage at walking pace) 0.93-0.96. At walking pace the climb takes the creepage the wheel is held at
(PeakSeekingParams.probe_follow); where the dither is seen the probe climbs only far below the peak
(probe_noise), so the set point no longer saws over the top. When the dry rail returns under a setpoint made
for the wet one (wet-to-dry at 12 s, mixed-v1 at 40 s), the wheel's sweep past the dry curve's maximum in
Adhesion restarts the search at that maximum (PeakSeekingParams.sweep_fall). best-fixed (2.75 %, the
closed-loop search of benchmarks/best_fixed_setpoint.py at full durations) is ahead of the old 1.5 % wherever
the curves are wide, and 0.0005 behind peak seeking on the oil spot (0.9870 against 0.9875: the oil curve is
flat and its peak near 2.75 %). The issue's >= 0.97 in every scenario is met at these lengths but on sanding
(0.9676: the climb from 2 % to the leaves' 10 % peak at walking pace, where the loop holds the set point and
only the probe climbs; 0.986 at the full 30 s). The suite-mean gain over best-fixed (>= 4 %), the spin (0 s)
and estimator (mu RMS <= 0.0138) targets are met.
"""
from __future__ import annotations

import pytest

from bench.commands.compare import COMPARED, DEFAULT_SCENARIOS

pytestmark = pytest.mark.claims

PS, BF, CC, CS, ORACLE = "peak-seeking", "best-fixed", "constant-creepage", "creep-speed", "oracle"
#: scenario -> (controller, force / oracle's) from the most force to the least
EXPECTED: dict[str, tuple[tuple[str, float], ...]] = {
    "wet-start-v1": ((ORACLE, 1.0), (PS, 0.9775), (CS, 0.9341), (BF, 0.7919), (CC, 0.7396)),
    "leaves-at-speed-v1": ((ORACLE, 1.0), (PS, 0.9896), (BF, 0.9730), (CC, 0.9481), (CS, 0.8689)),
    "wet-to-dry-v2": ((ORACLE, 1.0), (PS, 0.9792), (CS, 0.9618), (BF, 0.8703), (CC, 0.8019)),
    "dry-high-speed-v3": ((ORACLE, 1.0), (PS, 0.9937), (CC, 0.9860), (BF, 0.9833), (CS, 0.8596)),
    "oil-spot-v1": ((ORACLE, 1.0), (PS, 0.9875), (BF, 0.9870), (CC, 0.9391), (CS, 0.9204)),
    "sanding-v1": ((ORACLE, 1.0), (PS, 0.9676), (CS, 0.9452), (BF, 0.8316), (CC, 0.7520)),
    "mixed-v1": ((ORACLE, 1.0), (PS, 0.9886), (BF, 0.9696), (CS, 0.9309), (CC, 0.9130)),
}
#: how far a ratio may move before the table must be updated [-] (the closest pair, oil-spot-v1's peak-seeking
#: and best-fixed, differs by 0.0005: the lockstep runs are deterministic, so their order is asserted as
#: measured)
RATIO_TOLERANCE = 0.003


def _ratios(per: dict[str, dict[str, object]]) -> dict[str, float]:
    oracle = float(per[ORACLE]["mean_tractive_force_N"])
    return {name: float(m["mean_tractive_force_N"]) / oracle for name, m in per.items()}


def test_the_table_covers_the_suite_and_its_controllers() -> None:
    assert sorted(EXPECTED) == sorted(DEFAULT_SCENARIOS), "the suite changed: update EXPECTED"
    for scenario, rows in EXPECTED.items():
        assert sorted(name for name, _ in rows) == sorted(COMPARED), scenario


@pytest.mark.parametrize("scenario", DEFAULT_SCENARIOS)
def test_controllers_rank_and_ratios_as_tabled(suite_metrics, scenario: str) -> None:
    ratios = _ratios(suite_metrics[scenario])
    ranked = tuple(sorted(ratios, key=ratios.get, reverse=True))
    assert ranked == tuple(name for name, _ in EXPECTED[scenario]), {k: round(v, 4) for k, v in ratios.items()}
    for name, expected in EXPECTED[scenario]:
        assert abs(ratios[name] - expected) <= RATIO_TOLERANCE, (name, ratios[name], expected)


def test_the_suite_leaves_room_above_the_best_fixed_set_point_and_peak_seeking_meets_its_safety_targets(
        suite_metrics) -> None:
    """The oracle's suite-mean force is at least 5 % above the best fixed set point's (issue 12's headroom, here
    in closed loop): the suite can reward a controller that follows the peak. Peak seeking keeps its spin
    (<= 0.5 s beyond 3x the optimum, measured 0 s) and estimator (mu RMS <= 0.02, measured <= 0.0138)
    targets, and its suite-mean force is at least 4 % above best-fixed's."""
    def suite_mean(name: str) -> float:
        return sum(float(suite_metrics[s][name]["mean_tractive_force_N"]) for s in DEFAULT_SCENARIOS) / len(
            DEFAULT_SCENARIOS)

    assert suite_mean(ORACLE) / suite_mean(BF) - 1.0 >= 0.05
    assert suite_mean(PS) / suite_mean(BF) - 1.0 >= 0.04
    assert max(float(suite_metrics[s][PS]["longest_spin_s"]) for s in DEFAULT_SCENARIOS) <= 0.5
    assert max(float(suite_metrics[s][PS]["mu_rms_error"]) for s in DEFAULT_SCENARIOS) <= 0.02
