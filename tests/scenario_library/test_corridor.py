"""Maneuver corridors: bounds, reference line, lengths and the lane-change cut (paper Fig. 1, 6)."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import given
from hypothesis import strategies as st

from scenario_library.corridor import (
    CorridorError,
    follow_lane_corridor,
    lane_change_corridor,
    lane_corridor,
    lane_sequence,
)
from scenario_library.library.build import build
from scenario_library.network import RoadNetwork
from scenario_library.routing import plan_route, route_for_problem
from tests.scenario_library.roads import W, exit_lane_network


def _sound(corridor_polygon: shapely.Polygon, left: np.ndarray, right: np.ndarray) -> None:
    assert not shapely.LineString(left).crosses(shapely.LineString(right))
    assert corridor_polygon.is_valid and corridor_polygon.area > 0


def test_lane_corridor_length_matches_the_lanelets() -> None:
    net = exit_lane_network()
    corridor = lane_corridor(net, [1, 3])
    assert corridor.length == pytest.approx(net.length(1) + net.length(3))
    assert corridor.lanelet_ids == (1, 3)
    assert corridor.polygon.area == pytest.approx(160.0 * W)
    _sound(corridor.polygon, corridor.left, corridor.right)
    cut = lane_corridor(net, [1, 3], start_s=30.0, length=100.0)
    assert cut.length == pytest.approx(100.0)
    assert cut.reference[0].tolist() == pytest.approx([30.0, W / 2])


def test_lane_corridor_refuses_gaps_and_nothing_left() -> None:
    net = exit_lane_network()
    with pytest.raises(CorridorError, match="does not succeed"):
        lane_corridor(net, [1, 4])
    with pytest.raises(CorridorError, match="nothing left to drive"):
        lane_corridor(net, [1], start_s=100.0)


def test_speed_objectives_and_expected_speed() -> None:
    net = RoadNetwork.from_scenario(build("paper_route"))
    route = route_for_problem(net, next(iter(build("paper_route").planning_problems.values())))
    start = route.lanelet_ids[0]  # 30 km/h campus lane, then 50 km/h
    corridor = lane_corridor(net, lane_sequence(net, start, 200.0, route), length=200.0)
    speeds = set(np.round(corridor.speed_limits * 3.6, 6))
    assert speeds == {30.0, 50.0}
    assert 30 / 3.6 < corridor.mean_speed() < 50 / 3.6
    assert corridor.mean_speed(stop_deceleration=1.5) < corridor.mean_speed()
    assert corridor.speed_at(1.0) == pytest.approx(30 / 3.6)


def test_follow_lane_corridor_ends_where_the_lane_change_is_due() -> None:
    net = exit_lane_network()
    route = plan_route(net, [1], [6])
    where = net.locate(40.0, W / 2, heading=0.0)
    follow = follow_lane_corridor(net, where, route)
    assert follow.length == pytest.approx(120.0)  # the right lane's stretch ends at x = 160
    assert follow.lanelet_ids == (1, 3)
    capped = follow_lane_corridor(net, where, route, horizon=50.0)
    assert capped.length == pytest.approx(50.0)


def test_lane_change_corridor_cuts_the_ego_lane() -> None:
    net = exit_lane_network()
    route = plan_route(net, [1], [6])
    where = net.locate(40.0, W / 2, heading=0.0)
    change = lane_change_corridor(net, where, "left", route, d_max_lane_change=30.0)
    _sound(change.polygon, change.left, change.right)
    assert change.lanelet_ids[:2] == (1, 2)
    assert change.length == pytest.approx(120.0)  # the left lane, too, must be left by x = 160
    # Right bound: the ego lane's right bound for 30 m, then the shared boundary.
    assert change.right[0].tolist() == pytest.approx([40.0, 0.0])
    assert shapely.LineString(change.right).length == pytest.approx(120.0 + W)
    assert change.polygon.area == pytest.approx(30.0 * 2 * W + 90.0 * W)
    assert change.reference[:, 1] == pytest.approx(np.full(len(change.reference), 1.5 * W))
    with pytest.raises(CorridorError, match="no adjacent lane on the right"):
        lane_change_corridor(net, where, "right", route)


@given(x=st.floats(1.0, 150.0), d_max=st.floats(5.0, 80.0), lane=st.sampled_from([0, 1]))
def test_lane_change_corridor_bounds_never_cross(x: float, d_max: float, lane: int) -> None:
    net = exit_lane_network()
    route = plan_route(net, [1], [6])
    where = net.locate(x, (lane + 0.5) * W, heading=0.0)
    direction = "left" if lane == 0 else "right"
    change = lane_change_corridor(net, where, direction, route, d_max_lane_change=d_max)
    _sound(change.polygon, change.left, change.right)


def test_corridors_on_the_curved_paper_route() -> None:
    scenario = build("paper_route")
    net = RoadNetwork.from_scenario(scenario)
    route = route_for_problem(net, next(iter(scenario.planning_problems.values())))
    for lid in route.lanelet_ids:
        where = net.locate(*net.center(lid)[1], heading=None)
        if where.lanelet_id != lid:
            continue
        follow = follow_lane_corridor(net, where, route, horizon=300.0)
        _sound(follow.polygon, follow.left, follow.right)
        assert follow.length == pytest.approx(min(300.0, route.distance_left(lid, where.s)), abs=0.5)
        side = route.status(lid).direction
        if side and net.neighbour(lid, side) is not None:
            change = lane_change_corridor(net, where, side, route)
            _sound(change.polygon, change.left, change.right)


def test_velocity_objectives_slow_down_for_turns() -> None:
    scenario = build("paper_route")
    net = RoadNetwork.from_scenario(scenario)
    turn = next(lid for lid in net.ids if "intersection" in net.types(lid) and net.length(lid) > 30.0)
    corridor = lane_corridor(net, [turn])
    limit = net.speed_limit(turn)
    assert limit is not None
    assert corridor.speed_limits == pytest.approx(np.full(len(corridor.speed_limits), limit))
    assert corridor.velocity_objectives.min() < limit
    # The first turn is a right turn: its center line has a radius of 20 + 1.75 m.
    assert corridor.velocity_objectives.min() == pytest.approx(np.sqrt(2.0 * 21.75), rel=0.05)


def test_lane_change_at_the_very_end_of_the_ego_lane_keeps_the_target_lane() -> None:
    net = exit_lane_network()
    where = net.locate(159.99, 1.5 * W, heading=0.0)  # lane 4 ends at x = 160 without successor
    change = lane_change_corridor(net, where, "left", None, d_max_lane_change=30.0, horizon=30.0)
    assert change.lanelet_ids == (5, 6)
    assert change.length == pytest.approx(30.0, abs=0.05)
