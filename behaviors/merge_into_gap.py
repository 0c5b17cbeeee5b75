"""MergeIntoGap (paper III-C): merge into the gap as soon as it is big enough."""

from __future__ import annotations

from behaviors.change_lane import ChangeLane
from behaviors.maneuvers import Side
from behaviors.situation import EGO_BETWEEN_LANES, EGO_ON_ROAD, LANES, MERGE_GAP_EXISTS

__all__ = [
    "MergeIntoGap",
]


class MergeIntoGap(ChangeLane):
    """Last phase of MERGE_INTO_LANE: ChangeLane's gap conditions, as its own block.

    Committed through the maneuver: while the ego straddles the lanes, and before it has begun to move
    over (the target lane still helps the route and its gap is still there). Only ``between_lanes``, as
    ChangeLane has, is false on the tick the merge starts, so the sequence would end at once.
    """

    def __init__(self, direction: Side, name: str | None = None) -> None:
        lane = LANES[direction]
        super().__init__(
            direction,
            name or f"MergeIntoGap{direction.capitalize()}",
            commitment=EGO_ON_ROAD & (EGO_BETWEEN_LANES | (lane.helps_route & MERGE_GAP_EXISTS)),
        )
