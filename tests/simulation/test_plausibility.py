"""Plausible worlds: every bound holds at its edge and fails just past it, NaN and inf included."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from scenario_library.commonroad.model import (
    Interval,
    Lanelet,
    LaneletSet,
    Obstacle,
    PlanningProblem,
    Rectangle,
    Scenario,
    State,
)
from simulation.plausibility import (
    COORDINATE_BOUND,
    SPEED_BOUND,
    TIME_STEP_RANGE,
    ImplausibleWorldError,
    _plain_states_plausible,
    _state,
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


_QUANTITY_VALUES = [
    0.0,
    -3.5,
    SPEED_BOUND,
    -SPEED_BOUND,
    math.nextafter(SPEED_BOUND, math.inf),
    math.nan,
    math.inf,
    -math.inf,
    None,
    Interval(0.0, 1.0),
    Interval(0.0, math.inf),
    np.float64(2.0),
]
_POSITIONS = [
    np.array([1.0, 2.0]),
    np.array([COORDINATE_BOUND, -COORDINATE_BOUND]),
    np.array([math.nextafter(COORDINATE_BOUND, math.inf), 0.0]),
    np.array([math.nan, 0.0]),
    np.array([0.0, -math.inf]),
    None,
    Rectangle(4.0, 2.0, np.array([1.0, 1.0])),
    Rectangle(4.0, 2.0, np.array([math.inf, 1.0])),
    LaneletSet((2,)),
]


@given(
    st.lists(
        st.tuples(
            st.sampled_from(range(len(_POSITIONS))),
            *(st.sampled_from(range(len(_QUANTITY_VALUES))) for _ in range(5)),
        ),
        max_size=6,
    )
)
@settings(max_examples=300, deadline=None)
def test_a_trajectory_checked_at_once_agrees_with_its_states_one_by_one(
    rows: list[tuple[int, int, int, int, int, int]],
) -> None:
    """The whole-trajectory check passes exactly the trajectories of plain states in which the
    per-state check finds nothing, and declines (sends to the per-state check) all others."""
    states = tuple(
        State(
            time_step=k + 1,
            position=_POSITIONS[p],
            orientation=_QUANTITY_VALUES[o],
            velocity=_QUANTITY_VALUES[v],
            acceleration=_QUANTITY_VALUES[a],
            yaw_rate=_QUANTITY_VALUES[y],
            steering_angle=_QUANTITY_VALUES[s],
        )
        for k, (p, o, v, a, y, s) in enumerate(rows)
    )
    reasons = [reason for state in states for reason in _state("state", state)]
    plain = all(
        (state.position is None or isinstance(state.position, np.ndarray))
        and all(
            type(getattr(state, name)) is float or getattr(state, name) is None
            for name in ("orientation", "velocity", "acceleration", "yaw_rate", "steering_angle")
        )
        for state in states
    )
    assert _plain_states_plausible(states) == (plain and not reasons)


@pytest.mark.parametrize(
    "field", ["position", "orientation", "velocity", "acceleration", "yaw_rate", "steering_angle"]
)
def test_each_odd_value_in_one_state_of_a_plain_trajectory_is_declined(field: str) -> None:
    """Every value the per-state check refuses, or that is not plain, in one state among plain
    ones: the whole-trajectory check declines; every other value passes."""
    plain = State(1, position=np.array([1.0, 2.0]), orientation=0.1, velocity=10.0)
    for value in _POSITIONS if field == "position" else _QUANTITY_VALUES:
        odd = dataclasses.replace(plain, time_step=2, **{field: value})  # type: ignore[arg-type]
        states = (plain, odd, dataclasses.replace(plain, time_step=3))
        refused = bool(list(_state("state", odd)))
        is_plain = value is None or type(value) is float or isinstance(value, np.ndarray)
        assert _plain_states_plausible(states) == (is_plain and not refused), (field, value)
