"""ExitFromHighway (paper III-C): change onto the diverging exit lane the route takes."""

from __future__ import annotations

from behaviors import parameters as p
from behaviors.change_lane import ChangeLane, safe_gap
from behaviors.situation import EXIT_AHEAD, ON_HIGHWAY, ON_ROUTE, RIGHT

__all__ = [
    "ExitFromHighway",
]


class ExitFromHighway(ChangeLane):
    """Invocable on the highway when the route's exit is near and a lane change to the right brings the
    ego closer to it with a safe gap; committed until the change is complete."""

    default_speed = p.HIGHWAY_DEFAULT_SPEED

    def __init__(self, name: str = "ExitFromHighway") -> None:
        super().__init__(
            "right", name, invocation=ON_ROUTE & ON_HIGHWAY & EXIT_AHEAD & RIGHT.helps_route & safe_gap(RIGHT)
        )
