"""The tick's fast paths agree with the plain reference policies on random graphs and situations.

Two copies of each random graph are ticked side by side: one as it runs, one with every arbitrator's
``select`` replaced by its ``_select_reference``. Costs come from a pool meant to leave the fast path
(NaN, infinities, -0.0, sums that overflow, ints beyond 2**53, Fractions, booleans, strings, numpy
values), estimators also return tuples, results of the wrong length or raise, commands raise or return
``None``, and the hysteresis test is hit on its exact boundary. Every tick must give the same command,
path, trace (as a dict), domain violations, exception type and message, active state and hook calls.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from arbitration import (
    Arbitrator,
    Behavior,
    Candidate,
    CostArbitrator,
    Domain,
    Option,
    PriorityArbitrator,
    RandomArbitrator,
    SequenceArbitrator,
    Situation,
    boolean,
    iter_options,
    real,
)
from arbitration.errors import ArbitrationError

KINDS = ("priority", "cost", "cost", "random", "sequence")
SPEED = real("speed", low=0.0, high=10.0)
COSTS: tuple[object, ...] = (
    0.0,
    -0.0,
    0.7,
    1.0,
    1.0,
    2.5,
    -1.0,
    1e308,
    -1e308,
    math.nan,
    math.inf,
    -math.inf,
    3,
    2**60,
    2**60 + 1,
    Fraction(7, 10),
    True,
    "cheap",
    None,
    np.float64(0.5),
    np.float32(0.7),
)
RESULTS = ("list", "list", "list", "tuple", "short", "raise", "dict")
COMMANDS = ("ok", "ok", "ok", "ok", "raise", "none")


@dataclass
class Spec:
    """A graph shape: a leaf (no children) or an arbitrator of ``kind``."""

    kind: str
    children: list[tuple[Spec, bool, bool]] = field(default_factory=list)
    hysteresis: float = 0.0
    verifier: bool = False


def specs() -> st.SearchStrategy[Spec]:
    leaf = st.just(Spec("leaf"))
    placement = st.tuples(st.booleans(), st.booleans())

    def arbitrators(children: st.SearchStrategy[Spec]) -> st.SearchStrategy[Spec]:
        return st.builds(
            lambda kind, items, hysteresis, verifier: Spec(
                kind, [(child, *flags) for child, flags in items], hysteresis, verifier
            ),
            st.sampled_from(KINDS),
            st.lists(st.tuples(children, placement), min_size=1, max_size=5),
            st.sampled_from([0.0, 0.3, 0.5, 2.0]),
            st.sampled_from([False, False, False, True]),
        )

    return st.recursive(leaf, arbitrators, max_leaves=12).filter(lambda spec: spec.kind != "leaf")


class Leaf(Behavior):
    """Reads ``N.invocation``/``N.commitment`` (and, for some, the speed); its command does what the
    context says for ``N.command``; it logs its command and hook calls."""

    def __init__(self, name: str, reads_speed: bool) -> None:
        invocation = boolean(f"{name}.invocation")
        super().__init__(
            name,
            invocation=(invocation & (SPEED > 2.5)) if reads_speed else invocation,
            commitment=boolean(f"{name}.commitment"),
        )
        self.hooks: list[str] = []

    def command(self, context: Any) -> Any:
        self.hooks.append("command")
        mode = context[f"{self.name}.command"]
        if mode == "raise":
            raise RuntimeError("fails on purpose")
        return None if mode == "none" else self.name

    def gain_control(self, context: Any) -> None:
        self.hooks.append("gain")

    def lose_control(self, context: Any) -> None:
        self.hooks.append("lose")


def cost_in(context: Any, candidate: Candidate) -> object:
    """The candidate's cost in the context; an active one's may differ (so the active flag matters)."""
    name = candidate.option.name
    if candidate.active and f"{name}.active_cost" in context:
        return context[f"{name}.active_cost"]
    return context[f"{name}.cost"]


def estimator_of(name: str) -> Any:
    def estimate(candidates: Sequence[Candidate], context: Any) -> object:
        costs = [cost_in(context, candidate) for candidate in candidates]
        result = context[f"{name}.result"]
        if result == "tuple":
            return tuple(costs)
        if result == "short":
            return costs[1:]
        if result == "raise":
            raise ValueError("estimator fails on purpose")
        if result == "dict":
            return dict(enumerate(costs))
        return costs

    return estimate


def verifier(command: Any, context: Any) -> bool:
    return bool(context[f"{command}.verified"])


def build(spec: Spec, counter: list[int] | None = None) -> Arbitrator:
    counter = counter if counter is not None else [0]
    counter[0] += 1
    name = f"{spec.kind.upper()}{counter[0]}"
    check = verifier if spec.verifier else None
    arbitrator: Arbitrator
    if spec.kind == "priority":
        arbitrator = PriorityArbitrator(name, verifier=check)
    elif spec.kind == "cost":
        arbitrator = CostArbitrator(name, estimator_of(name), hysteresis=spec.hysteresis, verifier=check)
    elif spec.kind == "random":
        arbitrator = RandomArbitrator(name, seed=counter[0], verifier=check)
    else:
        arbitrator = SequenceArbitrator(name, verifier=check)
    for child, interruptable, fallback in spec.children:
        if child.kind == "leaf":
            counter[0] += 1
            option: Option = Leaf(f"L{counter[0]}", reads_speed=counter[0] % 3 == 0)
        else:
            option = build(child, counter)
        arbitrator.add(option, interruptable=interruptable, fallback=fallback)
    return arbitrator


def as_reference(root: Arbitrator) -> Arbitrator:
    """``root`` with every arbitrator running its plain reference policy."""
    for option in iter_options(root):
        reference = getattr(option, "_select_reference", None)
        if reference is not None:
            option.select = reference  # type: ignore[method-assign]
    return root


def situations(leaves: list[str], options: list[str], arbitrators: list[str]) -> st.SearchStrategy[Any]:
    entries: dict[str, st.SearchStrategy[Any]] = {"speed": st.sampled_from([0.0, 2.5, 5.0, -1.0, math.nan])}
    for name in leaves:
        entries[f"{name}.invocation"] = st.booleans()
        entries[f"{name}.commitment"] = st.booleans()
        entries[f"{name}.command"] = st.sampled_from(COMMANDS)
        entries[f"{name}.verified"] = st.booleans()
    for name in options:
        entries[f"{name}.cost"] = st.sampled_from(COSTS)
        entries[f"{name}.active_cost"] = st.sampled_from(COSTS)
    for name in arbitrators:
        entries[f"{name}.result"] = st.sampled_from(RESULTS)
    return st.fixed_dictionaries(entries)


@st.composite
def scenarios(draw: st.DrawFn) -> tuple[Spec, list[dict[str, Any]], bool]:
    spec = draw(specs())
    root = build(spec)
    leaves = [option.name for option in iter_options(root) if isinstance(option, Leaf)]
    options = [option.name for option in iter_options(root)]
    arbitrators = [option.name for option in iter_options(root) if isinstance(option, Arbitrator)]
    ticks = draw(st.lists(situations(leaves, options, arbitrators), min_size=1, max_size=8))
    return spec, ticks, draw(st.booleans())


def outcome(root: Arbitrator, values: dict[str, Any]) -> tuple[object, ...]:
    """Everything a tick shows: decision or error, trace, the state it leaves and the hooks it called."""
    try:
        decision = root.tick(Situation(values), context=values)
    except ArbitrationError as error:
        trace = getattr(error, "trace", None)
        shown: tuple[object, ...] = (type(error).__name__, str(error), trace and trace.to_dict())
    else:
        shown = (
            decision.command,
            decision.path,
            decision.domain_violations,
            decision.trace.to_dict(),
            decision.trace.failed,
        )
    state = [
        (option.name, option.active_index) for option in iter_options(root) if isinstance(option, Arbitrator)
    ]
    hooks = [(option.name, tuple(option.hooks)) for option in iter_options(root) if isinstance(option, Leaf)]
    return (*shown, state, hooks)


def same(left: object, right: object) -> bool:
    """Equality that counts NaN equal to NaN (costs in traces may be NaN)."""
    if isinstance(left, float) and isinstance(right, float) and math.isnan(left) and math.isnan(right):
        return True
    if isinstance(left, dict) and isinstance(right, dict):
        return left.keys() == right.keys() and all(same(left[key], right[key]) for key in left)
    if isinstance(left, list | tuple) and isinstance(right, list | tuple):
        return type(left) is type(right) and len(left) == len(right) and all(map(same, left, right))
    return bool(left == right) and type(left) is type(right)


@settings(max_examples=200, deadline=None)
@given(scenarios())
def test_fast_paths_agree_with_the_reference_policies(case: tuple[Spec, list[dict[str, Any]], bool]) -> None:
    spec, ticks, monitored = case
    fast, reference = build(spec), as_reference(build(spec))
    if monitored:
        for root in (fast, reference):
            root.domain = Domain([SPEED])
    for values in ticks:
        expected = outcome(reference, values)
        assert same(outcome(fast, values), expected), (values, expected)


def test_the_fast_path_runs_where_it_applies() -> None:
    """A cost arbitrator with an estimator and no verifier does not fall back to the reference (so the
    agreement test above compares two different implementations)."""
    arbitrator = CostArbitrator("COST", estimator_of("COST"), hysteresis=0.3)
    leaves = [Leaf(name, reads_speed=False) for name in ("A", "B")]
    for leaf in leaves:
        arbitrator.add(leaf, interruptable=True)
    calls: list[object] = []
    reference = arbitrator._select_reference

    def counted(tick: Any) -> Any:
        calls.append(tick)
        return reference(tick)

    arbitrator._select_reference = counted  # type: ignore[method-assign]
    values: dict[str, Any] = {"COST.result": "list", "A.cost": 1.0, "B.cost": 0.7}
    for name in ("A", "B"):
        values |= {f"{name}.invocation": True, f"{name}.commitment": True, f"{name}.command": "ok"}
    assert arbitrator.tick(Situation(values), context=values).path == ("COST", "B")
    arbitrator.reset()
    values["A.cost"], values["B.cost"] = 0.7, 1.0
    assert arbitrator.tick(Situation(values), context=values).path == ("COST", "A")
    # 0.7 < 1.0 - 0.3 holds of the exact values (the double 0.3 is below 3/10), though the rounded
    # difference is the double 0.7: A hands over to B.
    values["A.cost"], values["B.cost"] = 1.0, 0.7
    assert arbitrator.tick(Situation(values), context=values).path == ("COST", "B")
    assert calls == []


@pytest.mark.parametrize(
    ("active", "hysteresis", "rival"),
    [(1.0, 0.3, 0.7), (1.0, 0.3, 0.7000000000000001), (0.3, 0.1, 0.19999999999999998), (1e16, 1.0, 1e16 - 2)],
)
def test_hysteresis_of_the_fast_path_is_exact(active: float, hysteresis: float, rival: float) -> None:
    """On and beside the rounded boundary the fast path switches exactly when ``rival < active - h``
    holds of the exact values."""
    for root in (
        CostArbitrator("COST", estimator_of("COST"), hysteresis=hysteresis),
        as_reference(CostArbitrator("COST", estimator_of("COST"), hysteresis=hysteresis)),
    ):
        for name in ("A", "B"):
            root.add(Leaf(name, reads_speed=False), interruptable=True)
        values: dict[str, Any] = {"COST.result": "list", "A.cost": 0.0, "B.cost": 1.0}
        for name in ("A", "B"):
            values |= {f"{name}.invocation": True, f"{name}.commitment": True, f"{name}.command": "ok"}
        assert root.tick(Situation(values), context=values).path == ("COST", "A")
        values["A.cost"], values["B.cost"] = active, rival
        switches = Fraction(rival) < Fraction(active) - Fraction(hysteresis)
        assert root.tick(Situation(values), context=values).path == ("COST", "B" if switches else "A")


def test_a_replaced_run_command_is_what_the_fast_path_runs() -> None:
    """The direct call is taken only while ``run_command`` is still the behavior's own wrapper: a stand-in
    installed later (as the verification replay does) is called instead, as the reference calls it."""
    values: dict[str, Any] = {"COST.result": "list", "A.cost": 0.1, "B.cost": 2.0, "C.cost": 0.5}
    for name in ("A", "B", "C"):
        values |= {f"{name}.invocation": True, f"{name}.commitment": False, f"{name}.command": "ok"}
    shown = []
    for make in (lambda root: root, as_reference):
        arbitrator = make(CostArbitrator("COST", estimator_of("COST")))
        leaves = [Leaf(name, reads_speed=False) for name in ("A", "B", "C")]
        for leaf in leaves:
            arbitrator.add(leaf)
        ticks = [outcome(arbitrator, values)]
        leaves[0].run_command = lambda context: "stand-in"  # type: ignore[method-assign]
        leaves[2].run_command = leaves[2].command  # type: ignore[method-assign]
        ticks.append(outcome(arbitrator, values))
        del leaves[0].run_command  # the class's run_command: timed, and None is a failure
        values["A.command"] = "none"
        ticks.append(outcome(arbitrator, values))
        values["A.command"] = "ok"
        shown.append(ticks)
    assert [tick[0] for tick in shown[0]] == ["A", "stand-in", "C"]
    assert same(shown[0], shown[1])


def test_graphs_of_one_shape_share_the_generated_code_and_each_records_its_own_options() -> None:
    """A campaign builds a fresh graph per run: the cost arbitrator's generated loop is compiled once
    per text and shared, while each graph's failures are still recorded against its own options."""
    values: dict[str, Any] = {"COST.result": "list", "A.cost": 0.1, "B.cost": 2.0}
    values |= {"A.invocation": True, "A.commitment": False, "A.command": "raise"}
    values |= {"B.invocation": True, "B.commitment": False, "B.command": "ok"}
    shown, gathers = [], []
    for make in (lambda root: root, lambda root: root, as_reference):
        arbitrator = make(CostArbitrator("COST", estimator_of("COST")))
        for name in ("A", "B"):
            arbitrator.add(Leaf(name, reads_speed=False))
        shown.append(outcome(arbitrator, values))
        gathers.append(getattr(arbitrator, "_cost_hot", None))
    first, second, reference = shown
    assert first[0] == "B" and same(first, second) and same(first, reference)
    assert "fails on purpose" in str(first[3])  # A's failure is in the trace
    assert gathers[0] is not None and gathers[1] is not None and gathers[0][1] is not gathers[1][1]
    assert gathers[0][1].__code__ is gathers[1][1].__code__
