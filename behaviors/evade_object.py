"""EvadeObject (paper III-C): an evasive maneuver when a collision can be avoided laterally."""

from __future__ import annotations

from typing import Any

from arbitration import Behavior
from behaviors.situation import COLLISION_EVADABLE, COLLISION_PREDICTED, collision_assessment
from scenario_library.world import World

__all__ = [
    "EvadeObject",
]


class EvadeObject(Behavior):
    """Invocable when the imminent collision is evadable; committed while any collision is predicted.

    Evading brakes moderately, which soon lowers the braking needed below the imminence threshold: the
    maneuver must not hand control back while the obstacle is still ahead on the predicted path.
    """

    def __init__(self, name: str = "EvadeObject") -> None:
        super().__init__(name, invocation=COLLISION_EVADABLE, commitment=COLLISION_PREDICTED)

    def command(self, context: World) -> Any:
        from behaviors.last_resort import evade_command

        return evade_command(context, collision_assessment(context))
