"""Oriented-box collision checks by the separating axis theorem, vectorised over many boxes.

Every traffic participant is a rectangle; checking the ego against all of them (or all agents
pairwise) is a handful of numpy operations per step instead of building shapely geometry.
Touching boxes count as colliding, as with shapely's ``intersects``.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

__all__ = [
    "box_circle_overlap",
    "box_corners",
    "box_overlap",
    "boxes_overlap",
    "pairwise_overlaps",
]

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]


def box_corners(
    x: npt.ArrayLike,
    y: npt.ArrayLike,
    heading: npt.ArrayLike,
    length: npt.ArrayLike,
    width: npt.ArrayLike,
) -> FloatArray:
    """Corners of oriented boxes, shape ``(..., 4, 2)``, counter-clockwise from front left.

    Examples
    --------
    >>> box_corners(0.0, 0.0, 0.0, 4.0, 2.0).round(6).tolist()
    [[2.0, 1.0], [-2.0, 1.0], [-2.0, -1.0], [2.0, -1.0]]
    """
    values = (np.asarray(v, dtype=float) for v in (x, y, heading, length, width))
    xs, ys, hs, ls, ws = np.broadcast_arrays(*values)
    cos, sin = np.cos(hs), np.sin(hs)
    signs = np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]])
    along = signs[:, 0] * (0.5 * ls)[..., None]
    across = signs[:, 1] * (0.5 * ws)[..., None]
    cx = xs[..., None] + along * cos[..., None] - across * sin[..., None]
    cy = ys[..., None] + along * sin[..., None] + across * cos[..., None]
    return np.stack([cx, cy], axis=-1)


def boxes_overlap(
    a: tuple[npt.ArrayLike, npt.ArrayLike, npt.ArrayLike, npt.ArrayLike, npt.ArrayLike],
    b: tuple[npt.ArrayLike, npt.ArrayLike, npt.ArrayLike, npt.ArrayLike, npt.ArrayLike],
) -> BoolArray:
    """Whether boxes ``a`` and ``b`` (each ``(x, y, heading, length, width)``) overlap, broadcast.

    Two rectangles are disjoint exactly when one of their four edge normals separates them.

    Examples
    --------
    >>> boxes_overlap((0.0, 0.0, 0.0, 4.0, 2.0), ([3.9, 4.1], 0.0, 0.0, 4.0, 2.0)).tolist()
    [True, False]
    """
    ax, ay, ah, al, aw = (np.asarray(v, dtype=float) for v in a)
    bx, by, bh, bl, bw = (np.asarray(v, dtype=float) for v in b)
    dx = bx - ax
    dy = by - ay
    ca, sa = np.cos(ah), np.sin(ah)
    cb, sb = np.cos(bh), np.sin(bh)
    # |cos| and |sin| of the relative heading give the projections of b's axes on a's and back.
    c = np.abs(ca * cb + sa * sb)
    s = np.abs(sa * cb - ca * sb)
    hal, haw, hbl, hbw = 0.5 * al, 0.5 * aw, 0.5 * bl, 0.5 * bw
    tol = 1e-12
    on_a_long = np.abs(dx * ca + dy * sa) <= hal + hbl * c + hbw * s + tol
    on_a_lat = np.abs(-dx * sa + dy * ca) <= haw + hbl * s + hbw * c + tol
    on_b_long = np.abs(dx * cb + dy * sb) <= hbl + hal * c + haw * s + tol
    on_b_lat = np.abs(-dx * sb + dy * cb) <= hbw + hal * s + haw * c + tol
    result: BoolArray = on_a_long & on_a_lat & on_b_long & on_b_lat
    return result


def box_overlap(
    a: tuple[float, float, float, float, float], b: tuple[float, float, float, float, float]
) -> bool:
    """`boxes_overlap` of one pair of boxes in plain floats: the ego and the few objects near it.

    Examples
    --------
    >>> box_overlap((0.0, 0.0, 0.0, 4.0, 2.0), (3.9, 0.0, 0.0, 4.0, 2.0))
    True
    """
    ax, ay, ah, al, aw = a
    bx, by, bh, bl, bw = b
    dx = bx - ax
    dy = by - ay
    ca, sa = math.cos(ah), math.sin(ah)
    cb, sb = math.cos(bh), math.sin(bh)
    c = abs(ca * cb + sa * sb)
    s = abs(sa * cb - ca * sb)
    hal, haw, hbl, hbw = 0.5 * al, 0.5 * aw, 0.5 * bl, 0.5 * bw
    tol = 1e-12
    return (
        abs(dx * ca + dy * sa) <= hal + hbl * c + hbw * s + tol
        and abs(-dx * sa + dy * ca) <= haw + hbl * s + hbw * c + tol
        and abs(dx * cb + dy * sb) <= hbl + hal * c + haw * s + tol
        and abs(-dx * sb + dy * cb) <= hbw + hal * s + haw * c + tol
    )


def box_circle_overlap(
    box: tuple[npt.ArrayLike, npt.ArrayLike, npt.ArrayLike, npt.ArrayLike, npt.ArrayLike],
    cx: npt.ArrayLike,
    cy: npt.ArrayLike,
    radius: npt.ArrayLike,
) -> BoolArray:
    """Whether a box and circles overlap: the circle's centre is within ``radius`` of the box."""
    bx, by, bh, bl, bw = (np.asarray(v, dtype=float) for v in box)
    dx = np.asarray(cx, dtype=float) - bx
    dy = np.asarray(cy, dtype=float) - by
    cos, sin = np.cos(bh), np.sin(bh)
    along = np.abs(dx * cos + dy * sin) - 0.5 * bl
    across = np.abs(-dx * sin + dy * cos) - 0.5 * bw
    outside = np.hypot(np.maximum(along, 0.0), np.maximum(across, 0.0))
    result: BoolArray = outside <= np.asarray(radius, dtype=float) + 1e-12
    return result


def pairwise_overlaps(
    x: FloatArray, y: FloatArray, heading: FloatArray, length: FloatArray, width: FloatArray
) -> npt.NDArray[np.int64]:
    """Index pairs ``(i, j)``, ``i < j``, of overlapping boxes among one set, shape ``(k, 2)``."""
    overlap = boxes_overlap(
        (x[:, None], y[:, None], heading[:, None], length[:, None], width[:, None]),
        (x[None, :], y[None, :], heading[None, :], length[None, :], width[None, :]),
    )
    i, j = np.nonzero(np.triu(overlap, k=1))
    return np.stack([i, j], axis=1).astype(np.int64)
