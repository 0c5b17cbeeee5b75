"""LeaveGarage (paper III-C): bring the car from its garage or parking spot onto the route."""

from __future__ import annotations

from typing import Any

from arbitration import Behavior
from behaviors import parameters as p
from behaviors.situation import EGO_IN_PARKING_AREA, ON_ROUTE, PARKING_DISTANCE, PARKING_GOAL
from scenario_library.world import World

__all__ = [
    "LeaveGarage",
]


class LeaveGarage(Behavior):
    """Invocable in a parking area when the goal lies elsewhere; committed until the car is on its route."""

    def __init__(self, name: str = "LeaveGarage") -> None:
        super().__init__(
            name,
            invocation=EGO_IN_PARKING_AREA
            & ~ON_ROUTE
            & PARKING_GOAL.implies(PARKING_DISTANCE >= p.R_MAX_PARKING),
            commitment=~ON_ROUTE,
        )

    def command(self, context: World) -> Any:
        from behaviors.planning.parking import plan_garage_exit

        return plan_garage_exit(context)
