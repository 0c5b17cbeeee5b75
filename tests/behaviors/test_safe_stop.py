"""SafeStop, the fallback every proof leans on: always invocable, and in closed loop it never hits a
standing or slower object in its lane that the friction-limited deceleration could have stopped for."""

from __future__ import annotations

import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from arbitration import PriorityArbitrator, Situation
from behaviors import parameters as p
from behaviors.last_resort import safe_stop_command
from behaviors.safe_stop import SafeStop
from scenario_library.commands import CorridorCommand, TrajectoryCommand
from scenario_library.commonroad.model import Interval, LaneletSet, Scenario, State
from scenario_library.library.authoring import LANE_WIDTH, MapBuilder, Pose, RoadPath, Section, vehicle
from simulation.closed_loop import RunResult, simulate
from tests import worlds
from tests.behaviors.planning import emergency_worlds as ew

DT = 0.1
ROAD = 700.0
EGO_S = 30.0
CAR_LENGTH = 4.5
EGO_LENGTH = 4.508


def _world(
    lanes: int, radius: float | None, ego_lane: int, speed: float, gap: float, object_speed: float
) -> tuple[Scenario, Section]:
    """A road of ``lanes`` lanes (straight, or bending left on ``radius`` after 40 m), the ego in
    ``ego_lane`` at ``speed`` and a car ``gap`` metres (bumper to bumper) ahead in the same lane."""
    b = MapBuilder()
    path = RoadPath(Pose(0.0, 0.0, 0.0)).straight(40.0)
    if radius is not None:
        path = path.turn(radius, math.degrees(200.0 / radius), step=2.0)
    path = path.straight(ROAD - path.length)
    section = b.section(path, list(range(lanes)), speed=40.0)
    duration = speed / safe_stop_deceleration() + 6.0
    steps = int(duration / DT) + 2
    start = EGO_S + 0.5 * EGO_LENGTH + gap + 0.5 * CAR_LENGTH
    samples = []
    for k in range(steps):
        pose = section.pose(ego_lane, start + object_speed * k * DT)
        samples.append((pose.x, pose.y, pose.heading, object_speed))
    ego = section.pose(ego_lane, EGO_S)
    scenario = worlds.scenario(
        worlds.Map(*b.freeze()),
        [vehicle(800, samples, length=CAR_LENGTH)],
        ego=(ego.x, ego.y, speed, ego.heading),
        goal=State(time_step=Interval(1, 100000), position=LaneletSet((section[ego_lane],))),
        benchmark_id="ZAM_SafeStop-1_1_T-1",
    )
    return scenario, section


def safe_stop_deceleration() -> float:
    from behaviors.last_resort import SAFE_STOP_DECELERATION

    return SAFE_STOP_DECELERATION


def _safe_stop_alone() -> PriorityArbitrator:
    root = PriorityArbitrator("ROOT")
    root.add(SafeStop(), fallback=True)
    return root


def _run(scenario: Scenario, speed: float) -> RunResult:
    return simulate(
        scenario,
        _safe_stop_alone(),
        lambda world: Situation({}),
        duration=speed / safe_stop_deceleration() + 5.0,
        stop_at_goal=False,
        record_objects=False,
    )


def could_stop(speed: float, object_speed: float, gap: float) -> bool:
    """Whether braking at the friction limit, one tick late, keeps the ego behind the object."""
    closing = speed - object_speed
    return gap >= closing * closing / (2.0 * p.FRICTION_DECELERATION) + speed * DT + 0.5


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    lanes=st.sampled_from([1, 2]),
    radius=st.one_of(st.none(), st.floats(60.0, 400.0)),
    right_lane=st.booleans(),
    speed=st.floats(3.0, 33.0),
    slower=st.floats(0.0, 1.0),
    standing=st.booleans(),
    extra=st.floats(0.0, 25.0),
)
def test_safe_stop_alone_never_hits_what_it_could_stop_for(
    lanes: int,
    radius: float | None,
    right_lane: bool,
    speed: float,
    slower: float,
    standing: bool,
    extra: float,
) -> None:
    object_speed = 0.0 if standing else slower * speed * 0.95
    closing = speed - object_speed
    gap = closing * closing / (2.0 * p.FRICTION_DECELERATION) + speed * DT + 0.5 + extra
    assert could_stop(speed, object_speed, gap)
    ego_lane = 0 if right_lane or lanes == 1 else 1
    scenario, _ = _world(lanes, radius, ego_lane, speed, gap, object_speed)
    result = _run(scenario, speed)
    assert result.outcome != "collision", (result.message, speed, object_speed, gap)
    assert result.outcome not in ("error", "undefined_state"), result.message
    assert all(tick.behavior == "SafeStop" for tick in result.ticks)
    assert result.ticks[-1].ego.velocity < 0.05 or object_speed > 0.0


