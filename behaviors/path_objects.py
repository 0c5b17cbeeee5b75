"""Which objects a path meets, where and when: the objects a corridor command must stop or follow for.

Every object is predicted at constant velocity (the environment model's prediction) and its oriented
box checked against the band the ego sweeps along a reference line. An object meets the path where
its box first touches that band: now (it is in the path) or later (it is predicted to enter it, as a
car cutting in or a pedestrian stepping onto the road). Followers, behind the ego and travelling its
way, are left out: a stop is never blamed for being hit from behind (as in RSS).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
import shapely
from shapely.geometry.base import BaseGeometry

from scenario_library.geometry import FloatArray
from scenario_library.world import IntArray, World

__all__ = [
    "FOLLOWER_HEADING",
    "PREDICTION_STEP",
    "PREFILTER_INSTANTS",
    "SWEEP_MARGIN",
    "PathObject",
    "objects_on_path",
    "objects_on_path_reference",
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


@dataclass(frozen=True, slots=True)
class _Band:
    """A reference line with its band and what every query reads off them, computed once."""

    reference: FloatArray
    line: shapely.LineString
    band: BaseGeometry
    bounds: tuple[float, float, float, float]
    band_bounds: tuple[float, float, float, float]
    length: float
    tangent: FloatArray
    ends: FloatArray


_BANDS: dict[tuple[int, float], _Band] = {}
"""Bands by reference line: a corridor keeps its (frozen) reference over many ticks."""


def _band(reference: FloatArray, half_width: float) -> _Band:
    """The reference as a line, the band ``half_width`` either side of it (prepared), its bounds,
    length, segment directions and segment end stations; cached for a frozen reference."""
    key = (id(reference), half_width)
    found = _BANDS.get(key)
    if found is not None and found.reference is reference:
        return found
    line = shapely.LineString(reference)
    band = line.buffer(half_width, cap_style="flat")
    shapely.prepare(band)
    tangent = np.diff(reference, axis=0)
    ends = np.cumsum(np.hypot(tangent[:, 0], tangent[:, 1]))
    lo_x, lo_y, hi_x, hi_y = line.bounds
    b_lo_x, b_lo_y, b_hi_x, b_hi_y = band.bounds
    made = _Band(
        reference,
        line,
        band,
        (lo_x, lo_y, hi_x, hi_y),
        (b_lo_x, b_lo_y, b_hi_x, b_hi_y),
        float(line.length),
        tangent,
        ends,
    )
    if len(_BANDS) > 64:
        _BANDS.clear()
    if not reference.flags.writeable:  # only a frozen line can be recognised by identity
        _BANDS[key] = made
    return made


@functools.lru_cache(maxsize=16)
def _times(horizon: float) -> FloatArray:
    """The instants (s) at which predicted boxes are checked (read-only)."""
    times = np.arange(0.0, horizon + 1e-9, PREDICTION_STEP)
    times.flags.writeable = False
    return times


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


def _in_bounds(
    world: World, band: _Band, half_width: float, horizon: float, skip: npt.NDArray[np.bool_] | None
) -> IntArray:
    """The objects whose centre's straight sweep over the horizon, widened by their size and the band's
    half width, overlaps the line's bounding box (and that ``skip`` does not mark)."""
    objects = world.objects
    size = 0.5 * np.hypot(objects.length, objects.width)
    vx = objects.velocity * np.cos(objects.heading)
    vy = objects.velocity * np.sin(objects.heading)
    lo_x, lo_y, hi_x, hi_y = band.bounds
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
    return np.flatnonzero(boxed)


def _not_followers(world: World, rows: IntArray) -> IntArray:
    """``rows`` without the followers: behind the ego and heading its way."""
    objects, ego = world.objects, world.ego
    cos_e, sin_e = math.cos(ego.heading), math.sin(ego.heading)
    behind = (objects.x[rows] - ego.x) * cos_e + (objects.y[rows] - ego.y) * sin_e < 0.0
    same_way = np.cos(objects.heading[rows] - ego.heading) > math.cos(FOLLOWER_HEADING)
    kept: IntArray = rows[~(behind & same_way)]
    return kept


