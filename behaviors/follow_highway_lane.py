"""FollowHighwayLane (paper III-C): the typical ACC behavior on highways (and on-ramps up to their end)."""

from __future__ import annotations

from behaviors import parameters as p
from behaviors.maneuvers import CorridorBehavior, lane_follow_open_end
from behaviors.situation import ON_HIGHWAY, ON_RAMP, ON_ROUTE
from scenario_library.corridor import Corridor
from scenario_library.world import World

__all__ = [
    "FollowHighwayLane",
]


class FollowHighwayLane(CorridorBehavior):
    """Invocable on the route on a highway lanelet or an on-ramp; follows the lane in ACC."""

    default_speed = p.HIGHWAY_DEFAULT_SPEED

    def __init__(self, name: str = "FollowHighwayLane") -> None:
        super().__init__(name, invocation=ON_ROUTE & (ON_HIGHWAY | ON_RAMP))

    def open_end(self, world: World, corridor: Corridor) -> bool:
        return lane_follow_open_end(world, corridor)
