"""The paper's arbitration graphs: structure, proofs with Z3 under the driving domain, point E."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import pytest

from arbitration import Arbitrator, CostArbitrator, iter_options
from arbitration.graph import leaves
from behaviors import parameters as p
from behaviors.costs import CostInputs, ManeuverCost, maneuver_cost
from behaviors.graphs import automated_driving, paper_experiment
from behaviors.situation import COLLISION_IMMINENT, DOMAIN, DOMAIN_VIOLATED
from tests.behaviors.support import situation
from verification import fallback_reachable, invariant, no_dead_behavior, no_undefined_state, selected

PAPER_BEHAVIORS = {
    "FollowEgoLane",
    "ChangeLaneLeft",
    "ChangeLaneRight",
    "CrossIntersection",
    "ApproachGapLeft",
    "IndicateIntentionLeft",
    "MergeIntoGapLeft",
    "ApproachGapRight",
    "IndicateIntentionRight",
    "MergeIntoGapRight",
    "MergeOntoHighway",
    "FollowHighwayLane",
    "ChangeHighwayLaneLeft",
    "ChangeHighwayLaneRight",
    "ExitFromHighway",
    "LeaveGarage",
    "ParkNearGoal",
    "EmergencyStop",
    "EvadeObject",
    "SafeStop",
    "OutOfDomainStop",
}


@pytest.mark.parametrize(
    ("factory", "ranked"),
    [
        (
            automated_driving,
            [
                "OutOfDomainStop",
                "AVOID_COLLISION_IN_LAST_RESORT",
                "PARKING",
                "CrossIntersection",
                "URBAN_DRIVING",
                "HIGHWAY_DRIVING",
                "SafeStop",
            ],
        ),
        (paper_experiment, ["OutOfDomainStop", "ParkNearGoal", "URBAN_DRIVING", "SafeStop"]),
    ],
    ids=["automated_driving (Section III-D)", "paper_experiment (Fig. 5)"],
)
def test_the_roots_options_in_priority_order(factory: Callable[[], Arbitrator], ranked: list[str]) -> None:
    assert [placement.option.name for placement in factory().options] == ranked


def test_automated_driving_composes_section_iii_d() -> None:
    root = automated_driving()
    assert all(placement.interruptable for placement in root.options)  # the emergency branch can take over
    assert root.options[-1].fallback
    kinds = {option.name: option.kind for option in iter_options(root)}
    assert kinds["URBAN_DRIVING"] == kinds["HIGHWAY_DRIVING"] == "cost"
    assert kinds["AVOID_COLLISION_IN_LAST_RESORT"] == "cost"
    assert kinds["PARKING"] == "priority"
    assert kinds["MERGE_INTO_LANE_LEFT"] == kinds["MERGE_INTO_LANE_RIGHT"] == "sequence"
    assert {leaf.name for leaf in leaves(root)} == PAPER_BEHAVIORS


def test_paper_experiment_is_fig_5() -> None:
    urban = paper_experiment().options[2].option
    assert isinstance(urban, CostArbitrator)
    assert [placement.option.name for placement in urban.options] == [
        "FollowEgoLane",
        "ChangeLaneLeft",
        "ChangeLaneRight",
    ]


@pytest.mark.parametrize("make", [automated_driving, paper_experiment])
def test_proved_under_the_driving_domain(make: Any) -> None:
    root = make()
    for result in (
        no_undefined_state(root, DOMAIN, timeout_s=120),
        no_undefined_state(root, DOMAIN, robust=True, timeout_s=120),
        fallback_reachable(root, DOMAIN, timeout_s=120),
        no_dead_behavior(root, DOMAIN, timeout_s=120),
    ):
        assert result.status == "proved", result.explanation


def test_imminent_collision_selects_the_last_resort_branch() -> None:
    """Inside the domain; outside it the out-of-domain reaction decides (test_out_of_domain_stop)."""
    claim = (COLLISION_IMMINENT & ~DOMAIN_VIOLATED).implies(selected("AVOID_COLLISION_IN_LAST_RESORT"))
    result = invariant("collision.imminent selects the last resort", claim).check(
        automated_driving(), DOMAIN, timeout_s=120
    )
    assert result.status == "proved", result.explanation


def test_point_e() -> None:
    """v_hat 25.0 and 33.4 km/h, one and zero lane changes needed: J = -15.0 and -28.4 km/h."""
    kmh = p.KMH
    assert maneuver_cost(25.0 * kmh, 1, False) == pytest.approx(-15.0 * kmh)
    assert maneuver_cost(33.4 * kmh, 0, True) == pytest.approx(-28.4 * kmh)
    at_e = {
        "FollowEgoLane": CostInputs(25.0 * kmh, 1, False),
        "ChangeLaneRight": CostInputs(33.4 * kmh, 0, True),
    }
    root = paper_experiment()
    urban = root.options[2].option
    assert isinstance(urban, CostArbitrator)
    urban.estimator = ManeuverCost(lambda command, world: at_e[command])
    for placement in urban.options:
        placement.option.run_command = lambda context, name=placement.option.name: name  # type: ignore[attr-defined]
    values = situation(
        route__lane_changes_needed=1, right__available=True, right__helps_route=True, ego__velocity=8.0
    )
    decision = root.tick(values)
    assert decision.path == ("AUTOMATED_DRIVING", "URBAN_DRIVING", "ChangeLaneRight")
    assert decision.trace.node("FollowEgoLane").cost == pytest.approx(-15.0 * kmh)
    assert decision.trace.node("ChangeLaneRight").cost == pytest.approx(-28.4 * kmh)


def test_reproducer_six_evasion_is_not_claimed_where_its_command_may_fail() -> None:
    """EvadeObject's commitment admits states outside its precondition, where its command may fail: the
    claim that it keeps control while committed is a counterexample, not a proof (issue reproducer 6)."""
    from behaviors.situation import COLLISION_PREDICTED
    from verification import active, invariant, selected

    claim = (COLLISION_PREDICTED & active("EvadeObject")).implies(selected("EvadeObject"))
    result = invariant("evasion keeps control", claim)(automated_driving())
    assert result.status == "counterexample"
    witness = result.counterexample
    assert witness is not None and witness.reproduced, witness.text() if witness else result
