"""Closed loop: the simulator's tracking controller follows the planned legs into the spot."""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import replace

import numpy as np
import pytest

from arbitration import Behavior, PriorityArbitrator
from behaviors.planning import (
    Pose,
    clear_plans,
    exit_goal,
    parking_goal,
    parking_reached,
    plan_garage_exit,
    plan_parking,
)
from simulation.closed_loop import simulate
from tests.behaviors.planning.lots import (
    Lot,
    drive,
    entrance,
    garage_lot,
    parallel_lot,
    perpendicular_lot,
    world,
)

R_MIN = 0.5
"""Parking precision (m) the behavior asks for (its commitment ends within it)."""

HEADING_TOLERANCE = 0.15


@pytest.fixture(autouse=True)
def fresh_plans() -> Iterator[None]:
    clear_plans()
    yield
    clear_plans()


@pytest.mark.parametrize("name", ["paper_route", "emergency_in_parking"])
def test_built_in_scenarios_park_from_the_lot_entrance(name: str) -> None:
    sc, start = entrance(name)
    outcome = drive(sc, start, plan_parking, 60.0)
    assert outcome.collision == ()
    assert outcome.velocity == pytest.approx(0.0, abs=0.05)
    assert parking_reached(world(sc, outcome.final), R_MIN, HEADING_TOLERANCE)
    assert not outcome.reversed


@pytest.mark.parametrize(
    "lot",
    [
        pytest.param(perpendicular_lot(backwards=True), id="perpendicular-backwards"),
        pytest.param(parallel_lot(), id="parallel"),
    ],
)
def test_reverse_parking_is_followed_into_the_spot(lot: Lot) -> None:
    sc = lot.scenario
    outcome = drive(sc, lot.start, plan_parking, 90.0)
    assert outcome.collision == ()
    assert outcome.reversed
    assert parking_reached(world(sc, outcome.final), R_MIN, HEADING_TOLERANCE)


def test_leaving_the_garage_reaches_the_road() -> None:
    lot, route = garage_lot()
    outcome = drive(lot.scenario, lot.start, plan_garage_exit, 60.0, route=route)
    assert outcome.collision == ()
    assert outcome.reversed
    goal = exit_goal(world(lot.scenario, lot.start, route=route))
    assert goal is not None
    assert outcome.final.distance_to(goal) < R_MIN
    assert abs(math.remainder(outcome.final.heading - goal.heading, 2 * math.pi)) < HEADING_TOLERANCE


def test_simulate_runs_a_one_behavior_graph_into_the_paper_route_spot() -> None:
    """The same through the run loop: a graph of one always-invocable parking behavior whose
    command is the planner, the ego starting at the lot entrance (a copy of the problem)."""
    sc, start = entrance("paper_route")
    problem = next(iter(sc.planning_problems.values()))
    initial = replace(
        problem.initial_state,
        position=np.array([start.x, start.y]),
        orientation=start.heading,
        velocity=0.0,
    )
    at_entrance = replace(problem, initial_state=initial)
    root = PriorityArbitrator("ROOT")
    root.add(Behavior("ParkNearGoal", invocation=True, command=plan_parking), fallback=True)
    result = simulate(sc, root, lambda w: {}, duration=30.0, problem=at_entrance, stop_at_goal=False)
    assert result.outcome == "duration", result.message
    assert {tick.path for tick in result.ticks} == {("ROOT", "ParkNearGoal")}
    final = result.ticks[-1].ego
    goal = parking_goal(world(sc, Pose(final.x, final.y, final.heading)))
    assert goal is not None and math.hypot(final.x - goal.x, final.y - goal.y) < R_MIN
    assert abs(final.velocity) < 0.05
