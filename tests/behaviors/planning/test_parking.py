"""Planned parking and garage-leaving paths: feasible, collision-free, precise, kept across ticks."""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import replace

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from behaviors.planning import (
    NoGoalError,
    NoPathError,
    ParkingPath,
    PlannerParameters,
    Pose,
    clear_plans,
    garage_exit_plan,
    parking_goal,
    parking_lot,
    parking_plan,
    plan_garage_exit,
    plan_parking,
)
from behaviors.planning.lot import drivable_area
from behaviors.planning.occupancy import box_polygons
from scenario_library.commonroad.model import Scenario
from scenario_library.world import World
from tests.behaviors.planning.lots import (
    EGO_LENGTH,
    EGO_WIDTH,
    RADIUS,
    Lot,
    collides,
    entrance,
    garage_lot,
    inside,
    max_curvature,
    parallel_lot,
    perpendicular_lot,
    world,
)

POSITION_TOLERANCE = 0.3
HEADING_TOLERANCE = math.radians(5.0)


@pytest.fixture(autouse=True)
def fresh_plans() -> Iterator[None]:
    clear_plans()
    yield
    clear_plans()


def check(path: ParkingPath, w: World, sc: Scenario) -> None:
    """Everything a planned path must satisfy."""
    assert max_curvature(path) <= 1.0 / RADIUS + 1e-6
    for a, b in zip(path.legs, path.legs[1:], strict=False):
        assert np.allclose(a.positions[-1], b.positions[0])
        assert a.headings[-1] == pytest.approx(b.headings[0])
        assert a.direction != b.direction
    for leg in path.legs:
        steps = np.hypot(*np.diff(leg.positions, axis=0).T)
        assert np.all((steps > 0) & (steps < 0.25))
        assert np.all(np.abs(np.diff(np.unwrap(leg.headings))) < 0.25 / RADIUS)
        assert leg.velocities[-1] == 0.0
        assert np.all(np.sign(leg.velocities[:-1]) == leg.direction)
        top = 2.0 if leg.direction > 0 else 1.0
        assert np.all(np.abs(leg.velocities) <= top)
    assert not collides(path, sc)
    window = shapely.box(
        *shapely.MultiPoint([p for leg in path.legs for p in leg.positions]).buffer(10).bounds
    )
    first = path.legs[0]
    start = Pose(float(first.positions[0, 0]), float(first.positions[0, 1]), float(first.headings[0]))
    # the ego's own outline at the start counts as drivable (it may stand partly off the lane)
    own = box_polygons(start.x, start.y, start.heading, EGO_LENGTH, EGO_WIDTH)[0]
    assert inside(path, drivable_area(w, window, (start, path.goal)).union(own))
    distance, heading = path.end_error()
    assert distance <= POSITION_TOLERANCE
    assert heading <= HEADING_TOLERANCE


@pytest.mark.parametrize("name", ["paper_route", "emergency_in_parking"])
def test_built_in_lots_are_entered_nose_first(name: str) -> None:
    sc, start = entrance(name)
    w = world(sc, start)
    path = parking_plan(w)
    check(path, w, sc)
    assert not path.reverse
    goal = parking_goal(w)
    lot = parking_lot(w)
    assert goal is not None and lot is not None and lot.contains(shapely.Point(goal.x, goal.y))


@pytest.mark.parametrize(
    ("lot", "reverse"),
    [
        pytest.param(perpendicular_lot(backwards=False), False, id="perpendicular-nose-in"),
        pytest.param(perpendicular_lot(backwards=True), True, id="perpendicular-backwards"),
        pytest.param(parallel_lot(), True, id="parallel"),
    ],
)
def test_spots_are_reached_backwards_where_the_geometry_demands(lot: Lot, reverse: bool) -> None:
    w = world(lot.scenario, lot.start)
    path = parking_plan(w)
    check(path, w, lot.scenario)
    assert path.reverse == reverse
    if reverse:
        assert path.legs[-1].direction < 0 or path.legs[-2].direction < 0


def test_leaving_the_garage_backs_out_onto_the_road() -> None:
    lot, route = garage_lot()
    w = world(lot.scenario, lot.start, route=route)
    path = garage_exit_plan(w)
    check(path, w, lot.scenario)
    assert path.legs[0].direction < 0
    assert path.variant == "leave_garage"
    command = plan_garage_exit(w)
    assert command.reverse and command.variant.name == "leave_garage"


