"""IndicateIntention (paper III-C): level with the gap, indicate the lane change with the turn signals."""

from __future__ import annotations

from behaviors.change_lane import safe_gap
from behaviors.maneuvers import CorridorBehavior, Side
from behaviors.merge_gaps import toward_gap
from behaviors.situation import LANES, MERGE_ALIGNED, ON_ROUTE
from scenario_library.commands import CorridorCommand
from scenario_library.world import World

__all__ = [
    "IndicateIntention",
]


class IndicateIntention(CorridorBehavior):
    """Second phase of MERGE_INTO_LANE: invocable level with the gap; committed until the gap is safe to
    merge into. The command keeps the lane and the gap's speed with the turn signal on (maneuver
    variant ``indicate_*``, which the command carries and the trace shows)."""

    def __init__(self, direction: Side, name: str | None = None) -> None:
        lane = LANES[direction]
        super().__init__(
            name or f"IndicateIntention{direction.capitalize()}",
            invocation=ON_ROUTE & lane.helps_route & MERGE_ALIGNED,
            commitment=ON_ROUTE & MERGE_ALIGNED & ~safe_gap(lane),
        )
        self.direction: Side = direction
        self.variant_name = f"indicate_{direction}"

    def command(self, context: World) -> CorridorCommand:
        return toward_gap(context, super().command(context), self.direction)
