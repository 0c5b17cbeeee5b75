"""Physical plausibility of what a CommonRoad file describes, beyond what its schema says.

A well-formed file can still describe an absurd world: a coordinate typed 40000.0 for 40.0, a time
step of 1e-300 s, a trajectory that skips a step, bounds that cross. The reader warns about each
(``strict`` refuses it); the checks themselves live here, as functions of the values read.
"""

from __future__ import annotations

from collections.abc import Sequence
from itertools import pairwise

import numpy as np
import numpy.typing as npt

__all__ = [
    "MAX_COORDINATE",
    "MAX_TIME_STEP",
    "MIN_TIME_STEP",
    "crossing_segments",
    "time_step_break",
    "zero_lengths",
]

MAX_COORDINATE = 1e7
"""Largest plausible absolute coordinate or size in metres (10,000 km: any road on earth in a local
frame); beyond it, the geometry of a scenario (grids, polygons, distances) stops making sense."""

MIN_TIME_STEP = 1e-3
"""Smallest plausible ``timeStepSize`` in seconds (1 kHz)."""

MAX_TIME_STEP = 10.0
"""Largest plausible ``timeStepSize`` in seconds."""

_Array = npt.NDArray[np.float64]


def _orientation(p: _Array, q: _Array, r: _Array) -> _Array:
    """Sign of the turn p -> q -> r for rows of points: > 0 left, < 0 right, 0 collinear."""
    return np.sign((q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0]))


def crossing_segments(lefts: Sequence[_Array], rights: Sequence[_Array]) -> list[int | None]:
    """For each lanelet's bounds, the first ``i`` where the left bound's segment ``i`` properly
    crosses the right bound's segment ``i`` (their points ``i``, ``i + 1``), or ``None``.

    Bounds of a lanelet run side by side, point ``i`` of one opposite point ``i`` of the other; bounds
    that swap sides between two such pairs cross there. Touching (zero width, as where lanes merge)
    is no crossing. All lanelets are checked in one pass over their concatenated points; where
    coordinates so far out that the products overflow, no crossing is reported.

    Examples
    --------
    >>> left = np.array([[0.0, 3.0], [10.0, 3.0]])
    >>> beside, across = np.array([[0.0, 0.0], [10.0, 0.0]]), np.array([[0.0, 0.0], [10.0, 6.0]])
    >>> crossing_segments([left, left], [beside, across])
    [None, 0]
    """
    if not lefts:
        return []
    left, right = np.concatenate(lefts), np.concatenate(rights)
    a, b, c, d = left[:-1], left[1:], right[:-1], right[1:]
    with np.errstate(over="ignore", invalid="ignore"):  # beyond MAX_COORDINATE: warned about already
        crossing = (_orientation(a, b, c) * _orientation(a, b, d) < 0) & (
            _orientation(c, d, a) * _orientation(c, d, b) < 0
        )
    starts = np.cumsum([0] + [len(bound) for bound in lefts])
    crossing[starts[1:-1] - 1] = False  # the segment from one lanelet's last point to the next one's first
    result: list[int | None] = [None] * len(lefts)
    found = np.flatnonzero(crossing)
    for index in found[::-1].tolist():
        lanelet = int(np.searchsorted(starts, index, side="right")) - 1
        result[lanelet] = index - int(starts[lanelet])
    return result


def zero_lengths(centers: Sequence[_Array]) -> list[bool]:
    """For each centre line, whether it has no length (all its points equal).

    Examples
    --------
    >>> zero_lengths([np.array([[1.0, 2.0], [1.0, 2.0]]), np.array([[0.0, 0.0], [0.0, 1.0]])])
    [True, False]
    """
    if not centers:
        return []
    points = np.concatenate(centers)
    moves = (points[1:] != points[:-1]).any(axis=1)
    starts = np.cumsum([0] + [len(center) for center in centers])
    moves[starts[1:-1] - 1] = False
    counts = np.add.reduceat(np.append(moves, False), starts[:-1])
    return [not count for count in counts.tolist()]


def time_step_break(steps: Sequence[int]) -> tuple[int, str] | None:
    """Where a trajectory's time steps stop being sorted, unique and contiguous: the first index
    ``i`` where ``steps[i]`` goes back (``"unsorted"``), else where it repeats (``"repeated"``), else
    where it skips ahead (``"gap"``); ``None`` if every step follows its predecessor by one.

    Examples
    --------
    >>> time_step_break([1, 2, 3]) is None, time_step_break([1, 3, 2]), time_step_break([1, 3, 3])
    (True, (2, 'unsorted'), (2, 'repeated'))
    """
    if not steps or list(steps) == list(range(steps[0], steps[0] + len(steps))):
        return None
    differences = [b - a for a, b in pairwise(steps)]
    unsorted = [i for i, d in enumerate(differences) if d < 0]
    repeated = [i for i, d in enumerate(differences) if d == 0]
    gaps = [i for i, d in enumerate(differences) if d > 1]
    kind, indices = next(
        (k, found) for k, found in (("unsorted", unsorted), ("repeated", repeated), ("gap", gaps)) if found
    )
    return indices[0] + 1, kind
