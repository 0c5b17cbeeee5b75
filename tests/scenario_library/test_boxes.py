"""Oriented-box checks agree with shapely on random box pairs."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given
from hypothesis import strategies as st

from scenario_library.boxes import (
    box_circle_overlap,
    box_corners,
    box_overlap,
    boxes_overlap,
    pairwise_overlaps,
)

coordinate = st.floats(-10.0, 10.0)
heading = st.floats(-math.pi, math.pi)
size = st.floats(0.2, 8.0)
box = st.tuples(coordinate, coordinate, heading, size, size)


def polygon(b: tuple[float, float, float, float, float]) -> shapely.Polygon:
    return shapely.Polygon(box_corners(*b))


@given(box, box)
def test_boxes_overlap_like_shapely(a: tuple[float, ...], b: tuple[float, ...]) -> None:
    pa, pb = polygon(a), polygon(b)  # type: ignore[arg-type]
    distance = pa.distance(pb)
    overlap = pa.intersection(pb).area
    if distance < 1e-7 and overlap < 1e-7:
        return  # touching within rounding: either answer is right
    assert bool(boxes_overlap(a, b)) == pa.intersects(pb)  # type: ignore[arg-type]


@given(box, box)
def test_one_pair_in_plain_floats_as_vectorised(a: tuple[float, ...], b: tuple[float, ...]) -> None:
    assert box_overlap(a, b) == bool(boxes_overlap(a, b))  # type: ignore[arg-type]


@given(box, coordinate, coordinate, st.floats(0.1, 3.0))
def test_box_circle_like_shapely(b: tuple[float, ...], x: float, y: float, r: float) -> None:
    pb = polygon(b)  # type: ignore[arg-type]
    gap = pb.distance(shapely.Point(x, y)) - r
    if abs(gap) < 1e-7:
        return
    assert bool(box_circle_overlap(b, x, y, r)) == (gap < 0)  # type: ignore[arg-type]


def test_corners_have_the_box_area() -> None:
    corners = box_corners(1.0, 2.0, 0.7, 4.5, 1.8)
    assert shapely.Polygon(corners).area == pytest.approx(4.5 * 1.8)


def test_pairwise_overlaps_lists_each_pair_once() -> None:
    x = np.array([0.0, 3.0, 20.0])
    zeros = np.zeros(3)
    pairs = pairwise_overlaps(x, zeros, zeros, np.full(3, 4.0), np.full(3, 2.0))
    assert pairs.tolist() == [[0, 1]]
