"""IndicateIntention (paper III-C): level with the gap, indicate the lane change with the turn signals."""

from __future__ import annotations

from behaviors import parameters as p
from behaviors.change_lane import safe_gap
from behaviors.maneuvers import CorridorBehavior, NoCorridorError, Side
from behaviors.situation import LANES, MERGE_ALIGNED, ON_ROUTE
from scenario_library.corridor import Corridor, follow_lane_corridor
from scenario_library.world import World

__all__ = [
    "IndicateIntention",
]


class IndicateIntention(CorridorBehavior):
    """Second phase of MERGE_INTO_LANE: invocable level with the gap; committed until the gap is safe to
    merge into. The command keeps the lane with the turn signal on (maneuver variant ``indicate_*``)."""

    def __init__(self, direction: Side, name: str | None = None) -> None:
        lane = LANES[direction]
        super().__init__(
            name or f"IndicateIntention{direction.capitalize()}",
            invocation=ON_ROUTE & lane.helps_route & MERGE_ALIGNED,
            commitment=ON_ROUTE & MERGE_ALIGNED & ~safe_gap(lane),
        )
        self.variant_name = f"indicate_{direction}"

    def corridor(self, world: World) -> Corridor:
        where = world.lane_position
        if where is None:
            raise NoCorridorError("the ego is not on the map")
        return follow_lane_corridor(
            world.network, where, world.route, horizon=p.CORRIDOR_HORIZON, default_speed=self.default_speed
        )
