"""Build-time checks of a graph, each naming the node at fault."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

import arbitration.arbitrator as arbitrator_module
from arbitration import (
    Arbitrator,
    Behavior,
    CostArbitrator,
    CycleError,
    Domain,
    DuplicateNameError,
    GraphError,
    MissingVariableError,
    PlacedTwiceError,
    PriorityArbitrator,
    SequenceArbitrator,
    UndeclaredVariableError,
    boolean,
    real,
    validate,
)
from arbitration.arbitrator import MAX_DEPTH
from arbitration.conditions import Constant
from arbitration.graph import find, leaves, path_to
from arbitration.option import Option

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


# -------------------------------------------------------------------------------------------------
# Large graphs: building walks no graph, and a tick refuses a depth it could not run


class WalkCounter:
    """Counts every node visited by a graph walk or a walk up to the root while building."""

    def __init__(self, monkeypatch: pytest.MonkeyPatch) -> None:
        self.visits = 0
        original_iter, original_root = arbitrator_module.iter_options, Option.root

        def counting_iter(root: Option) -> Iterator[Option]:
            for option in original_iter(root):
                self.visits += 1
                yield option

        def counting_root(option: Option) -> Option:
            self.visits += len(path_to(option))
            return original_root(option)

        monkeypatch.setattr(arbitrator_module, "iter_options", counting_iter)
        monkeypatch.setattr(Option, "root", counting_root)


def chain_top_down(depth: int, domain: Domain | None = None) -> tuple[Arbitrator, Arbitrator]:
    """``depth`` nested arbitrators (priority, cost, sequence in turn), built from the root down."""
    root = make_level(0, domain)
    node = root
    for level in range(1, depth):
        child = make_level(level)
        node.add(child, cost=Constant(level) if isinstance(node, CostArbitrator) else None)
        node = child
    return root, node


def make_level(level: int, domain: Domain | None = None) -> Arbitrator:
    if level % 3 == 1:
        return CostArbitrator(f"L{level}", domain=domain)
    if level % 3 == 2:
        return SequenceArbitrator(f"L{level}", domain=domain)
    return PriorityArbitrator(f"L{level}", domain=domain)


def finish(bottom: Arbitrator) -> Behavior:
    drive = leaf("Drive", V > 1.0)
    bottom.add(drive, cost=Constant(0) if isinstance(bottom, CostArbitrator) else None)
    return drive


def test_building_a_10000_deep_chain_walks_no_graph(monkeypatch: pytest.MonkeyPatch) -> None:
    counter = WalkCounter(monkeypatch)
    root, bottom = chain_top_down(10_000)
    finish(bottom)
    assert counter.visits == 0
    assert path_to(bottom)[0] == "L0" and len(path_to(bottom)) == 10_000
    with pytest.raises(DuplicateNameError, match="'L5000'"):
        bottom.add(PriorityArbitrator("L5000"))
    with pytest.raises(CycleError, match="'L0'"):
        bottom.add(root)


def test_building_bottom_up_and_wide_walks_no_graph(monkeypatch: pytest.MonkeyPatch) -> None:
    counter = WalkCounter(monkeypatch)
    node = PriorityArbitrator("B9999")
    node.add(leaf("Drive"))
    for level in range(9_998, -1, -1):
        parent = PriorityArbitrator(f"B{level}")
        parent.add(node)
        node = parent
    wide = PriorityArbitrator("WIDE")
    for index in range(10_000):
        wide.add(leaf(f"W{index}"))
    assert counter.visits == 0
    # A small graph joining a large one: a clash is found on either side.
    with pytest.raises(DuplicateNameError, match="'W17'"):
        PriorityArbitrator("W17").add(wide)
    small = PriorityArbitrator("SMALL")
    small.add(leaf("Drive"))
    with pytest.raises(DuplicateNameError, match="'Drive'"):
        node.add(small)
    top = PriorityArbitrator("TOP")
    top.add(leaf("Alone")).add(wide)
    with pytest.raises(DuplicateNameError, match="'W9999'"):
        top.add(leaf("W9999"))
    with pytest.raises(CycleError):
        wide.add(top)


def test_a_domain_is_checked_once_per_added_option(monkeypatch: pytest.MonkeyPatch) -> None:
    counter = WalkCounter(monkeypatch)
    _, bottom = chain_top_down(2_000, Domain([V]))
    finish(bottom)
    assert counter.visits == 2_000  # each option's conditions checked once, when it was added


def test_a_tick_accepts_max_depth_and_refuses_more_with_a_graph_error() -> None:
    root, bottom = chain_top_down(MAX_DEPTH)
    finish(bottom)
    decision = root.tick({"ego.velocity": 5.0})
    assert len(decision.path) == MAX_DEPTH + 1 and decision.behavior == "Drive"
    assert decision.trace.node("Drive").chosen
    assert decision.trace.text().count("\n") == MAX_DEPTH
    assert '"Drive"' in decision.trace.to_json()
    root.reset()

    too_deep = PriorityArbitrator("TOO_DEEP")
    gains: list[object] = []
    too_deep.add(Behavior("Below", invocation=True, command=lambda c: 1, gain_control=gains.append))
    bottom.add(too_deep, cost=Constant(1) if isinstance(bottom, CostArbitrator) else None)
    message = rf"limit of {MAX_DEPTH} levels \('TOO_DEEP' is at level {MAX_DEPTH + 1}\)"
    with pytest.raises(GraphError, match=message):
        root.tick({"ego.velocity": 0.0})  # "Below" would be chosen: refused before any state changed
    assert gains == [] and root.active is None


def test_a_10000_deep_chain_gives_a_graph_error_not_a_recursion_error() -> None:
    root, bottom = chain_top_down(10_000)
    finish(bottom)
    for _ in range(2):  # every tick, not only the first
        with pytest.raises(GraphError, match=str(MAX_DEPTH)) as caught:
            root.tick({"ego.velocity": 5.0})
        assert caught.value.node == f"L{MAX_DEPTH}"
