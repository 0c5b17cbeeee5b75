"""What a property check returns: a status that is never a guess, the time it took, and why.

The statuses (DESIGN section 4):

``proved``
    the solver showed the property under the domain; ``explanation`` says why (the unsat core in the
    graph's words) and ``commands`` / ``assumptions`` name what the proof rests on.
``counterexample``
    it fails; ``counterexamples`` holds concrete refutations, replayed through the runtime.
``bounded``
    it holds for the ``details["k"]`` ticks searched from the initial state; no inductive argument
    closed (k-induction failed or timed out), so it is not a proof for all ticks.
``vacuous``
    there was nothing to check (e.g. no option it speaks of), or the domain is unsatisfiable, so any
    claim would "hold": not evidence of anything.
``unknown``
    the solver ran out of its budget or gave up.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal, TypeAlias

from verification.counterexample import Counterexample

__all__ = [
    "SEVERITY",
    "Result",
    "Status",
    "combine",
]

Status: TypeAlias = Literal["proved", "counterexample", "bounded", "vacuous", "unknown"]

#: Worst first: how statuses combine. A vacuous part claims nothing and hides nothing, so it does not
#: lower a proof beside it; only when nothing at all was checked is the whole vacuous.
SEVERITY: tuple[Status, ...] = ("counterexample", "unknown", "bounded", "proved", "vacuous")


@dataclass(frozen=True, slots=True)
class Result:
    """The outcome of one property.

    ``domain`` names the domain the verdict holds under. ``commands`` are the behaviors whose commands
    the verdict assumes to succeed (wherever their precondition holds); ``assumptions`` are the other
    premises in words (domain facts, estimator rankings). ``details`` holds property-specific facts
    (dead leaves, horizon, whether a bounded result holds for all ticks).
    """

    name: str
    status: Status
    seconds: float
    explanation: str
    counterexamples: tuple[Counterexample, ...] = ()
    details: Mapping[str, Any] = field(default_factory=dict)
    domain: str = ""
    commands: tuple[str, ...] = ()
    assumptions: tuple[str, ...] = ()

    @property
    def counterexample(self) -> Counterexample | None:
        """The first counterexample, if any."""
        return self.counterexamples[0] if self.counterexamples else None

    def rests_on(self) -> str:
        """What the verdict rests on, in one line (empty when it rests on nothing stated)."""
        parts = []
        if self.commands:
            parts.append("commands of " + ", ".join(self.commands) + " succeed")
        parts.extend(self.assumptions)
        return "; ".join(parts)

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable form."""
        return {
            "name": self.name,
            "status": self.status,
            "seconds": round(self.seconds, 6),
            "explanation": self.explanation,
            "domain": self.domain,
            "commands": list(self.commands),
            "assumptions": list(self.assumptions),
            "details": dict(self.details),
            "counterexamples": [c.to_dict() for c in self.counterexamples],
        }


def combine(statuses: list[Status]) -> Status:
    """The worst of ``statuses`` in :data:`SEVERITY` order; ``vacuous`` when there are none."""
    for status in SEVERITY:
        if status in statuses:
            return status
    return "vacuous"
