"""Which objects a path meets, where and when: the objects a corridor command must stop or follow for.

Every object is predicted at constant velocity (the environment model's prediction) and its oriented
box checked against the band the ego sweeps along a reference line. An object meets the path where
its box first touches that band: now (it is in the path) or later (it is predicted to enter it, as a
car cutting in or a pedestrian stepping onto the road). Followers, behind the ego and travelling its
way, are left out: a stop is never blamed for being hit from behind (as in RSS).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import shapely
from shapely.geometry.base import BaseGeometry

from scenario_library.geometry import FloatArray
from scenario_library.world import World

__all__ = [
    "FOLLOWER_HEADING",
    "PREDICTION_STEP",
    "PREFILTER_INSTANTS",
    "PathObject",
    "objects_on_path",
]

PREDICTION_STEP = 0.25
"""Spacing (s) of the predicted boxes checked against the path."""

PREFILTER_INSTANTS = 5
"""Instants over the horizon at which the pre-filter measures each object's distance to the line."""

FOLLOWER_HEADING = math.pi / 4
"""An object behind the ego heading within this (rad) of the ego's heading is a follower."""


@dataclass(frozen=True, slots=True)
class PathObject:
    """An object that meets the path: its row in ``world.objects``, when (s, 0 when it is in the path
    now) and where (the station, m along the reference line, of its box's nearest point then), and its
    speed along the path then (m/s, negative when it comes towards the ego)."""

    index: int
    object_id: int
    time: float
    station: float
    along_speed: float


_BANDS: dict[tuple[int, float], tuple[FloatArray, shapely.LineString, BaseGeometry]] = {}
"""Bands by reference line: a corridor keeps its (frozen) reference over many ticks."""


def _band(reference: FloatArray, half_width: float) -> tuple[shapely.LineString, BaseGeometry]:
    """The reference as a line and the band ``half_width`` either side of it, prepared (cached)."""
    key = (id(reference), half_width)
    found = _BANDS.get(key)
    if found is not None and found[0] is reference:
        return found[1], found[2]
    line = shapely.LineString(reference)
    band = line.buffer(half_width, cap_style="flat")
    shapely.prepare(band)
    if len(_BANDS) > 64:
        _BANDS.clear()
    if not reference.flags.writeable:  # only a frozen line can be recognised by identity
        _BANDS[key] = (reference, line, band)
    return line, band


def _corners(
    x: FloatArray, y: FloatArray, heading: FloatArray, length: FloatArray, width: FloatArray
) -> FloatArray:
    """Corners ``(..., 4, 2)`` of oriented boxes."""
    c, s = np.cos(heading)[..., None], np.sin(heading)[..., None]
    along = np.array([0.5, -0.5, -0.5, 0.5]) * length[..., None]
    across = np.array([0.5, 0.5, -0.5, -0.5]) * width[..., None]
    cx = x[..., None] + along * c - across * s
    cy = y[..., None] + along * s + across * c
    return np.stack([cx, cy], axis=-1)


def objects_on_path(
    world: World,
    reference: FloatArray,
    half_width: float,
    horizon: float,
    *,
    skip: npt.NDArray[np.bool_] | None = None,
) -> list[PathObject]:
    """The objects whose predicted box touches the band ``half_width`` either side of ``reference``
    within ``horizon`` seconds, closest station first.

    ``reference`` starts at the ego; a box reaching no further along it than the ego's front (or a
    follower's) does not count. ``skip`` marks objects the caller has accounted for already.
    """
    objects = world.objects
    if len(objects) == 0 or len(reference) < 2 or not horizon > 0:
        return []
    ego = world.ego
    line, band = _band(reference, half_width)
    length = float(line.length)
    # A sound pre-filter: an object's centre is checked against the line at a few instants; between
    # two of them it moves ``speed * step`` straight, so it comes no closer than half that less.
    speed = np.abs(objects.velocity)
    size = 0.5 * np.hypot(objects.length, objects.width)
    vx = objects.velocity * np.cos(objects.heading)
    vy = objects.velocity * np.sin(objects.heading)
    # First the bounding boxes: the box an object sweeps over the horizon (its centre moves on a
    # straight segment) against the band's; an object outside it cannot touch the band.
    lo_x, lo_y, hi_x, hi_y = line.bounds
    end_x, end_y = objects.x + vx * horizon, objects.y + vy * horizon
    reach = size + half_width
    boxed = (
        (np.maximum(objects.x, end_x) + reach >= lo_x)
        & (np.minimum(objects.x, end_x) - reach <= hi_x)
        & (np.maximum(objects.y, end_y) + reach >= lo_y)
        & (np.minimum(objects.y, end_y) - reach <= hi_y)
    )
    if skip is not None:
        boxed &= ~skip
    rows = np.flatnonzero(boxed)
    if len(rows) == 0:
        return []
    instants = np.linspace(0.0, horizon, PREFILTER_INSTANTS)
    px = objects.x[rows, None] + vx[rows, None] * instants[None, :]
    py = objects.y[rows, None] + vy[rows, None] * instants[None, :]
    closest = shapely.distance(line, shapely.points(px, py)).min(axis=1)
    slack = 0.5 * speed[rows] * (horizon / (PREFILTER_INSTANTS - 1))
    rows = rows[closest <= size[rows] + half_width + slack]
    if len(rows) == 0:
        return []
    cos_e, sin_e = math.cos(ego.heading), math.sin(ego.heading)
    behind = (objects.x[rows] - ego.x) * cos_e + (objects.y[rows] - ego.y) * sin_e < 0.0
    same_way = np.cos(objects.heading[rows] - ego.heading) > math.cos(FOLLOWER_HEADING)
    rows = rows[~(behind & same_way)]
    if len(rows) == 0:
        return []
    times = np.arange(0.0, horizon + 1e-9, PREDICTION_STEP)
    heading = objects.heading[rows][:, None]
    v = objects.velocity[rows][:, None]
    x = objects.x[rows][:, None] + v * np.cos(heading) * times[None, :]
    y = objects.y[rows][:, None] + v * np.sin(heading) * times[None, :]
    shape = x.shape
    corners = _corners(
        x,
        y,
        np.broadcast_to(heading, shape),
        np.broadcast_to(objects.length[rows][:, None], shape),
        np.broadcast_to(objects.width[rows][:, None], shape),
    )
    boxes = shapely.polygons(corners)
    touching = np.asarray(shapely.intersects(band, boxes), dtype=bool)
    front = 0.5 * ego.length
    found: list[PathObject] = []
    tangent = np.diff(reference, axis=0)
    ends = np.cumsum(np.hypot(tangent[:, 0], tangent[:, 1]))
    for position, (row, hits) in enumerate(zip(rows, touching, strict=True)):
        k_hits = np.flatnonzero(hits)
        if len(k_hits) == 0:
            continue
        k = int(k_hits[0])
        stations = shapely.line_locate_point(line, shapely.points(corners[position, k]))
        if float(stations.max()) <= front or float(stations.min()) >= length:
            continue
        station = float(stations.min())
        segment = min(int(np.searchsorted(ends, station)), len(tangent) - 1)
        direction = math.atan2(float(tangent[segment, 1]), float(tangent[segment, 0]))
        along = float(objects.velocity[row]) * math.cos(float(objects.heading[row]) - direction)
        found.append(PathObject(int(row), int(objects.ids[row]), float(times[k]), station, along))
    found.sort(key=lambda o: o.station)
    return found
