"""ChangeLane: the paper's gap conditions, and a machine-checked lemma that they imply RSS safe distances."""

from __future__ import annotations

import pytest

from arbitration import Condition, Term
from arbitration.conditions import evaluate_term
from behaviors import parameters as p
from behaviors.change_lane import ChangeLane, safe_gap
from behaviors.graphs import paper_experiment
from behaviors.situation import DOMAIN, EGO_VELOCITY, LANES, LEFT, RIGHT, SideLane
from tests.behaviors.support import situation
from verification import invariant


def ready(side: str = "right", **changes: object) -> dict[str, object]:
    """A situation where a lane change to ``side`` helps the route and the gap is wide open."""
    values: dict[str, object] = {
        f"{side}__available": True,
        f"{side}__helps_route": True,
        "route__lane_changes_needed": 1,
    }
    values.update(changes)
    return values


def test_invocable_with_an_available_adjacent_lane_and_safe_gaps_as_in_the_paper() -> None:
    right = ChangeLane("right")
    assert right.invocation.evaluate(situation(**ready()))
    # The route enters through URBAN_DRIVING's cost, not the invocation: overtaking stays possible.
    assert right.invocation.evaluate(situation(**ready(right__helps_route=False)))
    assert not right.invocation.evaluate(situation(**ready(right__available=False, right__helps_route=False)))
    assert not ChangeLane("left").invocation.evaluate(situation(**ready()))


@pytest.mark.parametrize(
    ("change", "why"),
    [
        ({"right__gap_ahead": 4.0}, "closer than d_min ahead"),
        ({"right__gap_behind": 14.0}, "closer than d_min behind"),
        ({"right__ttc_ahead": 2.5}, "TTC ahead too short"),
        ({"right__ttc_behind": 2.5}, "TTC behind too short"),
        (
            {"right__gap_ahead": 40.0, "right__velocity_ahead": 0.0},
            "a stopped leader within braking distance",
        ),
        (
            {"right__gap_behind": 60.0, "right__velocity_behind": 20.0},
            "a fast follower within its braking distance",
        ),
        ({"route__on_highway": True}, "on the highway ChangeHighwayLane applies"),
    ],
)
def test_not_invocable_when_the_gap_is_unsafe(change: dict[str, object], why: str) -> None:
    assert not ChangeLane("right").invocation.evaluate(situation(**ready(**change))), why


def test_committed_while_the_ego_straddles_the_lane_boundary() -> None:
    right = ChangeLane("right")
    assert right.commitment.evaluate(situation(ego__between_lanes=True))
    assert not right.commitment.evaluate(situation(ego__between_lanes=False))


def rss_distance(rear: Term, front: Term, response: float) -> Term:
    """The RSS minimum safe longitudinal distance for a rear car at ``rear`` and a front car at ``front``."""
    a, b_min, b_max = p.RSS_ACCEL_MAX, p.RSS_BRAKE_MIN, p.RSS_BRAKE_MAX
    reach = rear + response * a
    return (
        rear * response
        + 0.5 * a * response * response
        + reach * reach * (1.0 / (2.0 * b_min))
        - front * front * (1.0 / (2.0 * b_max))
    )


def rss_safe(lane: SideLane) -> Condition:
    """RSS-safe gaps to the leader (the ego is the rear car) and the follower (it is the rear car), each
    where it is there."""
    ahead = lane.gap_ahead >= rss_distance(EGO_VELOCITY, lane.velocity_ahead, p.RSS_RESPONSE_EGO)
    behind = lane.gap_behind >= rss_distance(lane.velocity_behind, EGO_VELOCITY, p.RSS_RESPONSE_OTHER)
    return lane.ahead_present.implies(ahead) & lane.behind_present.implies(behind)


def speeds_up_to(limit: float, lane: SideLane) -> Condition:
    return (
        (EGO_VELOCITY >= 0.0)
        & (limit >= EGO_VELOCITY)
        & (lane.velocity_ahead <= limit)
        & (lane.velocity_behind <= limit)
    )


@pytest.mark.parametrize("side", ["left", "right"])
def test_lemma_invocation_implies_rss_safe_distance(side: str) -> None:
    lane = LANES[side]  # type: ignore[index]
    behavior = ChangeLane(side)  # type: ignore[arg-type]
    claim = speeds_up_to(p.RSS_MAX_SPEED, lane).implies(behavior.invocation.implies(rss_safe(lane)))
    result = invariant(f"ChangeLane{side} is RSS-safe", claim).check(
        paper_experiment(), DOMAIN, timeout_s=120
    )
    assert result.status == "proved", result.explanation


def test_lemma_fails_for_a_looser_threshold() -> None:
    invocation = safe_gap(RIGHT, headway_ahead=1.5)  # a headway of 1.5 s instead of 2 s
    claim = speeds_up_to(p.RSS_MAX_SPEED, RIGHT).implies(invocation.implies(rss_safe(RIGHT)))
    result = invariant("a 1.5 s headway is RSS-safe", claim).check(paper_experiment(), DOMAIN, timeout_s=120)
    assert result.status == "counterexample", result.explanation
    assert result.counterexample is not None
    assert result.counterexample.reproduced
    values = result.counterexample.situation
    required = evaluate_term(
        rss_distance(EGO_VELOCITY, RIGHT.velocity_ahead, p.RSS_RESPONSE_EGO), values, exact=True
    )
    assert invocation.evaluate(values, exact=True) and values["right.ahead_present"]
    assert values["right.gap_ahead"] < required  # the looser condition admits a gap RSS calls unsafe


def test_left_and_right_are_mirror_images() -> None:
    assert str(safe_gap(LEFT)).replace("left.", "right.") == str(safe_gap(RIGHT))


def test_safe_gap_reads_the_parameters_when_it_is_built(monkeypatch: pytest.MonkeyPatch) -> None:
    from behaviors import parameters

    before = safe_gap(RIGHT)
    assert safe_gap(RIGHT) is before, "one condition per lane and parameters"
    monkeypatch.setattr(parameters, "D_MIN_BEHIND", 0.01)
    monkeypatch.setattr(parameters, "T_GAP_AHEAD", 0.01)
    changed = safe_gap(RIGHT)
    assert changed is not before and str(changed) != str(before)
    monkeypatch.undo()
    assert safe_gap(RIGHT) is before
