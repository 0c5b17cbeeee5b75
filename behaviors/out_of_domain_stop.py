"""OutOfDomainStop: the graphs' reaction to a tick outside the operational design domain.

Outside :data:`~behaviors.situation.DOMAIN` no proof about the graph holds, so no option whose
argument rests on the domain should decide. This behavior is the first option of the paper's graphs
(:mod:`behaviors.graphs`): invocable whenever the extraction reports ``domain.violated``, it brings the
car to a standstill in its lane with SafeStop's command (a minimal-risk maneuver) and stays committed
until the car stands, even if the values return into the domain meanwhile; then the graph resumes.
Back in the domain, an imminent collision ends the commitment, so the last-resort branch acts.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

from arbitration import Behavior
from behaviors import parameters as p
from behaviors.situation import COLLISION_IMMINENT, DOMAIN_VIOLATED, EGO_VELOCITY
from scenario_library.world import World

__all__ = [
    "OutOfDomainStop",
]


class OutOfDomainStop(Behavior):
    """Invocable on a domain violation; committed while violated, or while still moving (either
    direction) and no collision is imminent."""

    def __init__(self, name: str = "OutOfDomainStop") -> None:
        moving = (EGO_VELOCITY > p.STANDSTILL_SPEED) | (EGO_VELOCITY < -p.STANDSTILL_SPEED)
        super().__init__(
            name, invocation=DOMAIN_VIOLATED, commitment=DOMAIN_VIOLATED | (moving & ~COLLISION_IMMINENT)
        )

    def command(self, context: World) -> Any:
        """SafeStop's command; a speed that is not a number is taken as the domain's highest, so the
        stop is laid long enough for whatever the car really does."""
        from behaviors.last_resort import safe_stop_command

        speed = context.ego.velocity
        if not math.isfinite(speed):
            worst = EGO_VELOCITY.high if not speed < 0 else EGO_VELOCITY.low
            assert worst is not None
            context = replace(context, ego=replace(context.ego, velocity=float(worst)))
        return safe_stop_command(context)
