"""The liveness search (sampled situations, cheap runs from the domain-only solver, then the fixpoint)
finds exactly the dead leaves of the plain reference: full-model queries alone from the initial state."""

from __future__ import annotations

import pytest
from hypothesis import given, settings

from arbitration import Arbitrator, Domain
from tests.verification.graphs import domain, graphs
from verification import no_dead_behavior
from verification.examples import synthetic
from verification.properties import _Liveness
from verification.session import Budget, open_session


def _reference_dead(root: Arbitrator, checked: Domain) -> set[str]:
    session = open_session(root, checked, Budget(60.0))
    search = _Liveness(session)
    with search.staging():
        dead, disagreed = search.fixpoint(session.tick.leaves(), cheap=False)
    assert not disagreed
    return set(dead)


def _agree(root: Arbitrator, checked: Domain) -> None:
    result = no_dead_behavior(root, checked, timeout_s=60.0)
    assert result.status in ("proved", "counterexample"), result.explanation
    assert set(result.details["dead"]) == _reference_dead(root, checked)


@settings(max_examples=40, deadline=None)
@given(graphs())
def test_the_search_and_the_plain_fixpoint_find_the_same_dead_leaves(root: Arbitrator) -> None:
    _agree(root, domain())


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("atoms", [(3, 5), (1, 2)])
def test_the_same_dead_leaves_on_synthetic_graphs(seed: int, atoms: tuple[int, int]) -> None:
    root, checked = synthetic(40, seed=seed, atoms=atoms)
    _agree(root, checked)


def test_a_run_through_a_situation_outside_the_domain_witnesses_nothing() -> None:
    from arbitration import TRUE, Behavior, PriorityArbitrator, real
    from verification import Tick

    x, y = real("x", low=0.0, high=1.0), real("y", low=0.0, high=1.0)
    checked = Domain([x, y], assumptions=[x + y <= 1.0])
    root = PriorityArbitrator("ROOT", domain=checked)
    root.add(Behavior("Both", (x >= 0.9) & (y >= 0.9), command=lambda context: "both"))
    root.add(Behavior("SafeStop", TRUE, command=lambda context: "stop"), fallback=True)
    search = _Liveness(open_session(root, checked, Budget(60.0)))
    with search.staging():
        search.confirm([Tick({"x": 0.95, "y": 0.95}, {}, None)])
        search.confirm([Tick({"x": 0.5, "y": 0.25}, {}, None)])
    assert set(search.alive) == {"SafeStop"}
    assert no_dead_behavior(root, checked).details["dead"] == ["Both"]
