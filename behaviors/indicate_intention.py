"""IndicateIntention (paper III-C): level with the gap, indicate the lane change with the turn signals."""

from __future__ import annotations

from behaviors import parameters as p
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
    """Second phase of MERGE_INTO_LANE: invocable level with the gap; committed while it stays level
    with the gap until the gap is safe to merge into and the turn signal has been on for `T_INDICATE`
    (``<side>.signalled``), so the traffic in the target lane sees the intention before the merge.
    The command keeps the lane and the gap's speed with the turn signal on: maneuver variant
    ``indicate_*``, which the command carries, the vehicle's turn signal follows
    (`scenario_library.world.TurnSignal`) and the trace shows (``command`` and ``<side>.signalled``)."""

    def __init__(self, direction: Side, name: str | None = None) -> None:
        lane = LANES[direction]
        super().__init__(
            name or f"IndicateIntention{direction.capitalize()}",
            invocation=ON_ROUTE & lane.helps_route & MERGE_ALIGNED,
            commitment=ON_ROUTE & MERGE_ALIGNED & (~safe_gap(lane) | (lane.signalled < p.T_INDICATE)),
        )
        self.direction: Side = direction
        self.variant_name = f"indicate_{direction}"

    def command(self, context: World) -> CorridorCommand:
        return toward_gap(context, super().command(context), self.direction)
