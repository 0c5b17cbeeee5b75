"""The built-in scenarios: listed, loadable without warnings, valid 2020a, routable, well drawn."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest
import shapely

from scenario_library import library
from scenario_library.commonroad import Obstacle, Scenario, State
from scenario_library.commonroad.writer import to_bytes
from scenario_library.library.build import BUILDERS, build
from scenario_library.network import RoadNetwork
from scenario_library.routing import RoutingError, route_for_problem
from tests.scenario_library.commonroad.support import assert_round_trip, schema_2020a

NAMES = library.names()
REQUIRED = {
    "paper_route",
    "highway_merge",
    "highway_exit",
    "cut_in",
    "pedestrian_crossing",
    "unavoidable_obstacle",
    "highway_dense",
}


def test_catalogue() -> None:
    assert len(NAMES) >= 8
    assert set(NAMES) >= REQUIRED
    assert set(NAMES) == set(BUILDERS)
    for entry in library.catalogue():
        assert entry.description and "\n" not in entry.description
        assert library.describe(entry.name) == entry.description
        assert library.path(entry.name).name == entry.file_name


def test_unknown_name_lists_the_names() -> None:
    with pytest.raises(library.UnknownScenarioError, match=r"available: .*paper_route"):
        library.load("paper-route")


@pytest.mark.parametrize("name", NAMES)
def test_committed_file_is_what_the_builder_writes(name: str) -> None:
    assert library.path(name).read_bytes() == to_bytes(build(name)), (
        f"{name}.xml is stale: run python -m scenario_library.library.build"
    )


@pytest.mark.parametrize("name", NAMES)
def test_loads_without_warnings_validates_and_round_trips(name: str, tmp_path: Path) -> None:
    scenario = library.load(name)
    assert scenario.warnings == ()
    assert scenario == build(name)
    schema = schema_2020a()
    from lxml import etree

    assert schema.validate(etree.parse(str(library.path(name)))), schema.error_log
    assert_round_trip(scenario, tmp_path)


NO_ROUTE = {
    "lost_route": "by design: the goal's road is never reached, only the fallback applies",
    "leave_garage": "the start lies in a parking lot, on no drivable lanelet: routed from the road",
}
"""Scenarios whose initial state does not route to the goal, and why."""


@pytest.mark.parametrize("name", sorted(NO_ROUTE))
def test_scenarios_without_a_route_from_the_start_say_why(name: str) -> None:
    scenario = library.load(name)
    net = RoadNetwork.from_scenario(scenario)
    with pytest.raises(RoutingError):
        route_for_problem(net, next(iter(scenario.planning_problems.values())))


@pytest.mark.parametrize("name", [n for n in NAMES if n not in NO_ROUTE])
def test_routes_from_the_initial_state_to_the_goal(name: str) -> None:
    scenario = library.load(name)
    net = RoadNetwork.from_scenario(scenario)
    assert len(scenario.planning_problems) == 1
    problem = next(iter(scenario.planning_problems.values()))
    point = problem.initial_state.point
    assert point is not None
    assert net.locate(float(point[0]), float(point[1])).inside
    route = route_for_problem(net, problem)
    assert route.end in route.goal_lanelet_ids


def _circumradii(points: np.ndarray) -> np.ndarray:
    a, b, c = points[:-2], points[1:-1], points[2:]
    ab, bc, ca = (np.hypot(*(q - p).T) for p, q in ((a, b), (b, c), (c, a)))
    cross = np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])
    with np.errstate(divide="ignore"):
        return np.where(cross > 1e-9, ab * bc * ca / (2 * cross), np.inf)


@pytest.mark.parametrize("name", NAMES)
def test_road_geometry_is_drivable(name: str) -> None:
    """Lanes 3.5 m wide, curves of at least 15 m radius, links that meet, shared adjacent bounds."""
    scenario = build(name)
    for lanelet in scenario.lanelets.values():
        if {"parking", "crosswalk"} & set(lanelet.lanelet_types):
            continue
        widths = np.hypot(*(lanelet.left_vertices - lanelet.right_vertices).T)
        width = 2.5 if "sidewalk" in lanelet.lanelet_types else 3.5
        assert widths == pytest.approx(np.full(len(widths), width), abs=1e-5)
        for bound in (lanelet.left_vertices, lanelet.right_vertices):
            assert _circumradii(bound).min() >= 15.0 - 1e-6
        for succ in lanelet.successors:
            nxt = scenario.lanelets[succ]
            assert lanelet.left_vertices[-1] == pytest.approx(nxt.left_vertices[0])
            assert lanelet.right_vertices[-1] == pytest.approx(nxt.right_vertices[0])
            assert lanelet.lanelet_id in nxt.predecessors
        if lanelet.adjacent_left is not None:
            other = scenario.lanelets[lanelet.adjacent_left]
            if lanelet.adjacent_left_same_direction:
                assert other.adjacent_right == lanelet.lanelet_id
                assert np.array_equal(other.right_vertices, lanelet.left_vertices)
            else:
                assert other.adjacent_left == lanelet.lanelet_id
                assert np.array_equal(other.left_vertices[::-1], lanelet.left_vertices)


@pytest.mark.parametrize("name", NAMES)
def test_obstacles_start_apart_and_on_the_map(name: str) -> None:
    scenario = build(name)
    net = RoadNetwork.from_scenario(scenario)
    problem = next(iter(scenario.planning_problems.values()))
    ego = shapely.Point(problem.initial_state.point).buffer(3.0)
    shapes = []
    for obstacle in scenario.obstacles.values():
        state = obstacle.initial_state
        assert state is not None and state.point is not None
        assert obstacle.shape is not None
        x, y = state.point
        placed = shapely.affinity.translate(obstacle.shape.geometry(), x, y)
        footprint = shapely.affinity.rotate(placed, float(state.orientation), use_radians=True, origin=(x, y))
        assert not footprint.intersects(ego), f"obstacle {obstacle.obstacle_id} starts on the ego"
        shapes.append(footprint)
        on_road = obstacle.kind == "dynamic" and obstacle.obstacle_type != "pedestrian"
        # Those cars wait in a driveway (evade_stopped_car's out of sight, off the map, until it shows).
        if on_road and name not in ("unavoidable_obstacle", "evade_stopped_car"):
            assert net.locate(float(x), float(y)).inside
    for a, b in itertools.combinations(shapes, 2):
        assert not a.intersects(b)


def test_paper_route_shape() -> None:
    scenario = build("paper_route")
    net = RoadNetwork.from_scenario(scenario)
    problem = next(iter(scenario.planning_problems.values()))
    route = route_for_problem(net, problem)
    leaving = zip(route.lanelet_ids, (*route.transitions[1:], "end"), strict=True)
    driven = sum(net.length(lid) for lid, how in leaving if how not in ("left", "right"))
    assert 500.0 < driven < 2000.0
    assert scenario.intersections
    lots = net.ids_of_type("parking")
    assert len(lots) == 1
    goal = problem.goal_states[0]
    spot = goal.position.geometry()  # type: ignore[union-attr]
    assert net.polygon(lots[0]).contains(spot)
    assert isinstance(goal.orientation, object) and goal.orientation is not None
    parked = [o for o in scenario.obstacles.values() if o.obstacle_type == "parkedVehicle"]
    assert parked and all(net.polygon(lots[0]).contains(shapely.Point(o.initial_state.point)) for o in parked)
    assert spot.distance(net.polygon(route.end)) < 10.0  # the access lane ends beside the lot


def test_highway_dense_has_thirty_vehicles_on_three_lanes() -> None:
    scenario = build("highway_dense")
    net = RoadNetwork.from_scenario(scenario)
    vehicles = [o for o in scenario.obstacles.values() if o.kind == "dynamic"]
    assert len(vehicles) == 30
    assert all(len(o.trajectory) >= 1 for o in vehicles)
    assert max(len(net.lanes_across(lid)) for lid in net.ids) == 3
    problem = next(iter(scenario.planning_problems.values()))
    route = route_for_problem(net, problem)
    assert sum(net.length(lid) for lid in route.lanelet_ids) >= 2000.0


def _lane_of(net: RoadNetwork, point: np.ndarray) -> int:
    return net.locate(float(point[0]), float(point[1])).lanelet_id


def _encounter(name: str) -> tuple[Scenario, RoadNetwork, State, Obstacle, int]:
    """A built-in scenario with one other road user: the scenario, its network, the ego's initial
    state, the other road user and the ego's lanelet."""
    scenario = build(name)
    net = RoadNetwork.from_scenario(scenario)
    ego = next(iter(scenario.planning_problems.values())).initial_state
    other = next(iter(scenario.obstacles.values()))
    return scenario, net, ego, other, _lane_of(net, ego.point)