def _meeting(
    world: World, band: _Band, rows: IntArray, horizon: float, *, boxed: bool = False
) -> list[PathObject]:
    """Of ``rows``, the objects whose predicted box touches the band, where and when they first do,
    closest station first: the exact check both the reference and the fast path end with.

    ``boxed`` (the fast path, finite values only) tests only the boxes whose bounding box meets the
    band's against the band itself: one whose bounding box lies beyond the band's on a side cannot
    touch it, which is how the intersection test itself starts, so the answers are the same.
    """
    objects = world.objects
    times = _times(horizon)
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
    if boxed:
        cx, cy = corners[..., 0], corners[..., 1]
        b_lo_x, b_lo_y, b_hi_x, b_hi_y = band.band_bounds
        near = (cx.max(axis=-1) >= b_lo_x) & (cx.min(axis=-1) <= b_hi_x)
        near &= (cy.max(axis=-1) >= b_lo_y) & (cy.min(axis=-1) <= b_hi_y)
        touching = np.zeros(shape, dtype=bool)
        if near.any():
            boxes = shapely.polygons(corners[near])
            touching[near] = np.asarray(shapely.intersects(band.band, boxes), dtype=bool)
    else:
        touching = np.asarray(shapely.intersects(band.band, shapely.polygons(corners)), dtype=bool)
    front = 0.5 * world.ego.length
    found: list[PathObject] = []
    tangent, ends, line, length = band.tangent, band.ends, band.line, band.length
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

    The fast path of `objects_on_path_reference`, with the same result: its pre-filter is the box an
    object sweeps over the horizon (one polygon per object instead of one per instant), tested
    against the band itself, and the reference's own pre-filters run in one pass over the tick's
    objects in plain floats (`_swept`). Objects with a non-finite pose, speed or size go the
    reference's way.
    """
    objects = world.objects
    if len(objects) == 0 or len(reference) < 2 or not horizon > 0:
        return []
    movers = _movers(world)
    if not movers.finite:
        return objects_on_path_reference(world, reference, half_width, horizon, skip=skip)
    band = _band(reference, half_width)
    rows, sweeps = _swept(world, movers, band, half_width, horizon, skip)
    if len(rows) == 0:
        return []
    rows = rows[np.asarray(shapely.intersects(band.band, sweeps), dtype=bool)]
    if len(rows) == 0:
        return []
    return _meeting(world, band, rows, horizon, boxed=True)


SWEEP_MARGIN = 1e-6
"""How much (m) the swept box is widened each way: far above the rounding of any box's corners."""


_BOUNDS_MARGIN = 1e-9
"""How much `_swept` widens the reach of `_in_bounds`, per metre of the coordinates, travel and size
involved (and 1e-9 m at least): its plain-float sizes and directions may differ from the array
functions' in the last bit, and a pre-filter may keep more, never fewer."""

_FOLLOWER_COS = math.cos(FOLLOWER_HEADING)


@dataclass(slots=True)
class _Movers:
    """This module's per-tick slot of a world: the objects' columns as plain floats, read by every
    `objects_on_path` call of the tick, and whether all of them are finite."""

    ready: bool = False
    finite: bool = True
    x: list[float] = field(default_factory=list)
    y: list[float] = field(default_factory=list)
    heading: list[float] = field(default_factory=list)
    velocity: list[float] = field(default_factory=list)
    length: list[float] = field(default_factory=list)
    width: list[float] = field(default_factory=list)


def _movers(world: World) -> _Movers:
    """The tick's `_Movers`, made on first use."""
    found = world.slot(_Movers)
    if not found.ready:
        objects = world.objects
        found.x, found.y = objects.x.tolist(), objects.y.tolist()
        found.heading, found.velocity = objects.heading.tolist(), objects.velocity.tolist()
        found.length, found.width = objects.length.tolist(), objects.width.tolist()
        found.finite = math.isfinite(
            sum(found.x)
            + sum(found.y)
            + sum(found.heading)
            + sum(found.velocity)
            + sum(found.length)
            + sum(found.width)
        )
        found.ready = True
    return found


def _same_way(heading: float, ego_heading: float) -> bool:
    """`_not_followers`'s heading test of one object, as its array cosine decides it."""
    cos = math.cos(heading - ego_heading)
    if abs(cos - _FOLLOWER_COS) > 1e-12:  # far from the threshold both cosines agree on the side
        return cos > _FOLLOWER_COS
    return bool(np.cos(np.array([heading]) - ego_heading)[0] > _FOLLOWER_COS)


