"""ChangeLane: the paper's gap conditions, and a machine-checked lemma that they imply RSS safe distances."""

from __future__ import annotations

import numpy as np
import pytest

import tests.worlds as tw
from arbitration import Condition, CostArbitrator, Placement, PriorityArbitrator, Term
from arbitration.conditions import evaluate_term
from behaviors import change_lane
from behaviors import parameters as p
from behaviors.change_lane import ChangeLane, clears_lead, room_to_pull_out, safe_gap
from behaviors.costs import urban_cost
from behaviors.follow_ego_lane import FollowEgoLane
from behaviors.graphs import automated_driving_options, compose, paper_experiment
from behaviors.graphs import situation as graph_situation
from behaviors.situation import DOMAIN, EGO_VELOCITY, LANES, LEFT, ON_HIGHWAY, ON_ROUTE, RIGHT, SideLane
from property_tests.corpus import CORPUS_DIR, read_entry
from property_tests.properties import check_all, collision_at_fault
from scenario_library.world import World
from simulation import RunResult, simulate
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


@pytest.mark.parametrize(
    ("lead", "invocable", "why"),
    [
        ({}, True, "no car ahead"),
        ({"lead__distance": 4.5, "lead__velocity": 4.2}, False, "4.5 m behind a slow car (the regression)"),
        ({"lead__distance": 30.0, "lead__velocity": 0.0}, True, "a standing car far enough ahead"),
        ({"lead__distance": 12.0, "lead__velocity": 0.0}, False, "a standing car 12 m ahead"),
        ({"lead__distance": 12.0, "lead__velocity": 13.0}, True, "a car ahead at the ego's speed"),
    ],
)
def test_not_invocable_without_room_to_pull_out_past_the_car_ahead(
    lead: dict[str, object], invocable: bool, why: str
) -> None:
    values = ready("left", **lead) | {"ego__velocity": 4.2}
    assert ChangeLane("left").invocation.evaluate(situation(**values)) == invocable, why
    assert room_to_pull_out().evaluate(situation(**values)) == invocable, why


def test_room_to_pull_out_grows_with_the_ego_speed() -> None:
    slow = situation(ego__velocity=5.0, lead__distance=20.0, lead__velocity=5.0)
    fast = situation(ego__velocity=20.0, lead__distance=20.0, lead__velocity=5.0)
    assert room_to_pull_out().evaluate(slow)
    assert not room_to_pull_out().evaluate(fast)  # the change is longer: 60 % of 3 s at 20 m/s


def _behind(gap: float, velocity: float, ego_y: float = 1.75) -> tuple[World, np.ndarray]:
    """The ego at 5 m/s in lane 1 of a two-lane road, a car ``gap`` m ahead in that lane, and the
    reference line of a change to the left laid from a lane-centred start."""
    sc = tw.scenario(
        tw.road(2), [(7, "dynamic", "car", 30.0 + 4.5 + gap, 1.75, 0.0, velocity)], ego=(30.0, 1.75, 5.0)
    )
    reference = ChangeLane("left").corridor(tw.world(sc)).reference
    return tw.world(sc, (30.0, ego_y, 0.0, 5.0)), reference


def test_a_change_clears_a_car_that_leaves_it_room() -> None:
    assert clears_lead(*_behind(30.0, 0.0))
    assert clears_lead(*_behind(10.0, 10.0))  # it would stop 6 m further on, braking hard


def test_a_change_cannot_clear_a_car_it_must_stop_behind() -> None:
    assert not clears_lead(*_behind(4.5, 0.0))
    assert not clears_lead(*_behind(10.0, 0.0))


def test_a_change_already_clear_of_the_car_is_not_blocked() -> None:
    world, reference = _behind(4.5, 0.0, ego_y=4.0)
    assert clears_lead(world, reference)


def _stuck_graph() -> PriorityArbitrator:
    """automated_driving with a ChangeLaneLeft invocable on safe gaps alone: it starts the change
    behind the slow car of the ``lane_change_stuck`` regression, so only the abort can save it."""
    urban = CostArbitrator("URBAN_DRIVING", urban_cost, hysteresis=p.URBAN_HYSTERESIS)
    urban.add(FollowEgoLane(), interruptable=True)
    urban.add(ChangeLane("left", invocation=ON_ROUTE & ~ON_HIGHWAY & safe_gap(LEFT)))
    options = [
        Placement(urban, interruptable=True) if placement.option.name == "URBAN_DRIVING" else placement
        for placement in automated_driving_options()
    ]
    return compose("AUTOMATED_DRIVING", options)


def _stuck_run() -> RunResult:
    entry = read_entry(CORPUS_DIR / "lane_change_stuck.json")
    return simulate(entry.scenario(), _stuck_graph(), graph_situation, duration=entry.duration)


def _completes(run: RunResult) -> bool:
    return next(v for v in check_all(run) if v.property == "lane_change_completes").holds


def test_a_change_that_cannot_clear_the_car_ahead_aborts_back_into_its_lane() -> None:
    run = _stuck_run()
    assert run.ticks[0].behavior == "ChangeLaneLeft"
    assert _completes(run)
    assert collision_at_fault(run) is None
    assert run.ticks[-1].metrics.within_lanelet == 101  # back in its own lane, behind the car


def test_without_the_abort_the_change_straddles_the_lanes(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(change_lane, "clears_lead", lambda world, reference: True)
    assert not _completes(_stuck_run())