def test_the_case_from_the_issue_stops_behind_the_standing_car() -> None:
    # 15 m/s, a standing car 32 m ahead: full braking needs 14 m, comfortable braking 37.5 m.
    scenario, _ = _world(1, None, 0, 15.0, 32.0, 0.0)
    result = _run(scenario, 15.0)
    assert result.outcome != "collision", result.message
    final = result.ticks[-1].ego
    assert final.velocity < 0.05
    rear_of_car = EGO_S + 0.5 * EGO_LENGTH + 32.0
    assert final.x + 0.5 * EGO_LENGTH < rear_of_car  # straight road along +x: behind the car


def test_too_close_to_stop_is_not_claimed() -> None:
    # The claim is conditional: 20 m/s and a standing car 10 m ahead cannot be stopped for.
    assert not could_stop(20.0, 0.0, 10.0)


def test_safe_stop_pulls_to_the_road_edge_in_the_rightmost_lane_only() -> None:
    for lanes, lane, moves in ((2, 0, True), (2, 1, False)):
        scenario, _ = _world(lanes, None, lane, 15.0, 300.0, 0.0)
        result = _run(scenario, 15.0)
        final = result.ticks[-1].ego
        centre = (lane + 0.5) * LANE_WIDTH
        assert final.velocity < 0.05
        if moves:
            assert final.y < centre - 0.2  # towards the right edge (y = 0), still inside the lane
            assert final.y - 0.5 * 1.61 > 0.0
        else:
            assert final.y == pytest.approx(centre, abs=0.1)


def test_safe_stop_command_stops_before_objects_in_and_entering_its_path() -> None:
    road = ew.straight_road(2)
    standing = (7, "car", 20.0 + 2.254 + 32.0 + 2.25, 1.75, 0.0, 0.0)
    beside = (8, "car", 40.0, 5.25, 0.0, 15.0)  # the next lane, same speed: never in the path
    command = safe_stop_command(ew.world(road, (20.0, 1.75, 0.0, 15.0), [standing, beside]))
    assert isinstance(command, CorridorCommand)
    assert [o.object_id for o in command.objects] == [7]
    assert [s.station for s in command.stops] == pytest.approx([32.0 + 2.254 - 2.0], abs=0.3)
    driving_away = (7, "car", 20.0 + 2.254 + 12.0 + 2.25, 1.75, 0.0, 8.0)
    command = safe_stop_command(ew.world(road, (20.0, 1.75, 0.0, 15.0), [driving_away]))
    assert isinstance(command, CorridorCommand)
    credit = 8.0**2 / (2 * p.FRICTION_DECELERATION)  # it can brake no harder than the friction limit
    assert [s.station for s in command.stops] == pytest.approx([12.0 + 2.254 - 2.0 + credit], abs=0.3)
    walker = (9, "pedestrian", 50.0, -3.0, math.pi / 2, 1.5)  # steps into the lane in about 2.5 s
    command = safe_stop_command(ew.world(road, (20.0, 1.75, 0.0, 15.0), [walker]))
    assert isinstance(command, CorridorCommand) and [o.object_id for o in command.objects] == [9]
    assert command.stops[0].station < 50.0 - 20.0


def test_safe_stop_ignores_a_follower() -> None:
    follower = (7, "car", 5.0, 1.75, 0.0, 20.0)  # behind, faster: its own business (RSS)
    command = safe_stop_command(ew.world(ew.straight_road(1), (20.0, 1.75, 0.0, 10.0), [follower]))
    assert isinstance(command, CorridorCommand) and command.objects == () and command.stops == ()


def test_safe_stop_off_the_road_shortens_its_stop_before_an_object() -> None:
    ahead = (7, "car", 20.0 + 2.254 + 4.0 + 2.25, 30.0, 0.0, 0.0)
    command = safe_stop_command(ew.world(ew.straight_road(1), (20.0, 30.0, 0.0, 6.0), [ahead]))
    assert isinstance(command, TrajectoryCommand)
    assert command.length == pytest.approx(4.0 - 2.0, abs=0.3)  # not the 6 m comfortable braking needs
