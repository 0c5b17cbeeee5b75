"""EmergencyStop (paper III-C): a full-stop trajectory when an unavoidable collision is anticipated."""

from __future__ import annotations

from typing import Any

from arbitration import Behavior
from behaviors.situation import COLLISION_IMMINENT, EGO_VELOCITY, collision_assessment
from scenario_library.world import World

__all__ = [
    "STANDSTILL",
    "EmergencyStop",
]

STANDSTILL = 0.1
"""Below this speed (m/s) the emergency stop is complete."""


class EmergencyStop(Behavior):
    """Invocable when a collision is imminent; committed until the car stands still (|v| <= 0.1 m/s,
    so a car rolling backwards is still being stopped)."""

    def __init__(self, name: str = "EmergencyStop") -> None:
        super().__init__(
            name,
            invocation=COLLISION_IMMINENT,
            commitment=COLLISION_IMMINENT | (EGO_VELOCITY > STANDSTILL) | (EGO_VELOCITY < -STANDSTILL),
        )

    def command(self, context: World) -> Any:
        from behaviors.last_resort import emergency_stop_command

        return emergency_stop_command(context, collision_assessment(context))
