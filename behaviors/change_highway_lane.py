"""ChangeHighwayLane(direction) (paper III-C): lane changes on highways, to overtake or follow the route."""

from __future__ import annotations

from behaviors import parameters as p
from behaviors.change_lane import ChangeLane, safe_gap
from behaviors.maneuvers import NoCorridorError, Side
from behaviors.situation import LANES, ON_HIGHWAY, ON_ROUTE
from scenario_library.corridor import Corridor, lane_change_corridor
from scenario_library.world import World

__all__ = [
    "ChangeHighwayLane",
]


class ChangeHighwayLane(ChangeLane):
    """Invocable on the highway with a safe gap in the adjacent lane (not only where the route needs it);
    HIGHWAY_DRIVING's cost decides whether it pays (a slower leader ahead, say)."""

    default_speed = p.HIGHWAY_DEFAULT_SPEED

    def __init__(self, direction: Side, name: str | None = None) -> None:
        lane = LANES[direction]
        super().__init__(
            direction,
            name or f"ChangeHighwayLane{direction.capitalize()}",
            invocation=ON_ROUTE & ON_HIGHWAY & lane.available & safe_gap(lane),
        )

    def corridor(self, world: World) -> Corridor:
        where = world.lane_position
        if where is None:
            raise NoCorridorError("the ego is not on the map")
        if self.aborting(world) or self.crossed(world):
            return super().corridor(world)
        route = world.route
        target = world.network.neighbour(where.lanelet_id, self.direction)
        on_corridor = route is not None and target is not None and target in route
        return lane_change_corridor(
            world.network,
            where,
            self.direction,
            route if on_corridor else None,
            d_max_lane_change=p.D_MAX_LANE_CHANGE * 2.0,
            horizon=p.CORRIDOR_HORIZON,
            default_speed=self.default_speed,
        )
