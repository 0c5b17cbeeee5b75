"""Decisions and their traces: what every node of the graph saw and did in one tick.

The trace is what makes the system explainable (the paper's Fig. 5 colours) and is the raw material of
reports. Conditions are pure functions of the immutable situation, so the trace evaluates them only when
read; command facts (errors, costs, verification) are recorded as they happen.
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, NamedTuple, cast

from arbitration.behavior import Behavior
from arbitration.conditions import Value
from arbitration.cost_value import cost_rejection, valid_cost

if TYPE_CHECKING:
    from arbitration.arbitrator import Arbitrator, Selection, TickState
    from arbitration.option import Option, Placement
    from arbitration.situation import Situation

__all__ = [
    "Attempt",
    "Decision",
    "Trace",
    "TraceNode",
]


_NO_COST = object()  # marks "no cost was estimated", as distinct from any value an estimator returned


class Attempt:
    """What happened when an arbitrator tried an option's command this tick.

    A plain class with class-level defaults: creating one is a single allocation, which matters
    because every tried option gets one every tick.
    """

    error: str | None = None
    verification: bool | None = None


@dataclass(frozen=True, slots=True)
class TraceNode:
    """One node of the graph in one tick.

    ``commitment`` is the commitment condition's truth (for arbitrators: whether the active option is
    committed); ``applicable`` is ``invocation or (active and commitment)``; ``attempted`` says whether the
    node's command was asked for; ``verification`` is None when no verifier ran.
    """

    name: str
    kind: str
    active: bool
    invocation: bool
    commitment: bool
    applicable: bool
    attempted: bool
    chosen: bool
    cost: float | None = None
    cost_rejected: str | None = None
    verification: bool | None = None
    error: str | None = None
    interruptable: bool = False
    fallback: bool = False
    children: tuple[TraceNode, ...] = field(default=())

    def walk(self) -> Iterator[TraceNode]:
        """This node and all below it, depth first."""
        yield self
        for child in self.children:
            yield from child.walk()

    def to_dict(self) -> dict[str, Any]:
        """A JSON-serialisable nested dictionary."""
        return {
            "name": self.name,
            "kind": self.kind,
            "active": self.active,
            "invocation": self.invocation,
            "commitment": self.commitment,
            "applicable": self.applicable,
            "attempted": self.attempted,
            "chosen": self.chosen,
            "cost": _json_float(self.cost),
            "cost_rejected": self.cost_rejected,
            "verification": self.verification,
            "error": self.error,
            "interruptable": self.interruptable,
            "fallback": self.fallback,
            "children": [child.to_dict() for child in self.children],
        }

    def summary(self) -> str:
        """One line: name, kind, flags and the facts of this tick."""
        flags = [self.kind]
        if self.interruptable:
            flags.append("interruptable")
        if self.fallback:
            flags.append("fallback")
        facts = [
            f"invocation={_tf(self.invocation)}",
            f"commitment={_tf(self.commitment)}",
            f"applicable={_tf(self.applicable)}",
        ]
        if self.active:
            facts.append("was active")
        if self.cost is not None:
            facts.append(f"cost={self.cost:g}")
        if self.cost_rejected:
            facts.append(f"cost rejected: {self.cost_rejected}")
        if self.verification is not None:
            facts.append(f"verified={_tf(self.verification)}")
        if self.error:
            facts.append(f"error: {self.error}")
        mark = "  <= chosen" if self.chosen else ""
        return f"{self.name} [{', '.join(flags)}] {' '.join(facts)}{mark}"


def _tf(value: bool) -> str:
    return "T" if value else "F"


def _json_float(value: float | None) -> float | str | None:
    if value is None or (value == value and abs(value) != float("inf")):
        return value
    return repr(value)


class Trace:
    """The trace of one tick: a tree of :class:`TraceNode`, built on first access and exact."""

    __slots__ = ("_chosen", "_prestate", "_root", "_selection", "_situation", "_tick", "_tree", "_tried")

    def __init__(
        self,
        root: Arbitrator,
        situation: Situation,
        prestate: Mapping[int, int],
        tick: TickState,
        selection: Selection | None,
    ) -> None:
        self._root = root
        self._situation = situation
        self._prestate = prestate
        self._tick = tick
        self._selection = selection
        self._chosen: frozenset[int] = frozenset()
        self._tree: TraceNode | None = None
        self._tried: frozenset[int] = frozenset()

    @property
    def situation(self) -> Situation:
        """The situation the tick saw."""
        return self._situation

    @property
    def tree(self) -> TraceNode:
        """The root node of the trace tree."""
        if self._tree is None:
            self._tried = frozenset(self._tick.tried)
            chosen: set[int] = set()
            node = self._selection
            while node is not None:
                chosen.add(id(node.arbitrator.options[node.choice].option))
                node = node.child
            self._chosen = frozenset(chosen)
            self._tree = self._build(self._root, active=False, placement=None, raw_cost=_NO_COST)
        return self._tree

    def _build(
        self, option: Option, *, active: bool, placement: Placement | None, raw_cost: object
    ) -> TraceNode:
        values: Mapping[str, Value] = self._situation
        invocation = option.invocable(values)
        children: tuple[TraceNode, ...] = ()
        if isinstance(option, Behavior):
            commitment = option.committed(values)
        else:  # every other option is an arbitrator (DESIGN section 3)
            arbitrator = cast("Arbitrator", option)
            commitment = arbitrator.committed_in(values, self._active_index)
            state = self._prestate.get(id(arbitrator))
            costs: dict[int, object] = {}
            entry = self._tick.costs.get(id(arbitrator))
            if entry is not None:
                costs = dict(zip(entry[0], entry[1], strict=True))
            children = tuple(
                self._build(
                    child.option,
                    active=state == index,
                    placement=child,
                    raw_cost=costs.get(index, _NO_COST),
                )
                for index, child in enumerate(arbitrator.options)
            )
        attempt = self._tick.attempts.get(id(option))
        cost: float | None = None
        rejected: str | None = None
        if raw_cost is not _NO_COST:
            cost = valid_cost(raw_cost)
            rejected = cost_rejection(raw_cost)
        return TraceNode(
            name=option.name,
            kind=option.kind,
            active=active,
            invocation=invocation,
            commitment=commitment,
            applicable=invocation or (active and commitment),
            attempted=id(option) in self._tried or attempt is not None or raw_cost is not _NO_COST,
            chosen=id(option) in self._chosen,
            cost=cost,
            cost_rejected=rejected,
            verification=None if attempt is None else attempt.verification,
            error=None if attempt is None else attempt.error,
            interruptable=placement is not None and placement.interruptable,
            fallback=placement is not None and placement.fallback,
            children=children,
        )

    def _active_index(self, arbitrator: Arbitrator) -> int | None:
        return self._prestate.get(id(arbitrator))

    @property
    def failed(self) -> bool:
        """Whether some node's ``error`` is set (a command or verifier failed this tick), read off the
        attempt log without building the tree: a campaign asks it of every tick."""
        return any(attempt.error is not None for attempt in self._tick.attempts.values())

    def node(self, name: str) -> TraceNode:
        """The trace node of the option called ``name``."""
        for node in self.tree.walk():
            if node.name == name:
                return node
        raise KeyError(f"no option named {name!r} in the trace of {self._root.name!r}")

    def to_dict(self) -> dict[str, Any]:
        """The trace and its situation as JSON-serialisable data."""
        return {"situation": self._situation.to_dict(), "tree": self.tree.to_dict()}

    def to_json(self) -> str:
        """The trace as a JSON document."""
        return json.dumps(self.to_dict())

    def text(self) -> str:
        """The trace as an indented text tree, one node per line."""
        lines: list[str] = []

        def render(node: TraceNode, prefix: str, last: bool, top: bool) -> None:
            branch = "" if top else ("└── " if last else "├── ")
            lines.append(f"{prefix}{branch}{node.summary()}")
            extension = "" if top else ("    " if last else "│   ")
            for position, child in enumerate(node.children):
                render(child, prefix + extension, position == len(node.children) - 1, False)

        render(self.tree, "", True, True)
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.text()


class Decision(NamedTuple):
    """The outcome of one tick: the command, the active path root to leaf, and the trace.

    ``domain_violations`` lists the domain assumptions the tick's situation broke (only when the root
    was given a domain): evidence against a proof's premise, never dropped silently.
    """

    command: Any
    path: tuple[str, ...]
    trace: Trace
    domain_violations: tuple[str, ...] = ()

    @property
    def behavior(self) -> str:
        """The name of the leaf behavior in control."""
        return self.path[-1]

    def to_dict(self) -> dict[str, Any]:
        """Path, violations and trace as JSON-serialisable data (the command is left out)."""
        return {
            "path": list(self.path),
            "domain_violations": list(self.domain_violations),
            "trace": self.trace.to_dict(),
        }
