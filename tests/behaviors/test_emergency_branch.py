"""The emergency branch takes over from any other behavior, committed maneuvers included."""

from __future__ import annotations

import itertools
from functools import cache

from arbitration import CostArbitrator, PriorityArbitrator, iter_options
from arbitration.graph import find
from behaviors.graphs import automated_driving, situation
from scenario_library.library import load
from simulation.closed_loop import RunResult, simulate
from tests.behaviors.support import situation as hand_made

LAST_RESORT = {"EmergencyStop", "EvadeObject"}


@cache
def run(name: str) -> RunResult:
    return simulate(load(name), automated_driving(), situation, duration=40.0)


def stretches(result: RunResult) -> list[str]:
    return [name for name, _ in itertools.groupby(result.behaviors())]


def test_an_obstacle_appearing_ahead_triggers_the_last_resort_branch() -> None:
    result = run("unavoidable_obstacle")
    names = stretches(result)
    takeover = next(index for index, name in enumerate(names) if name in LAST_RESORT)
    assert names[takeover - 1] == "FollowEgoLane"
    assert not any(tick.metrics.collision for tick in result.ticks)
    assert result.outcome == "goal", result.message


def stubbed_graph() -> PriorityArbitrator:
    """``automated_driving()`` whose commands just name their behavior (the arbitration is under test)."""
    root = automated_driving()
    for option in iter_options(root):
        if not option.is_arbitrator:
            option.run_command = lambda context, name=option.name: name  # type: ignore[attr-defined]
    return root


def test_a_committed_parking_maneuver_is_interrupted() -> None:
    root = stubbed_graph()
    near = {"ego__velocity": 0.1, "parking__distance": 15.0, "route__on_route": False}
    assert root.tick(hand_made(**near)).path[-1] == "ParkNearGoal"
    moving = {**near, "ego__velocity": 1.2, "parking__distance": 6.0}
    assert root.tick(hand_made(**moving)).path[-1] == "ParkNearGoal"  # committed until the spot is reached
    danger = {**moving, "collision__imminent": True, "collision__ttc": 0.9, "parking__free_space": False}
    decision = root.tick(hand_made(**danger))
    assert decision.path[:2] == ("AUTOMATED_DRIVING", "AVOID_COLLISION_IN_LAST_RESORT")
    assert decision.trace.node("ParkNearGoal").commitment


def test_a_committed_lane_change_is_interrupted() -> None:
    root = stubbed_graph()
    urban = find(root, "URBAN_DRIVING")
    assert isinstance(urban, CostArbitrator)
    urban.estimator = lambda candidates, context: [
        -1.0 if c.command == "ChangeLaneRight" else 0.0 for c in candidates
    ]
    change = {
        "right__available": True,
        "right__helps_route": True,
        "route__lane_changes_needed": 1,
    }
    assert root.tick(hand_made(**change)).path[-1] == "ChangeLaneRight"
    straddling = {
        **change,
        "ego__between_lanes": True,
        "right__helps_route": False,
        "right__available": False,
    }
    assert root.tick(hand_made(**straddling)).path[-1] == "ChangeLaneRight"  # committed
    danger = {**straddling, "collision__imminent": True, "collision__ttc": 0.8}
    decision = root.tick(hand_made(**danger))
    assert decision.path[:2] == ("AUTOMATED_DRIVING", "AVOID_COLLISION_IN_LAST_RESORT")
    assert decision.trace.node("ChangeLaneRight").commitment
