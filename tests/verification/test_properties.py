"""The single-tick properties give honest verdicts: liveness from the initial state, explained proofs, the
command-success assumptions they rest on, and vacuous results under an empty domain."""

from __future__ import annotations

import random
from collections.abc import Sequence
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from arbitration import (
    TRUE,
    Arbitrator,
    Behavior,
    Candidate,
    CostArbitrator,
    Domain,
    PriorityArbitrator,
    SequenceArbitrator,
    Situation,
    UndefinedStateError,
    boolean,
    real,
)
from tests.verification.graphs import domain, graphs, random_situation
from verification import check, fallback_reachable, no_dead_behavior, no_undefined_state

speed = real("v", low=0.0, high=10.0)


def _leaf(name: str, invocation: Any, commitment: Any = None, **options: Any) -> Behavior:
    return Behavior(name, invocation, commitment, command=lambda context: name, **options)


def _stop(**options: Any) -> Behavior:
    return _leaf("SafeStop", TRUE, **options)


def test_a_sequence_whose_first_option_never_runs_is_dead_in_every_option() -> None:
    """Reproducer 9: Z follows Y, Y is never invocable, so neither can ever gain control."""
    root = PriorityArbitrator("ROOT")
    sequence = SequenceArbitrator("SEQ")
    sequence.add(_leaf("Y", speed < 0.0))
    sequence.add(_leaf("Z", speed > 1.0))
    root.add(sequence)
    root.add(_stop(), interruptable=True, fallback=True)
    result = no_dead_behavior(root, Domain([speed]))
    assert result.status == "counterexample"
    assert result.details["dead"] == ["Y", "Z"]
    assert "'Z' never gains control from the initial state: it can only follow 'Y'" in result.explanation


def test_every_option_of_a_live_sequence_is_reached_by_a_run_from_the_initial_state() -> None:
    root = PriorityArbitrator("ROOT")
    sequence = SequenceArbitrator("SEQ")
    for name, low, high in (("First", 0.0, 0.5), ("Second", 1.0, 1.5), ("Third", 2.0, 2.5)):
        sequence.add(_leaf(name, speed > low, speed < high))
    root.add(sequence)
    root.add(_stop(), interruptable=True, fallback=True)
    result = no_dead_behavior(root, Domain([speed]))
    assert result.status == "proved", result.explanation
    assert result.details["runs"]["Third"] == 3  # it can only run on the third tick


def test_a_leaf_only_a_kept_branch_lets_through_is_alive_by_a_longer_run() -> None:
    """L is invocable only where the higher-ranked H is, so from the initial state H always wins; once X
    has made the non-interruptable branch P active and committed, P keeps control and L wins inside it."""
    h, l_, x = boolean("h"), boolean("l"), boolean("x")
    root = PriorityArbitrator("ROOT")
    branch = PriorityArbitrator("P")
    branch.add(_leaf("L", l_))
    branch.add(_leaf("X", x, TRUE), interruptable=True)
    root.add(_leaf("H", h), interruptable=True)
    root.add(branch)
    root.add(_stop(), interruptable=True, fallback=True)
    domain = Domain([h, l_, x], assumptions=[l_.implies(h)])
    result = no_dead_behavior(root, domain)
    assert result.status == "proved", result.explanation
    assert result.details["runs"]["L"] == 2


class _PricesBAboveA:
    """An estimator that always ranks B above A (reproducer 8)."""

    def __call__(self, candidates: Sequence[Candidate], context: Any) -> list[float]:
        return [2.0 if c.option.name == "B" else 1.0 for c in candidates]


def test_an_estimated_cost_makes_reachability_conditional_and_says_so() -> None:
    root = PriorityArbitrator("ROOT")
    lanes = CostArbitrator("LANES", estimator=_PricesBAboveA())
    lanes.add(_leaf("A", speed > 1.0), interruptable=True)
    lanes.add(_leaf("B", speed > 2.0), interruptable=True)
    root.add(lanes)
    root.add(_stop(), interruptable=True, fallback=True)
    result = no_dead_behavior(root, Domain([speed]))
    assert result.details["if_ranked_lowest"] == ["B"]
    assert "B only if its cost estimator ranks it lowest" in result.explanation
    assert "the estimator of 'LANES' ranks 'B' lowest in some situation" in result.assumptions
    # At run time the estimator never lets B win where A competes: the verdict was right to hedge.
    assert root.tick({"v": 5.0}).path == ("ROOT", "LANES", "A")


