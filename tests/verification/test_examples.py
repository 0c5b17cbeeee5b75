"""Each example graph: the properties hold or fail exactly as designed, with replayed counterexamples."""

from __future__ import annotations

import pytest

from verification import check, fallback_reachable, no_dead_behavior, no_undefined_state
from verification.examples import (
    EXAMPLES,
    Example,
    blocking_parking,
    missing_fallback,
    partial_fallback,
    safe_driving,
    shadowed_behavior,
)


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_expected_statuses_and_reproduced_counterexamples(name: str) -> None:
    example: Example = EXAMPLES[name]()
    report = check(example.root, example.domain, invariants=example.invariants, steps=example.steps)
    for prop, status in example.expect.items():
        assert report.result(prop).status == status, report.table()
    for witness in report.counterexamples():
        assert witness.reproduced, witness.text()


def test_safe_graph_proves_everything() -> None:
    example = safe_driving()
    report = check(example.root, example.domain, invariants=example.invariants, steps=example.steps)
    assert report.status == "proved", report.table()
    assert report.exit_code == 0


def test_missing_fallback_gives_the_speed_gap() -> None:
    example = missing_fallback()
    result = no_undefined_state(example.root, example.domain)
    assert result.status == "counterexample"
    witness = result.counterexample
    assert witness is not None and witness.reproduced
    speed = witness.situation["ego.velocity"]
    assert 1.0 <= speed <= 2.0  # type: ignore[operator]
    assert witness.ticks[0].expected is None and witness.ticks[0].observed is None
    assert "FollowEgoLane: not applicable" in result.explanation
    fallback = fallback_reachable(example.root, example.domain)
    assert fallback.status == "counterexample"
    assert "has no option placed as fallback" in fallback.explanation


def test_fallback_with_partial_invocation() -> None:
    example = partial_fallback()
    result = fallback_reachable(example.root, example.domain)
    assert result.status == "counterexample"
    assert "ego.velocity <= 50.0 is not valid" in result.explanation
    witness = result.counterexample
    assert witness is not None and witness.reproduced
    assert witness.situation["ego.velocity"] > 50.0  # type: ignore[operator]


def test_shadowed_behavior_is_named_with_its_shadow() -> None:
    example = shadowed_behavior()
    result = no_dead_behavior(example.root, example.domain)
    assert result.status == "counterexample"
    assert result.details["dead"] == ["ChangeLane"]
    assert result.details["cores"]["ChangeLane"] == ["FollowEgoLane"]
    assert (
        "whenever it is invocable, 'FollowEgoLane' (invocation ego.velocity > 1.0) is invocable"
        in result.explanation
    )
    witness = result.counterexample
    assert witness is not None and witness.reproduced
    assert witness.ticks[0].observed == ("AUTOMATED_DRIVING", "FollowEgoLane")


def test_contradictory_invocation_is_explained_by_the_domain() -> None:
    from arbitration import TRUE, Behavior, Domain, PriorityArbitrator, real

    v = real("ego.velocity", low=0.0, high=60.0)
    root = PriorityArbitrator("ROOT")
    root.add(Behavior("Reverse", v < 0.0, command=lambda c: "r"))
    root.add(Behavior("SafeStop", TRUE, command=lambda c: "s"), fallback=True)
    result = no_dead_behavior(root, Domain([v]))
    assert result.status == "counterexample"
    assert result.details["cores"]["Reverse"] == [
        "ego.velocity >= 0.0",
        "invocation of Reverse: ego.velocity < 0.0",
    ]
    assert "'Reverse' can never be invoked" in result.explanation


def test_blocking_parking_counterexample_has_parking_active() -> None:
    example = blocking_parking()
    (claim,) = example.invariants
    result = claim.check(example.root, example.domain)
    assert result.status == "counterexample"
    witness = result.counterexample
    assert witness is not None and witness.reproduced
    assert witness.situation["collision.imminent"] is True
    assert witness.active == {"AUTOMATED_DRIVING": "PARKING", "PARKING": "ParkNearGoal"}
    assert witness.ticks[0].observed == ("AUTOMATED_DRIVING", "PARKING", "ParkNearGoal")


def test_replay_leaves_the_graph_as_it_was() -> None:
    from arbitration import iter_options

    example = blocking_parking()
    example.root.tick(
        {
            "ego.velocity": 10.0,
            "collision.imminent": False,
            "collision.evadable": False,
            "parking.distance": 100.0,
            "left.gap": 0.0,
        }
    )
    nodes = list(iter_options(example.root))
    before = [_own(node) for node in nodes]
    (claim,) = example.invariants
    assert claim.check(example.root, example.domain).status == "counterexample"
    assert [_own(node) for node in nodes] == before


def _own(node: object) -> dict[str, object]:
    """The node's attributes except the runtime's lazily filled caches."""
    return {key: value for key, value in vars(node).items() if not key.endswith("_cache")}
