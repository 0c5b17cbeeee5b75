"""ApproachGap (paper III-C): in dense traffic, approach the most promising gap by de- or accelerating."""

from __future__ import annotations

from behaviors.change_lane import safe_gap
from behaviors.maneuvers import CorridorBehavior, Side
from behaviors.merge_gaps import toward_gap
from behaviors.situation import LANES, MERGE_ALIGNED, MERGE_GAP_EXISTS, ON_HIGHWAY, ON_ROUTE
from scenario_library.commands import CorridorCommand
from scenario_library.world import World

__all__ = [
    "ApproachGap",
]


class ApproachGap(CorridorBehavior):
    """First phase of MERGE_INTO_LANE: the lane the route needs has a feasible gap (`behaviors.merge_gaps`)
    but the ego is not level with the most promising one. The command follows the ego lane, adapting
    its speed towards that gap (maneuver variant ``approach_gap_*``)."""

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
        self.variant_name = f"approach_gap_{direction}"

    def command(self, context: World) -> CorridorCommand:
        return toward_gap(context, super().command(context), self.direction)
