"""The test world builder: its roads are what their docstrings say, its scenarios are valid CommonRoad,
and its worlds are the closed loop's own."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from arbitration import Situation
from behaviors.lane_keeping import lane_keeping_graph
from behaviors.lane_keeping import situation as lane_keeping_situation
from scenario_library.network import RoadNetwork
from scenario_library.routing import plan_route
from scenario_library.world import World
from simulation.closed_loop import simulate
from tests import worlds
from tests.scenario_library.commonroad.support import assert_round_trip

W = worlds.LANE_WIDTH


@pytest.mark.parametrize("lanes", [1, 2, 3, 4])
def test_lane_k_has_id_k_plus_one_between_its_offsets_with_the_limit(lanes: int) -> None:
    road = worlds.road(lanes, 100.0, speed=12.5)
    assert sorted(road.lanelets) == list(range(1, lanes + 1))
    for k in range(lanes):
        lanelet = road.lanelets[k + 1]
        assert np.allclose(lanelet.right_vertices[:, 1], k * W)
        assert np.allclose(lanelet.left_vertices[:, 1], (k + 1) * W)
        assert lanelet.right_vertices[0, 0] == 0.0 and lanelet.right_vertices[-1, 0] == 100.0
        assert lanelet.speed_limit == 12.5
        assert lanelet.adjacent_left == (k + 2 if k < lanes - 1 else None)
    assert len(road.signs) == 1


@pytest.mark.parametrize("lanes", [0, 5])
def test_a_road_has_one_to_four_lanes(lanes: int) -> None:
    with pytest.raises(ValueError, match="1 to 4 lanes"):
        worlds.road(lanes)


@pytest.mark.parametrize("radius", [20.0, 40.0])
def test_a_turning_road_turns_on_the_centre_line_of_its_lane(radius: float) -> None:
    network = RoadNetwork(worlds.road(1, 20.0, step=5.0, turn=(radius, 90.0)).lanelets)
    centre = network.center(1)
    assert centre[0] == pytest.approx([0.0, 0.0], abs=1e-6)
    assert centre[-1] == pytest.approx([20.0 + radius, radius], abs=1e-6)
    bend = centre[centre[:, 0] > 20.0 + 1e-9]
    assert np.hypot(bend[:, 0] - 20.0, bend[:, 1] - radius) == pytest.approx(radius, abs=1e-5)


def test_the_oncoming_lane_runs_the_other_way_on_the_left() -> None:
    road = worlds.road(1, 50.0, oncoming=True)
    ours, theirs = road.lanelets[1], road.lanelets[2]
    assert theirs.right_vertices[0, 0] == 50.0 and theirs.right_vertices[-1, 0] == 0.0
    assert np.allclose(theirs.left_vertices[::-1], ours.left_vertices)
    assert ours.adjacent_left == 2 and ours.adjacent_left_same_direction is False
    assert theirs.adjacent_left == 1 and theirs.adjacent_left_same_direction is False


def test_the_sidewalk_is_lanelet_99_right_of_the_road() -> None:
    sidewalk = worlds.road(2, 60.0, sidewalk=True).lanelets[99]
    assert sidewalk.lanelet_types == ("sidewalk",)
    assert np.allclose(sidewalk.left_vertices[:, 1], 0.0) and np.allclose(sidewalk.right_vertices[:, 1], -2.5)


def test_the_exit_lane_needs_two_lane_changes_from_the_right_lane() -> None:
    network = RoadNetwork(worlds.exit_lane_road().lanelets)
    assert network.successors(1) == (3,) and network.successors(2) == (4,) and network.successors(5) == (6,)
    route = plan_route(network, [1], [6])
    assert route.lane_changes_needed(1) == 2


def test_the_on_ramp_becomes_an_acceleration_lane_right_of_the_carriageway() -> None:
    road = worlds.on_ramp_road(speed=25.0)
    network = RoadNetwork(road.lanelets)
    assert "accessRamp" in network.types(3) and "accessRamp" in network.types(4)
    assert network.successors(3) == (4,) and network.successors(1) == (5,) and network.successors(5) == (7,)
    assert network.left(4) == 5 and network.left(3) is None
    assert network.locate(150.0, -0.5 * W).lanelet_id == 4
    assert network.locate(50.0, 0.5 * W).lanelet_id == 1
    route = plan_route(network, [3], [8])
    assert route.lane_changes_needed(3) == 2
    assert all(lanelet.speed_limit == 25.0 for lanelet in road.lanelets.values())


def test_the_crossroads_lets_every_arm_drive_straight_across() -> None:
    road = worlds.crossroads()
    network = RoadNetwork(road.lanelets)
    (intersection,) = road.intersections.values()
    assert len(intersection.incomings) == 4
    for incoming in intersection.incomings:
        (through,) = incoming.successors_straight
        (out,) = network.successors(through)
        assert plan_route(network, list(incoming.incoming_lanelets), [out]).lanelet_ids[-1] == out


def test_a_parking_lot_covers_its_rectangle() -> None:
    lot = worlds.parking_lot(0.0, 0.0, 40.0, 28.0).lanelets[1]
    assert lot.lanelet_types == ("parking",)
    assert RoadNetwork({1: lot}).polygon(1).area == pytest.approx(40.0 * 28.0)


def test_a_scenario_is_valid_commonroad_and_round_trips(tmp_path: Path) -> None:
    rows: list[worlds.ObstacleRow] = [
        (501, "static", "parkedVehicle", 60.0, 1.75, 0.0, 0.0),
        (502, "dynamic", "pedestrian", 80.0, -1.0, math.pi / 2, 1.2),
    ]
    sc = worlds.scenario(worlds.road(2, 200.0, speed=13.9, sidewalk=True), rows, ego=(20.0, 1.75, 10.0))
    assert_round_trip(sc, tmp_path)


def test_the_world_is_the_closed_loops_world_of_the_first_step() -> None:
    sc = worlds.scenario(
        worlds.road(2, 300.0, speed=13.9),
        [worlds.obstacle(7, "dynamic", "car", 60.0, 1.75, 0.0, 8.0, recorded=5)],
        ego=(20.0, 1.75, 10.0),
    )
    seen: list[World] = []

    def recording(world: World) -> Situation:
        seen.append(world)
        return lane_keeping_situation(world)

    simulate(sc, lane_keeping_graph(), recording, duration=0.1, network=worlds.network_of(sc))
    mine, theirs = worlds.world(sc), seen[0]
    assert (mine.ego.x, mine.ego.y, mine.ego.heading, mine.ego.velocity) == (
        theirs.ego.x,
        theirs.ego.y,
        theirs.ego.heading,
        theirs.ego.velocity,
    )
    assert mine.objects.ids.tolist() == theirs.objects.ids.tolist() == [7]
    assert mine.objects.kinds == theirs.objects.kinds
    assert mine.lane_position == theirs.lane_position
    assert mine.route is not None and theirs.route is not None
    assert mine.route.lanelet_ids == theirs.route.lanelet_ids
    assert (mine.lanes is None) == (theirs.lanes is None)
