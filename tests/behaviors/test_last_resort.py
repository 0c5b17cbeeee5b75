"""The last-resort commands (EmergencyStop, EvadeObject, SafeStop): valid, drivable, and effective in
closed loop on the built-in critical scenarios."""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from arbitration import Behavior, PriorityArbitrator, Situation, boolean, real
from behaviors import lane_keeping
from behaviors.last_resort import (
    EvasionError,
    emergency_stop_command,
    evade_command,
    safe_stop_command,
)
from behaviors.prediction import CollisionAssessment, assess_collision
from behaviors.prediction import collision as c
from scenario_library.commands import CorridorCommand, DrivingCommand, TrajectoryCommand, corridor_command
from scenario_library.corridor import follow_lane_corridor
from scenario_library.library import load
from scenario_library.network import RoadNetwork
from scenario_library.vehicle import BMW_320I, VehicleState, state_from_center, step
from scenario_library.world import EgoState, World
from simulation.closed_loop import RunResult, simulate
from simulation.controller import TrackingController
from tests.behaviors.planning import emergency_worlds as ew

EGO_X = 20.0
HALF = 0.5 * 4.508
A_MAX = c.full_braking(BMW_320I)


def ahead(gap: float, lane_y: float = 1.75) -> ew.Row:
    return (7, "car", EGO_X + HALF + gap + 2.25, lane_y, 0.0, 0.0)


def drive(command: DrivingCommand, ego: tuple[float, float, float, float], ticks: int) -> list[VehicleState]:
    """Execute one command open loop from a box-centre state: the rear-axle states, tick by tick."""
    controller = TrackingController()
    state = state_from_center(*ego, BMW_320I)
    states = [state]
    for _ in range(ticks):
        control = controller.control(state, command, 0.1)
        state = step(state, control.acceleration, control.steering_rate, 0.1, BMW_320I, control.reverse)
        states.append(state)
    return states


def inside_road(command: CorridorCommand, scenario: Any) -> bool:
    return bool(ew.road_area(scenario).buffer(1e-6).covers(command.polygon()))


# --- EmergencyStop ---------------------------------------------------------------------------------


def test_emergency_stop_brakes_at_the_friction_limit_straight_in_the_lane() -> None:
    road = ew.straight_road(2)
    w = ew.world(road, (EGO_X, 1.75, 0.0, 15.0), [ahead(12.0)])
    command = emergency_stop_command(w)
    assert isinstance(command, CorridorCommand)
    assert command.variant.name == "emergency_stop" and command.max_deceleration == A_MAX
    assert np.all(command.velocities == 0.0)
    braking = 15.0**2 / (2 * A_MAX)
    assert [s.station for s in command.stops] == pytest.approx([HALF + braking])
    assert command.reference[0].tolist() == pytest.approx([EGO_X, 1.75])
    assert np.allclose(command.reference[:, 1], 1.75)
    assert [o.object_id for o in command.objects] == [7] and command.variant.passing == ((7, "behind"),)
    assert inside_road(command, road)
    states = drive(command, (EGO_X, 1.75, 0.0, 15.0), 30)
    # The controller keeps a 0.3 m margin before the stop, so the first step brakes a little above it.
    assert (15.0 - states[1].velocity) / 0.1 == pytest.approx(A_MAX, rel=0.03)
    assert states[-1].velocity == 0.0
    travelled = states[-1].x - states[0].x
    assert travelled == pytest.approx(braking, abs=0.5)


def test_emergency_stop_keeps_the_lateral_offset() -> None:
    w = ew.world(ew.straight_road(2), (EGO_X, 2.4, 0.05, 12.0), [])
    command = emergency_stop_command(w)
    assert isinstance(command, CorridorCommand)
    assert np.allclose(command.reference[:, 1], 2.4, atol=1e-6)


def test_emergency_stop_off_the_road_and_reversing_is_a_straight_trajectory() -> None:
    off = emergency_stop_command(ew.world(ew.straight_road(1), (EGO_X, 30.0, 1.0, 8.0), []))
    assert isinstance(off, TrajectoryCommand) and off.max_deceleration == A_MAX
    direction = off.positions[-1] - off.positions[0]
    assert math.atan2(direction[1], direction[0]) == pytest.approx(1.0)
    assert off.length == pytest.approx(8.0**2 / (2 * A_MAX))
    back = emergency_stop_command(ew.world(ew.straight_road(1), (EGO_X, 1.75, 0.0, -2.0), []))
    assert isinstance(back, TrajectoryCommand) and back.positions[-1][0] < EGO_X
    states = drive(back, (EGO_X, 1.75, 0.0, -2.0), 10)
    assert states[-1].velocity == 0.0


