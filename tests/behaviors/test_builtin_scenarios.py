"""Every built-in scenario under ``automated_driving()`` in closed loop: its outcome, the behaviors in
the order they drive, no collision and no deadlock; together they select all 20 behaviors.

`BEHAVIORS_IN_ORDER` is what each run must show, in this order (other behaviors may come between);
`table` renders the runs as the README's table.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from functools import cache
from typing import Any

import pytest

from arbitration.graph import leaves
from behaviors import parameters as p
from behaviors.graphs import automated_driving, situation
from scenario_library.library import load, names
from scenario_library.network import RoadNetwork
from simulation.closed_loop import RunResult, simulate

DEADLOCK = 10.0
"""Standing this long (s) in a live lane while the route goes on is a deadlock."""

STANDING = 0.1
"""Below this speed (m/s) the car stands."""

BLOCKED = 10.0
"""A standing object this close (m) ahead in the lane blocks it: waiting behind it is no deadlock."""

OUTCOMES: dict[str, str] = {name: "goal" for name in names()}
OUTCOMES["lost_route"] = "safe stop"

BEHAVIORS_IN_ORDER: dict[str, tuple[str, ...]] = {
    "paper_route": (
        "FollowEgoLane",
        "ChangeLaneRight",
        "CrossIntersection",
        "ChangeLaneLeft",
        "CrossIntersection",
        "ChangeLaneRight",
        "CrossIntersection",
        "ChangeLaneLeft",
        "ChangeLaneLeft",
        "CrossIntersection",
        "FollowEgoLane",
        "ParkNearGoal",
    ),
    "highway_merge": ("FollowHighwayLane", "MergeOntoHighway", "ChangeHighwayLaneLeft"),
    "highway_exit": ("FollowHighwayLane", "ChangeHighwayLaneRight"),
    "cut_in": ("FollowHighwayLane", "ChangeHighwayLaneLeft", "FollowHighwayLane"),
    "pedestrian_crossing": ("FollowEgoLane",),
    "unavoidable_obstacle": ("FollowEgoLane", "EmergencyStop", "FollowEgoLane"),
    "highway_dense": ("FollowHighwayLane",),
    "emergency_in_parking": ("ParkNearGoal",),
    "urban_intersection": ("FollowEgoLane", "CrossIntersection", "FollowEgoLane"),
    "merge_dense_right": ("ApproachGapRight", "IndicateIntentionRight", "MergeIntoGapRight", "FollowEgoLane"),
    "merge_dense_left": ("ApproachGapLeft", "IndicateIntentionLeft", "MergeIntoGapLeft", "FollowEgoLane"),
    "highway_exit_lane": ("FollowHighwayLane", "ExitFromHighway"),
    "leave_garage": ("LeaveGarage", "FollowEgoLane"),
    "evade_stopped_car": ("FollowEgoLane", "EvadeObject", "FollowEgoLane"),
    "lost_route": ("SafeStop",),
    "urban_overtake": ("ChangeLaneLeft", "FollowEgoLane"),
    "signalised_junction": ("FollowEgoLane", "CrossIntersection", "FollowEgoLane"),
    "right_before_left": ("FollowEgoLane", "CrossIntersection", "FollowEgoLane"),
}

ALL_BEHAVIORS = frozenset(leaf.name for leaf in leaves(automated_driving())) - {"OutOfDomainStop"}
"""The paper's twenty behaviors; OutOfDomainStop, the reaction to a domain violation, is exercised in
closed loop by ``test_out_of_domain_stop.py`` (no built-in scenario leaves the domain)."""


@cache
def run(name: str) -> RunResult:
    scenario = load(name)
    network = RoadNetwork.from_scenario(scenario)
    return simulate(
        scenario,
        automated_driving(),
        situation,
        record_objects=False,
        network=network,
    )


def order(result: RunResult) -> tuple[str, ...]:
    """The behaviors in control, each run of ticks once."""
    found: list[str] = []
    for behavior in result.behaviors():
        if not found or found[-1] != behavior:
            found.append(behavior)
    return tuple(found)


def in_order(expected: tuple[str, ...], seen: tuple[str, ...]) -> bool:
    """Whether ``expected`` is a subsequence of ``seen``."""
    rest = iter(seen)
    return all(any(b == e for b in rest) for e in expected)


def outcome(result: RunResult) -> str:
    """``goal``, ``safe stop`` (standing under SafeStop at the end) or the run's own outcome."""
    if result.outcome == "goal":
        return "goal"
    last = result.ticks[-1]
    if last.behavior == "SafeStop" and abs(last.ego.velocity) < STANDING:
        return "safe stop"
    return result.outcome


def longest_deadlock(ticks: Iterable[tuple[float, Mapping[str, Any]]], dt: float) -> float:
    """The longest time (s) standing in a live lane while the route goes on (not at its end, not in a
    parking lot, not off the route, not waiting right behind a standing object that blocks the lane),
    over ``(velocity, situation)`` per tick."""
    longest = standing = 0.0
    for velocity, values in ticks:
        goes_on = bool(values.get("route.on_route")) and float(values.get("route.distance_to_end", 0.0)) > 8.0
        live = bool(values.get("ego.on_road")) and not bool(values.get("ego.in_parking_area"))
        blocked = (
            float(values.get("lead.distance", math.inf)) < BLOCKED
            and float(values.get("lead.velocity", math.inf)) < STANDING
        )
        if abs(velocity) < STANDING and goes_on and live and not blocked:
            standing += dt
            longest = max(longest, standing)
        else:
            standing = 0.0
    return longest


def deadlock(result: RunResult) -> float:
    """`longest_deadlock` of a run."""
    return longest_deadlock(((t.ego.velocity, t.situation or {}) for t in result.ticks), result.dt)


