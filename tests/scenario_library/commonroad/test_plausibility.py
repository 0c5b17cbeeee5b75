"""Plausibility checks: crossing bounds, zero-length lanelets, broken time-step sequences."""

from __future__ import annotations

import numpy as np
import pytest

from scenario_library.commonroad.plausibility import crossing_segments, time_step_break, zero_lengths


def _bound(*points: tuple[float, float]) -> np.ndarray:
    return np.array(points, dtype=np.float64)


def test_bounds_side_by_side_do_not_cross() -> None:
    left, right = _bound((0, 3), (5, 3.5), (10, 3)), _bound((0, 0), (5, 0.5), (10, 0))
    assert crossing_segments([left], [right]) == [None]


def test_bounds_that_swap_sides_cross_in_that_segment() -> None:
    left, right = _bound((0, 3), (5, 3), (10, 3)), _bound((0, 0), (5, 0), (10, 6))
    assert crossing_segments([left], [right]) == [1]


@pytest.mark.parametrize(
    "right",
    [_bound((0, 3), (10, 0)), _bound((0, 0), (10, 3)), _bound((0, 3), (10, 3))],
    ids=["touching at the start", "touching at the end", "zero width throughout"],
)
def test_touching_is_no_crossing(right: np.ndarray) -> None:
    assert crossing_segments([_bound((0, 3), (10, 3))], [right]) == [None]


def test_lanelets_checked_together_do_not_cross_each_other() -> None:
    """The segment from one lanelet's last point to the next one's first is no segment of either."""
    first = (_bound((0, 3), (10, 3)), _bound((0, 0), (10, 0)))
    second = (_bound((10, 0), (0, 0)), _bound((10, 3), (0, 3)))  # driven the other way
    crossing = (_bound((0, 3), (10, 3)), _bound((0, 0), (10, 6)))
    lefts, rights = zip(first, second, crossing, strict=True)
    assert crossing_segments(list(lefts), list(rights)) == [None, None, 0]
    assert crossing_segments([], []) == []


def test_zero_length_centre_lines() -> None:
    still, moving = _bound((1, 1), (1, 1), (1, 1)), _bound((1, 1), (1, 1), (1, 2))
    assert zero_lengths([still, moving, still]) == [True, False, True]
    assert zero_lengths([]) == []


@pytest.mark.parametrize(
    ("steps", "expected"),
    [
        ([1, 2, 3], None),
        ([5], None),
        ([], None),
        ([1, 2, 4], (2, "gap")),
        ([1, 2, 2, 3], (2, "repeated")),
        ([1, 3, 2], (2, "unsorted")),
        ([1, 3, 3, 2], (3, "unsorted")),
        ([1, 3, 3], (2, "repeated")),
    ],
)
def test_time_step_breaks_are_found_and_named(steps: list[int], expected: tuple[int, str] | None) -> None:
    assert time_step_break(steps) == expected
