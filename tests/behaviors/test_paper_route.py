"""The built-in ``paper_route`` driven end to end by the paper's experiment graph (Fig. 5), as in Fig. 3."""

from __future__ import annotations

import itertools
from functools import cache

import pytest

from behaviors import parameters as p
from behaviors.graphs import paper_experiment, situation
from scenario_library.library import load
from simulation.closed_loop import RunResult, simulate


@cache
def run() -> RunResult:
    return simulate(
        load("paper_route"),
        paper_experiment(),
        situation,
        duration=300.0,
        stop_at_goal=False,
        standstill_timeout=10.0,
    )


def phases(result: RunResult) -> list[tuple[str, int, int]]:
    """Consecutive stretches of one leaf behavior: (behavior, first tick, last tick)."""
    found: list[tuple[str, int, int]] = []
    for behavior, group in itertools.groupby(enumerate(result.behaviors()), key=lambda item: item[1]):
        ticks = [index for index, _ in group]
        found.append((behavior, ticks[0], ticks[-1]))
    return found


def test_no_collision_and_no_undefined_state() -> None:
    result = run()
    assert result.outcome == "standstill", result.message
    assert all(tick.path for tick in result.ticks)
    assert not any(tick.metrics.collision for tick in result.ticks)
    assert result.failure is None


def test_the_drive_follows_the_paper() -> None:
    result = run()
    names = [name for name, _, _ in phases(result)]
    assert names[0] == "FollowEgoLane"
    assert names[-3:] == ["FollowEgoLane", "ParkNearGoal", "SafeStop"]
    assert set(names) == {"FollowEgoLane", "ChangeLaneLeft", "ChangeLaneRight", "ParkNearGoal", "SafeStop"}


def test_lane_changes_happen_where_the_route_needs_them() -> None:
    result = run()
    changes = [(name, first) for name, first, _ in phases(result) if name.startswith("ChangeLane")]
    assert len(changes) >= 4
    for name, first in changes:
        values = result.ticks[first].situation
        assert values is not None
        side = "left" if name.endswith("Left") else "right"
        assert values["route.lane_changes_needed"] > 0
        assert values[f"{side}.helps_route"], (name, result.ticks[first].t)


def test_two_consecutive_lane_changes_onto_the_exit_lane_emerge() -> None:
    """No behavior hand-codes a double lane change: it emerges from the routing term of the cost."""
    result = run()
    stretch = phases(result)
    found = False
    for (a, a0, _), (b, _, _), (c, c0, _) in zip(stretch, stretch[1:], stretch[2:], strict=False):
        if a == c and a.startswith("ChangeLane") and b == "FollowEgoLane":
            before = result.ticks[a0].situation
            after = result.ticks[c0].situation
            assert before is not None and after is not None
            if before["route.lane_changes_needed"] == after["route.lane_changes_needed"] + 1:
                gap = result.ticks[c0].t - result.ticks[a0].t
                found = found or gap < 20.0
    assert found


def test_stops_at_the_end_of_the_route_then_parks_then_safe_stop() -> None:
    result = run()
    stretch = phases(result)
    park = next(index for index, (name, _, _) in enumerate(stretch) if name == "ParkNearGoal")
    assert stretch[park - 1][0] == "FollowEgoLane"
    _, park_first, park_last = stretch[park]
    arrival = result.ticks[park_first]
    assert arrival.situation is not None
    assert arrival.situation["ego.velocity"] < p.V_MAX_PARKING  # FollowEgoLane brought the car to a stop
    assert arrival.situation["route.distance_to_end"] < 10.0  # at the end of the route
    assert result.ticks[park_last + 1].situation["parking.reached"]  # type: ignore[index]
    final = result.ticks[-1]
    assert final.behavior == "SafeStop"
    assert abs(final.ego.velocity) < 0.05


@pytest.mark.parametrize("graph", ["paper_experiment"])
def test_time_to_drive_is_plausible(graph: str) -> None:
    result = run()
    assert 60.0 < result.duration < 200.0
