"""Road network: graph, speed limits, locating points and shapes."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from scenario_library.commonroad.model import Lanelet
from scenario_library.library.build import build
from scenario_library.network import EmptyNetworkError, RoadNetwork, UnknownLaneletError
from tests.scenario_library.roads import MappedProblems, W, exit_lane_network, straight_lane


def test_graph_links_and_lengths() -> None:
    net = exit_lane_network()
    assert net.successors(1) == (3,)
    assert net.predecessors(3) == (1,)
    assert net.left(4) == 5 and net.right(4) == 3 and net.left(5) is None
    assert net.lanes_across(4) == (5, 4, 3)
    assert net.length(1) == pytest.approx(100.0)
    assert net.neighbour(3, "left") == 4


def test_a_predecessor_link_alone_connects_lanelets() -> None:
    # Lanelet 1 does not name 3 as successor, but 3 names 1 as predecessor.
    net = RoadNetwork({1: straight_lane(1, 0, 10, 0), 3: straight_lane(3, 10, 20, 0, predecessors=(1,))})
    assert net.successors(1) == (3,)
    assert net.predecessors(3) == (1,)


def test_opposite_direction_neighbours_are_no_lanes_to_change_into() -> None:
    a = straight_lane(1, 0, 50, 0, adjacent_left=2, adjacent_left_same_direction=False)
    b = Lanelet(2, a.left_vertices[::-1] + np.array([0.0, W]), a.left_vertices[::-1])
    net = RoadNetwork({1: a, 2: b})
    assert net.left(1) is None


def test_unknown_lanelet_and_empty_network_are_named() -> None:
    with pytest.raises(UnknownLaneletError, match="no lanelet with id 42"):
        exit_lane_network().successors(42)
    with pytest.raises(EmptyNetworkError, match="without lanelets"):
        RoadNetwork({}).locate(0.0, 0.0)


def test_locate_inside_outside_and_by_heading() -> None:
    net = exit_lane_network()
    p = net.locate(30.0, 1.0)
    assert (p.lanelet_id, p.inside) == (1, True)
    assert (p.s, p.d) == pytest.approx((30.0, -0.75))
    off_road = net.locate(30.0, -4.0)
    assert (off_road.lanelet_id, off_road.inside) == (1, False)
    assert off_road.d == pytest.approx(-5.75)
    # On the shared bound of lanes 1 and 2 the closer center line decides; both contain the point.
    assert set(net.lanelets_at(30.0, W)) == {1, 2}


def test_locate_at_a_crossroads_follows_the_heading() -> None:
    net = RoadNetwork.from_scenario(build("urban_intersection"))
    x, y = 103.5, 3.5  # the middle of the intersection box
    east = net.locate(x, y, heading=0.0)
    north = net.locate(x, y, heading=math.pi / 2)
    assert "intersection" in net.types(east.lanelet_id)
    assert abs(east.heading) < 1e-6
    assert north.heading == pytest.approx(math.pi / 2)


def test_locate_many_equals_locating_one_by_one() -> None:
    net = RoadNetwork.from_scenario(build("paper_route"))
    rng = np.random.default_rng(3)
    points = rng.uniform([0.0, -450.0], [650.0, 10.0], size=(40, 2))
    headings = rng.uniform(-math.pi, math.pi, size=40)
    many = net.locate_many(points, headings)
    for i, (point, heading) in enumerate(zip(points, headings, strict=True)):
        assert many[i] == net.locate(*point, heading=heading)


def test_thirty_vehicles_on_the_highway_are_located_at_once() -> None:
    net = RoadNetwork.from_scenario(build("highway_dense"))
    rng = np.random.default_rng(0)
    points = np.column_stack((rng.uniform(0, 3000, 30), rng.uniform(0.2, 10.3, 30)))
    located = net.locate_many(points, np.zeros(30))
    assert located.inside.all()
    assert all(int(lanelet_id) in net for lanelet_id in located.lanelet_id)


def test_shapes_in_lanelets() -> None:
    net = exit_lane_network()
    car = shapely.box(48.0, 0.8, 52.5, 2.6)
    assert net.lanelets_containing(car) == (1,)
    across_joint = shapely.box(98.0, 0.8, 102.5, 2.6)
    assert net.lanelets_containing(across_joint) == ()
    assert net.is_covered(across_joint, [1, 3])
    changing = shapely.box(48.0, 2.5, 52.5, 4.3)
    assert net.lanelets_intersecting(changing) == (1, 2)
    assert not net.is_covered(changing, [2])
    assert net.is_covered(changing, [1, 2])


def test_speed_limits_come_from_signs() -> None:
    net = RoadNetwork.from_scenario(build("paper_route"))
    limits = {round(v * 3.6, 6) for lid in net.ids if (v := net.speed_limit(lid)) is not None}
    assert {30.0, 50.0, 60.0} <= limits
    assert net.ids_of_type("parking")
    assert not net.is_drivable(net.ids_of_type("parking")[0])


def test_initial_states_of_shared_files_lie_on_their_lanelets(mapped_file: MappedProblems) -> None:
    net = mapped_file.net
    for problem in mapped_file.problems:
        point = problem.initial_state.point
        assert point is not None
        located = net.locate(float(point[0]), float(point[1]))
        assert located.lanelet_id in net
        assert located.inside or mapped_file.off_map


def test_a_crossing_or_oncoming_lanelet_does_not_bind_a_vehicle_but_one_along_it_does() -> None:
    import dataclasses

    east = dataclasses.replace(straight_lane(1, 0, 100, 0), speed_limit=16.0)
    ahead = dataclasses.replace(straight_lane(2, 100, 200, 0), speed_limit=8.0)
    # A northbound crossing lanelet over x in [45, 48.5], and a westbound one beside the east lane.
    north = Lanelet(3, [[45.0, -50.0], [45.0, 50.0]], [[48.5, -50.0], [48.5, 50.0]], speed_limit=10.0)
    west = Lanelet(4, [[100.0, 0.0], [0.0, 0.0]], [[100.0, W], [0.0, W]], speed_limit=5.0)
    net = RoadNetwork({1: east, 2: ahead, 3: north, 4: west})
    # In the junction box, heading east: the crossing road's 10 m/s does not bind, nor the oncoming 5.
    assert net.binding_speed_limit((1, 3, 4), 46.0, 1.75, 0.0) == 16.0
    # Heading north on the crossing road, its own limit binds, the east lane's does not.
    assert net.binding_speed_limit((1, 3), 46.75, 1.0, math.pi / 2) == 10.0
    # The front in the next lanelet of the same lane: its lower limit binds at once.
    assert net.binding_speed_limit((1, 2), 98.0, 1.75, 0.0) == 8.0
    # Heading nowhere along any (across every lanelet): all of them bind.
    assert net.binding_speed_limit((1, 4), 50.0, 1.75, math.pi / 2) == 5.0
    assert net.binding_speed_limit((), 0.0, 0.0, 0.0) == math.inf