def test_every_scenario_has_its_expectation() -> None:
    assert set(BEHAVIORS_IN_ORDER) == set(names()) == set(OUTCOMES)


@pytest.mark.parametrize("name", names())
def test_builtin_scenario(name: str) -> None:
    result = run(name)
    assert result.failure is None, result.failure
    assert outcome(result) == OUTCOMES[name], result.message
    assert not any(tick.metrics.collided for tick in result.ticks), result.message
    seen = order(result)
    assert in_order(BEHAVIORS_IN_ORDER[name], seen), seen
    assert deadlock(result) <= DEADLOCK


def test_the_signalised_junction_is_entered_on_green_only() -> None:
    result = run("signalised_junction")
    red = [t for t in result.ticks if t.situation is not None and t.situation["intersection.red_light"]]
    assert red and result.ticks[-1].situation is not None
    front = 0.5 * result.ticks[0].ego.length
    assert all(t.ego.x + front < 100.0 for t in red)  # the junction begins at x = 100 m
    # It came to a crawl at the line (the stop 1 m before it) as the light turned green.
    assert min(abs(t.ego.velocity) for t in red) < 0.5


def test_right_before_left_lets_the_car_from_the_right_go_first() -> None:
    result = run("right_before_left")
    ticks = [t for t in result.ticks if t.situation is not None]
    yielding = [
        t for t in ticks if t.situation["intersection.conflict_right"] and t.behavior == "CrossIntersection"
    ]
    assert yielding, "the car from its right came while the ego approached the junction"
    # It slowed for it, holding at the line (the stop 1 m before the junction) until it had passed.
    assert min(t.ego.velocity for t in yielding) < 0.5 * ticks[0].ego.velocity
    front = 0.5 * ticks[0].ego.length
    assert all(t.ego.x + front < 100.0 for t in yielding)  # before the junction (it begins at x = 100 m)
    entered = next(t for t in ticks if t.ego.x + front >= 100.0)
    assert not entered.situation["intersection.conflict_right"]
    assert entered.t > max(t.t for t in yielding)


@pytest.mark.parametrize("side", ["left", "right"])
def test_a_dense_merge_indicates_before_it_merges(side: str) -> None:
    """Approach the gap, indicate with the turn signal on for `T_INDICATE`, then merge (paper III-C)."""
    result = run(f"merge_dense_{side}")
    ticks = [t for t in result.ticks if t.situation is not None]
    names = [t.behavior for t in ticks]
    indicate, merge = f"IndicateIntention{side.capitalize()}", f"MergeIntoGap{side.capitalize()}"
    first_merge = names.index(merge)
    indicating = [t for t in ticks[:first_merge] if t.behavior == indicate]
    assert len(indicating) > 1
    assert ticks[first_merge - 1].behavior == indicate, "the merge follows the indication at once"
    assert all(t.command == f"corridor:indicate_{side}" for t in indicating)
    assert indicating[0].situation[f"{side}.signalled"] == 0.0  # the signal goes on with the indication
    assert [t.situation[f"{side}.signalled"] for t in indicating[1:]] == pytest.approx(
        [k * result.dt for k in range(1, len(indicating))]
    )
    assert ticks[first_merge].situation[f"{side}.signalled"] >= p.T_INDICATE
    assert len(indicating) * result.dt == pytest.approx(p.T_INDICATE, abs=result.dt)
    other = "right" if side == "left" else "left"
    assert all(t.situation[f"{other}.signalled"] == 0.0 for t in ticks)
    after = [t for t in ticks[first_merge:] if t.behavior == "FollowEgoLane"]
    assert after and after[-1].situation[f"{side}.signalled"] == 0.0, "the signal goes off after the merge"


def test_the_built_in_scenarios_select_all_twenty_behaviors() -> None:
    assert len(ALL_BEHAVIORS) == 20
    selected = {behavior for name in names() for behavior in order(run(name))}
    assert selected >= ALL_BEHAVIORS, sorted(ALL_BEHAVIORS - selected)


def test_the_deadlock_measure_counts_standing_in_a_live_lane_only() -> None:
    live = {"route.on_route": True, "route.distance_to_end": 300.0, "ego.on_road": True}
    ticks = [(5.0, live)] + [(0.0, live)] * 120 + [(-0.05, live)] * 10 + [(3.0, live)]
    assert longest_deadlock(ticks, 0.1) == pytest.approx(13.0)  # reversing at 5 cm/s is standing too
    at_the_end = {**live, "route.distance_to_end": 2.0}
    assert longest_deadlock([(0.0, at_the_end)] * 200, 0.1) == 0.0
    off_route = {**live, "route.on_route": False}
    assert longest_deadlock([(0.0, off_route)] * 200, 0.1) == 0.0
    parked = {**live, "ego.in_parking_area": True}
    assert longest_deadlock([(0.0, parked)] * 200, 0.1) == 0.0
    blocked = {**live, "lead.distance": 3.0, "lead.velocity": 0.0}
    assert longest_deadlock([(0.0, blocked)] * 200, 0.1) == 0.0
    queue = {**live, "lead.distance": 3.0, "lead.velocity": 2.0}  # behind a moving car: it goes on
    assert longest_deadlock([(0.0, queue)] * 200, 0.1) == pytest.approx(20.0)


def table() -> str:
    """The README's table: scenario, outcome, behaviors in order."""
    rows = ["| scenario | outcome | behaviors in order |", "| --- | --- | --- |"]
    for name in names():
        result = run(name)
        rows.append(f"| `{name}` | {outcome(result)} | {' > '.join(order(result))} |")
    return "\n".join(rows)


if __name__ == "__main__":
    print(table())
