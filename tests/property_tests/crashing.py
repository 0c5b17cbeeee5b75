"""A graph whose situation function kills its worker process on maps of three lanelets or more.

The campaign tests use it to show that a dead worker becomes an infrastructure failure of the runs
it held, never a verdict.
"""

from __future__ import annotations

import os
from typing import Any

from behaviors.lane_keeping import lane_keeping_graph
from behaviors.lane_keeping import situation as lane_keeping_situation
from scenario_library.commonroad.model import Scenario
from scenario_library.world import World

__all__ = ["graph", "situation", "wide"]


def graph() -> Any:
    """The lane-keeping graph."""
    return lane_keeping_graph()


def wide(scenario: Scenario) -> bool:
    """Maps this graph's worker dies on: three lanelets or more."""
    return len(scenario.lanelets) >= 3


def situation(world: World) -> Any:
    """The lane-keeping situation, or the end of this process on a wide map."""
    if wide(world.scenario):
        os._exit(3)
    return lane_keeping_situation(world)
