"""Straight roads and scenarios for the simulator tests (imported as ``roads``), drawn by `tests.worlds`."""

from __future__ import annotations

from collections.abc import Sequence

from scenario_library.commonroad.model import Lanelet, Scenario, State
from tests import worlds

LANE_WIDTH = worlds.LANE_WIDTH

ObstacleRow = worlds.ObstacleRow


def lanes(count: int = 3, length: float = 1000.0, speed_limit: float | None = 30.0) -> dict[int, Lanelet]:
    """``count`` parallel straight lanes along +x, lane ``k`` (id ``k + 1``) centred at 1.75 + 3.5 k."""
    return worlds.road(count, length, step=20.0, speed=speed_limit).lanelets


def scenario(
    obstacles: Sequence[ObstacleRow] = (),
    *,
    count: int = 3,
    length: float = 1000.0,
    ego: tuple[float, float, float] = (20.0, 1.75, 20.0),
    goal: State | None = None,
    speed_limit: float | None = 30.0,
) -> Scenario:
    """A straight multi-lane road with the ego and the given obstacles (one state each)."""
    road = worlds.road(count, length, step=20.0, speed=speed_limit)
    return worlds.scenario(road, obstacles, ego=ego, goal=goal)
