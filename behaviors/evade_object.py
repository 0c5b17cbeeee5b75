"""EvadeObject (paper III-C): an evasive maneuver when a collision can be avoided laterally."""

from __future__ import annotations

from typing import Any

from arbitration import Behavior
from behaviors.situation import COLLISION_EVADABLE, COLLISION_IMMINENT, collision_assessment
from scenario_library.world import World


class EvadeObject(Behavior):
    """Invocable when the imminent collision is evadable; committed while the threat lasts."""

    def __init__(self, name: str = "EvadeObject") -> None:
        super().__init__(name, invocation=COLLISION_EVADABLE, commitment=COLLISION_IMMINENT)

    def command(self, context: World) -> Any:
        from behaviors.planning.emergency import evade_command

        return evade_command(context, collision_assessment(context))
