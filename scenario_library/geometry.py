"""Polyline geometry on numpy arrays: arc length, projection, cutting and lateral offsets.

Lane bounds, center lines and corridor bounds are all polylines (``(N, 2)`` float arrays).
Everything the road network, routing and corridors need from them lives here, vectorised over
points so that locating thirty vehicles per simulation step stays cheap.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from scenario_library.errors import ScenarioLibraryError

FloatArray = npt.NDArray[np.float64]

__all__ = [
    "GeometryError",
    "Projection",
    "arc",
    "arc_lengths",
    "as_polyline",
    "concatenate",
    "curvature",
    "cut",
    "headings_at",
    "interpolate",
    "offset",
    "project",
    "straight",
]

_EPS = 1e-12


class GeometryError(ScenarioLibraryError, ValueError):
    """A polyline is unusable: fewer than two points, wrong shape or non-finite values."""


def as_polyline(points: npt.ArrayLike, name: str = "polyline") -> FloatArray:
    """Return ``points`` as a finite ``(N, 2)`` float array with N >= 2 and no repeated vertices.

    Examples
    --------
    >>> as_polyline([[0, 0], [0, 0], [1, 0]]).tolist()
    [[0.0, 0.0], [1.0, 0.0]]
    """
    array = np.asarray(points, dtype=np.float64)
    if array.ndim != 2 or array.shape[1] < 2:
        raise GeometryError(f"{name}: expected an (N, 2) array of points, got shape {array.shape}")
    array = array[:, :2]
    if not np.all(np.isfinite(array)):
        raise GeometryError(f"{name}: contains non-finite coordinates")
    if len(array) > 1:
        step = np.hypot(*np.diff(array, axis=0).T)
        array = array[np.concatenate(([True], step > 1e-9))]
    if len(array) < 2:
        raise GeometryError(f"{name}: needs at least two distinct points")
    return array


def arc_lengths(polyline: FloatArray) -> FloatArray:
    """Cumulative arc length at each vertex, starting at 0.

    Examples
    --------
    >>> arc_lengths(np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 5.0]])).tolist()
    [0.0, 5.0, 6.0]
    """
    steps = np.hypot(*np.diff(polyline, axis=0).T)
    return np.concatenate(([0.0], np.cumsum(steps)))


def interpolate(polyline: FloatArray, s: npt.ArrayLike, *, stations: FloatArray | None = None) -> FloatArray:
    """Points at arc lengths ``s`` (clipped to the polyline); shape ``(len(s), 2)`` or ``(2,)``.

    Examples
    --------
    >>> interpolate(np.array([[0.0, 0.0], [10.0, 0.0]]), 2.5).tolist()
    [2.5, 0.0]
    """
    if stations is None:
        stations = arc_lengths(polyline)
    # minimum/maximum rather than clip and stack: corridors interpolate two points at a time, where
    # the wrappers of those cost more than the arithmetic.
    s_array = np.minimum(np.maximum(np.asarray(s, dtype=np.float64), 0.0), stations[-1])
    points = np.empty((*s_array.shape, 2))
    points[..., 0] = np.interp(s_array, stations, polyline[:, 0])
    points[..., 1] = np.interp(s_array, stations, polyline[:, 1])
    return points


def headings_at(polyline: FloatArray, s: npt.ArrayLike) -> FloatArray:
    """Tangent direction (rad) of the segment containing each arc length ``s``.

    Examples
    --------
    >>> float(headings_at(np.array([[0.0, 0.0], [0.0, 5.0]]), 1.0))
    1.5707963267948966
    """
    stations = arc_lengths(polyline)
    s_array = np.asarray(s, dtype=np.float64)
    index = np.clip(np.searchsorted(stations, s_array, side="right") - 1, 0, len(polyline) - 2)
    delta = polyline[index + 1] - polyline[index]
    return np.arctan2(delta[..., 1], delta[..., 0])


def curvature(polyline: FloatArray) -> FloatArray:
    """Signed curvature (1/m, left turns > 0) at each vertex, from the turn between its segments.

    Examples
    --------
    >>> bend = arc([0.0, 0.0], 0.0, 20.0, np.pi / 2, step=1.0)
    >>> bool(np.allclose(curvature(bend)[1:-1], 1 / 20.0, rtol=1e-3))
    True
    """
    delta = np.diff(polyline, axis=0)
    heading = np.arctan2(delta[:, 1], delta[:, 0])
    turn = (np.diff(heading) + np.pi) % (2.0 * np.pi) - np.pi
    step = np.hypot(delta[:, 0], delta[:, 1])
    inner = turn / np.maximum((step[:-1] + step[1:]) / 2.0, _EPS)
    if len(inner) == 0:
        return np.zeros(len(polyline))
    return np.concatenate(([inner[0]], inner, [inner[-1]]))


@dataclass(frozen=True, slots=True)
class Projection:
    """Points projected onto a polyline: arc length, lateral offset (left > 0), tangent heading."""

    s: FloatArray
    d: FloatArray
    heading: FloatArray


def project(polyline: FloatArray, points: npt.ArrayLike, *, stations: FloatArray | None = None) -> Projection:
    """Project points onto the closest place of ``polyline`` (vectorised over points and segments).

    ``stations`` may pass the polyline's `arc_lengths` where the caller keeps them.

    Points beyond the ends are projected onto the extended first or last segment, so ``s`` may be
    negative or exceed the length there: a vehicle just past the end keeps a useful arc length.

    Examples
    --------
    >>> p = project(np.array([[0.0, 0.0], [10.0, 0.0]]), [[4.0, 1.5], [12.0, -1.0]])
    >>> p.s.tolist(), p.d.tolist()
    ([4.0, 12.0], [1.5, -1.0])
    """
    pts = np.atleast_2d(np.asarray(points, dtype=np.float64))[:, :2]
    start = polyline[:-1]
    delta = np.diff(polyline, axis=0)
    seg_len2 = np.maximum(np.einsum("ij,ij->i", delta, delta), _EPS)
    rel = pts[:, None, :] - start[None, :, :]
    t = np.einsum("nmk,mk->nm", rel, delta) / seg_len2
    t_clipped = np.minimum(np.maximum(t, 0.0), 1.0)
    closest = start[None, :, :] + t_clipped[..., None] * delta[None, :, :]
    dist2 = np.sum((pts[:, None, :] - closest) ** 2, axis=-1)
    best = np.argmin(dist2, axis=1)
    rows = np.arange(len(pts))
    t_best = t_clipped[rows, best]
    raw = t[rows, best]
    before = (best == 0) & (raw < 0.0)
    after = (best == len(delta) - 1) & (raw > 1.0)
    t_best = np.where(before | after, raw, t_best)
    seg = delta[best]
    seg_length = np.sqrt(seg_len2[best])
    if stations is None:
        stations = arc_lengths(polyline)
    s = stations[best] + t_best * seg_length
    foot = start[best] + t_best[:, None] * seg
    offset_vec = pts - foot
    cross = seg[:, 0] * offset_vec[:, 1] - seg[:, 1] * offset_vec[:, 0]
    d = cross / seg_length
    heading = np.arctan2(seg[:, 1], seg[:, 0])
    return Projection(s=s, d=d, heading=heading)


def cut(
    polyline: FloatArray, s_start: float, s_end: float, *, stations: FloatArray | None = None
) -> FloatArray:
    """Sub-polyline between arc lengths ``s_start`` and ``s_end`` (clipped), with exact end points.

    ``stations`` may pass the polyline's `arc_lengths` where the caller keeps them.

    Examples
    --------
    >>> cut(np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]]), 5.0, 15.0).tolist()
    [[5.0, 0.0], [10.0, 0.0], [10.0, 5.0]]
    """
    if stations is None:
        stations = arc_lengths(polyline)
    end = float(stations[-1])
    lo = min(max(float(s_start), 0.0), end)
    hi = min(max(float(s_end), 0.0), end)
    if hi - lo < 1e-9:
        raise GeometryError(f"cut: empty range [{s_start}, {s_end}] on a polyline of length {stations[-1]}")
    inner = polyline[(stations > lo + 1e-9) & (stations < hi - 1e-9)]
    ends = interpolate(polyline, np.array([lo, hi]), stations=stations)
    return np.vstack((ends[:1], inner, ends[1:]))


def concatenate(polylines: list[FloatArray]) -> FloatArray:
    """Join polylines end to start, dropping a joint vertex shared by consecutive pieces.

    Examples
    --------
    >>> concatenate([np.array([[0.0, 0.0], [1.0, 0.0]]), np.array([[1.0, 0.0], [2.0, 0.0]])]).shape
    (3, 2)
    """
    if not polylines:
        raise GeometryError("concatenate: no polylines")
    return as_polyline(np.vstack(polylines), "concatenated polyline")


def _vertex_normals(polyline: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Left unit normals at vertices (bisector of adjacent segments) and the miter scale factor."""
    delta = np.diff(polyline, axis=0)
    tangent = delta / np.maximum(np.hypot(*delta.T), _EPS)[:, None]
    vertex_tangent = np.vstack((tangent[:1], tangent[:-1] + tangent[1:], tangent[-1:]))
    norm = np.hypot(*vertex_tangent.T)
    vertex_tangent = vertex_tangent / np.maximum(norm, _EPS)[:, None]
    normal = np.stack((-vertex_tangent[:, 1], vertex_tangent[:, 0]), axis=1)
    cos_half = np.ones(len(polyline))
    cos_half[1:-1] = np.einsum("ij,ij->i", vertex_tangent[1:-1], tangent[1:])
    return normal, 1.0 / np.clip(cos_half, 0.5, 1.0)


