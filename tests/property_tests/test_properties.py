"""Every property holds on a run that keeps it and fails, at the right tick, on one that breaks it."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from arbitration import real
from property_tests import properties as p
from property_tests.properties import PROPERTIES, check_all, rss_safe_distance
from scenario_library.world import Objects

from .runs import Row, run_of


def objects_at(
    x: float,
    obstacle_type: str = "car",
    object_id: int = 7,
    *,
    y: float = 0.0,
    heading: float = 0.0,
    speed: float = 0.0,
) -> Objects:
    """One 4.5 m x 1.8 m road user with its centre at ``(x, y)``."""
    return Objects(
        np.array([object_id]),
        ("agent",),
        (obstacle_type,),
        np.array([x]),
        np.array([y]),
        np.array([heading]),
        np.array([speed]),
        np.full(1, 4.5),
        np.full(1, 1.8),
    )


def test_a_quiet_run_keeps_every_property() -> None:
    run = run_of([Row(x=float(k)) for k in range(100)])
    verdicts = check_all(run)
    assert [v.property for v in verdicts] == [prop.name for prop in PROPERTIES]
    assert all(v.holds for v in verdicts), [v for v in verdicts if not v.holds]


def test_every_property_is_documented() -> None:
    assert len({prop.name for prop in PROPERTIES}) == len(PROPERTIES) == 11
    assert all(prop.description for prop in PROPERTIES)


@pytest.mark.parametrize("outcome", ["undefined_state", "error"])
def test_command_every_tick_fails_on_an_undefined_state_or_error(outcome: str) -> None:
    verdict = p.command_every_tick(run_of([Row()] * 3, outcome=outcome))  # type: ignore[arg-type]
    assert not verdict.holds and verdict.actual == outcome and verdict.tick == 2


def test_command_every_tick_fails_on_a_tick_without_a_command() -> None:
    verdict = p.command_every_tick(run_of([Row(), Row(behavior=""), Row()]))
    assert not verdict.holds and verdict.tick == 1


def test_a_domain_violation_is_reported_with_its_assumption() -> None:
    verdict = p.no_domain_violation(run_of([Row(), Row(violations=("ego.velocity <= 60",)), Row()]))
    assert not verdict.holds and verdict.actual == 1.0 and verdict.tick == 1
    assert "ego.velocity <= 60" in verdict.message


def test_rear_ending_is_the_egos_fault_being_rear_ended_is_not() -> None:
    ahead = run_of([Row(), Row(collision=(7,))], objects=[objects_at(5.0), objects_at(4.0)])
    behind = run_of([Row(), Row(collision=(7,))], objects=[objects_at(-5.0), objects_at(-4.0)])
    assert not p.no_collision_at_fault(ahead).holds
    assert p.no_collision_at_fault(ahead).tick == 1
    assert p.no_collision_at_fault(behind).holds


def test_a_car_that_cuts_in_and_is_hit_within_the_response_time_is_not_the_egos_fault() -> None:
    rows = [Row(lead_id=3), Row(lead_id=7), Row(lead_id=7, collision=(7,))]  # 7 cut in 0.1 s before
    cut_in = run_of(rows, objects=[objects_at(5.0)] * 3)
    assert p.no_collision_at_fault(cut_in).holds
    followed = [Row(lead_id=7) for _ in range(6)] + [Row(lead_id=7, collision=(7,))]  # 0.6 s as lead
    assert not p.no_collision_at_fault(run_of(followed, objects=[objects_at(5.0)] * 7)).holds


def test_hitting_a_pedestrian_is_always_the_egos_fault() -> None:
    walker = run_of([Row(collision=(7,))], objects=[objects_at(-1.0, "pedestrian")])
    assert not p.no_collision_at_fault(walker).holds
    crawling = run_of([Row(velocity=p.STANDSTILL, collision=(7,))], objects=[objects_at(-1.0, "pedestrian")])
    assert not p.no_collision_at_fault(crawling).holds


@pytest.mark.parametrize("obstacle_type", ["pedestrian", "car"])
@pytest.mark.parametrize("velocity", [0.0, 0.05, -0.05])
def test_a_standing_ego_that_is_walked_or_driven_into_is_not_at_fault(
    obstacle_type: str, velocity: float
) -> None:
    """Found by garage starts: a walker crossing a lot's aisle on its recorded path walked into the
    nose of an ego that had stopped for it."""
    hit = run_of(
        [Row(velocity=velocity), Row(velocity=velocity, collision=(7,))],
        objects=[objects_at(3.0, obstacle_type)] * 2,
    )
    assert p.no_collision_at_fault(hit).holds


def test_changing_into_occupied_space_is_the_egos_fault() -> None:
    beside = run_of([Row(within_lanelet=None, collision=(7,))], objects=[objects_at(0.5)])
    assert not p.no_collision_at_fault(beside).holds


def _follower(gap: float, speed: float, lateral: float = 0.0, heading: float = 0.0) -> Objects:
    """A car behind the ego (at x = 0, 4.5 m long) with ``gap`` metres between the bumpers."""
    return objects_at(-(gap + 4.5), object_id=9, y=lateral, heading=heading, speed=speed)


def _lane_change_onto(follower: Objects, beside: float = 3.0) -> tuple[list[Row], list[Objects]]:
    """A lane change of the ego ending in ``follower``'s lane: while it begins the follower is
    ``beside`` metres to its side (in the target lane), when it ends as ``follower`` says."""
    rows = [Row(velocity=20.0), Row(velocity=20.0, within_lanelet=None), Row(velocity=20.0, within_lanelet=2)]
    before = replace(follower, y=follower.y + beside)
    return rows, [before, before, follower]


def test_rss_gap_to_follower_holds_with_room_and_fails_when_cutting_in_close() -> None:
    safe = rss_safe_distance(25.0, 20.0, p.RSS_FOLLOWER)
    rows, objects = _lane_change_onto(_follower(safe + 0.5, 25.0))
    kept = p.rss_gap_to_follower(run_of(rows, objects=objects))
    assert kept.holds and kept.actual == pytest.approx(0.5, abs=0.01)
    rows, objects = _lane_change_onto(_follower(safe - 0.5, 25.0))
    broken = p.rss_gap_to_follower(run_of(rows, objects=objects))
    assert not broken.holds and broken.tick == 2 and broken.actual == pytest.approx(-0.5, abs=0.01)


def test_the_old_follower_that_changes_lanes_behind_the_ego_is_no_new_follower() -> None:
    """Found on the exit slice: a car that followed the ego in its lane changed into the exit lane
    after it, 45 m behind; that gap was its own choice, not one the ego cut into."""
    close = rss_safe_distance(25.0, 20.0, p.RSS_FOLLOWER) - 5.0
    rows, objects = _lane_change_onto(_follower(close, 25.0), beside=0.0)
    assert p.rss_gap_to_follower(run_of(rows, objects=objects)).holds


def test_rss_gap_to_follower_ignores_other_lanes_oncoming_traffic_and_runs_without_a_change() -> None:
    close = rss_safe_distance(25.0, 20.0, p.RSS_FOLLOWER) - 5.0
    for follower in (_follower(close, 25.0, lateral=3.5), _follower(close, 25.0, heading=np.pi)):
        rows, objects = _lane_change_onto(follower)
        assert p.rss_gap_to_follower(run_of(rows, objects=objects)).holds
    no_change = run_of([Row(velocity=20.0)] * 3, objects=[_follower(close, 25.0)] * 3)
    verdict = p.rss_gap_to_follower(no_change)
    assert verdict.holds and verdict.actual == "no lane change with a new follower"


def test_rss_distance_kept_while_following_and_broken_when_closing_in() -> None:
    safe = rss_safe_distance(20.0, 20.0)
    following = [Row(velocity=20.0, lead_id=3, lead_distance=safe + 1.0) for _ in range(30)]
    assert p.rss_distance_kept(run_of(following)).holds
    closing = following[:10] + [Row(velocity=20.0, lead_id=3, lead_distance=safe - 2.0) for _ in range(10)]
    verdict = p.rss_distance_kept(run_of(closing))
    assert not verdict.holds and verdict.tick == 10
    assert verdict.actual == pytest.approx(-2.0)


def test_after_a_cut_in_the_ego_has_its_response_time_and_then_must_brake() -> None:
    safe = rss_safe_distance(20.0, 20.0)
    cut = [Row(velocity=20.0)] * 5 + [Row(velocity=20.0, lead_id=9, lead_distance=safe - 5.0)] * 5
    assert p.rss_distance_kept(run_of(cut)).holds, "inside the response time"
    late = cut + [Row(velocity=20.0, lead_id=9, lead_distance=safe - 5.0)] * 3
    assert not p.rss_distance_kept(run_of(late)).holds
    braking = cut + [Row(velocity=20.0, acceleration=-6.0, lead_id=9, lead_distance=safe - 5.0)] * 3
    assert p.rss_distance_kept(run_of(braking)).holds, "the proper response: braking at brake_min"


def _lead(speed: float, distance: float, heading: float = 0.0) -> Objects:
    """Lead 9 ``distance`` metres ahead (bumper to bumper, a 4.5 m ego at x = 0) at ``speed``."""
    return objects_at(distance + 4.5, object_id=9, heading=heading, speed=speed)


def test_a_lead_pulling_away_is_judged_at_its_recorded_speed() -> None:
    """Without objects a gap that opens counts as one kept at the ego's speed; with them, a lead
    at 28 m/s needs less room before an ego at 20 m/s (and a slower one more)."""
    same, faster = rss_safe_distance(20.0, 20.0), rss_safe_distance(20.0, 28.0)
    gap = 0.5 * (same + faster)
    rows = [Row(velocity=20.0, lead_id=9, lead_distance=gap) for _ in range(10)]
    assert not p.rss_distance_kept(run_of(rows)).holds
    assert p.rss_distance_kept(run_of(rows, objects=[_lead(28.0, gap)] * 10)).holds
    slower = run_of(rows, objects=[_lead(12.0, gap)] * 10)
    assert p.rss_distance_kept(slower).actual == pytest.approx(gap - rss_safe_distance(20.0, 12.0))
    across = run_of(rows, objects=[_lead(28.0, gap, heading=np.pi / 2)] * 10)  # crossing: no speed along
    assert p.rss_distance_kept(across).actual == pytest.approx(gap - rss_safe_distance(20.0, 0.0), abs=1e-6)


def test_rss_safe_distance_matches_the_formula() -> None:
    rho, a, b_min, b_max = 0.5, 2.0, 6.0, 8.0
    v_r, v_f = 25.0, 15.0
    expected = v_r * rho + a * rho**2 / 2 + (v_r + rho * a) ** 2 / (2 * b_min) - v_f**2 / (2 * b_max)
    assert rss_safe_distance(v_r, v_f) == pytest.approx(expected)
    assert rss_safe_distance(0.0, 30.0) == 0.0


def test_a_lane_change_must_end_in_a_lane() -> None:
    short = [Row()] + [Row(within_lanelet=None)] * 40 + [Row()]
    assert p.lane_change_completes(run_of(short)).holds
    stuck = [Row()] + [Row(within_lanelet=None)] * 120
    verdict = p.lane_change_completes(run_of(stuck))
    assert not verdict.holds and verdict.actual == pytest.approx(12.0)


def test_oscillation_between_two_behaviors_is_found() -> None:
    calm = [Row(behavior="A")] * 30 + [Row(behavior="B")] * 30
    assert p.no_oscillation(run_of(calm)).holds
    flapping = [Row(behavior="A" if k % 4 < 2 else "B") for k in range(40)]
    verdict = p.no_oscillation(run_of(flapping))
    assert not verdict.holds and verdict.actual > p.MAX_SWITCHES
    assert verdict.tick == 10  # the fifth switch between A and B


def test_a_chain_of_reactions_is_no_oscillation_but_a_pair_flapping_inside_it_is() -> None:
    """Six switches in 1.8 s through five behaviors (a found run: a lane change started, aborted for
    a car alongside, started again, an emergency stop, the change again) hold; the same switches
    between two behaviors fail."""
    chain = "A" * 3 + "B" * 3 + "A" * 3 + "B" * 3 + "C" * 3 + "D" * 3 + "E" * 3
    assert p.no_oscillation(run_of([Row(behavior=b) for b in chain])).holds
    pair = "A" * 3 + "B" * 3 + "A" * 3 + "B" * 3 + "A" * 3 + "B" * 3
    verdict = p.no_oscillation(run_of([Row(behavior=b) for b in pair]))
    assert not verdict.holds and verdict.actual == 5.0 and verdict.tick == 15


def test_speeding_beyond_the_tolerance_fails() -> None:
    assert p.speed_limit_kept(run_of([Row(over_limit=0.5)] * 10)).holds
    verdict = p.speed_limit_kept(run_of([Row()] * 3 + [Row(over_limit=2.5)]))
    assert not verdict.holds and verdict.actual == 2.5 and verdict.tick == 3


def test_standing_in_a_live_lane_is_a_deadlock_a_queue_is_not() -> None:
    standing = [Row(velocity=0.0)] * 150
    verdict = p.no_deadlock(run_of(standing))
    assert not verdict.holds and verdict.actual == pytest.approx(15.0)
    queued = [Row(velocity=0.0, lead_id=2, lead_distance=3.0)] * 150
    assert p.no_deadlock(run_of(queued)).holds


def test_a_stop_off_the_route_is_no_deadlock_on_the_route_it_is() -> None:
    lost = [Row(velocity=0.0, situation={"route.on_route": False})] * 150
    assert p.no_deadlock(run_of(lost)).holds
    on_route = [Row(velocity=0.0, situation={"route.on_route": True, "route.distance_to_end": 300.0})] * 150
    verdict = p.no_deadlock(run_of(on_route))
    assert not verdict.holds and verdict.actual == pytest.approx(15.0)


@pytest.mark.parametrize(("outcome", "holds"), [("goal", True), ("standstill", True), ("collision", False)])
def test_goal_or_safe_stop(outcome: str, holds: bool) -> None:
    assert p.goal_or_safe_stop(run_of([Row()], outcome=outcome)).holds is holds  # type: ignore[arg-type]


def test_a_command_failure_counts_unless_outside_its_stated_precondition() -> None:
    from arbitration import Behavior, PriorityArbitrator

    speed = real("v", low=0.0, high=50.0)

    def fails(_: object) -> str:
        raise RuntimeError("no corridor")

    root = PriorityArbitrator("ROOT")
    root.add(Behavior("Fragile", invocation=speed > 1.0, command=fails))
    root.add(Behavior("Stop", invocation=speed >= 0.0, command=lambda _: "stop"), fallback=True)
    decision = root.tick({"v": 5.0})
    run = run_of([Row()])
    tick = run.ticks[0]
    from dataclasses import replace

    failed = replace(run, ticks=(replace(tick, decision=decision, situation={"v": 5.0}),))
    assert not p.no_command_failure(failed).holds
    assert p.no_command_failure(failed, {"Fragile": speed > 10.0}).holds
    assert not p.no_command_failure(failed, {"Fragile": speed > 1.0}).holds