def test_emergency_stop_at_standstill_holds_the_car() -> None:
    command = emergency_stop_command(ew.world(ew.straight_road(2), (EGO_X, 1.75, 0.0, 0.0), [ahead(1.0)]))
    states = drive(command, (EGO_X, 1.75, 0.0, 0.0), 20)
    assert all(s.velocity == 0.0 for s in states)


# --- EvadeObject -----------------------------------------------------------------------------------


def test_evasion_moves_to_the_free_side_within_the_road() -> None:
    road = ew.straight_road(2)
    w = ew.world(road, (EGO_X, 1.75, 0.0, 20.0), [ahead(25.0)])
    a = assess_collision(w)
    assert a.evadable and a.evade_side == "left"
    command = evade_command(w, a)
    assert command.variant.name == "evade_left" and command.variant.passing == ((7, "left"),)
    assert command.reference[0].tolist() == pytest.approx([EGO_X, 1.75])
    assert command.reference[-1][1] == pytest.approx(1.75 + a.evade_offset)
    assert command.velocities[0] == pytest.approx(20.0) and np.all(np.diff(command.velocities) <= 1e-9)
    assert inside_road(command, road)
    assert 2 in command.variant.target_lanelets and set(command.lanelet_ids) <= {1, 2}
    states = drive(command, (EGO_X, 1.75, 0.0, 20.0), 25)
    centre_y = [s.y + 0.5 * BMW_320I.wheelbase * math.sin(s.heading) for s in states]
    assert centre_y[-1] > 1.75 + 1.5 and max(centre_y) < 7.0 - 0.805


def test_evasion_to_the_right_when_the_left_is_taken() -> None:
    road = ew.straight_road(3)
    alongside = (8, "car", EGO_X + 2.0, 8.75, 0.0, 20.0)
    w = ew.world(road, (EGO_X, 5.25, 0.0, 20.0), [ahead(25.0, lane_y=5.25), alongside])
    command = evade_command(w)
    assert command.variant.name == "evade_right" and command.reference[-1][1] < 5.25 - 1.0
    assert inside_road(command, road)


def test_no_evasion_without_a_free_drivable_side() -> None:
    w = ew.world(ew.straight_road(1), (EGO_X, 1.75, 0.0, 20.0), [ahead(25.0)])
    with pytest.raises(EvasionError):
        evade_command(w)
    with pytest.raises(EvasionError):
        evade_command(ew.world(ew.straight_road(2), (EGO_X, 1.75, 0.0, 20.0), []), CollisionAssessment())


def test_a_slow_evasion_comes_to_rest_at_a_virtual_stop() -> None:
    w = ew.world(ew.straight_road(2), (EGO_X, 1.75, 0.0, 3.0), [ahead(2.0)])
    a = assess_collision(w)
    assert a.imminent and a.evade_side is not None
    command = evade_command(w, a)
    assert [s.station for s in command.stops] == pytest.approx([HALF + 3.0**2 / 6.0])


# --- SafeStop --------------------------------------------------------------------------------------


def test_safe_stop_brakes_comfortably_in_the_lane() -> None:
    road = ew.straight_road(2)
    w = ew.world(road, (EGO_X, 1.75, 0.0, 14.0), [])
    command = safe_stop_command(w)
    assert isinstance(command, CorridorCommand)
    assert command.variant.name == "safe_stop" and command.max_deceleration == 3.0
    assert np.all(command.velocities == 0.0) and command.lanelet_ids[0] == 1
    assert inside_road(command, road)
    states = drive(command, (EGO_X, 1.75, 0.0, 14.0), 80)
    decelerations = [(a.velocity - b.velocity) / 0.1 for a, b in itertools.pairwise(states)]
    assert max(decelerations) <= 3.0 + 1e-6 and decelerations[0] == pytest.approx(3.0)
    assert states[-1].velocity < 0.05
    assert states[-1].x - states[0].x == pytest.approx(14.0**2 / 6.0, abs=2.0)


def test_safe_stop_keeps_a_standing_car_standing() -> None:
    w = ew.world(ew.straight_road(2), (EGO_X, 1.75, 0.0, 0.0), [])
    states = drive(safe_stop_command(w), (EGO_X, 1.75, 0.0, 0.0), 30)
    assert all(s.velocity == 0.0 for s in states) and states[-1].x == pytest.approx(states[0].x)


