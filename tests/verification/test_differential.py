"""The verifier against the runtime on random graphs: a proof is never contradicted by a sampled tick,
and every counterexample is reproduced."""

from __future__ import annotations

import random

import z3
from hypothesis import given
from hypothesis import strategies as st

from arbitration import Arbitrator, Situation, UndefinedStateError
from arbitration.graph import leaves
from tests.verification.graphs import atoms, domain, graphs, random_situation, random_state
from verification import bounded, invariant, no_dead_behavior, no_undefined_state, selected
from verification.invariants import claim_holds
from verification.replay import runtime_values, set_active
from verification.session import Budget, open_session

SAMPLES = 40


def _runtime_path(
    root: Arbitrator, situation: dict[str, object], state: dict[str, str]
) -> tuple[str, ...] | None:
    root.reset()
    set_active(root, state)
    try:
        return root.tick(Situation(runtime_values(situation))).path
    except UndefinedStateError:
        return None


@given(graphs(), st.integers(0, 2**32 - 1))
def test_no_undefined_state_agrees_with_runtime(root: Arbitrator, seed: int) -> None:
    result = no_undefined_state(root, domain(), timeout_s=30)
    assert result.status in ("proved", "counterexample")
    if result.status == "proved":
        rng = random.Random(seed)
        for _ in range(SAMPLES):
            situation, state = random_situation(rng), random_state(root, rng)
            assert _runtime_path(root, situation, state) is not None, (situation, state)
    else:
        witness = result.counterexample
        assert witness is not None and witness.reproduced, witness.text() if witness else result
        assert _runtime_path(root, witness.situation, witness.active) is None


@given(graphs(), atoms(), st.data(), st.integers(0, 2**32 - 1))
def test_selection_invariant_agrees_with_runtime(
    root: Arbitrator, atom: object, data: st.DataObject, seed: int
) -> None:
    names = [leaf.name for leaf in leaves(root)]
    target = data.draw(st.sampled_from(names))
    claim = atom.implies(selected(target))  # type: ignore[attr-defined]
    result = invariant("random", claim).check(root, domain(), timeout_s=30)
    assert result.status in ("proved", "counterexample")
    if result.status == "proved":
        rng = random.Random(seed)
        for _ in range(SAMPLES):
            situation, state = random_situation(rng), random_state(root, rng)
            path = _runtime_path(root, situation, state)
            assert claim_holds(root, claim, situation, state, path), (situation, state, path)
    else:
        witness = result.counterexample
        assert witness is not None and witness.reproduced, witness.text() if witness else result


@given(graphs(), st.integers(0, 2**32 - 1))
def test_dead_behaviors_are_exactly_those_the_model_cannot_select(root: Arbitrator, seed: int) -> None:
    result = no_dead_behavior(root, domain(), timeout_s=30)
    assert result.status in ("proved", "counterexample")
    session = open_session(root, domain(), Budget(30))
    tick = session.tick
    exact = [
        leaf.name
        for leaf in leaves(root)
        if session.ask(z3.And(tick.selected[leaf.name], z3.Not(tick.active[leaf.name]))) == "unsat"
    ]
    assert result.details.get("dead", []) == exact
    for witness in result.counterexamples:
        assert witness.reproduced, witness.text()
    rng = random.Random(seed)
    dead = set(exact)
    for _ in range(SAMPLES):
        situation, state = random_situation(rng), random_state(root, rng)
        path = _runtime_path(root, situation, state)
        if path is not None and path[-1] not in state.values():
            assert path[-1] not in dead, (situation, state, path)


@given(graphs(max_depth=2))
def test_robust_counterexamples_are_reproduced(root: Arbitrator) -> None:
    result = no_undefined_state(root, domain(), robust=True, timeout_s=30)
    assert result.status in ("proved", "counterexample")
    if result.status == "counterexample":
        witness = result.counterexample
        assert witness is not None and witness.reproduced, witness.text()


@given(graphs(max_depth=2))
def test_bounded_counterexamples_are_replayed_tick_by_tick(root: Arbitrator) -> None:
    steps = {"x0": 0.5, "x1": 1.0}
    for result in bounded(root, domain(), 3, steps=steps, timeout_s=30):
        assert result.status in ("proved", "counterexample")
        for witness in result.counterexamples:
            assert witness.reproduced, witness.text()
            assert witness.active == {}
