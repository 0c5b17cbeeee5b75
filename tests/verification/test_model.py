"""Failure variables of the robust model: rejected commands, failing commands and NaN costs, replayed."""

from __future__ import annotations

from arbitration import TRUE, Behavior, CostArbitrator, Domain, PriorityArbitrator, real
from verification import no_undefined_state

v = real("ego.velocity", low=0.0, high=10.0)


def _behavior(name: str, invocation: object = TRUE) -> Behavior:
    return Behavior(name, invocation, command=lambda context: name)  # type: ignore[arg-type]


def test_a_fallback_under_a_verifier_is_used_even_when_rejected() -> None:
    root = PriorityArbitrator("ROOT", verifier=lambda command, context: False)
    root.add(_behavior("Cruise"))
    root.add(_behavior("SafeStop"), fallback=True)
    assert no_undefined_state(root, Domain([v]), robust=True).status == "proved"


def test_rejection_without_fallback_is_a_replayed_counterexample() -> None:
    root = PriorityArbitrator("ROOT", verifier=lambda command, context: True)
    root.add(_behavior("Cruise"))
    root.add(_behavior("Crawl", v < 1.0))
    assert no_undefined_state(root, Domain([v])).status == "proved"
    result = no_undefined_state(root, Domain([v]), robust=True)
    assert result.status == "counterexample"
    witness = result.counterexample
    assert witness is not None
    assert witness.reproduced, witness.text()
    tick = witness.ticks[0]
    assert set(tick.rejected) | set(tick.failing) >= {"Cruise"}
    assert "rejects its command" in result.explanation or "its command fails" in result.explanation


def test_nan_costs_of_an_estimator_leave_the_cost_arbitrator_without_command() -> None:
    root = PriorityArbitrator("ROOT")
    urban = CostArbitrator("URBAN_DRIVING", estimator=lambda candidates, context: [1.0] * len(candidates))
    urban.add(_behavior("FollowEgoLane"), fallback=True)
    urban.add(_behavior("ChangeLane"), fallback=True)
    root.add(urban, fallback=True)
    result = no_undefined_state(root, Domain([v]), robust=True)
    assert result.status == "counterexample"
    witness = result.counterexample
    assert witness is not None
    assert witness.reproduced, witness.text()
    assert set(witness.ticks[0].invalid_costs) == {"FollowEgoLane", "ChangeLane"}
    assert "estimated cost is NaN" in result.explanation
