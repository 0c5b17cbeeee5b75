"""Dummy behaviors with public toggles and counters, driven by boolean situation variables.

Each dummy ``name`` reads ``name.invocation`` and ``name.commitment`` from the situation, so tests set
exactly which conditions hold; counters record every call the arbitration makes.
"""

from __future__ import annotations

from typing import Any

from arbitration import Behavior, Situation, boolean


class Dummy(Behavior):
    """A behavior whose command returns its name (or raises when ``fail`` is set)."""

    def __init__(self, name: str) -> None:
        super().__init__(
            name,
            invocation=boolean(f"{name}.invocation"),
            commitment=boolean(f"{name}.commitment"),
        )
        self.fail = False
        self.commands = 0
        self.gains = 0
        self.losses = 0

    def command(self, context: Any) -> str:
        self.commands += 1
        if self.fail:
            raise RuntimeError(f"{self.name} failed on purpose")
        return self.name

    def gain_control(self, context: Any) -> None:
        self.gains += 1

    def lose_control(self, context: Any) -> None:
        self.losses += 1


def situation(*dummies: Dummy, invocable: tuple[str, ...] = (), committed: tuple[str, ...] = ()) -> Situation:
    """A situation for ``dummies`` where exactly the named invocations and commitments hold."""
    values: dict[str, bool] = {}
    for dummy in dummies:
        values[f"{dummy.name}.invocation"] = dummy.name in invocable
        values[f"{dummy.name}.commitment"] = dummy.name in committed
    return Situation(values)
