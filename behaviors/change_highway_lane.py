"""ChangeHighwayLane(direction) (paper III-C): lane changes on highways, to overtake or follow the route."""

from __future__ import annotations

from arbitration import Condition
from behaviors import parameters as p
from behaviors.change_lane import ChangeLane, safe_gap
from behaviors.maneuvers import NoCorridorError, Side
from behaviors.situation import (
    DISTANCE_LEFT,
    EXIT_AHEAD,
    LANE_CHANGES_NEEDED,
    LANES,
    ON_HIGHWAY,
    ON_ROUTE,
    SideLane,
)
from scenario_library.corridor import Corridor
from scenario_library.world import World

__all__ = [
    "ChangeHighwayLane",
    "route_change_due",
]


def route_change_due(lane: SideLane) -> Condition:
    """The route's next lane changes are due within `D_EXIT` and this side does not help them: changing
    there now would leave too little room to get back (a lane change away from the exit)."""
    return (LANE_CHANGES_NEEDED > 0) & (DISTANCE_LEFT < p.D_EXIT) & ~lane.helps_route


class ChangeHighwayLane(ChangeLane):
    """Invocable on the highway with a safe gap in the adjacent lane (not only where the route needs it);
    HIGHWAY_DRIVING's cost decides whether it pays (a slower leader ahead, say).

    Not where the route's own lane changes are due soon on the other side (`route_change_due`), and not
    for the change onto the route's exit lane, which is ExitFromHighway's (otherwise, with the same
    invocation and cost, the earlier option in the cost order would always shadow it)."""

    default_speed = p.HIGHWAY_DEFAULT_SPEED

    def __init__(self, direction: Side, name: str | None = None) -> None:
        lane = LANES[direction]
        invocation = ON_ROUTE & ON_HIGHWAY & lane.available & safe_gap(lane) & ~route_change_due(lane)
        if direction == "right":
            invocation = invocation & ~(EXIT_AHEAD & lane.helps_route)
        super().__init__(
            direction, name or f"ChangeHighwayLane{direction.capitalize()}", invocation=invocation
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
        return self.change_corridor(world, where, route if on_corridor else None, p.D_MAX_LANE_CHANGE * 2.0)
