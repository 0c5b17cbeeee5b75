"""What a property check returns: a status that is never a guess, the time it took, and why."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal, TypeAlias

from verification.counterexample import Counterexample

__all__ = [
    "Result",
    "Status",
    "combine",
]

Status: TypeAlias = Literal["proved", "counterexample", "unknown"]


@dataclass(frozen=True, slots=True)
class Result:
    """The outcome of one property.

    ``proved``: the solver showed it holds under the domain; ``counterexample``: it fails, with concrete
    refutations in ``counterexamples`` where one exists; ``unknown``: the solver ran out of time or gave
    up. ``details`` holds property-specific facts (dead leaves, horizon, whether a bounded proof holds for
    all ticks).
    """

    name: str
    status: Status
    seconds: float
    explanation: str
    counterexamples: tuple[Counterexample, ...] = ()
    details: Mapping[str, Any] = field(default_factory=dict)

    @property
    def counterexample(self) -> Counterexample | None:
        """The first counterexample, if any."""
        return self.counterexamples[0] if self.counterexamples else None

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable form."""
        return {
            "name": self.name,
            "status": self.status,
            "seconds": round(self.seconds, 6),
            "explanation": self.explanation,
            "details": dict(self.details),
            "counterexamples": [c.to_dict() for c in self.counterexamples],
        }


def combine(statuses: list[Status]) -> Status:
    """A counterexample outweighs unknown, which outweighs proved."""
    if "counterexample" in statuses:
        return "counterexample"
    if "unknown" in statuses:
        return "unknown"
    return "proved"
