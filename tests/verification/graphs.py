"""Hypothesis strategies for random arbitration graphs, situations and consistent active states."""

from __future__ import annotations

import random
from typing import Any

from hypothesis import strategies as st

from arbitration import (
    TRUE,
    Arbitrator,
    Behavior,
    CostArbitrator,
    Domain,
    PriorityArbitrator,
    RandomArbitrator,
    SequenceArbitrator,
    boolean,
    enum,
    integer,
    real,
)
from arbitration.conditions import Condition, Not, Variable, all_of, any_of
from tests.arbitration.comparisons import compare

XS = [real(f"x{i}", low=-4.0, high=4.0) for i in range(3)]
N = integer("n", low=0, high=3)
B = boolean("b")
E = enum("mode", ("urban", "highway", "parking"))
DOMAIN_VARIABLES: list[Variable] = [*XS, N, B, E]
GRID = [v / 2 for v in range(-8, 9)]


def domain() -> Domain:
    """Bounds only."""
    return Domain(DOMAIN_VARIABLES)


@st.composite
def atoms(draw: Any) -> Condition:
    kind = draw(st.sampled_from(["real", "real", "sum", "int", "bool", "enum"]))
    if kind == "bool":
        return B
    if kind == "enum":
        return E.eq(draw(st.sampled_from(E.values)))
    op = draw(st.sampled_from(["<", "<=", ">", ">="]))
    if kind == "int":
        term: Any = N
        bound: float = draw(st.integers(0, 3))
    else:
        term = draw(st.sampled_from(XS))
        if kind == "sum":
            term = term + draw(st.sampled_from(XS))
        bound = draw(st.sampled_from(GRID))
    return compare(term, op, bound)


@st.composite
def conditions(draw: Any) -> Condition:
    items = draw(st.lists(atoms(), min_size=1, max_size=3))
    combined = all_of(*items) if draw(st.booleans()) else any_of(*items)
    return Not(combined) if draw(st.integers(0, 5)) == 0 else combined


def _command(name: str) -> Any:
    return lambda context: name


@st.composite
def graphs(draw: Any, max_depth: int = 3) -> Arbitrator:
    """A random graph with every policy, flags, optional verifiers and symbolic costs."""
    counter = {"n": 0}

    def fresh(prefix: str) -> str:
        counter["n"] += 1
        return f"{prefix}{counter['n']}"

    def leaf() -> Behavior:
        name = fresh("L")
        invocation = TRUE if draw(st.integers(0, 7)) == 0 else draw(conditions())
        commitment = None if draw(st.booleans()) else draw(conditions())
        return Behavior(name, invocation, commitment, command=_command(name))

    def node(depth: int) -> Arbitrator:
        kind = draw(st.sampled_from(["priority", "priority", "cost", "random", "sequence"]))
        name = fresh(kind[0].upper())
        verifier = (lambda command, context: True) if draw(st.integers(0, 4)) == 0 else None
        arbitrator: Arbitrator
        estimated = False
        if kind == "cost":
            estimated = draw(st.integers(0, 3)) == 0
            arbitrator = CostArbitrator(
                name,
                estimator=_by_name_length if estimated else None,
                hysteresis=draw(st.sampled_from([0.0, 0.5, 1.0])),
                verifier=verifier,
            )
        elif kind == "random":
            arbitrator = RandomArbitrator(name, seed=draw(st.integers(0, 9)), verifier=verifier)
        elif kind == "sequence":
            arbitrator = SequenceArbitrator(name, verifier=verifier)
        else:
            arbitrator = PriorityArbitrator(name, verifier=verifier)
        for _ in range(draw(st.integers(1, 3))):
            nested = depth < max_depth and draw(st.integers(0, 3)) == 0
            child = node(depth + 1) if nested else leaf()
            cost = None
            if isinstance(arbitrator, CostArbitrator) and not estimated:
                cost = draw(st.sampled_from(XS)) + float(draw(st.integers(0, 2)))
            arbitrator.add(
                child, interruptable=draw(st.booleans()), fallback=draw(st.integers(0, 4)) == 0, cost=cost
            )
        return arbitrator

    return node(1)


def _by_name_length(candidates: Any, context: Any) -> list[float]:
    return [float(len(candidate.option.name)) for candidate in candidates]


def random_state(root: Arbitrator, rng: random.Random) -> dict[str, str]:
    """A consistent active state: nothing, or one path from the root down to a leaf."""
    state: dict[str, str] = {}
    if rng.random() < 0.3:
        return state
    node: Any = root
    while isinstance(node, Arbitrator) and node.options:
        placement = rng.choice(node.options)
        state[node.name] = placement.option.name
        node = placement.option
    return state


def random_situation(rng: random.Random) -> dict[str, Any]:
    """A situation of the domain, on the half-unit grid where the conditions' boundaries lie."""
    values: dict[str, Any] = {x.name: rng.choice(GRID) for x in XS}
    values["n"] = rng.randint(0, 3)
    values["b"] = rng.random() < 0.5
    values["mode"] = rng.choice(E.values)
    return values
