"""Hand-made road geometry and scenarios for the simulator's tests (imported as ``roads``)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import cast

import numpy as np

from scenario_library.commonroad.model import (
    Circle,
    Interval,
    Lanelet,
    LaneletSet,
    Obstacle,
    ObstacleKind,
    PlanningProblem,
    Rectangle,
    Scenario,
    State,
)

LANE_WIDTH = 3.5

#: ``(obstacle_id, kind, type, x, y, heading, velocity)``; kind ``static`` or ``dynamic``.
ObstacleRow = tuple[int, str, str, float, float, float, float]


def lanes(count: int = 3, length: float = 1000.0, speed_limit: float | None = 30.0) -> dict[int, Lanelet]:
    """``count`` parallel straight lanes along +x, lane ``k`` (id ``k + 1``) centred at 1.75 + 3.5 k."""
    xs = np.linspace(0.0, length, int(length / 20.0) + 1)
    result = {}
    for k in range(count):
        result[k + 1] = Lanelet(
            k + 1,
            np.column_stack([xs, np.full_like(xs, LANE_WIDTH * (k + 1))]),
            np.column_stack([xs, np.full_like(xs, LANE_WIDTH * k)]),
            adjacent_left=k + 2 if k < count - 1 else None,
            adjacent_left_same_direction=True if k < count - 1 else None,
            adjacent_right=k if k > 0 else None,
            adjacent_right_same_direction=True if k > 0 else None,
            speed_limit=speed_limit,
        )
    return result


def scenario(
    obstacles: Sequence[ObstacleRow] = (),
    *,
    count: int = 3,
    length: float = 1000.0,
    ego: tuple[float, float, float] = (20.0, 1.75, 20.0),
    goal: State | None = None,
    speed_limit: float | None = 30.0,
) -> Scenario:
    """A straight multi-lane road with the ego and the given obstacles (one-step trajectories)."""
    table = {}
    for oid, kind, obstacle_type, x, y, heading, v in obstacles:
        shape = Circle(0.4) if obstacle_type == "pedestrian" else Rectangle(4.5, 1.8)
        initial = State(0, position=np.array([x, y]), orientation=heading, velocity=v)
        table[oid] = Obstacle(oid, cast(ObstacleKind, kind), obstacle_type, shape, initial)
    if goal is None:
        # Reachable (so there is a route) but only long after any test run ends.
        goal = State(Interval(99999, 100000), position=LaneletSet(tuple(range(1, count + 1))))
    problem = PlanningProblem(
        1, State(0, position=np.array(ego[:2]), orientation=0.0, velocity=ego[2]), (goal,)
    )
    return Scenario(
        0.1,
        "ZAM_Test-1_1_T-1",
        lanelets=lanes(count, length, speed_limit),
        obstacles=table,
        planning_problems={1: problem},
    )
