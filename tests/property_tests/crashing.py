"""A graph whose situation function kills its worker process on roads of three lanes or more.

The campaign tests use it to show that a dead worker becomes an infrastructure failure of the runs
it held, never a verdict.
"""

from __future__ import annotations

import os
from typing import Any

from behaviors.lane_keeping import lane_keeping_graph
from behaviors.lane_keeping import situation as lane_keeping_situation
from scenario_library.world import World

__all__ = ["graph", "situation"]


def graph() -> Any:
    """The lane-keeping graph."""
    return lane_keeping_graph()


def situation(world: World) -> Any:
    """The lane-keeping situation, or the end of this process on a wide road."""
    if len({lanelet.lanelet_id for lanelet in world.scenario.lanelets.values()}) >= 3:
        os._exit(3)
    return lane_keeping_situation(world)
