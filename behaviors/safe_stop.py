"""SafeStop (paper III-C): the fail-safe fallback, always invocable, bringing the car to a safe stop."""

from __future__ import annotations

from typing import Any

from arbitration import TRUE, Behavior
from scenario_library.world import World

__all__ = [
    "SafeStop",
]


class SafeStop(Behavior):
    """Always invocable: brakes comfortably to a standstill in the current lane and keeps it there."""

    def __init__(self, name: str = "SafeStop") -> None:
        super().__init__(name, invocation=TRUE)

    def command(self, context: World) -> Any:
        from behaviors.last_resort import safe_stop_command

        return safe_stop_command(context)
