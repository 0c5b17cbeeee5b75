"""Plausible worlds: every bound holds at its edge and fails just past it, NaN and inf included."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from scenario_library.commonroad.model import Lanelet, Obstacle, PlanningProblem, Rectangle, Scenario, State
from simulation.plausibility import (
    COORDINATE_BOUND,
    SPEED_BOUND,
    TIME_STEP_RANGE,
    ImplausibleWorldError,
    check_world,
    implausibilities,
)

from .roads import scenario


def _with_vertex(world: Scenario, value: float) -> Scenario:
    lanelet = world.lanelets[2]
    left = np.array(lanelet.left_vertices, dtype=float)
    left[3, 0] = value
    lanelets = dict(world.lanelets)
    lanelets[2] = Lanelet(2, left, lanelet.right_vertices)
    return dataclasses.replace(world, lanelets=lanelets)


def _with_ego(world: Scenario, **values: float) -> Scenario:
    problem = next(iter(world.planning_problems.values()))
    initial = dataclasses.replace(problem.initial_state, **values)  # type: ignore[arg-type]
    return dataclasses.replace(world, planning_problems={1: PlanningProblem(1, initial, problem.goal_states)})


def test_the_test_road_is_plausible() -> None:
    assert list(implausibilities(scenario(), None, 0.1)) == []


def test_coordinates_at_the_bound_pass_and_just_past_it_fail() -> None:
    assert list(implausibilities(_with_vertex(scenario(), COORDINATE_BOUND), None, 0.1)) == []
    beyond = math.nextafter(COORDINATE_BOUND, math.inf)
    with pytest.raises(ImplausibleWorldError, match="lanelet 2 left_vertices: coordinate"):
        check_world(_with_vertex(scenario(), beyond), None, 0.1)


@pytest.mark.parametrize("value", [1e308, -1e308, math.inf, -math.inf, math.nan])
def test_absurd_vertices_are_named(value: float) -> None:
    with pytest.raises(ImplausibleWorldError, match=r"ZAM_Test-1_1_T-1 .*lanelet 2 left_vertices"):
        check_world(_with_vertex(scenario(), value), None, 0.1)


@pytest.mark.parametrize("dt", [TIME_STEP_RANGE[0], 0.1, TIME_STEP_RANGE[1]])
def test_time_steps_in_range_pass(dt: float) -> None:
    check_world(scenario(), None, dt)


@pytest.mark.parametrize(
    "dt",
    [
        1e300,
        1e-300,
        0.0,
        -0.1,
        math.nan,
        math.inf,
        math.nextafter(TIME_STEP_RANGE[1], math.inf),
        math.nextafter(TIME_STEP_RANGE[0], 0.0),
    ],
)
def test_time_steps_out_of_range_fail(dt: float) -> None:
    with pytest.raises(ImplausibleWorldError, match="simulation time step"):
        check_world(scenario(), None, dt)
    with pytest.raises(ImplausibleWorldError, match="scenario time step"):
        check_world(dataclasses.replace(scenario(), time_step=dt), None, 0.1)


def test_ego_and_obstacle_states_are_checked() -> None:
    with pytest.raises(ImplausibleWorldError, match="planning problem 1 initial state velocity"):
        check_world(_with_ego(scenario(), velocity=math.nextafter(SPEED_BOUND, math.inf)), None, 0.1)
    with pytest.raises(ImplausibleWorldError, match="planning problem 1 initial state orientation"):
        check_world(_with_ego(scenario(), orientation=math.nan), None, 0.1)
    check_world(_with_ego(scenario(), velocity=-SPEED_BOUND), None, 0.1)
    state = State(0, position=np.array([50.0, 1e300]), orientation=0.0, velocity=10.0)
    far = dataclasses.replace(
        scenario(), obstacles={7: Obstacle(7, "static", "car", Rectangle(4.0, 2.0), state)}
    )
    with pytest.raises(ImplausibleWorldError, match="obstacle 7 initial state position"):
        check_world(far, None, 0.1)
    huge = Obstacle(7, "static", "car", Rectangle(1e300, 2.0), State(0, position=np.array([50.0, 1.0])))
    with pytest.raises(ImplausibleWorldError, match="obstacle 7 shape: shape size"):
        check_world(dataclasses.replace(scenario(), obstacles={7: huge}), None, 0.1)


def test_many_reasons_are_cut_short() -> None:
    world = _with_vertex(dataclasses.replace(scenario(), time_step=math.nan), math.nan)
    with pytest.raises(ImplausibleWorldError, match=r"\(and more\)$"):
        check_world(world, None, math.inf)
