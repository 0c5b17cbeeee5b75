"""Reeds-Shepp curves: every pair of poses is joined, ends exactly, lengths are plausible."""

from __future__ import annotations

import doctest
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import behaviors.planning.pose
import behaviors.planning.reeds_shepp
from behaviors.planning.pose import Pose, wrap_angle
from behaviors.planning.reeds_shepp import ReedsSheppPath, Segment, reeds_shepp_paths, sample, shortest

RADIUS = 5.0

coordinates = st.floats(-30.0, 30.0, allow_nan=False)
headings = st.floats(-math.pi, math.pi, allow_nan=False)
poses = st.builds(Pose, coordinates, coordinates, headings)


def test_doctests() -> None:
    assert doctest.testmod(behaviors.planning.reeds_shepp).failed == 0
    assert doctest.testmod(behaviors.planning.pose).failed == 0


@given(poses, poses)
def test_every_pair_of_poses_is_joined_exactly(start: Pose, goal: Pose) -> None:
    path = shortest(start, goal, RADIUS)
    end = path.end(start)
    assert end.distance_to(goal) < 1e-5
    assert abs(wrap_angle(end.heading - goal.heading)) < 1e-6
    assert path.length >= start.distance_to(goal) - 1e-6
    assert len(path.segments) <= 5


@given(poses, poses)
def test_the_shortest_length_is_symmetric(start: Pose, goal: Pose) -> None:
    there = shortest(start, goal, RADIUS).length
    back = shortest(goal, start, RADIUS).length
    assert there == pytest.approx(back, abs=1e-6)


@given(poses, poses)
def test_samples_are_dense_and_no_tighter_than_the_radius(start: Pose, goal: Pose) -> None:
    path = shortest(start, goal, RADIUS)
    s = sample(path, start, 0.2)
    step = np.hypot(np.diff(s.x), np.diff(s.y))
    assert np.all(step <= 0.2 + 1e-9)
    turn = np.abs(np.diff(s.heading))
    # on an arc of radius r the chord c and the turn t satisfy c = 2 r sin(t / 2)
    assert np.all(2.0 * np.sin(0.5 * turn) <= step / RADIUS + 1e-9)
    assert s.x[-1] == pytest.approx(goal.x, abs=1e-5)
    assert s.y[-1] == pytest.approx(goal.y, abs=1e-5)


def test_straight_ahead_and_straight_back() -> None:
    ahead = shortest(Pose(0.0, 0.0, 0.0), Pose(7.0, 0.0, 0.0), RADIUS)
    assert ahead.segments == (Segment(0, 7.0),)
    back = shortest(Pose(0.0, 0.0, 0.0), Pose(-4.0, 0.0, 0.0), RADIUS)
    assert back.segments == (Segment(0, -4.0),)
    assert back.reverse_length == 4.0


def test_a_half_turn_is_a_half_circle() -> None:
    path = shortest(Pose(0.0, 0.0, 0.0), Pose(0.0, 2 * RADIUS, math.pi), RADIUS)
    assert path.length == pytest.approx(math.pi * RADIUS)
    assert path.cusps == 0


def test_a_sideways_shift_needs_gear_changes() -> None:
    path = shortest(Pose(0.0, 0.0, 0.0), Pose(0.0, 1.0, 0.0), RADIUS)
    assert path.cusps >= 1
    assert path.reverse_length > 0


def test_cost_charges_reverse_and_cusps() -> None:
    path = ReedsSheppPath((Segment(0, 2.0), Segment(1, -3.0)), RADIUS)
    assert path.cost() == 5.0
    assert path.cost(reverse_factor=2.0, cusp_penalty=4.0) == 2.0 + 6.0 + 4.0


def test_candidates_come_shortest_first() -> None:
    found = reeds_shepp_paths(Pose(0.0, 0.0, 0.0), Pose(3.0, 4.0, 1.0), RADIUS)
    lengths = [p.length for p in found]
    assert lengths == sorted(lengths)
    assert len(found) > 1


def test_radius_must_be_positive() -> None:
    with pytest.raises(ValueError, match="radius"):
        reeds_shepp_paths(Pose(0.0, 0.0, 0.0), Pose(1.0, 0.0, 0.0), 0.0)
