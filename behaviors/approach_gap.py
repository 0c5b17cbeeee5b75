"""ApproachGap (paper III-C): in dense traffic, approach the most promising gap by de- or accelerating."""

from __future__ import annotations

import numpy as np

from behaviors import parameters as p
from behaviors.change_lane import safe_gap
from behaviors.maneuvers import CorridorBehavior, NoCorridorError, Side, objects_in, situation_of
from behaviors.situation import LANES, MERGE_ALIGNED, MERGE_GAP_EXISTS, ON_HIGHWAY, ON_ROUTE
from scenario_library.commands import CorridorCommand
from scenario_library.corridor import Corridor, follow_lane_corridor
from scenario_library.world import World

__all__ = [
    "ApproachGap",
]


class ApproachGap(CorridorBehavior):
    """First phase of MERGE_INTO_LANE: a gap exists in the lane the route needs but the ego is not level
    with it. The command follows the ego lane at the speed of the gap's traffic."""

    def __init__(self, direction: Side, name: str | None = None) -> None:
        lane = LANES[direction]
        super().__init__(
            name or f"ApproachGap{direction.capitalize()}",
            invocation=ON_ROUTE
            & ~ON_HIGHWAY
            & lane.helps_route
            & MERGE_GAP_EXISTS
            & ~MERGE_ALIGNED
            & ~safe_gap(lane),
            commitment=ON_ROUTE & MERGE_GAP_EXISTS & ~MERGE_ALIGNED,
        )
        self.direction: Side = direction

    def corridor(self, world: World) -> Corridor:
        where = world.lane_position
        if where is None:
            raise NoCorridorError("the ego is not on the map")
        return follow_lane_corridor(
            world.network, where, world.route, horizon=p.CORRIDOR_HORIZON, default_speed=self.default_speed
        )

    def command(self, context: World) -> CorridorCommand:
        built = self.build(context)
        command = built.command.derive(objects=objects_in(context, built.area))
        situation = situation_of(context)
        if situation is None:
            return command
        lane = LANES[self.direction]
        v_gap = 0.5 * (
            float(situation[lane.velocity_ahead.name]) + float(situation[lane.velocity_behind.name])
        )
        velocities = np.minimum(command.velocities, max(v_gap, 0.0))
        return CorridorCommand.of(
            command.left_bound,
            command.right_bound,
            command.reference,
            velocities,
            objects=command.objects,
            variant=command.variant,
            lanelet_ids=command.lanelet_ids,
        )