def test_safe_stop_off_the_road_goes_straight_ahead() -> None:
    command = safe_stop_command(ew.world(ew.straight_road(1), (EGO_X, 30.0, 0.7, 6.0), []))
    assert isinstance(command, TrajectoryCommand) and command.max_deceleration == 3.0
    direction = command.positions[-1] - command.positions[0]
    assert math.atan2(direction[1], direction[0]) == pytest.approx(0.7)
    assert command.length == pytest.approx(6.0**2 / 6.0)


def test_safe_stop_in_an_oncoming_lane_follows_the_road_axis() -> None:
    # Lane 2 points the ego's way here; facing against it, the stop runs straight along the road.
    command = safe_stop_command(ew.world(ew.straight_road(2), (EGO_X, 5.25, math.pi - 0.2, 6.0), []))
    assert isinstance(command, TrajectoryCommand)
    assert np.allclose(command.positions[:, 1], 5.25) and command.positions[-1][0] < EGO_X


# --- closed loop -----------------------------------------------------------------------------------

IMMINENT = boolean("collision.imminent", description="comfortable braking cannot avoid it")
EVADABLE = boolean("collision.evadable", description="imminent, and a lateral evasion avoids it")
PREDICTED = boolean("collision.predicted", description="a collision is predicted at constant speed")
VELOCITY = real("ego.velocity", unit="m/s", low=-20.0, high=60.0)
ON_ROUTE = boolean("route.on_route", description="on the route")


def situation(world: World) -> Situation:
    a = assess_collision(world)
    values = dict(lane_keeping.situation(world))
    values["collision.imminent"] = a.imminent
    values["collision.evadable"] = a.imminent and a.evadable
    values["collision.predicted"] = a.collision_predicted
    return Situation(values)


def blind(world: World) -> DrivingCommand:
    """Lane following that sees no objects: what the last resort has to make up for."""
    assert world.lane_position is not None
    return corridor_command(
        follow_lane_corridor(world.network, world.lane_position, world.route), open_end=True
    )


def graph(
    follower: Callable[[], Behavior] | None, evade: bool = False, emergency: bool = True
) -> PriorityArbitrator:
    """A tiny priority graph: [EvadeObject], EmergencyStop when imminent, else a lane follower; SafeStop."""
    root = PriorityArbitrator("LAST_RESORT_TEST")
    if evade:
        root.add(Behavior("EvadeObject", invocation=EVADABLE, commitment=PREDICTED, command=evade_command))
    if emergency:
        commitment = IMMINENT | (VELOCITY > 0.1)
        root.add(
            Behavior(
                "EmergencyStop", invocation=IMMINENT, commitment=commitment, command=emergency_stop_command
            )
        )
    lane = follower() if follower is not None else Behavior("BlindFollow", invocation=ON_ROUTE, command=blind)
    root.add(lane, interruptable=True)
    root.add(Behavior("SafeStop", invocation=True, command=safe_stop_command), fallback=True)
    return root


def run(scenario: Any, root: PriorityArbitrator, duration: float) -> RunResult:
    return simulate(scenario, root, situation, duration=duration, stop_at_goal=False)


def impact_speed(result: RunResult) -> float:
    """The ego's speed when the run ended in a collision (0 without one)."""
    return result.ticks[-1].ego.velocity if result.outcome == "collision" else 0.0


@pytest.mark.parametrize(("name", "duration"), [("unavoidable_obstacle", 7.0), ("pedestrian_crossing", 9.0)])
def test_emergency_stop_prevents_or_softens_the_collision(name: str, duration: float) -> None:
    scenario = load(name)
    unbraked = run(scenario, graph(None, emergency=False), duration)
    assert unbraked.outcome == "collision"  # the scenario is critical for a driver that does not look
    braked = run(scenario, graph(None), duration)
    assert "EmergencyStop" in braked.behaviors()
    assert braked.outcome != "collision" or impact_speed(braked) < 0.5 * impact_speed(unbraked)
    assert braked.outcome != "error", braked.message
    # With an attentive lane follower the emergency branch changes nothing for the worse.
    careful = run(scenario, graph(lane_keeping.FollowLane), duration)
    assert careful.outcome not in ("collision", "error", "undefined_state"), careful.message


