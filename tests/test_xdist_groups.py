"""How this session's tests are split over pytest-xdist workers (tests/conftest.py): each file on one worker,
the claim tests together (one closed-loop suite per session), the real-time tests together (never two at once)."""
from __future__ import annotations

import pytest


def _group(item: pytest.Item) -> str:
    marks = [m for m in item.iter_markers("xdist_group")]
    assert len(marks) == 1, f"{item.nodeid} has {len(marks)} xdist groups"
    return marks[0].args[0]


def test_a_file_a_session_fixture_and_the_real_time_mode_each_stay_on_one_worker(request: pytest.FixtureRequest):
    groups_of_file: dict[str, set[str]] = {}
    for item in request.session.items:
        group = _group(item)
        groups_of_file.setdefault(item.nodeid.split("::")[0], set()).add(group)
        if item.get_closest_marker("realtime") or item.nodeid.startswith("tests/bench/realtime/"):
            assert group == "realtime", item.nodeid
        if "suite_metrics" in item.fixturenames:
            assert group == "claims", item.nodeid
    split = {f: g for f, g in groups_of_file.items() if len(g) > 1}
    assert not split, f"files whose tests would run on more than one worker: {split}"


def test_the_longest_groups_come_first(request: pytest.FixtureRequest):
    """The claims group, then the real-time group, then the rest: the scheduler hands them out in this order
    (``--no-loadscope-reorder``), so the minutes they take overlap with the rest of the suite."""
    order: list[str] = []
    for item in request.session.items:
        if not order or order[-1] != _group(item):
            order.append(_group(item))
    assert len(order) == len(set(order)), "a group's tests must be contiguous"
    first = [g for g in ("claims", "realtime") if g in order]
    assert order[:len(first)] == first
