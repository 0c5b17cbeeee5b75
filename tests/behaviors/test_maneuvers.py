"""What the corridor behaviors share: the objects a corridor command carries, and its open ends."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import shapely
from hypothesis import given
from hypothesis import strategies as st

from behaviors import maneuvers
from behaviors.maneuvers import objects_in
from scenario_library.world import EgoState, Objects
from tests.behaviors.planning import emergency_worlds as ew

EGO = (20.0, 1.75, 0.0, 15.0)


def _lane_area(lanes: int = 1) -> shapely.Polygon:
    return shapely.box(0.0, 0.0, 400.0, 3.5 * lanes)


def _line() -> np.ndarray:
    return np.column_stack([np.linspace(20.0, 220.0, 41), np.full(41, 1.75)])


def test_the_closest_object_in_the_corridor_is_the_acc_object() -> None:
    rows = [(7, "car", 60.0, 1.75, 0.0, 10.0), (8, "car", 90.0, 1.75, 0.0, 10.0)]
    found = objects_in(ew.world(ew.straight_road(2), EGO, rows), _lane_area(), reference=_line())
    assert [(o.object_id, o.acc) for o in found] == [(7, True), (8, False)]


def test_an_object_predicted_to_cut_in_is_an_acc_object_before_it_is_inside() -> None:
    # In the left lane, 25 m ahead, drifting right at about 1.6 m/s: in the ego's path within 3 s.
    cut_in = (9, "car", 45.0, 5.25, -0.12, 13.0)
    world = ew.world(ew.straight_road(2), EGO, [cut_in])
    found = objects_in(world, _lane_area(), reference=_line())
    assert [(o.object_id, o.acc) for o in found] == [(9, True)]
    assert objects_in(world, _lane_area()) == ()  # by the corridor alone it is not there yet
    parallel = (9, "car", 45.0, 5.25, 0.0, 13.0)  # keeps its lane: not an ACC object
    assert objects_in(ew.world(ew.straight_road(2), EGO, [parallel]), _lane_area(), reference=_line()) == ()


def test_a_pedestrian_stepping_into_the_path_is_an_acc_object() -> None:
    walker = (5, "pedestrian", 50.0, -1.0, math.pi / 2, 1.5)
    found = objects_in(
        ew.world(ew.straight_road(1, sidewalk=True), EGO, [walker]), _lane_area(), reference=_line()
    )
    assert [(o.object_id, o.acc) for o in found] == [(5, True)]


def test_a_lane_change_keeps_the_target_lanes_follower() -> None:
    follower = (6, "car", 5.0, 5.25, 0.0, 18.0)
    world = ew.world(ew.straight_road(2), EGO, [follower])
    both_lanes = _lane_area(2)
    assert objects_in(world, both_lanes) == ()
    kept = objects_in(world, both_lanes, followers=True)
    assert [(o.object_id, o.role, o.acc) for o in kept] == [(6, "following", False)]


_ALONG = st.one_of(
    st.sampled_from([0.0, -0.0, 5.0, -5.0, 30.0, math.nan, math.inf, -math.inf]), st.floats(-80.0, 80.0)
)


@given(
    st.lists(st.tuples(_ALONG, st.floats(-4.0, 4.0), st.booleans()), max_size=14),
    st.floats(-math.pi, math.pi),
)
def test_the_closest_objects_in_plain_floats_agree_with_the_reference(
    placed: list[tuple[float, float, bool]], yaw: float
) -> None:
    """Ahead and behind, ties (equal distances, zero of either sign), non-finite distances, more
    objects than a command takes: the same rows in the same order both ways."""
    n = len(placed)
    along = np.array([a for a, _, _ in placed], dtype=float)
    across = np.array([d for _, d, _ in placed], dtype=float)
    c, s = math.cos(yaw), math.sin(yaw)
    found = Objects(
        np.arange(1, n + 1, dtype=np.int64),
        ("agent",) * n,
        ("car",) * n,
        20.0 + along * c - across * s,
        1.75 + along * s + across * c,
        np.zeros(n),
        np.zeros(n),
        np.full(n, 4.5),
        np.full(n, 1.8),
    )
    world = dataclasses.replace(
        ew.world(ew.straight_road(2), EGO), objects=found, ego=EgoState(20.0, 1.75, yaw, 15.0)
    )
    inside = np.array([there for _, _, there in placed], dtype=bool)
    with np.errstate(invalid="ignore"):
        assert maneuvers._closest(world, inside) == maneuvers._closest_reference(world, inside)
        # A second command of the tick reads the slot.
        assert maneuvers._closest(world, ~inside) == maneuvers._closest_reference(world, ~inside)