def _swept(
    world: World,
    movers: _Movers,
    band: _Band,
    half_width: float,
    horizon: float,
    skip: npt.NDArray[np.bool_] | None,
) -> tuple[IntArray, npt.NDArray[np.object_]]:
    """The rows `_in_bounds` keeps (a few more within `_BOUNDS_MARGIN`) that are no followers
    (`_not_followers`) and whose swept box overlaps the band's bounding box, with those boxes as
    polygons. All values must be finite.

    An object moves along its heading at constant speed, so every predicted box is the box now
    shifted along the heading: all of them lie in the one box spanning the shift (widened by
    `SWEEP_MARGIN`), which is a sound pre-filter; a box whose corners all lie beyond one side of the
    band's bounding box cannot touch the band. A few objects a call: plain floats are quicker here
    than array operations.
    """
    lo_x, lo_y, hi_x, hi_y = band.bounds
    b_lo_x, b_lo_y, b_hi_x, b_hi_y = band.band_bounds
    last = float(_times(horizon)[-1])
    ego = world.ego
    ego_x, ego_y, ego_heading = ego.x, ego.y, ego.heading
    cos_e, sin_e = math.cos(ego_heading), math.sin(ego_heading)
    skipped = skip.tolist() if skip is not None else None
    kept: list[int] = []
    corners: list[list[tuple[float, float]]] = []
    for row, (x, y, heading, v, length, width) in enumerate(
        zip(movers.x, movers.y, movers.heading, movers.velocity, movers.length, movers.width, strict=True)
    ):
        if skipped is not None and skipped[row]:
            continue
        c, s = math.cos(heading), math.sin(heading)
        end_x, end_y = x + v * c * horizon, y + v * s * horizon
        size = 0.5 * math.hypot(length, width)
        travel = abs(v) * horizon
        # Relative too: the last bit of a far position or a long travel is more than a nanometre.
        reach = size + half_width + _BOUNDS_MARGIN * (1.0 + abs(x) + abs(y) + travel + size)
        if (
            max(x, end_x) + reach < lo_x
            or min(x, end_x) - reach > hi_x
            or max(y, end_y) + reach < lo_y
            or min(y, end_y) - reach > hi_y
        ):
            continue
        if (x - ego_x) * cos_e + (y - ego_y) * sin_e < 0.0 and _same_way(heading, ego_heading):
            continue  # a follower
        shift = v * last
        half = 0.5 * abs(length) + SWEEP_MARGIN
        ahead, back = max(shift, 0.0) + half, min(shift, 0.0) - half
        side = 0.5 * abs(width) + SWEEP_MARGIN
        ax, ay, bx, by = ahead * c, ahead * s, back * c, back * s
        sx, sy = side * s, side * c
        box = [
            (x + ax - sx, y + ay + sy),
            (x + bx - sx, y + by + sy),
            (x + bx + sx, y + by - sy),
            (x + ax + sx, y + ay - sy),
        ]
        xs, ys = [p[0] for p in box], [p[1] for p in box]
        if max(xs) < b_lo_x or min(xs) > b_hi_x or max(ys) < b_lo_y or min(ys) > b_hi_y:
            continue
        kept.append(row)
        corners.append(box)
    if not kept:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=object)
    sweeps: npt.NDArray[np.object_] = np.asarray(shapely.polygons(np.array(corners)), dtype=object)
    return np.array(kept, dtype=np.int64), sweeps


def objects_on_path_reference(
    world: World,
    reference: FloatArray,
    half_width: float,
    horizon: float,
    *,
    skip: npt.NDArray[np.bool_] | None = None,
) -> list[PathObject]:
    """`objects_on_path`, plainly: a few instants' centre distances to the line pre-filter the objects,
    then every predicted box of the rest is checked (agreement test: ``tests/behaviors``)."""
    objects = world.objects
    if len(objects) == 0 or len(reference) < 2 or not horizon > 0:
        return []
    band = _band(reference, half_width)
    rows = _in_bounds(world, band, half_width, horizon, skip)
    if len(rows) == 0:
        return []
    # A sound pre-filter: an object's centre is checked against the line at a few instants; between
    # two of them it moves ``speed * step`` straight, so it comes no closer than half that less.
    speed = np.abs(objects.velocity)
    size = 0.5 * np.hypot(objects.length, objects.width)
    vx = objects.velocity * np.cos(objects.heading)
    vy = objects.velocity * np.sin(objects.heading)
    instants = np.linspace(0.0, horizon, PREFILTER_INSTANTS)
    px = objects.x[rows, None] + vx[rows, None] * instants[None, :]
    py = objects.y[rows, None] + vy[rows, None] * instants[None, :]
    closest = shapely.distance(band.line, shapely.points(px, py)).min(axis=1)
    slack = 0.5 * speed[rows] * (horizon / (PREFILTER_INSTANTS - 1))
    rows = rows[closest <= size[rows] + half_width + slack]
    if len(rows) == 0:
        return []
    rows = _not_followers(world, rows)
    if len(rows) == 0:
        return []
    return _meeting(world, band, rows, horizon)
