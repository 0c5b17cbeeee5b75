"""What an arbitrator chooses among: options (behaviors or arbitrators) and their placement flags."""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from arbitration.conditions import Condition, Term, Value

if TYPE_CHECKING:
    from collections.abc import Mapping

    from arbitration.arbitrator import Arbitrator

__all__ = [
    "STRUCTURE",
    "Option",
    "Placement",
    "structure_changed",
]

# Bumped on every structural change anywhere, so cached per-graph facts know when to refresh.
_structure_version = itertools.count()
STRUCTURE = {"version": next(_structure_version)}


def structure_changed() -> None:
    """Invalidate caches derived from graph structure (called by ``Arbitrator.add``)."""
    STRUCTURE["version"] = next(_structure_version)


class Option:
    """A node of an arbitration graph: it has an invocation and a commitment and yields commands."""

    kind: str = "option"
    #: Class-level flag: cheaper than isinstance() on the hot path of a tick.
    is_arbitrator: bool = False

    def __init__(self, name: str) -> None:
        if not isinstance(name, str) or not name.strip():
            raise ValueError(f"an option needs a non-empty name, got {name!r}")
        self.name = name
        self.parent: Arbitrator | None = None

    @property
    def invocation(self) -> Condition:
        """The invocation condition as data (for arbitrators: derived from their options)."""
        raise NotImplementedError

    def invocable(self, values: Mapping[str, Value]) -> bool:
        """Whether the invocation condition holds on the raw situation values."""
        raise NotImplementedError

    def committed(self, values: Mapping[str, Value]) -> bool:
        """Whether this option, if active, would like to continue (its commitment holds)."""
        raise NotImplementedError

    def release(self, context: Any) -> None:
        """Lose control: call the hooks of this option and everything active below it."""
        raise NotImplementedError

    def root(self) -> Option:
        """The topmost arbitrator above this option (itself when unplaced)."""
        node: Option = self
        while node.parent is not None:
            node = node.parent
        return node

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r})"


@dataclass(frozen=True, slots=True)
class Placement:
    """An option as placed in one arbitrator, with the flags of DESIGN section 3.

    ``interruptable``: a higher-ranked applicable option may take over while this one is committed.
    ``fallback``: its command is used even if the arbitrator's command verifier rejects it.
    ``weight``: relative probability in a random arbitrator.
    ``cost``: a symbolic cost term for cost arbitrators without an estimator (then proven exactly).
    """

    option: Option
    interruptable: bool = False
    fallback: bool = False
    weight: float = 1.0
    cost: Term | None = None
