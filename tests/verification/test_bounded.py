"""Bounded properties: oscillation without hysteresis, k-induction with it, sequences and commitment."""

from __future__ import annotations

import pytest

from arbitration import TRUE, Behavior, Domain, PriorityArbitrator, SequenceArbitrator, real
from verification import BadPropertyError, bounded
from verification.examples import damped_cost, oscillating_cost


def _by_name(results: tuple[object, ...]) -> dict[str, object]:
    return {r.name: r for r in results}  # type: ignore[attr-defined]


def test_oscillation_without_hysteresis_is_replayed_tick_by_tick() -> None:
    example = oscillating_cost()
    (result,) = bounded(example.root, example.domain, 3, steps=example.steps, properties=["no_oscillation"])
    assert result.status == "counterexample"
    witness = result.counterexample
    assert witness is not None
    assert witness.reproduced, witness.text()
    assert len(witness.ticks) == 3
    leaves = [tick.observed[-1] for tick in witness.ticks if tick.observed]
    assert leaves[0] == leaves[2] != leaves[1]
    assert witness.active == {}
    for before, after in zip(witness.ticks, witness.ticks[1:], strict=False):
        for name, step in example.steps.items():
            assert abs(after.situation[name] - before.situation[name]) <= step  # type: ignore[operator]


@pytest.mark.parametrize("k", [3, 5])
def test_hysteresis_prevents_oscillation_for_all_ticks(k: int) -> None:
    example = damped_cost()
    (result,) = bounded(example.root, example.domain, k, steps=example.steps, properties=["no_oscillation"])
    assert result.status == "proved"
    assert result.details["unbounded"] is True
    assert "for all ticks" in result.explanation


def test_without_step_bounds_even_hysteresis_does_not_help() -> None:
    example = damped_cost()
    (result,) = bounded(example.root, example.domain, 3, properties=["no_oscillation"])
    assert result.status == "counterexample"
    assert result.counterexample is not None and result.counterexample.reproduced


def _merge() -> tuple[PriorityArbitrator, Domain]:
    gap = real("gap", low=0.0, high=10.0)
    root = PriorityArbitrator("ROOT")
    merge = SequenceArbitrator("MERGE_INTO_LANE")
    merge.add(Behavior("ApproachGap", gap > 2.0, commitment=gap > 3.0, command=lambda c: "a"))
    merge.add(Behavior("IndicateIntention", gap > 5.0, command=lambda c: "i"))
    merge.add(Behavior("MergeIntoGap", gap > 4.0, command=lambda c: "m"))
    root.add(merge)
    root.add(Behavior("SafeStop", TRUE, command=lambda c: "s"), fallback=True, interruptable=True)
    return root, Domain([gap])


def test_sequence_runs_in_order_for_all_ticks() -> None:
    root, domain = _merge()
    results = _by_name(bounded(root, domain, 3, properties=["sequence_in_order"]))
    result = results["bounded sequence_in_order"]
    assert result.status == "proved" and result.details["unbounded"] is True  # type: ignore[attr-defined]


def test_waiting_sequence_breaks_commitment() -> None:
    root, domain = _merge()
    (result,) = bounded(root, domain, 3, steps={"gap": 1.0}, properties=["commitment_honoured"])
    assert result.status == "counterexample"
    witness = result.counterexample
    assert witness is not None
    assert witness.reproduced, witness.text()
    assert witness.ticks[-1].observed == ("ROOT", "SafeStop")


def test_bad_arguments_are_refused() -> None:
    example = damped_cost()
    with pytest.raises(BadPropertyError):
        bounded(example.root, example.domain, 0)
    with pytest.raises(BadPropertyError):
        bounded(example.root, example.domain, 3, steps={"missing": 1.0})
    with pytest.raises(BadPropertyError):
        bounded(example.root, example.domain, 3, properties=["eventually"])


def test_nothing_to_check_is_vacuous_not_proved() -> None:
    """Reproducer 10: commitment_honoured with no non-interruptable placement has nothing to check."""
    v = real("v", low=0.0, high=10.0)
    root = PriorityArbitrator("ROOT")
    root.add(Behavior("Fast", v > 5.0, command=lambda c: "fast"), interruptable=True)
    root.add(Behavior("SafeStop", TRUE, command=lambda c: "stop"), interruptable=True, fallback=True)
    results = _by_name(bounded(root, Domain([v]), 3))
    for name in ("bounded commitment_honoured", "bounded sequence_in_order", "bounded no_oscillation"):
        assert results[name].status == "vacuous", results[name]  # type: ignore[attr-defined]
        assert "nothing to check" in results[name].explanation  # type: ignore[attr-defined]


def test_a_search_without_induction_is_bounded() -> None:
    example = damped_cost()
    (result,) = bounded(
        example.root, example.domain, 3, steps=example.steps, properties=["no_oscillation"], induction=False
    )
    assert result.status == "bounded"
    assert result.details == {"k": 3, "unbounded": False}
    assert "for the first 3 ticks" in result.explanation


def test_induction_that_does_not_close_leaves_the_result_bounded() -> None:
    """Reproducer 10: a bounded result whose k-induction fails is not a proof."""
    from verification.examples import synthetic

    root, domain = synthetic(12, seed=3, interruptable_top=False)
    steps = {name: 0.5 for name in domain.variables}
    (result,) = bounded(root, domain, 2, steps=steps, properties=["commitment_honoured"])
    assert result.status == "bounded", result.explanation
    assert "k-induction at k = 2 did not close" in result.explanation
    assert result.commands  # it rests on the commands it trusted


def test_an_unsatisfiable_domain_makes_bounded_properties_vacuous() -> None:
    example = damped_cost()
    from verification.examples import lane_cost

    empty = Domain(list(example.domain.variables.values()), assumptions=[lane_cost > 20.0])
    results = bounded(example.root, empty, 3, steps=example.steps)
    assert {r.status for r in results} == {"vacuous"}