def offset(polyline: FloatArray, distance: float) -> FloatArray:
    """Polyline shifted sideways by ``distance`` (left > 0), with mitred vertices.

    Exact for straight pieces and finely sampled arcs; derives lane bounds from a reference line.

    Examples
    --------
    >>> offset(np.array([[0.0, 0.0], [10.0, 0.0]]), 1.75).tolist()
    [[0.0, 1.75], [10.0, 1.75]]
    """
    normal, scale = _vertex_normals(polyline)
    return np.asarray(polyline + distance * scale[:, None] * normal, dtype=np.float64)


def straight(
    start: npt.ArrayLike,
    heading: float,
    length: float,
    step: float = 5.0,
    count: int | None = None,
) -> FloatArray:
    """Points of a straight piece from ``start`` in direction ``heading`` (rad).

    ``count`` segments if given, else as many as keep them at most ``step`` long.

    Examples
    --------
    >>> straight([0.0, 0.0], 0.0, 10.0, step=5.0).tolist()
    [[0.0, 0.0], [5.0, 0.0], [10.0, 0.0]]
    """
    if length <= 0.0:
        raise GeometryError(f"straight: length must be positive, got {length}")
    count = count if count is not None else max(1, int(np.ceil(length / step)))
    s = np.linspace(0.0, length, count + 1)
    origin = np.asarray(start, dtype=np.float64)
    direction = np.array([np.cos(heading), np.sin(heading)])
    return np.asarray(origin + s[:, None] * direction, dtype=np.float64)


def arc(
    start: npt.ArrayLike,
    heading: float,
    radius: float,
    angle: float,
    step: float = 1.0,
    count: int | None = None,
) -> FloatArray:
    """Points of a circular arc from ``start``; ``angle`` > 0 turns left, < 0 turns right.

    ``count`` segments if given, else as many as keep them at most ``step`` long.

    Examples
    --------
    >>> np.round(arc([0.0, 0.0], 0.0, 10.0, np.pi / 2)[-1], 9).tolist()
    [10.0, 10.0]
    """
    if radius <= 0.0 or angle == 0.0:
        raise GeometryError(f"arc: needs a positive radius and a non-zero angle: {radius}, {angle}")
    count = count if count is not None else max(2, int(np.ceil(radius * abs(angle) / step)))
    sign = np.sign(angle)
    origin = np.asarray(start, dtype=np.float64)
    center = origin + sign * radius * np.array([-np.sin(heading), np.cos(heading)])
    phi = heading - sign * np.pi / 2 + np.linspace(0.0, angle, count + 1)
    points = center + radius * np.stack((np.cos(phi), np.sin(phi)), axis=1)
    return np.asarray(points, dtype=np.float64)
