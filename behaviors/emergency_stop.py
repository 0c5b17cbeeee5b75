"""EmergencyStop (paper III-C): a full-stop trajectory when an unavoidable collision is anticipated."""

from __future__ import annotations

from typing import Any

from arbitration import Behavior
from behaviors.situation import COLLISION_IMMINENT, EGO_VELOCITY
from scenario_library.world import World

STANDSTILL = 0.1
"""Below this speed (m/s) the emergency stop is complete."""


class EmergencyStop(Behavior):
    """Invocable when a collision is imminent; committed until the car stands still."""

    def __init__(self, name: str = "EmergencyStop") -> None:
        super().__init__(
            name,
            invocation=COLLISION_IMMINENT,
            commitment=COLLISION_IMMINENT | (EGO_VELOCITY > STANDSTILL),
        )

    def command(self, context: World) -> Any:
        from behaviors.planning.emergency import emergency_stop_command

        assessment = context.cache.get("collision")
        return emergency_stop_command(context, assessment if assessment is not None else None)  # type: ignore[arg-type]