@pytest.mark.slow  # a long campaign: run with -m slow
@settings(max_examples=8, deadline=None)
@given(
    st.floats(-6.0, 4.0),
    st.floats(-1.5, 1.5),
    st.floats(-0.5, 0.5),
)
def test_any_start_in_the_aisle_finds_the_spot(along: float, lateral: float, turned: float) -> None:
    clear_plans()
    lot = perpendicular_lot(backwards=True)
    start = Pose(lot.start.x + 6.0 + along, lot.start.y + lateral, turned)
    w = world(lot.scenario, start)
    check(parking_plan(w), w, lot.scenario)


# --- the command across ticks ---------------------------------------------------------------


def test_the_command_is_the_current_leg_and_the_plan_is_kept() -> None:
    lot = perpendicular_lot(backwards=True)
    w = world(lot.scenario, lot.start)
    first = plan_parking(w)
    path = parking_plan(w)
    assert first.variant.name == "park"
    assert not first.reverse  # forward past the spot first
    assert np.allclose(first.positions[-1], path.legs[0].positions[-1])
    assert first.velocities[-1] == 0.0
    # a tick later, a little further along: the same plan, trimmed
    ahead = path.legs[0].positions[40]
    moved = world(lot.scenario, Pose(float(ahead[0]), float(ahead[1]), float(path.legs[0].headings[40])), 1.0)
    again = plan_parking(moved)
    assert parking_plan(moved) is path
    assert len(again.positions) < len(first.positions)
    # at rest at the cusp: the next leg, backwards
    cusp = path.legs[0].end
    there = world(lot.scenario, cusp)
    assert plan_parking(there).reverse
    assert parking_plan(there) is path


def test_a_deviation_of_more_than_a_metre_replans() -> None:
    lot = perpendicular_lot(backwards=False)
    w = world(lot.scenario, lot.start)
    path = parking_plan(w)
    nearby = world(lot.scenario, Pose(lot.start.x, lot.start.y + 0.5, 0.0))
    assert parking_plan(nearby) is path
    away = world(lot.scenario, Pose(lot.start.x, lot.start.y + 1.5, 0.0))
    assert parking_plan(away) is not path


def test_at_the_goal_the_command_holds() -> None:
    lot = perpendicular_lot(backwards=False)
    there = world(lot.scenario, lot.goal)
    command = plan_parking(there)
    assert np.all(command.velocities == 0.0)
    path = parking_plan(there)
    assert path.length < 0.05 and not path.reverse


def test_a_blocked_goal_names_start_and_goal() -> None:
    lot = perpendicular_lot(backwards=False)
    w = world(lot.scenario, lot.start)
    occupied = Pose(13.0, 16.5, math.pi / 2)  # a parked car's spot
    with pytest.raises(NoPathError, match=r"no path from \(3\.00, 10\.00.*\) to \(13\.00, 16\.50") as error:
        plan_parking(w, occupied)
    assert error.value.goal == occupied and "blocked" in str(error.value)


def test_a_goal_too_far_away_is_refused() -> None:
    lot = perpendicular_lot(backwards=False)
    w = world(lot.scenario, lot.start)
    with pytest.raises(NoPathError, match="farther apart"):
        plan_parking(w, Pose(500.0, 0.0, 0.0))


def test_without_a_goal_there_is_nothing_to_plan() -> None:
    lot = perpendicular_lot(backwards=False)
    w = world(lot.scenario, lot.start)
    with pytest.raises(NoGoalError):
        plan_parking(replace(w, problem=None))
    with pytest.raises(NoGoalError):
        plan_garage_exit(replace(w, route=None))


def test_the_planning_time_is_bounded() -> None:
    lot = parallel_lot()
    w = world(lot.scenario, lot.start)
    with pytest.raises(NoPathError, match="out of planning time"):
        plan_parking(w, parameters=PlannerParameters(time_budget=0.0))


def test_a_failed_plan_is_not_retried_from_the_same_place() -> None:
    lot = perpendicular_lot(backwards=False)
    w = world(lot.scenario, lot.start)
    occupied = Pose(13.0, 16.5, math.pi / 2)
    with pytest.raises(NoPathError) as first:
        plan_parking(w, occupied)
    with pytest.raises(NoPathError) as second:
        plan_parking(world(lot.scenario, lot.start.ahead(0.5)), occupied)
    assert second.value is first.value
    with pytest.raises(NoPathError) as elsewhere:
        plan_parking(world(lot.scenario, lot.start.ahead(2.0)), occupied)
    assert elsewhere.value is not first.value
