"""OutOfDomainStop: a tick outside the driving domain is reported, counted and answered by a stop.

The closed-loop worlds are a straight two-lane urban road where the route needs a change to the
right lane and a follower comes from behind in it: once at 75 m/s (above the domain's 60 m/s), once
at a normal speed with a sensor fault that reports its station as NaN (so its gap is NaN).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace

import numpy as np
import pytest

from arbitration import PriorityArbitrator, Situation
from behaviors import parameters as p
from behaviors.change_lane import ChangeLane
from behaviors.graphs import automated_driving, paper_experiment
from behaviors.out_of_domain_stop import OutOfDomainStop
from behaviors.situation import DOMAIN, DOMAIN_VIOLATED, SituationSlot, situation
from scenario_library.commonroad.model import Interval, LaneletSet, PlanningProblem, Scenario, State
from scenario_library.library.authoring import MapBuilder, Pose, RoadPath, vehicle
from scenario_library.world import World
from simulation.closed_loop import RunResult, simulate
from tests.behaviors import support
from verification import invariant, selected

EGO_LENGTH = 4.508
FOLLOWER = 800


def follower_road(ego_speed: float, gap: float, follower_speed: float, steps: int = 60) -> Scenario:
    """Ego in the left lane at s = 700 m; the goal is the right lane, where a follower drives ``gap``
    (bumper to bumper) behind at ``follower_speed`` for ``steps`` steps (then it is gone)."""
    b = MapBuilder()
    section = b.section(RoadPath(Pose(0.0, 0.0, 0.0)).straight(2000.0, step=50.0), [0, 1], speed=60.0)
    lanelets, signs, _ = b.freeze()
    ego_s = 700.0
    start = section.pose(1, ego_s)
    behind = ego_s - gap - 0.5 * (EGO_LENGTH + 4.5)
    track = []
    for k in range(steps + 1):
        pose = section.pose(0, behind + follower_speed * 0.1 * k)
        track.append((pose.x, pose.y, 0.0, follower_speed))
    initial = State(
        time_step=0,
        position=np.array([start.x, start.y]),
        orientation=0.0,
        velocity=ego_speed,
        yaw_rate=0.0,
        slip_angle=0.0,
    )
    goal = State(time_step=Interval(1, 1000), position=LaneletSet((section[0],)))
    return Scenario(
        time_step=0.1,
        benchmark_id="ZAM_OutOfDomain-1_1_T-1",
        lanelets=lanelets,
        traffic_signs=signs,
        obstacles={FOLLOWER: vehicle(FOLLOWER, track)},
        planning_problems={1: PlanningProblem(1, initial, (goal,))},
    )


def nan_station(world: World) -> Situation:
    """The situation of ``world`` as seen by a faulty sensor: the follower's station is NaN."""
    lanes = world.object_lanes
    if lanes is None or FOLLOWER not in world.objects.ids.tolist():
        return situation(world)
    station = lanes.station.copy()
    station[lanes.point == world.objects.index_of(FOLLOWER)] = math.nan
    faulty = replace(world, object_lanes=replace(lanes, station=station))
    result = situation(faulty)
    world.slot(SituationSlot).situation = result  # the commands of the tick read the faulty one
    return result


def violating_ticks(result: RunResult) -> int:
    """Ticks whose decision reported a domain violation: the run's count of violated assumptions."""
    return sum(1 for tick in result.ticks if tick.domain_violations)


def rss_behind(v_rear: float, v_front: float) -> float:
    """The RSS safe distance (m) behind the ego for a follower at ``v_rear`` (parameters of the lemma)."""
    a, b_min, b_max, rho = p.RSS_ACCEL_MAX, p.RSS_BRAKE_MIN, p.RSS_BRAKE_MAX, p.RSS_RESPONSE_OTHER
    reach = v_rear + rho * a
    return v_rear * rho + 0.5 * a * rho * rho + reach * reach / (2 * b_min) - v_front * v_front / (2 * b_max)