def test_the_emergency_stop_in_unavoidable_obstacle_stops_before_the_car() -> None:
    result = run(load("unavoidable_obstacle"), graph(None), 5.0)
    takeover = result.behaviors().index("EmergencyStop")
    stopped = min(result.ticks[takeover:], key=lambda t: t.ego.velocity)
    assert result.outcome != "collision" and stopped.ego.velocity <= 0.1 + 1e-6
    assert stopped.ego.x + HALF < 65.0 - 0.9  # the car stands sideways across the lane at x = 65


def test_evading_a_standing_car_into_the_free_lane() -> None:
    scenario = ew.obstacle_scenario([(7, "car", 50.0, 1.75, 0.0, 0.0)], ego=(10.0, 1.75, 15.0))
    result = run(scenario, graph(None, evade=True), 5.0)
    assert result.outcome != "collision", result.message
    assert "EvadeObject" in result.behaviors() and "EmergencyStop" not in result.behaviors()
    last = result.ticks[-1].ego
    assert last.x > 50.0 + 2.25 + HALF and last.y > 3.5 + 0.805  # past it, wholly in the left lane
    assert all(abs(t.ego.y - 3.5) < 3.5 - 0.8 for t in result.ticks)  # never off the road


# --- properties ------------------------------------------------------------------------------------

lane_y = st.sampled_from([1.75, 5.25, 8.75])
rows = st.lists(
    st.tuples(
        st.sampled_from(["car", "pedestrian", "bicycle", "truck"]),
        st.floats(-30.0, 90.0),
        st.floats(-1.0, 11.5),
        st.floats(-math.pi, math.pi),
        st.floats(0.0, 20.0),
    ),
    max_size=6,
)


@settings(deadline=None)
@given(
    ego_y=lane_y,
    offset=st.floats(-0.8, 0.8),
    heading=st.floats(-0.3, 0.3),
    speed=st.floats(0.0, 30.0),
    others=rows,
    framed=st.booleans(),
)
def test_assessment_and_commands_are_consistent_and_valid(
    ego_y: float,
    offset: float,
    heading: float,
    speed: float,
    others: list[tuple[str, float, float, float, float]],
    framed: bool,
) -> None:
    road = ew.straight_road(3)
    table = [(10 + i, kind, EGO_X + x, y, h, v) for i, (kind, x, y, h, v) in enumerate(others)]
    w = ew.world(road, (EGO_X, ego_y + offset, heading, speed), table, framed=framed)
    a = assess_collision(w)
    assert a.damage_stop >= 0.0 and a.damage_evade >= 0.0
    assert not a.imminent or a.collision_predicted
    assert a.collision_predicted == (a.object_id is not None)
    assert not a.avoidable_by_braking or a.damage_stop == 0.0
    assert a.evadable == (a.evadable_left or a.evadable_right)
    if a.evadable:
        assert a.evade_side is not None and a.damage_evade == pytest.approx(c.EVASION_RISK)
    if a.evade_side is None:
        assert a.damage_evade == math.inf
    else:
        evasion = evade_command(w, a)
        assert evasion.variant.name == f"evade_{a.evade_side}"
        assert (evasion.reference[-1][1] - evasion.reference[0][1]) * a.evade_offset > 0
    stop = emergency_stop_command(w, a)
    assert isinstance(stop, CorridorCommand) and stop.max_deceleration == A_MAX
    band = 0.805 + 0.2  # half the ego's width plus the corridor margin
    if band <= ego_y + offset <= 3 * 3.5 - band:
        assert inside_road(stop, road)
    safe = safe_stop_command(w)
    assert isinstance(safe, CorridorCommand) and np.all(safe.velocities == 0.0)


def test_a_pedestrian_stepping_out_in_the_parking_lot() -> None:
    scenario = load("emergency_in_parking")
    network = RoadNetwork.from_scenario(scenario)
    ego = EgoState(68.0, 1.75, 0.0, 2.0)
    walker = ew.objects([(800, "pedestrian", 71.5, 0.5, math.pi / 2, 1.2)])
    w = World(scenario, network, None, None, 0.0, 0, 0.1, ego, walker, network.locate(68.0, 1.75, 0.0))
    a = assess_collision(w)
    assert a.imminent and a.obstacle_type == "pedestrian" and a.avoidable_by_braking
    assert a.damage_stop == 0.0
    command = emergency_stop_command(w, a)
    assert isinstance(command, TrajectoryCommand) and command.max_deceleration == A_MAX
    states = drive(command, (68.0, 1.75, 0.0, 2.0), 5)
    assert states[-1].velocity == 0.0 and states[-1].x - states[0].x < 0.3
