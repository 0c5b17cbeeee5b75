"""ParkNearGoal (paper III-C): park in the goal's parking spot once the car is near it at standstill."""

from __future__ import annotations

from typing import Any

from arbitration import Behavior
from behaviors import parameters as p
from behaviors.situation import (
    EGO_VELOCITY,
    PARKING_DISTANCE,
    PARKING_FREE_SPACE,
    PARKING_GOAL,
    PARKING_REACHED,
)
from scenario_library.world import World

__all__ = [
    "ParkNearGoal",
]


class ParkNearGoal(Behavior):
    """Invocable near standstill (|v| < v_max, forwards or backwards), the spot closer than r_max and
    no dynamic object within r_min_freespace; committed until the parking pose is reached within
    r_min, so that no other behavior takes over during the tight maneuver. The command is a
    collision-free path into the spot, driving forwards and backwards as needed, planned once and
    followed slowly."""

    def __init__(self, name: str = "ParkNearGoal") -> None:
        super().__init__(
            name,
            invocation=(EGO_VELOCITY < p.V_MAX_PARKING)
            & PARKING_GOAL
            & (EGO_VELOCITY > -p.V_MAX_PARKING)
            & (PARKING_DISTANCE < p.R_MAX_PARKING)
            & PARKING_FREE_SPACE
            & ~PARKING_REACHED,
            commitment=~PARKING_REACHED,
        )

    def command(self, context: World) -> Any:
        from behaviors.planning.parking import plan_parking

        return plan_parking(context)