def test_a_75_m_s_follower_reaches_the_monitor_and_the_car_stops() -> None:
    result = simulate(follower_road(45.0, 600.0, 75.0), automated_driving(), situation, duration=3.0)
    first = result.ticks[0]
    assert first.situation is not None
    seen = Situation(first.situation)
    assert seen["right.velocity_behind"] == 75.0  # as measured, not clamped to 60
    assert seen["right.gap_behind"] == pytest.approx(600.0)
    assert seen["domain.violated"] is True
    assert first.domain_violations == ("right.velocity_behind <= 60.0",)
    change = ChangeLane("right")
    assert rss_behind(75.0, 45.0) == pytest.approx(870.9, abs=0.1)  # far more than the 600 m gap
    assert not change.invocation.evaluate(seen)
    clamped = seen.replace({"right.velocity_behind": 60.0, "domain.violated": False})
    assert change.invocation.evaluate(clamped)  # what the clamping extraction let through
    assert violating_ticks(result) == len(result.ticks)  # the follower is there throughout
    assert {tick.behavior for tick in result.ticks} == {"OutOfDomainStop"}
    speeds = [tick.ego.velocity for tick in result.ticks]
    assert speeds[-1] < speeds[0] - 0.8 * p.SAFE_STOP_DECELERATION * result.duration


def test_a_nan_gap_reaches_the_monitor_and_is_never_a_free_lane() -> None:
    result = simulate(follower_road(10.0, 40.0, 10.0), automated_driving(), nan_station, duration=1.0)
    first = result.ticks[0]
    assert first.situation is not None
    seen = Situation(first.situation)
    assert seen["right.behind_present"] is True and math.isnan(float(seen["right.gap_behind"]))
    assert set(first.domain_violations) == {"right.gap_behind >= -30.0", "right.gap_behind <= 100000.0"}
    assert not ChangeLane("right").invocation.evaluate(seen)
    free = seen.replace(
        {"right.gap_behind": p.GAP_CAP, "right.ttc_behind": p.TTC_CAP, "domain.violated": False}
    )
    assert ChangeLane("right").invocation.evaluate(free)  # the old reading of a NaN: a free lane
    assert violating_ticks(result) == len(result.ticks)
    assert {tick.behavior for tick in result.ticks} == {"OutOfDomainStop"}


def test_the_same_road_without_the_fault_lies_in_the_domain() -> None:
    result = simulate(follower_road(10.0, 40.0, 10.0), automated_driving(), situation, duration=1.0)
    assert violating_ticks(result) == 0
    assert "OutOfDomainStop" not in {tick.behavior for tick in result.ticks}


def test_the_stop_holds_until_standstill_then_the_graph_resumes() -> None:
    scenario = follower_road(10.0, 600.0, 75.0, steps=10)  # the fast follower is gone after 1 s
    result = simulate(scenario, automated_driving(), situation, duration=8.0)
    violated = [tick.t for tick in result.ticks if tick.domain_violations]
    assert violated and max(violated) < 1.5
    stopping = [tick for tick in result.ticks if tick.behavior == "OutOfDomainStop"]
    assert stopping[0].t == 0.0
    after = stopping[-1]
    assert abs(after.ego.velocity) <= 0.2  # it handed back only at standstill
    assert after.t > max(violated) + 1.0  # well after the values returned into the domain
    resumed = [tick.behavior for tick in result.ticks if tick.t > after.t]
    assert resumed and "OutOfDomainStop" not in resumed and "SafeStop" not in resumed


def test_the_paper_experiment_reacts_the_same_way() -> None:
    result = simulate(follower_road(45.0, 600.0, 75.0), paper_experiment(), situation, duration=0.5)
    assert {tick.behavior for tick in result.ticks} == {"OutOfDomainStop"}
    assert violating_ticks(result) == len(result.ticks)


def test_conditions() -> None:
    stop = OutOfDomainStop()
    assert stop.invocation.evaluate(support.situation(domain__violated=True))
    assert not stop.invocation.evaluate(support.situation())
    assert stop.commitment.evaluate(support.situation(ego__velocity=5.0))  # still stopping
    assert stop.commitment.evaluate(support.situation(ego__velocity=-0.5))  # reversing counts
    assert not stop.commitment.evaluate(support.situation(ego__velocity=0.05))  # stands
    imminent = support.situation(ego__velocity=5.0, collision__imminent=True)
    assert not stop.commitment.evaluate(imminent)  # back in the domain, the last resort acts
    assert stop.commitment.evaluate(imminent.replace({"domain.violated": True}))


@pytest.mark.parametrize("make", [automated_driving, paper_experiment])
def test_proved_a_violation_selects_the_stop(make: Callable[[], PriorityArbitrator]) -> None:
    claim = DOMAIN_VIOLATED.implies(selected("OutOfDomainStop"))
    result = invariant("a violation selects OutOfDomainStop", claim).check(make(), DOMAIN, timeout_s=120)
    assert result.status == "proved", result.explanation
