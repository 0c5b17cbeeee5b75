"""Routing: cheapest lanelet route with lane changes, lane changes needed and the distance left."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pytest

from scenario_library.commonroad.model import Interval, LaneletSet, PlanningProblem, Rectangle, State
from scenario_library.library.build import build
from scenario_library.network import RoadNetwork
from scenario_library.routing import (
    GOAL_ACCESS_DISTANCE,
    NoRouteError,
    RoutingError,
    access_route,
    goal_lanelets,
    plan_route,
    route_for_problem,
)
from tests.scenario_library.roads import MappedProblems, exit_lane_network, straight_lane


@dataclass
class FakeGraph:
    """A lane graph without geometry: routing only needs these six questions answered."""

    lengths: dict[int, float]
    succ: dict[int, tuple[int, ...]] = field(default_factory=dict)
    lefts: dict[int, int] = field(default_factory=dict)

    @property
    def ids(self) -> tuple[int, ...]:
        return tuple(self.lengths)

    def successors(self, lanelet_id: int) -> tuple[int, ...]:
        return self.succ.get(lanelet_id, ())

    def predecessors(self, lanelet_id: int) -> tuple[int, ...]:
        return tuple(a for a, bs in self.succ.items() if lanelet_id in bs)

    def left(self, lanelet_id: int) -> int | None:
        return self.lefts.get(lanelet_id)

    def right(self, lanelet_id: int) -> int | None:
        return next((a for a, b in self.lefts.items() if b == lanelet_id), None)

    def length(self, lanelet_id: int) -> float:
        return self.lengths[lanelet_id]

    def is_drivable(self, lanelet_id: int) -> bool:
        return True


def test_double_lane_change_to_an_exit_lane() -> None:
    route = plan_route(exit_lane_network(), [1], [6])
    assert route.lanelet_ids == (1, 3, 4, 5, 6)
    assert route.transitions == ("start", "follow", "left", "left", "follow")
    assert route.lane_change_count == 2
    status = route.status(1)
    assert (status.lane_changes, status.direction, status.stretch_lane_changes) == (2, "left", 2)
    assert status.distance_left == pytest.approx(160.0)  # both changes before the exit lane ends
    assert route.lane_changes_needed(2) == 1  # the parallel lane beside the route
    assert route.lane_changes_needed(5) == 0
    assert route.distance_left(5, s=20.0) == pytest.approx(80.0)  # to the route's end
    assert not route.on_route(2) and route.on_route(4)


def test_lane_changes_due_depend_on_the_horizon() -> None:
    route = plan_route(exit_lane_network(), [1], [6])
    assert route.lane_changes_due(1, s=50.0, horizon=200.0) == 2
    assert route.lane_changes_due(1, s=50.0, horizon=100.0) == 0
    assert route.lane_changes_due(6) == 0


def test_lane_change_beats_a_long_detour_but_not_a_short_one() -> None:
    # 1 -> 2 straight on; 1's left neighbour 3 leads to the goal 4 directly; 2 -> 4 is a detour.
    lengths = {1: 50.0, 2: 50.0, 3: 50.0, 4: 10.0}
    direct = FakeGraph(lengths, succ={1: (2,), 2: (4,), 3: (4,)}, lefts={1: 3})
    assert plan_route(direct, [1], [4]).lanelet_ids == (1, 2, 4)  # following is as short, no change
    detour = FakeGraph({**lengths, 2: 500.0}, succ={1: (2,), 2: (4,), 3: (4,)}, lefts={1: 3})
    assert plan_route(detour, [1], [4], lane_change_cost=50.0).lanelet_ids == (1, 3, 4)


def test_no_route_names_start_and_goal() -> None:
    graph = FakeGraph({1: 10.0, 2: 10.0, 3: 10.0}, succ={1: (2,)})
    with pytest.raises(NoRouteError, match=r"from lanelet\(s\) \[1\] to goal lanelet\(s\) \[3\]"):
        plan_route(graph, [1], [3])
    with pytest.raises(RoutingError, match=r"\[9\] are not lanelets"):
        plan_route(graph, [1], [9])


def _problem(goal: object, x: float = 10.0, y: float = 1.75) -> PlanningProblem:
    start = State(0, position=np.array([x, y]), orientation=0.0, velocity=10.0, yaw_rate=0.0, slip_angle=0.0)
    return PlanningProblem(1, start, (State(Interval(0, 100), position=goal),))  # type: ignore[arg-type]


def test_goals_by_lanelet_reference_or_by_shape() -> None:
    net = exit_lane_network()
    assert goal_lanelets(net, _problem(LaneletSet((6,)))) == {6}
    assert goal_lanelets(net, _problem(Rectangle(4.0, 2.0, np.array([180.0, 8.75])))) == {6}
    off_road = Rectangle(4.0, 2.0, np.array([215.0, 8.75]))  # beyond the end, like a parking spot
    assert goal_lanelets(net, _problem(off_road)) == {6}
    assert goal_lanelets(net, _problem(None)) is None
    route = route_for_problem(net, _problem(Rectangle(4.0, 2.0, np.array([180.0, 8.75]))))
    assert route.end == 6


def test_start_lanelet_prefers_the_direction_of_travel() -> None:
    ahead = straight_lane(1, 0, 100, 0, successors=(2,))
    goal = straight_lane(2, 100, 150, 0)
    # 3 overlaps 1 but points the other way (a lanelet of the oncoming direction drawn on top).
    against = ahead.__class__(3, ahead.right_vertices[::-1], ahead.left_vertices[::-1])
    net = RoadNetwork({1: ahead, 2: goal, 3: against})
    assert route_for_problem(net, _problem(LaneletSet((2,)))).start == 1


def test_paper_route_needs_lane_changes_and_a_double_one() -> None:
    scenario = build("paper_route")
    net = RoadNetwork.from_scenario(scenario)
    route = route_for_problem(net, next(iter(scenario.planning_problems.values())))
    assert route.lane_change_count == 5
    changes = [t for t in route.transitions if t in ("left", "right")]
    assert changes == ["right", "left", "right", "left", "left"]
    pairs = list(zip(route.transitions, route.transitions[1:], strict=False))
    assert ("left", "left") in pairs  # two consecutive lane changes onto the exit lane
    assert any(route.status(lid).stretch_lane_changes == 2 for lid in route.lanelet_ids)
    assert net.ids_of_type("parking")
    end = net.lanelet(route.end)
    assert net.speed_limit(route.end) == pytest.approx(30 / 3.6)
    assert not end.successors  # the access lane ends at the parking lot


def test_point_e_of_the_paper() -> None:
    """74 m before its lane ends, the left lane needs one lane change; the right lane none soon."""
    scenario = build("paper_route")
    net = RoadNetwork.from_scenario(scenario)
    route = route_for_problem(net, next(iter(scenario.planning_problems.values())))
    left_lanes = [lid for lid in route.lanes if route.status(lid).direction == "right" and net.right(lid)]
    # The 60 km/h road entered on its left lane.
    left = next(
        lid for lid in left_lanes if net.speed_limit(lid) == pytest.approx(60 / 3.6) and net.predecessors(lid)
    )
    right = net.right(left)
    assert right is not None
    s = route.distance_left(left) - 74.0
    assert route.distance_left(left, s) == pytest.approx(74.0)
    assert route.lane_changes_due(left, s, horizon=74.0) == 1
    assert route.lane_changes_due(right, s, horizon=243.0) == 0


def test_routes_on_shared_files(mapped_file: MappedProblems) -> None:
    net = mapped_file.net
    for problem in mapped_file.problems:
        if mapped_file.off_map:
            with pytest.raises(RoutingError, match="planning problem 4000"):
                route_for_problem(net, problem)
            continue
        route = route_for_problem(net, problem)
        assert route.end in route.goal_lanelet_ids
        steps = zip(route.lanelet_ids, route.lanelet_ids[1:], route.transitions[1:], strict=False)
        for here, nxt, how in steps:
            if how == "follow":
                assert nxt in net.successors(here)
            else:
                assert net.neighbour(here, how) == nxt


def _garage_before_a_road(lot_gap: float = 0.0) -> tuple[RoadNetwork, dict[str, int]]:
    """A lot (type ``parking``) ``lot_gap`` metres before a road of two 40 m sections of two
    lanes, the goal on the second section's left lane (within reach of the lot too)."""
    from scenario_library.library.authoring import MapBuilder, Pose, RoadPath

    builder = MapBuilder()
    first = builder.section(RoadPath(Pose(0.0, 0.0, 0.0)).straight(40.0, step=10.0), [0, 1])
    second = builder.section(RoadPath(first.end).straight(40.0, step=10.0), [0, 1])
    builder.link(first, second, {0: 0, 1: 1})
    lot_end = -lot_gap
    xs = np.array([lot_end - 30.0, lot_end])
    lot = builder.lanelet(
        np.column_stack([xs, [12.0, 12.0]]), np.column_stack([xs, [-10.0, -10.0]]), ("parking",)
    )
    lanelets, _, _ = builder.freeze()
    return RoadNetwork(lanelets), {"lot": lot, "first_right": first[0], "goal": second[1]}


def _parked_problem(goal: int, x: float = -15.0) -> PlanningProblem:
    initial = State(time_step=0, position=np.array([x, 1.75]), orientation=-np.pi / 2, velocity=0.0)
    return PlanningProblem(1, initial, (State(time_step=Interval(0, 100), position=LaneletSet((goal,))),))


def test_a_start_parked_in_a_lot_routes_from_the_nearest_lanelet_the_goal_is_reached_from() -> None:
    network, ids = _garage_before_a_road()
    problem = _parked_problem(ids["goal"])
    with pytest.raises(RoutingError):
        route_for_problem(network, problem)  # the lot is no lanelet a route can start from
    found = access_route(network, problem)
    assert found is not None
    assert found.lanelet_ids[0] == ids["first_right"], "the nearest, not the cheapest (the goal's own)"
    assert found.lanelet_ids[-1] == ids["goal"]


def test_no_access_route_from_a_lot_farther_than_the_access_distance() -> None:
    network, ids = _garage_before_a_road(lot_gap=GOAL_ACCESS_DISTANCE + 20.0)
    assert access_route(network, _parked_problem(ids["goal"], x=-(GOAL_ACCESS_DISTANCE + 35.0))) is None
