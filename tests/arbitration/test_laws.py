"""Laws over randomly generated graphs and situations, checked against a plain reference semantics.

The reference below restates DESIGN section 3 directly and without any of the runtime's shortcuts
(lazy evaluation, compiled scans, inlined loops), so agreement is evidence that the fast path is exact.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from hypothesis import given, settings
from hypothesis import strategies as st

from arbitration import (
    Arbitrator,
    Behavior,
    Candidate,
    CostArbitrator,
    Option,
    PriorityArbitrator,
    RandomArbitrator,
    SequenceArbitrator,
    Situation,
    UndefinedStateError,
    boolean,
    iter_options,
)
from arbitration.conditions import evaluate_unchecked

KINDS = ("priority", "cost", "random", "sequence")


@dataclass
class Spec:
    """A graph shape: a leaf (no children) or an arbitrator of ``kind``."""

    kind: str
    children: list[tuple[Spec, bool, bool, float]] = field(default_factory=list)
    hysteresis: float = 0.0


def specs() -> st.SearchStrategy[Spec]:
    leaf = st.just(Spec("leaf"))
    placement = st.tuples(st.booleans(), st.booleans(), st.sampled_from([0.5, 1.0, 2.0]))

    def arbitrators(children: st.SearchStrategy[Spec]) -> st.SearchStrategy[Spec]:
        return st.builds(
            lambda kind, items, hysteresis: Spec(
                kind, [(child, *flags) for child, flags in items], hysteresis
            ),
            st.sampled_from(KINDS),
            st.lists(st.tuples(children, placement), min_size=1, max_size=4),
            st.sampled_from([0.0, 0.5, 2.0]),
        )

    return st.recursive(leaf, arbitrators, max_leaves=10).filter(lambda spec: spec.kind != "leaf")


class Leaf(Behavior):
    """Reads ``N.invocation``/``N.commitment``; its command fails when the context says ``N.fail``."""

    def __init__(self, name: str) -> None:
        super().__init__(
            name, invocation=boolean(f"{name}.invocation"), commitment=boolean(f"{name}.commitment")
        )

    def command(self, context: Any) -> str:
        if context[f"{self.name}.fail"]:
            raise RuntimeError("fails on purpose")
        return self.name


def cost_of(name: str, context: Any) -> float:
    return float(context[f"{name}.cost"])


def estimator(candidates: Sequence[Candidate], context: Any) -> list[float]:
    return [cost_of(candidate.option.name, context) for candidate in candidates]


def build(spec: Spec, seed: int, counter: list[int] | None = None) -> Arbitrator:
    counter = counter if counter is not None else [0]
    counter[0] += 1
    name = f"{spec.kind.upper()}{counter[0]}"
    arbitrator: Arbitrator
    if spec.kind == "priority":
        arbitrator = PriorityArbitrator(name)
    elif spec.kind == "cost":
        arbitrator = CostArbitrator(name, estimator, hysteresis=spec.hysteresis)
    elif spec.kind == "random":
        arbitrator = RandomArbitrator(name, seed=seed + counter[0])
    else:
        arbitrator = SequenceArbitrator(name)
    for child, interruptable, fallback, weight in spec.children:
        if child.kind == "leaf":
            counter[0] += 1
            option: Option = Leaf(f"L{counter[0]}")
        else:
            option = build(child, seed, counter)
        arbitrator.add(option, interruptable=interruptable, fallback=fallback, weight=weight)
    return arbitrator


def leaves_of(root: Arbitrator) -> list[Leaf]:
    return [option for option in iter_options(root) if isinstance(option, Leaf)]


# --- the reference semantics -----------------------------------------------------------------------


def committed(option: Option, v: dict[str, Any]) -> bool:
    if isinstance(option, Leaf):
        return bool(v[f"{option.name}.commitment"])
    assert isinstance(option, Arbitrator)
    index = option.active_index
    if index is None:
        return False
    if isinstance(option, SequenceArbitrator) and index < len(option.options) - 1:
        return True
    return committed(option.options[index].option, v)


def invocable(option: Option, v: dict[str, Any]) -> bool:
    if isinstance(option, Leaf):
        return bool(v[f"{option.name}.invocation"])
    assert isinstance(option, Arbitrator)
    if isinstance(option, SequenceArbitrator):
        return invocable(option.options[0].option, v)
    return any(invocable(placement.option, v) for placement in option.options)


def applicable(arbitrator: Arbitrator, index: int, v: dict[str, Any]) -> bool:
    option = arbitrator.options[index].option
    return invocable(option, v) or (arbitrator.active_index == index and committed(option, v))


def possible(option: Option, v: dict[str, Any]) -> set[tuple[str, ...]]:
    """Every path (below ``option``) the runtime may choose; empty when it yields no command."""
    if isinstance(option, Leaf):
        return set() if v[f"{option.name}.fail"] else {()}
    assert isinstance(option, Arbitrator)
    placements = option.options

    memo: dict[int, set[tuple[str, ...]]] = {}

    def through(index: int) -> set[tuple[str, ...]]:
        if index not in memo:
            child = placements[index].option
            memo[index] = {(child.name, *path) for path in possible(child, v)}
        return memo[index]

    active = option.active_index
    if isinstance(option, SequenceArbitrator):
        if active is not None:
            if committed(placements[active].option, v):
                return through(active)
            if active + 1 < len(placements):
                return through(active + 1) if invocable(placements[active + 1].option, v) else set()
        return through(0) if invocable(placements[0].option, v) else set()
    kept = -1
    if (
        active is not None
        and not placements[active].interruptable
        and committed(placements[active].option, v)
    ):
        paths = through(active)
        if paths:
            return paths
        kept = active
    order = [i for i in range(len(placements)) if i != kept and applicable(option, i, v)]
    yielding = [i for i in order if through(i)]
    if not yielding:
        return set()
    if isinstance(option, PriorityArbitrator):
        return through(yielding[0])
    if isinstance(option, RandomArbitrator):
        return set().union(*(through(i) for i in yielding))
    assert isinstance(option, CostArbitrator)
    costs = {i: cost_of(placements[i].option.name, v) for i in yielding}
    valid = [i for i in yielding if math.isfinite(costs[i])]
    if not valid:
        return set()
    best = min(valid, key=lambda i: (costs[i], i))
    if active in valid and not costs[best] < costs[active] - option.hysteresis:  # type: ignore[index]
        best = active  # type: ignore[assignment]
    return through(best)


# --- situations --------------------------------------------------------------------------------------


def situations(names: list[str], options: list[str]) -> st.SearchStrategy[dict[str, Any]]:
    entries: dict[str, st.SearchStrategy[Any]] = {}
    for name in options:
        entries[f"{name}.cost"] = st.sampled_from([0.0, 0.5, 1.0, 1.0, 2.5, -1.0, math.nan, math.inf])
    for name in names:
        entries[f"{name}.invocation"] = st.booleans()
        entries[f"{name}.commitment"] = st.booleans()
        entries[f"{name}.fail"] = st.sampled_from([False, False, False, True])
        entries[f"{name}.cost"] = st.sampled_from([0.0, 0.5, 1.0, 1.0, 2.5, -1.0, math.nan, math.inf])
    return st.fixed_dictionaries(entries)


@st.composite
def scenarios(draw: st.DrawFn) -> tuple[Spec, int, list[dict[str, Any]]]:
    spec = draw(specs())
    seed = draw(st.integers(0, 1000))
    root = build(spec, seed)
    names = [leaf.name for leaf in leaves_of(root)]
    options = [option.name for option in iter_options(root)]
    ticks = draw(st.lists(situations(names, options), min_size=1, max_size=6))
    return spec, seed, ticks


def check_trace_against_direct_evaluation(
    root: Arbitrator, trace: Any, before: dict[int, int | None]
) -> None:
    situation = trace.situation
    for option in iter_options(root):
        node = trace.node(option.name)
        assert node.invocation == evaluate_unchecked(option.invocation, situation)
        if isinstance(option, Behavior):
            assert node.commitment == evaluate_unchecked(option.commitment, situation)
        parent = option.parent
        was_active = parent is not None and before[id(parent)] == parent.options.index(
            next(p for p in parent.options if p.option is option)
        )
        assert node.active == was_active
        assert node.applicable == (node.invocation or (was_active and node.commitment))


@settings(max_examples=100)
@given(scenarios())
def test_runtime_agrees_with_the_reference_semantics(case: tuple[Spec, int, list[dict[str, Any]]]) -> None:
    spec, seed, ticks = case
    root = build(spec, seed)
    for values in ticks:
        situation = Situation(values)
        expected = possible(root, values)
        before = {
            id(option): option.active_index for option in iter_options(root) if isinstance(option, Arbitrator)
        }
        try:
            decision = root.tick(situation, context=values)
        except UndefinedStateError as error:
            # A decision is returned whenever some option can yield a command.
            assert expected == set(), expected
            check_trace_against_direct_evaluation(root, error.trace, before)
            continue
        assert decision.path[1:] in expected
        if not any(isinstance(option, RandomArbitrator) for option in iter_options(root)):
            assert expected == {decision.path[1:]}
        # The chosen leaf is applicable, and the trace agrees with direct evaluation.
        leaf = decision.trace.node(decision.path[-1])
        assert leaf.applicable and leaf.chosen
        check_trace_against_direct_evaluation(root, decision.trace, before)
        assert [node.name for node in decision.trace.tree.walk() if node.chosen] == list(decision.path[1:])


@settings(max_examples=60)
@given(scenarios())
def test_same_state_situation_and_seed_give_the_same_decision(
    case: tuple[Spec, int, list[dict[str, Any]]],
) -> None:
    spec, seed, ticks = case
    first, second = build(spec, seed), build(spec, seed)
    for values in ticks:
        outcomes = []
        for root in (first, second):
            try:
                outcomes.append(root.tick(Situation(values), context=values).path)
            except UndefinedStateError:
                outcomes.append(("undefined",))
        assert outcomes[0] == outcomes[1]
