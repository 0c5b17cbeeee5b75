"""FollowEgoLane (paper III-C): follow the route's lane in ACC."""

from __future__ import annotations

from behaviors.maneuvers import CorridorBehavior, lane_follow_open_end
from behaviors.situation import ON_HIGHWAY, ON_RAMP, ON_ROUTE
from scenario_library.corridor import Corridor
from scenario_library.world import World

__all__ = [
    "FollowEgoLane",
]


class FollowEgoLane(CorridorBehavior):
    """Invocable while the ego pose matches an urban lanelet of the route; committed likewise.

    The corridor runs along consecutive lanelets of the route from the ego lanelet; where a lane change
    is needed it ends at the last lanelet where the change is still possible (Fig. 6), and at the end of
    the route it ends there, so the car stops. Leading vehicles in it are flagged for ACC.
    """

    def __init__(self, name: str = "FollowEgoLane") -> None:
        urban = ON_ROUTE & ~ON_HIGHWAY & ~ON_RAMP
        super().__init__(name, invocation=urban)

    def open_end(self, world: World, corridor: Corridor) -> bool:
        return lane_follow_open_end(world, corridor)
