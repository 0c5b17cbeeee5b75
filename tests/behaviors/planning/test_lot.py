"""The lot as the parking behaviors' conditions see it: goal, lot area, free space, arrival."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
import shapely

from behaviors.planning import (
    Pose,
    exit_goal,
    free_space,
    in_parking_area,
    parking_distance,
    parking_goal,
    parking_lot,
    parking_reached,
)
from behaviors.planning.lot import drivable_area, goal_of_problem
from scenario_library.commonroad.model import (
    Circle,
    Interval,
    LaneletSet,
    PlanningProblem,
    Rectangle,
    ShapeGroup,
    State,
)
from scenario_library.library import load
from scenario_library.world import EgoState, Objects
from tests.behaviors.planning.lots import garage_lot, lanelet, perpendicular_lot, scenario, world


def test_goal_is_the_spot_centre_with_the_middle_of_the_orientation_interval() -> None:
    lot = perpendicular_lot(backwards=True)
    w = world(lot.scenario, lot.start)
    goal = parking_goal(w)
    assert goal is not None
    assert (goal.x, goal.y) == pytest.approx((lot.goal.x, lot.goal.y))
    assert goal.heading == pytest.approx(-math.pi / 2)


def test_paper_route_goal_lies_in_its_parking_lot() -> None:
    sc = load("paper_route")
    problem = next(iter(sc.planning_problems.values()))
    goal = goal_of_problem(problem)
    assert goal is not None
    w = world(sc, goal)
    area = parking_lot(w)
    assert area is not None and area.contains(shapely.Point(goal.x, goal.y))
    assert in_parking_area(w)
    assert goal.heading == pytest.approx(math.pi / 2, abs=1e-5)


def test_goals_without_a_spot_give_none() -> None:
    initial = State(time_step=0, position=np.zeros(2), orientation=0.0, velocity=0.0)
    lanes = PlanningProblem(1, initial, (State(time_step=Interval(0, 10), position=LaneletSet((1,))),))
    assert goal_of_problem(lanes) is None
    assert goal_of_problem(None) is None
    circle = PlanningProblem(
        1,
        initial,
        (State(time_step=Interval(0, 10), position=Circle(2.0, np.array([3.0, 4.0])), orientation=1.0),),
    )
    goal = goal_of_problem(circle)
    assert goal is not None and (goal.x, goal.y, goal.heading) == (3.0, 4.0, 1.0)


def test_distance_and_arrival() -> None:
    lot = perpendicular_lot(backwards=False)
    far = world(lot.scenario, lot.start)
    assert parking_distance(far) == pytest.approx(math.hypot(16.0 - 3.0, 16.5 - 10.0))
    assert not parking_reached(far, 0.5, 0.15)
    there = world(lot.scenario, lot.goal.ahead(0.3))
    assert parking_reached(there, 0.5, 0.15)
    assert not parking_reached(there, 0.2, 0.15)
    turned = world(lot.scenario, replace(lot.goal, heading=lot.goal.heading + 0.3))
    assert not parking_reached(turned, 0.5, 0.15)
    no_problem = replace(far, problem=None)
    assert parking_distance(no_problem) == math.inf
    assert not parking_reached(no_problem, 0.5, 0.15)


def test_in_parking_area() -> None:
    lot, route = garage_lot()
    assert in_parking_area(world(lot.scenario, lot.start, route=route))
    assert not in_parking_area(world(lot.scenario, lot.goal, route=route))


def test_free_space_ignores_parked_cars_but_not_road_users() -> None:
    lot = perpendicular_lot(backwards=False)
    w = world(lot.scenario, lot.goal)
    assert free_space(w, 6.0)  # parked neighbours 3 m away are static
    walker = Objects(
        np.array([7], dtype=np.int64), ("pedestrian",), ("pedestrian",),
        np.array([lot.goal.x + 4.0]), np.array([lot.goal.y]), np.zeros(1), np.zeros(1),
        np.array([0.6]), np.array([0.6]),
    )  # fmt: skip
    crowded = replace(w, objects=Objects.concatenate([w.objects, walker]))
    assert not free_space(crowded, 6.0)
    assert free_space(crowded, 3.0)
    empty = replace(w, objects=Objects.empty())
    assert free_space(empty, 100.0)


def test_exit_goal_is_on_the_first_road_lanelet_past_the_ego_length() -> None:
    lot, route = garage_lot()
    w = world(lot.scenario, lot.start, route=route)
    goal = exit_goal(w)
    assert goal is not None
    assert goal.y == pytest.approx(10.0)
    assert goal.x == pytest.approx(-(0.5 * EgoState(0, 0, 0, 0).length + 0.5))
    assert abs(abs(goal.heading) - math.pi) < 1e-9
    assert exit_goal(replace(w, route=None)) is None


def test_the_drivable_area_is_the_lot_the_route_and_what_lies_under_ego_start_and_goal() -> None:
    lot = lanelet(1, 0.0, 0.0, 30.0, 20.0, ("parking",))
    sidewalk = lanelet(2, 0.0, -2.0, 30.0, 0.0, ("sidewalk",))
    road = lanelet(3, 0.0, -5.5, 30.0, -2.0, ("urban",))
    start = Pose(5.0, 10.0, 0.0)
    sc = scenario([lot, sidewalk, road], [], start, Pose(20.0, 10.0, 0.0))
    w = world(sc, start)
    window = shapely.box(-10.0, -10.0, 40.0, 30.0)
    area = drivable_area(w, window)
    assert area.contains(shapely.Point(15.0, 10.0))
    assert not area.contains(shapely.Point(15.0, -1.0))  # the sidewalk
    assert not area.contains(shapely.Point(15.0, -4.0))  # an unrelated road
    on_road = drivable_area(w, window, (Pose(25.0, -4.0, 0.0),))
    assert on_road.contains(shapely.Point(15.0, -4.0))
    assert not on_road.contains(shapely.Point(15.0, -1.0))


def test_a_group_of_spots_gives_its_first_spot() -> None:
    initial = State(time_step=0, position=np.zeros(2), orientation=0.0, velocity=0.0)
    spots = ShapeGroup(
        (Rectangle(5.0, 3.0, np.array([1.0, 2.0]), 0.5), Rectangle(5.0, 3.0, np.array([4.0, 2.0]), 0.5))
    )
    goal = goal_of_problem(PlanningProblem(1, initial, (State(time_step=Interval(0, 9), position=spots),)))
    assert goal is not None and (goal.x, goal.y, goal.heading) == (1.0, 2.0, 0.5)


def test_the_goal_kept_for_the_last_problem_is_each_problems_own() -> None:
    """Asked about problems in turn (again, another, back, none), the kept goal pose is always the
    one `goal_of_problem` gives for the problem asked about."""
    from behaviors.planning import lot as lot_module

    spots = [perpendicular_lot(backwards=True), perpendicular_lot(backwards=False), garage_lot()[0]]
    problems = [next(iter(spot.scenario.planning_problems.values())) for spot in spots]
    for problem in (problems[0], problems[0], problems[1], problems[0], None, problems[2], problems[2]):
        assert lot_module._goal_of(problem) == goal_of_problem(problem)
