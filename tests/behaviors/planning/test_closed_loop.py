"""Closed loop: the simulator's tracking controller follows the planned legs into the spot."""

from __future__ import annotations

import math
from collections.abc import Iterator

import pytest

from behaviors.planning import clear_plans, exit_goal, parking_reached, plan_garage_exit, plan_parking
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
