"""Differential test against the reference implementation, the PyPI package ``arbitration-graphs``.

Random graphs of priority and cost arbitrators (costs distinct, no hysteresis, which the reference does
not have) are built with both libraries and ticked through the same random situations; the chosen
behavior must agree on every tick up to and including the first undefined state.

One difference is by design and kept out: the reference counts an active arbitrator as committed while
*any* of its options is invocable, whereas DESIGN section 3 says "its active option is committed". The
two agree whenever nested arbitrators are placed interruptable (then commitment only matters through
applicability, where both reduce to the same condition), so the generated graphs place them so.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from arbitration import Arbitrator, Behavior, CostArbitrator, PriorityArbitrator, UndefinedStateError, boolean

ag = pytest.importorskip(
    "arbitration_graphs", reason="arbitration-graphs (test extra, a CPython 3.11 wheel) is not installed"
)


@dataclass
class Shape:
    kind: str  # "leaf", "priority" or "cost"
    children: list[tuple[Shape, bool]] = field(default_factory=list)


def shapes() -> st.SearchStrategy[Shape]:
    def arbitrators(inner: st.SearchStrategy[Shape]) -> st.SearchStrategy[Shape]:
        placed = st.tuples(inner, st.booleans()).map(
            lambda item: (item[0], item[1] or item[0].kind != "leaf")  # nested arbitrators interruptable
        )
        return st.builds(
            Shape, st.sampled_from(["priority", "cost"]), st.lists(placed, min_size=1, max_size=4)
        )

    return st.recursive(st.just(Shape("leaf")), arbitrators, max_leaves=8).filter(lambda s: s.kind != "leaf")


class Leaf(Behavior):
    def __init__(self, name: str) -> None:
        super().__init__(name, invocation=boolean(f"{name}.inv"), commitment=boolean(f"{name}.com"))

    def command(self, context: Any) -> str:
        return self.name


def ours(shape: Shape, counter: list[int]) -> Arbitrator:
    counter[0] += 1
    name = f"A{counter[0]}"
    arbitrator: Arbitrator = (
        PriorityArbitrator(name)
        if shape.kind == "priority"
        else CostArbitrator(name, lambda candidates, env: [env[f"{c.option.name}.cost"] for c in candidates])
    )
    for child, interruptable in shape.children:
        if child.kind == "leaf":
            counter[0] += 1
            arbitrator.add(Leaf(f"L{counter[0]}"), interruptable=interruptable)
        else:
            arbitrator.add(ours(child, counter), interruptable=interruptable)
    return arbitrator


class TheirLeaf(ag.Behavior):  # type: ignore[misc]
    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.label = name

    def get_command(self, time: Any, env: Any) -> str:
        return self.label

    def check_invocation_condition(self, time: Any, env: Any) -> bool:
        return bool(env[f"{self.label}.inv"])

    def check_commitment_condition(self, time: Any, env: Any) -> bool:
        return bool(env[f"{self.label}.com"])


class TheirCost(ag.CostEstimator):  # type: ignore[misc]
    def estimate_cost(self, time: Any, env: Any, command: Any, is_active: bool) -> float:
        return float(env[f"{command}.cost"])


def theirs(shape: Shape, counter: list[int], keep: list[Any]) -> Any:
    counter[0] += 1
    name = f"A{counter[0]}"
    if shape.kind == "priority":
        arbitrator, flags = ag.PriorityArbitrator(name), ag.PriorityArbitrator.Option.Flags
    else:
        estimator = TheirCost()
        keep.append(estimator)
        arbitrator, flags = ag.CostArbitrator(name, estimator), ag.CostArbitrator.Option.Flags
    for child, interruptable in shape.children:
        if child.kind == "leaf":
            counter[0] += 1
            option = TheirLeaf(f"L{counter[0]}")
        else:
            option = theirs(child, counter, keep)
        keep.append(option)
        arbitrator.add_option(option, flags.INTERRUPTABLE if interruptable else flags.NO_FLAGS)
    return arbitrator


def cost_of_command(shape: Shape) -> bool:
    """The reference costs the command; a nested arbitrator's command is its leaf's name, so costs are
    keyed by leaf names on both sides: only graphs whose cost arbitrators hold leaves qualify."""
    if shape.kind == "cost" and any(child.kind != "leaf" for child, _ in shape.children):
        return False
    return all(cost_of_command(child) for child, _ in shape.children if child.kind != "leaf")


@settings(max_examples=80)
@given(shapes().filter(cost_of_command), st.data())
def test_chosen_behavior_agrees_with_the_reference(shape: Shape, data: st.DataObject) -> None:
    root = ours(shape, [0])
    keep: list[Any] = []
    reference = theirs(shape, [0], keep)
    leaves = [option.name for option in _leaves(root)]
    costs = data.draw(st.permutations([float(i) for i in range(len(leaves))]))
    for step in range(data.draw(st.integers(1, 6))):
        env: dict[str, Any] = {}
        for leaf, cost in zip(leaves, costs, strict=True):
            env[f"{leaf}.inv"] = data.draw(st.booleans())
            env[f"{leaf}.com"] = data.draw(st.booleans())
            env[f"{leaf}.cost"] = cost
        try:
            mine: str | None = root.tick(
                {k: v for k, v in env.items() if not k.endswith(".cost")}, env
            ).command
        except UndefinedStateError:
            mine = None
        try:
            other: str | None = reference.get_command(float(step), env)
        except Exception:  # the reference raises when nothing is applicable
            other = None
        assert mine == other, (step, env)
        if mine is None:
            # After an undefined state the reference forgets its active behavior, while this runtime
            # keeps the state of the last tick that yielded a command: the runs diverge by design.
            break


def _leaves(root: Arbitrator) -> list[Behavior]:
    from arbitration.graph import leaves

    return list(leaves(root))