def test_cut_in_ends_ahead_of_ego_in_its_lane() -> None:
    _, net, ego, cutter, ego_lane = _encounter("cut_in")
    assert _lane_of(net, cutter.initial_state.point) != ego_lane
    at_4s = cutter.state_at_time(40)
    assert at_4s is not None and _lane_of(net, at_4s.point) == ego_lane
    ego_x_at_4s = ego.point[0] + 4.0 * ego.velocity
    gap = at_4s.point[0] - ego_x_at_4s - 4.5
    assert 5.0 < gap < 25.0


def test_pedestrian_crosses_the_ego_lane() -> None:
    _, net, _, walker, ego_lane = _encounter("pedestrian_crossing")
    assert walker.obstacle_type == "pedestrian"
    points = [s.point for s in walker.trajectory]
    inside = [net.polygon(ego_lane).contains(shapely.Point(p)) for p in points]
    assert not inside[0] and any(inside) and not inside[-1]
    assert net.ids_of_type("crosswalk")


def test_unavoidable_obstacle_needs_emergency_braking() -> None:
    scenario, net, ego, car, ego_lane = _encounter("unavoidable_obstacle")
    moving = next(s for s in car.trajectory if s.velocity and s.velocity > 0)
    final = car.trajectory[-1]
    assert net.polygon(ego_lane).contains(shapely.Point(final.point))
    t = moving.time_step * scenario.time_step
    gap = final.point[0] - 0.9 - (ego.point[0] + ego.velocity * t + 2.25)
    v = ego.velocity
    assert v**2 / (2 * 9.0) < gap < v**2 / (2 * 4.0), "comfortable braking must fail, full braking succeed"
    left = net.left(ego_lane)
    assert left is not None  # a free lane to evade into
    assert math.isclose(net.speed_limit(ego_lane) or 0.0, 50 / 3.6)
