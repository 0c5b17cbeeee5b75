"""MergeIntoGap (paper III-C): merge into the gap as soon as it is big enough."""

from __future__ import annotations

from behaviors.change_lane import ChangeLane
from behaviors.maneuvers import Side

__all__ = [
    "MergeIntoGap",
]


class MergeIntoGap(ChangeLane):
    """Last phase of MERGE_INTO_LANE: ChangeLane's gap conditions and commitment, as its own block."""

    def __init__(self, direction: Side, name: str | None = None) -> None:
        super().__init__(direction, name or f"MergeIntoGap{direction.capitalize()}")
