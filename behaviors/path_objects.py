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
import shapely

from scenario_library.geometry import FloatArray
from scenario_library.world import World

__all__ = [
    "FOLLOWER_HEADING",
    "PREDICTION_STEP",
    "PathObject",
    "objects_on_path",
]

PREDICTION_STEP = 0.25
"""Spacing (s) of the predicted boxes checked against the path."""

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
    world: World, reference: FloatArray, half_width: float, horizon: float
) -> list[PathObject]:
    """The objects whose predicted box touches the band ``half_width`` either side of ``reference``
    within ``horizon`` seconds, closest station first.

    ``reference`` starts at the ego; a box reaching no further along it than the ego's front (or a
    follower's) does not count.
    """
    objects = world.objects
    if len(objects) == 0 or len(reference) < 2 or not horizon > 0:
        return []
    ego = world.ego
    line = shapely.LineString(reference)
    band = line.buffer(half_width, cap_style="flat")
    shapely.prepare(band)
    length = float(line.length)
    # A sound pre-filter: only objects that can come within reach of the line in the horizon.
    speed = np.abs(objects.velocity)
    reach = shapely.distance(line, shapely.points(objects.x, objects.y))
    size = 0.5 * np.hypot(objects.length, objects.width)
    rows = np.flatnonzero(reach <= speed * horizon + size + half_width)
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