def test_a_proof_names_the_commands_it_rests_on() -> None:
    """Reproducer 10: the proof reduces to the fallback always applying and its command succeeding."""
    root = PriorityArbitrator("ROOT")
    root.add(_leaf("Fast", speed > 5.0))
    root.add(_stop(), interruptable=True, fallback=True)
    for robust in (False, True):
        result = no_undefined_state(root, Domain([speed]), robust=robust)
        assert result.status == "proved"
        assert result.commands == ("SafeStop",)
        assert "'SafeStop' is always invocable and its command is assumed to succeed" in result.explanation
    assert fallback_reachable(root, Domain([speed])).commands == ("SafeStop",)


def test_a_command_that_returns_none_loses_its_tick_and_the_proof_says_what_it_assumed() -> None:
    """Reproducer 7: a None command is a failure at run time; the proof rests on that command."""
    root = PriorityArbitrator("ROOT")
    root.add(Behavior("SafeStop", TRUE, command=lambda context: None), fallback=True)
    with pytest.raises(UndefinedStateError) as raised:
        root.tick({"v": 1.0})
    assert "returned None" in raised.value.trace.text()
    result = no_undefined_state(root, Domain([speed]), robust=True)
    assert result.status == "proved" and result.commands == ("SafeStop",)


def test_a_precondition_lets_the_command_fail_outside_it() -> None:
    root = PriorityArbitrator("ROOT")
    root.add(_stop(precondition=speed < 8.0), fallback=True)
    result = no_undefined_state(root, Domain([speed]))
    assert result.status == "counterexample"
    witness = result.counterexample
    assert witness is not None
    assert witness.reproduced, witness.text()
    assert witness.situation["v"] >= 8.0  # type: ignore[operator]
    assert witness.ticks[0].failing == ("SafeStop",)


def test_a_precondition_that_always_holds_keeps_the_proof() -> None:
    root = PriorityArbitrator("ROOT")
    root.add(_stop(precondition=speed <= 10.0), fallback=True)
    result = no_undefined_state(root, Domain([speed]))
    assert result.status == "proved"
    assert "wherever its precondition v <= 10.0 holds" in result.explanation


def test_an_unsatisfiable_domain_makes_every_verdict_vacuous() -> None:
    """Item 8: Domain([v], assumptions=[v > 20]) with v in [0, 10] proves nothing."""
    root = PriorityArbitrator("ROOT")
    root.add(_leaf("Fast", speed > 5.0))
    summary = check(root, Domain([speed], assumptions=[speed > 20.0]), k=3)
    assert {r.status for r in summary.results} == {"vacuous"}, summary.table()
    assert summary.status == "vacuous" and summary.exit_code == 5


def test_an_infinite_budget_is_no_limit() -> None:
    root = PriorityArbitrator("ROOT")
    root.add(_stop(), fallback=True)
    assert no_undefined_state(root, Domain([speed]), timeout_s=float("inf")).status == "proved"


@pytest.mark.parametrize("timeout", [0.0, -1.0, float("nan")])
def test_a_budget_must_be_a_positive_number(timeout: float) -> None:
    from verification import BadPropertyError

    root = PriorityArbitrator("ROOT")
    root.add(_stop(), fallback=True)
    with pytest.raises(BadPropertyError, match="timeout_s"):
        no_dead_behavior(root, Domain([speed]), timeout_s=timeout)


def test_a_spent_budget_leaves_liveness_unknown() -> None:
    from verification.examples import synthetic

    root, domain = synthetic(300, seed=0, atoms=(1, 2))
    result = no_dead_behavior(root, domain, timeout_s=0.05)
    assert result.status == "unknown"
    assert "timeout after 0.05 s" in result.explanation


@settings(max_examples=40, deadline=None)
@given(graphs(), st.integers(0, 2**32 - 1))
def test_no_run_from_the_initial_state_ever_selects_a_dead_leaf(root: Arbitrator, seed: int) -> None:
    """Deadness is a claim about every run from the initial state; random runs of the real tick must
    never select a leaf reported dead, and every leaf a run selects was reported alive."""
    result = no_dead_behavior(root, domain(), timeout_s=30)
    assert result.status in ("proved", "counterexample"), result.explanation
    dead = set(result.details["dead"])
    rng = random.Random(seed)
    root.reset()
    for _ in range(30):
        try:
            path = root.tick(Situation(random_situation(rng))).path
        except UndefinedStateError:
            continue
        assert path[-1] not in dead, (path, result.explanation)
