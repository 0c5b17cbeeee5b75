"""FollowHighwayLane (paper III-C): the typical ACC behavior on highways (and on-ramps up to their end)."""

from __future__ import annotations

from behaviors import parameters as p
from behaviors.maneuvers import CorridorBehavior, NoCorridorError
from behaviors.situation import ON_HIGHWAY, ON_RAMP, ON_ROUTE
from scenario_library.corridor import Corridor, follow_lane_corridor
from scenario_library.world import World


class FollowHighwayLane(CorridorBehavior):
    """Invocable on the route on a highway lanelet or an on-ramp; follows the lane in ACC."""

    def __init__(self, name: str = "FollowHighwayLane") -> None:
        super().__init__(name, invocation=ON_ROUTE & (ON_HIGHWAY | ON_RAMP))

    def corridor(self, world: World) -> Corridor:
        where = world.lane_position
        if where is None:
            raise NoCorridorError("the ego is not on the map")
        return follow_lane_corridor(world.network, where, world.route, horizon=p.CORRIDOR_HORIZON)
