"""Build-time checks of a graph, each naming the node at fault."""

from __future__ import annotations

import pytest

from arbitration import (
    Behavior,
    CostArbitrator,
    CycleError,
    Domain,
    DuplicateNameError,
    GraphError,
    MissingVariableError,
    PlacedTwiceError,
    PriorityArbitrator,
    UndeclaredVariableError,
    boolean,
    real,
    validate,
)
from arbitration.graph import find, leaves, path_to

V = real("ego.velocity", unit="m/s", low=0.0, high=60.0)
IMMINENT = boolean("collision.imminent")


def leaf(name: str, invocation: object = True) -> Behavior:
    return Behavior(name, invocation=invocation, command=lambda context: name)  # type: ignore[arg-type]


def test_duplicate_names_within_one_graph() -> None:
    root = PriorityArbitrator("ROOT")
    inner = PriorityArbitrator("INNER")
    inner.add(leaf("SafeStop"))
    root.add(leaf("SafeStop"))
    with pytest.raises(DuplicateNameError, match="'SafeStop'") as caught:
        root.add(inner)
    assert caught.value.node == "SafeStop"


def test_one_instance_placed_twice() -> None:
    stop = leaf("SafeStop")
    first, second = PriorityArbitrator("A"), PriorityArbitrator("B")
    first.add(stop)
    with pytest.raises(PlacedTwiceError, match="already placed in 'A'"):
        second.add(stop)


def test_a_cycle() -> None:
    outer, inner = PriorityArbitrator("OUTER"), PriorityArbitrator("INNER")
    outer.add(inner)
    with pytest.raises(CycleError, match="'OUTER'"):
        inner.add(outer)
    lone = PriorityArbitrator("LONE")
    with pytest.raises(CycleError):
        lone.add(lone)


def test_condition_over_an_undeclared_variable() -> None:
    domain = Domain([V])
    root = PriorityArbitrator("ROOT", domain=domain)
    root.add(leaf("Drive", V > 1.0))
    with pytest.raises(UndeclaredVariableError, match=r"'EmergencyStop'.*'collision\.imminent'"):
        root.add(leaf("EmergencyStop", IMMINENT))
    unbound = PriorityArbitrator("FREE")
    unbound.add(leaf("Evade", IMMINENT))
    with pytest.raises(UndeclaredVariableError) as caught:
        validate(unbound, domain)
    assert caught.value.node == "Evade"


def test_validate_refuses_empty_arbitrators_and_non_roots() -> None:
    root, inner = PriorityArbitrator("ROOT"), PriorityArbitrator("EMPTY")
    root.add(inner)
    with pytest.raises(GraphError, match="'EMPTY' has no options"):
        validate(root)
    with pytest.raises(GraphError, match="not a root"):
        validate(inner)


def test_bad_weights_and_hysteresis() -> None:
    with pytest.raises(GraphError, match="weight"):
        PriorityArbitrator("ROOT").add(leaf("A"), weight=0.0)
    with pytest.raises(GraphError, match="hysteresis"):
        CostArbitrator("COST", lambda c, x: [], hysteresis=-1.0)


def test_ticking_a_placed_arbitrator_is_refused() -> None:
    root, inner = PriorityArbitrator("ROOT"), PriorityArbitrator("INNER")
    inner.add(leaf("A"))
    root.add(inner)
    with pytest.raises(GraphError, match="tick the root"):
        inner.tick({})


def test_tick_checks_the_situation_against_every_variable_read() -> None:
    root = PriorityArbitrator("ROOT")
    root.add(leaf("Drive", V > 1.0)).add(leaf("SafeStop"))
    with pytest.raises(MissingVariableError, match=r"ego\.velocity"):
        root.tick({})


def test_domain_violations_are_reported_with_the_decision() -> None:
    domain = Domain([V, IMMINENT], assumptions=[IMMINENT.implies(V < 50.0)])
    root = PriorityArbitrator("ROOT", domain=domain)
    root.add(leaf("Drive", V > 1.0)).add(leaf("SafeStop"))
    assert root.tick({"ego.velocity": 3.0, "collision.imminent": False}).domain_violations == ()
    assert root.tick({"ego.velocity": 70.0, "collision.imminent": False}).domain_violations == (
        "ego.velocity <= 60.0",
    )
    assert root.tick({"ego.velocity": 55.0, "collision.imminent": True}).domain_violations == (
        "collision.imminent -> ego.velocity < 50.0",
    )


def test_queries() -> None:
    root, inner = PriorityArbitrator("ROOT"), PriorityArbitrator("INNER")
    inner.add(leaf("A")).add(leaf("B"))
    root.add(inner).add(leaf("SafeStop"))
    assert [b.name for b in leaves(root)] == ["A", "B", "SafeStop"]
    assert path_to(find(root, "B")) == ("ROOT", "INNER", "B")
    with pytest.raises(KeyError):
        find(root, "C")
