"""Yielding in a lot: the command stops short of a road user's predicted way, and only then."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from behaviors.planning.pose import Pose
from behaviors.planning.yielding import YIELD_MARGIN, yield_to_road_users
from scenario_library.commands import TrajectoryCommand
from scenario_library.world import Objects, World
from tests.behaviors.planning.lots import perpendicular_lot, world

AISLE = 10.0
"""The lot's aisle runs along y = 10 (`perpendicular_lot`)."""


def _along_aisle(start: float = 3.0, end: float = 35.0, speed: float = 1.5) -> TrajectoryCommand:
    xs = np.arange(start, end + 1e-9, 0.5)
    positions = np.column_stack([xs, np.full(len(xs), AISLE)])
    return TrajectoryCommand.of(positions, np.zeros(len(xs)), np.full(len(xs), speed))


def _with(w: World, *users: tuple[float, float, float, float, str]) -> World:
    """``w`` with only the road users ``(x, y, heading, speed, kind)`` (0.5 m pedestrians)."""
    n = len(users)
    return replace(
        w,
        objects=Objects(
            np.arange(1, n + 1),
            tuple(u[4] for u in users),
            tuple("pedestrian" for _ in users),
            np.array([u[0] for u in users], dtype=float),
            np.array([u[1] for u in users], dtype=float),
            np.array([u[2] for u in users], dtype=float),
            np.array([u[3] for u in users], dtype=float),
            np.full(n, 0.5),
            np.full(n, 0.5),
        ),
    )


def _ego_world() -> World:
    lot = perpendicular_lot(backwards=False)
    return world(lot.scenario, Pose(5.0, AISLE, 0.0), velocity=1.5)


def test_a_walker_crossing_ahead_is_waited_for_before_its_way() -> None:
    w = _with(_ego_world(), (20.0, AISLE - 4.0, math.pi / 2, 1.2, "pedestrian"))
    command = yield_to_road_users(w, _along_aisle())
    reach = 0.25 * math.sqrt(2) + 0.5 * w.ego.width + YIELD_MARGIN
    stop_front = float(command.positions[-1, 0]) + 0.5 * w.ego.length
    assert stop_front == pytest.approx(20.0 - reach - YIELD_MARGIN, abs=0.05)
    assert command.velocities[-1] == 0.0 and command.length < _along_aisle().length


def test_a_standing_walker_in_the_way_is_waited_for_one_beside_it_is_not() -> None:
    command = _along_aisle()
    in_way = yield_to_road_users(_with(_ego_world(), (25.0, AISLE, 0.0, 0.0, "pedestrian")), command)
    assert float(in_way.positions[-1, 0]) < 25.0 - 0.5 * 4.5 and in_way.velocities[-1] == 0.0
    beside = _with(_ego_world(), (25.0, AISLE + 5.0, 0.0, 0.0, "pedestrian"))
    assert yield_to_road_users(beside, command).length == pytest.approx(command.length)


def test_static_objects_and_road_users_behind_or_walking_away_are_no_reason_to_wait() -> None:
    command = _along_aisle()
    for user in [
        (25.0, AISLE, 0.0, 0.0, "static"),  # the path planner keeps clear of those
        (1.0, AISLE, math.pi, 1.2, "pedestrian"),  # behind, walking away
        (20.0, AISLE + 3.5, math.pi / 2, 1.2, "pedestrian"),  # beside the way, walking off it
    ]:
        assert yield_to_road_users(_with(_ego_world(), user), command).length == pytest.approx(command.length)


def test_a_conflict_the_ego_already_overlaps_is_cleared_not_stood_in() -> None:
    w = _with(_ego_world(), (5.5, AISLE - 1.5, math.pi / 2, 1.2, "pedestrian"))
    assert yield_to_road_users(w, _along_aisle()).length == pytest.approx(_along_aisle().length)


def test_at_the_yield_line_the_ego_is_held_where_it_is() -> None:
    w = _with(_ego_world(), (10.4, AISLE - 4.0, math.pi / 2, 1.2, "pedestrian"))
    command = yield_to_road_users(w, _along_aisle())
    assert float(command.positions[-1, 0]) == pytest.approx(w.ego.x, abs=0.05)
    assert command.velocities[-1] == 0.0
    held = yield_to_road_users(w, _along_aisle(start=w.ego.x))  # nothing of the path is left
    assert len(held.positions) == 2 and np.all(held.velocities == 0.0)
    assert held.positions[0] == pytest.approx([w.ego.x, AISLE])
