"""MergeOntoHighway (paper III-C): from the on-ramp into the highway's right lane when the gap is safe."""

from __future__ import annotations

from behaviors import parameters as p
from behaviors.change_lane import ChangeLane, safe_gap
from behaviors.situation import LEFT, ON_RAMP, ON_ROUTE

__all__ = [
    "MergeOntoHighway",
]


class MergeOntoHighway(ChangeLane):
    """Invocable on an on-ramp with a safe gap on the left; committed until the ego is fully on the
    highway lane (or back on the ramp after an abort)."""

    default_speed = p.HIGHWAY_DEFAULT_SPEED

    def __init__(self, name: str = "MergeOntoHighway") -> None:
        super().__init__("left", name, invocation=ON_ROUTE & ON_RAMP & safe_gap(LEFT))
