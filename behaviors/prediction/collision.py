"""Collision prediction for the last-resort maneuvers (paper III-C EmergencyStop, EvadeObject; III-D).

The ego is predicted along its current lane at its current speed and lateral offset (off the lanes:
on the circle its steering sets); every other road user at constant velocity, vehicles on a lane in
that lane's frame so that traffic in a bend keeps to its lane. Oriented boxes are checked at 0.1 s
samples for several ego motion profiles at once: constant speed (is a collision predicted, when,
with whom), braking at a grid of decelerations (which braking avoids it: comfortable, full, none)
and lateral evasion to either side while braking moderately (can it be evaded, to which side,
within the lanelets). Each option's expected damage is the impact speed squared, weighted by how
vulnerable the obstacle is, so that AVOID_COLLISION_IN_LAST_RESORT can pick the least harmful one.

Objects behind the ego that travel its way are left out: braking is never blamed for being hit
from behind by a follower (responsibility lies with the follower, as in RSS).

Most ticks predict no contact at all. So each object is first checked on its straight line,
widened by how far its lane can bend the prediction away (`_may_touch`, a sound pre-test), and
only objects that pass are predicted exactly; beyond the horizon only once a contact is found.
"""

from __future__ import annotations

import bisect
import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Literal, cast

import numpy as np
import numpy.typing as npt
import shapely

from behaviors.parameters import FRICTION_DECELERATION
from scenario_library.boxes import boxes_overlap
from scenario_library.corridor import lane_band, lane_sequence
from scenario_library.lane_frame import LaneFrame
from scenario_library.network import DRIVABLE_EXCLUDED_TYPES, RoadNetwork
from scenario_library.vehicle import BMW_320I, VehicleParameters
from scenario_library.world import Objects, World

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.int64]
_Boxes = tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]
"""Boxes over time: ``x, y, heading`` ``(n, k)`` and ``length, width`` ``(n,)``."""
Side = Literal["left", "right"]

__all__ = [
    "ASSESSMENT_STEP",
    "BRAKING_GRID",
    "DEFAULT_HORIZON",
    "DEFAULT_SEVERITY",
    "DRIVABLE_MARGIN",
    "EVADE_CLEARANCE",
    "EVADE_COMFORT_LATERAL_ACCELERATION",
    "EVADE_DECELERATION",
    "EVADE_MAX_CURVATURE",
    "EVADE_MAX_LATERAL_ACCELERATION",
    "EVADE_MIN_LENGTH",
    "EVADE_OFFSETS",
    "EVASION_RISK",
    "EVASION_SURFACE_EXCLUDED",
    "IMMINENT_DECELERATION",
    "IMMINENT_TTC",
    "IMPACT_RESOLUTION",
    "LANE_HEADING_TOLERANCE",
    "MAX_EXTENT",
    "SEVERITY",
    "WALKERS",
    "CollisionAssessment",
    "EgoPath",
    "Side",
    "assess_collision",
    "collision_outlook",
    "ego_path",
    "evasive_lateral",
    "evasive_length",
    "full_braking",
    "latest_assessment",
    "stopping_distance",
]

DEFAULT_HORIZON = 5.0
"""How far ahead (s) collisions are predicted at constant speed: the environment model's horizon."""

ASSESSMENT_STEP = 0.1
"""Spacing (s) of the sampled states: the simulator's step."""

MAX_EXTENT = 10.0
"""Braking profiles are followed until the ego stops at `IMMINENT_DECELERATION`, up to this (s)."""

IMMINENT_DECELERATION = 4.0
"""A collision is imminent when avoiding it by braking needs more than this (m/s^2).

Above the 3 m/s^2 that the lane behaviors brake with for comfort, with a margin so that ordinary
following (whose IDM may brake somewhat harder) is not taken for an emergency.
"""

IMPACT_RESOLUTION = 1e-9
"""Relative speeds (m/s) below this are no impact: far below what anything measures, and their
square (the damage) would underflow to zero while the impact speed itself did not."""

IMMINENT_TTC = 1.0
"""A collision predicted closer than this (s) is imminent whatever braking could still do."""

BRAKING_GRID = (0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0)
"""Decelerations (m/s^2) tried to find the least braking that avoids the collision; the vehicle's
full braking (`full_braking`) is always tried last."""

EVADE_DECELERATION = 3.0
"""Moderate braking (m/s^2) while evading: slows down without taking time from the lateral motion."""

EVADE_OFFSETS = (1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0)
"""Lateral offsets (m) tried to each side, smallest first; ego width plus margin (2.1 m) and a
full lane width lie in this range."""

EVADE_CLEARANCE = 0.5
"""Margin (m) around the ego box that an evasive path must keep free of every predicted object."""

EVADE_MAX_LATERAL_ACCELERATION = 8.0
"""Lateral acceleration (m/s^2) an evasive offset may take at most: near the friction limit."""

EVADE_COMFORT_LATERAL_ACCELERATION = 3.0
"""No evasive offset is stretched out more than this lateral acceleration (m/s^2) allows."""

EVADE_MAX_CURVATURE = 0.05
"""Curvature (1/m) an evasive path may take at most: a 20 m radius, which the steering (0.4 rad/s)
follows in time; at low speed this, not the lateral acceleration, keeps the offset trackable."""

EVADE_MIN_LENGTH = 5.0
"""Shortest distance (m) over which a lateral offset is driven."""

DRIVABLE_MARGIN = 0.2
"""Sideways margin (m) of the ego box that must also lie in the lanelets when evading."""

EVASION_RISK = 1.0
"""Damage charged to a successful evasion (severity-weighted (m/s)^2): leaving the lane on a
prediction is a risk of its own, so braking wins when both avoid the collision."""

LANE_HEADING_TOLERANCE = math.pi / 3
"""The ego follows its lane in the prediction only while heading within this (rad) of it."""

SEVERITY: Mapping[str, float] = {
    "pedestrian": 10.0,
    "bicycle": 8.0,
    "motorcycle": 5.0,
    "car": 1.0,
    "taxi": 1.0,
    "priorityVehicle": 1.0,
    "parkedVehicle": 1.0,
    "truck": 1.5,
    "bus": 1.5,
    "train": 3.0,
    "building": 2.0,
    "pillar": 2.0,
    "median_strip": 1.0,
    "constructionZone": 0.5,
    "roadBoundary": 0.5,
    "unknown": 1.0,
}
"""Weight of an impact by obstacle type: vulnerable road users highest, heavy or rigid ones above cars."""

DEFAULT_SEVERITY = 1.0
"""Weight of obstacle types not in `SEVERITY`."""

WALKERS: frozenset[str] = frozenset({"pedestrian", "bicycle"})
"""Obstacle types predicted straight on even on a lane: they cross it rather than follow it."""

EVASION_SURFACE_EXCLUDED: frozenset[str] = DRIVABLE_EXCLUDED_TYPES - {"parking"}
"""Lanelet types an evasion must not enter: a parking lot is drivable surface, a sidewalk is not."""

_PATH_STEP = 1.0
_LANE_SPEED = 0.5
_LANE_ALIGNMENT = math.pi / 4
_LANE_BUCKET = 50.0
_ARC_STEP = 0.5
_FOLLOWER_SPEED = 0.1
_ROUNDING = 1e-6


# --- the ego's predicted path ----------------------------------------------------------------------


@dataclass(frozen=True, slots=True, eq=False)
class EgoPath:
    """A predicted path: a line sampled from a vehicle's foot point onwards (see `ego_path`).

    ``points[i]`` lies ``stations[i]`` metres along the line; the vehicle sits ``d0`` to the left of
    it (negative: right) and heads ``slope`` (tan of the angle) off it. ``lanelet_ids`` are the
    lanelets the line follows (empty off the lanes). Objects' lanes use the same shape.
    """

    points: FloatArray
    stations: FloatArray
    headings: FloatArray
    d0: float
    slope: float
    lanelet_ids: tuple[int, ...]

    def pose(
        self, s: npt.ArrayLike, d: npt.ArrayLike | float = 0.0
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``x, y, heading`` at arc lengths ``s`` and lateral offsets ``d`` (left > 0), broadcast.

        Beyond its last point the line continues straight.
        """
        s_arr = np.asarray(s, dtype=np.float64)
        d_arr = np.asarray(d, dtype=np.float64)
        end = float(self.stations[-1])
        inside = np.minimum(s_arr, end)
        heading = np.interp(inside, self.stations, self.headings)
        x = np.interp(inside, self.stations, self.points[:, 0])
        y = np.interp(inside, self.stations, self.points[:, 1])
        if s_arr.size and float(s_arr.max()) > end:
            beyond = np.maximum(s_arr - end, 0.0)
            last = float(self.headings[-1])
            x = x + beyond * math.cos(last)
            y = y + beyond * math.sin(last)
        x = x - d_arr * np.sin(heading)
        y = y + d_arr * np.cos(heading)
        if heading.shape != x.shape:
            heading = heading + np.zeros(x.shape)
        return np.asarray(x), np.asarray(y), np.asarray(heading)


def _wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))


def _straight(x: float, y: float, heading: float, reach: float, slope: float) -> EgoPath:
    stations = np.array([0.0, max(reach, 1.0)])
    c, s = math.cos(heading), math.sin(heading)
    points = np.column_stack([x + c * stations, y + s * stations])
    return EgoPath(points, stations, np.full(2, heading), 0.0, slope, ())


@functools.lru_cache(maxsize=1024)
def _lane_columns(network: RoadNetwork, ids: tuple[int, ...]) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The lane's centre line (`lane_band`) as contiguous ``x`` and ``y`` columns with its arc
    lengths, for interpolation (read-only)."""
    band = lane_band(network, ids)
    centre, along = band.reference, band.reference_stations
    x, y = np.ascontiguousarray(centre[:, 0]), np.ascontiguousarray(centre[:, 1])
    x.flags.writeable = False
    y.flags.writeable = False
    return x, y, along


def _circle(x: float, y: float, heading: float, reach: float, curvature: float, slope: float) -> EgoPath:
    """A path turning at ``curvature`` (1/m, left > 0) for at most half a circle, then straight."""
    if abs(curvature) < 1e-4:
        return _straight(x, y, heading, reach, slope)
    count = max(math.ceil(reach / _ARC_STEP), 1) + 1
    stations = np.linspace(0.0, max(reach, 1.0), count)
    turning = np.minimum(stations, math.pi / abs(curvature))
    headings = heading + curvature * turning
    px = x + (np.sin(headings) - math.sin(heading)) / curvature + (stations - turning) * np.cos(headings)
    py = y - (np.cos(headings) - math.cos(heading)) / curvature + (stations - turning) * np.sin(headings)
    return EgoPath(np.column_stack([px, py]), stations, headings, 0.0, slope, ())


def ego_path(world: World, reach: float, vehicle: VehicleParameters = BMW_320I) -> EgoPath:
    """The ego's predicted path over ``reach`` metres from its centre.

    Driving forwards along a lane (centre in a drivable lanelet, heading within
    `LANE_HEADING_TOLERANCE` of it): the lane, following the route, at the ego's lateral offset.
    On the road but across its lane (reversing, or in an oncoming lane after evading): straight along
    the road's axis. Elsewhere (a parking lot, off the road, crosswise): on the circle its steering
    angle sets, for at most half a turn.
    """
    ego = world.ego
    where = world.lane_position
    backwards = ego.velocity < 0.0
    motion = ego.heading + (math.pi if backwards else 0.0)
    on_road = where is not None and where.inside and world.network.is_drivable(where.lanelet_id)
    if where is not None and on_road:
        off_lane = _wrap(ego.heading - where.heading)
        if not backwards and abs(off_lane) < LANE_HEADING_TOLERANCE:
            return _lane_path(world, reach)
        axis = where.heading if math.cos(motion - where.heading) >= 0 else where.heading + math.pi
        off = _wrap(motion - axis)
        if abs(off) < LANE_HEADING_TOLERANCE:
            return _straight(ego.x, ego.y, axis, reach, math.tan(off))
    limit = vehicle.max_curvature
    curvature = min(max(math.tan(ego.steering) / vehicle.wheelbase, -limit), limit)
    return _circle(ego.x, ego.y, motion, reach, -curvature if backwards else curvature, 0.0)


def _lane_path(world: World, reach: float) -> EgoPath:
    """The ego's lane ahead as a path (see `ego_path`)."""
    ego = world.ego
    where = world.lane_position
    assert where is not None
    ids = lane_sequence(world.network, where.lanelet_id, where.s + reach, world.route)
    centre_x, centre_y, along = _lane_columns(world.network, ids)
    end = float(along[-1])
    start = min(max(where.s, 0.0), end)
    stations = _samples(reach, max(math.ceil(reach / _PATH_STEP), 1) + 1)
    ahead = start + stations
    where_s = np.minimum(ahead, end)
    x = np.interp(where_s, along, centre_x)
    y = np.interp(where_s, along, centre_y)
    if float(ahead[-1]) > end:  # past the lane's end it runs straight on
        tail_heading = math.atan2(float(centre_y[-1] - centre_y[-2]), float(centre_x[-1] - centre_x[-2]))
        extra = np.maximum(ahead - end, 0.0)
        x = x + extra * math.cos(tail_heading)
        y = y + extra * math.sin(tail_heading)
    raw = np.arctan2(y[1:] - y[:-1], x[1:] - x[:-1])
    segment = np.empty(len(raw))
    segment[0] = raw[0]
    segment[1:] = raw[0] + ((raw[1:] - raw[:-1] + math.pi) % (2.0 * math.pi) - math.pi).cumsum()
    headings = np.empty(len(stations))
    headings[0], headings[-1] = segment[0], segment[-1]
    headings[1:-1] = 0.5 * (segment[:-1] + segment[1:])
    slope = math.tan(max(min(_wrap(ego.heading - float(headings[0])), 0.7), -0.7))
    return EgoPath(np.column_stack([x, y]), stations, headings, where.d, slope, ids)


def _samples(reach: float, count: int) -> FloatArray:
    """``np.linspace(0.0, reach, count)``, the same values without its fixed cost (a few µs a call)."""
    step = reach / (count - 1)
    if step == 0.0:
        return np.linspace(0.0, reach, count)
    stations = np.arange(count, dtype=np.float64) * step
    stations[-1] = reach
    return stations


# --- motion profiles -------------------------------------------------------------------------------


def full_braking(vehicle: VehicleParameters = BMW_320I) -> float:
    """Deceleration (m/s^2) of full braking: the friction limit, or the vehicle's bound if lower.

    The vehicle model accepts more (its acceleration bound is not a tyre promise), so neither
    "avoidable by braking" nor the emergency stop counts on more than `FRICTION_DECELERATION`.
    """
    return min(vehicle.acceleration_max, FRICTION_DECELERATION)


def stopping_distance(speed: float, deceleration: float) -> float:
    """Distance (m) to stand still from ``speed`` at a constant ``deceleration``."""
    return speed * speed / (2.0 * deceleration) if deceleration > 0 else math.inf


def _braking(speed: float, decelerations: FloatArray, times: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Distance travelled and speed, ``(m, k)``, braking at each deceleration from ``speed``."""
    a = decelerations[:, None]
    t_stop = np.where(a > 0, speed / np.maximum(a, 1e-12), np.inf)
    t = np.minimum(times[None, :], t_stop)
    travelled = speed * t - 0.5 * a * t * t
    velocity = np.maximum(speed - a * times[None, :], 0.0)
    return travelled, velocity


def evasive_length(speed: float, offset: float, available: float) -> float:
    """Distance (m) over which a lateral ``offset`` is driven: the ``available`` distance, kept
    between what the maximum and the comfortable evasive lateral acceleration allow, and never
    curving more than `EVADE_MAX_CURVATURE`."""
    shape = 5.7735 * abs(offset)  # peak second derivative of the quintic ramp, times its length^2
    shortest = max(
        speed * math.sqrt(shape / EVADE_MAX_LATERAL_ACCELERATION), math.sqrt(shape / EVADE_MAX_CURVATURE)
    )
    longest = max(speed * math.sqrt(shape / EVADE_COMFORT_LATERAL_ACCELERATION), shortest)
    return max(min(max(available, shortest), longest), EVADE_MIN_LENGTH)


def evasive_lateral(
    s: npt.ArrayLike, d0: float, offset: npt.ArrayLike, length: npt.ArrayLike, slope: float
) -> tuple[FloatArray, FloatArray]:
    """Lateral position and its slope along an evasive path, broadcast over ``s``, offsets, lengths.

    A quintic Hermite ramp from ``d0`` (leaving at ``slope``) to ``d0 + offset`` over ``length``,
    with zero slope and curvature at its end: steering starts and ends smoothly.
    """
    s_arr = np.asarray(s, dtype=np.float64)
    off = np.asarray(offset, dtype=np.float64)
    span = np.asarray(length, dtype=np.float64)
    u = np.clip(s_arr / span, 0.0, 1.0)
    u2, u3 = u * u, u * u * u
    ramp = u3 * (10.0 - 15.0 * u + 6.0 * u2)
    ramp_du = 30.0 * u2 * (1.0 - u) ** 2
    lead = u - 6.0 * u3 + 8.0 * u3 * u - 3.0 * u3 * u2
    lead_du = 1.0 - 18.0 * u2 + 32.0 * u3 - 15.0 * u2 * u2
    inside = (s_arr >= 0.0) & (s_arr <= span)
    lateral = d0 + off * ramp + slope * span * lead
    gradient = np.where(inside, (off * ramp_du + slope * span * lead_du) / span, 0.0)
    return np.asarray(lateral), np.asarray(gradient)


# --- objects and box checks ------------------------------------------------------------------------


@dataclass(frozen=True, slots=True, eq=False)
class _Objects:
    """The objects that matter with their predicted poses ``(n, k)``; speeds ``(n,)`` are held."""

    ids: npt.NDArray[np.int64]
    types: tuple[str, ...]
    x: FloatArray
    y: FloatArray
    heading: FloatArray
    length: FloatArray
    width: FloatArray
    speed: FloatArray

    @property
    def boxes(self) -> _Boxes:
        """The predicted boxes, for `_hits`."""
        return self.x, self.y, self.heading, self.length, self.width

    @property
    def severity(self) -> FloatArray:
        """Impact weight per object (`SEVERITY`): needed only where a contact is found."""
        return np.array([SEVERITY.get(t, DEFAULT_SEVERITY) for t in self.types], dtype=np.float64)


def _relevant(
    world: World, path: EgoPath, extent: float, lateral_reach: float, slack: float
) -> npt.NDArray[np.intp]:
    """Indices of objects that could meet the ego: near its reach, and not a follower behind it.

    ``slack`` (m) is how far a prediction may stray beyond its travel (`_deviation` over ``extent``):
    offsets carried round a lane's bends, starts off the object's position.
    """
    objects = world.objects
    if len(objects) == 0:
        return np.zeros(0, dtype=np.intp)
    ego = world.ego
    motion = float(path.headings[0])
    c, s = math.cos(motion), math.sin(motion)
    dx, dy = objects.x - ego.x, objects.y - ego.y
    along = dx * c + dy * s
    same_way = np.cos(objects.heading - motion) > 0.0
    follower = (along < -0.5 * ego.length) & same_way & (objects.velocity > _FOLLOWER_SPEED)
    # Anywhere within its travel: lane-following predictions may bend away from the straight line.
    radius = 0.5 * np.hypot(objects.length, objects.width) + np.abs(objects.velocity) * extent + slack
    lo_x, hi_x = objects.x - radius, objects.x + radius
    lo_y, hi_y = objects.y - radius, objects.y + radius
    grow = 0.5 * math.hypot(ego.length, ego.width) + lateral_reach
    px, py = path.points[:, 0], path.points[:, 1]
    near = (
        (hi_x >= px.min() - grow)
        & (lo_x <= px.max() + grow)
        & (hi_y >= py.min() - grow)
        & (lo_y <= py.max() + grow)
    )
    kept: npt.NDArray[np.intp] = (near & ~follower).nonzero()[0]
    return kept


def _along_lane_frame(
    world: World,
    index: npt.NDArray[np.intp],
    movers: npt.NDArray[np.intp],
    times: FloatArray,
    out: tuple[FloatArray, FloatArray, FloatArray],
) -> bool:
    """Lane-following predictions from the simulator's lane frame, where the world has one.

    The frame already places every object on its lanes; of several, the one its heading matches
    best. Lanes there chain lanelets along their first successor. Fills ``out`` (rows ``movers``) and
    says whether the frame was there to do it.
    """
    frame, on = world.lanes, world.object_lanes
    if frame is None or on is None:
        return False
    objects = world.objects
    wanted = index[movers]
    row_of = np.full(len(objects), -1, dtype=np.intp)  # object -> its row in ``out`` (-1: not wanted)
    row_of[wanted] = movers
    pick = (row_of[on.point] >= 0).nonzero()[0]
    if len(pick) == 0:
        return True
    point, lane, station, lateral = on.point[pick], on.lane[pick], on.station[pick], on.offset[pick]
    off = (objects.heading[point] - frame.heading(station, lane) + math.pi) % (2.0 * math.pi) - math.pi
    order = np.lexsort((np.abs(lateral), np.abs(off), point))
    first = np.ones(len(order), dtype=bool)
    first[1:] = point[order][1:] != point[order][:-1]
    best = order[first]
    drivable = _drivable_frame_lanelets(world.network, frame)[frame.lanelet_at(station[best])]
    keep = best[(np.abs(off[best]) < _LANE_ALIGNMENT) & drivable]
    if len(keep) == 0:
        return True
    rows = row_of[point[keep]]
    v = objects.velocity[point[keep]][:, None]
    dh = off[keep][:, None]
    along = station[keep][:, None] + v * np.cos(dh) * times
    across = lateral[keep][:, None] + v * np.sin(dh) * times
    lanes = np.repeat(lane[keep][:, None], len(times), axis=1)
    px, py, ph = frame.pose(along, lanes, across)
    x, y, heading = out
    x[rows], y[rows] = px, py
    heading[rows] = ph + dh
    return True


@functools.lru_cache(maxsize=64)
def _drivable_frame_lanelets(network: RoadNetwork, frame: LaneFrame) -> BoolArray:
    """Per lanelet of the frame (``frame.lanelet_ids``), whether it is drivable (read-only)."""
    drivable = np.array([network.is_drivable(lid) for lid in frame.lanelet_ids], dtype=bool)
    drivable.flags.writeable = False
    return drivable


@functools.lru_cache(maxsize=4096)
def _drivable_lanelet(network: RoadNetwork, lanelet_id: int) -> bool:
    return network.is_drivable(lanelet_id)


@functools.lru_cache(maxsize=1024)
def _object_lane(network: RoadNetwork, lanelet_id: int, length: float) -> EgoPath:
    """The lane an object drives along: successors while there is exactly one, ``length`` metres."""
    ids = [lanelet_id]
    covered = network.length(lanelet_id)
    while covered < length:
        following = network.successors(ids[-1])
        if len(following) != 1 or following[0] in ids:
            break  # a branch: which way it goes is unknown, so it carries straight on from here
        ids.append(following[0])
        covered += network.length(following[0])
    band = lane_band(network, tuple(ids))
    centre, along = band.reference, band.reference_stations
    steps = np.diff(centre, axis=0)
    raw = np.arctan2(steps[:, 1], steps[:, 0])
    turns = (np.diff(raw) + math.pi) % (2.0 * math.pi) - math.pi
    segment = raw[0] + np.concatenate(([0.0], np.cumsum(turns)))
    headings = np.concatenate(([segment[0]], 0.5 * (segment[:-1] + segment[1:]), [segment[-1]]))
    return EgoPath(centre, along, headings, 0.0, 0.0, tuple(ids))


def _predicted(world: World, index: npt.NDArray[np.intp], times: FloatArray, extent: float) -> _Objects:
    """Constant-velocity predictions at ``times``; a vehicle driving along a lane keeps to it.

    Constant velocity in the lane's frame (speed along it and across it held): on straight lanes
    exactly the straight-line prediction, on curves it does not cut through the neighbouring lanes.
    Objects at branches carry straight on from the branch; walkers and standing objects go straight.
    ``extent`` (s) is the longest horizon predicted for this tick: lanes off the map are looked up
    that far whatever ``times`` asks for, so that predictions at the same time are the same.
    """
    objects = world.objects
    speed = objects.velocity[index]
    heading = np.repeat(objects.heading[index, None], len(times), axis=1)
    x, y = _straight_on(objects, index, times)
    types = tuple(objects.obstacle_types[i] for i in index.tolist())
    network = world.network
    movers = _may_follow_lanes(types, speed).nonzero()[0]
    out = (x, y, heading)
    if len(movers) and not _along_lane_frame(world, index, movers, times, out) and len(network):
        found = network.locate_many(
            np.column_stack([objects.x[index[movers]], objects.y[index[movers]]]),
            objects.heading[index[movers]],
        )
        offset = (objects.heading[index[movers]] - found.heading + math.pi) % (2.0 * math.pi) - math.pi
        reach = found.s + np.abs(speed[movers]) * extent
        buckets = _LANE_BUCKET * np.ceil(reach / _LANE_BUCKET)
        along_lane = found.inside & (np.abs(offset) < _LANE_ALIGNMENT)
        keys: dict[tuple[int, float], list[int]] = {}
        for q in along_lane.nonzero()[0].tolist():
            keys.setdefault((int(found.lanelet_id[q]), float(buckets[q])), []).append(q)
        groups = [
            (_object_lane(network, lanelet, bucket), members)
            for (lanelet, bucket), members in keys.items()
            if _drivable_lanelet(network, lanelet)
        ]
        for lane, members in groups:
            q_idx = np.array(members)
            rows = movers[q_idx]
            v = speed[rows][:, None]
            along = found.s[q_idx][:, None] + v * np.cos(offset[q_idx])[:, None] * times[None, :]
            lateral = found.d[q_idx][:, None] + v * np.sin(offset[q_idx])[:, None] * times[None, :]
            px, py, ph = lane.pose(along, lateral)
            x[rows], y[rows] = px, py
            heading[rows] = ph + offset[q_idx][:, None]
    return _Objects(
        ids=objects.ids[index],
        types=types,
        x=x,
        y=y,
        heading=heading,
        length=objects.length[index],
        width=objects.width[index],
        speed=speed,
    )


def _straight_on(
    objects: Objects, index: npt.NDArray[np.intp] | None, times: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Positions ``(n, k)`` of the objects ``index`` (all: ``None``) keeping their velocity straight on."""
    x, y, heading, speed = objects.x, objects.y, objects.heading, objects.velocity
    if index is not None:
        x, y, heading, speed = x[index], y[index], heading[index], speed[index]
    along_x = x[:, None] + (speed * np.cos(heading))[:, None] * times
    along_y = y[:, None] + (speed * np.sin(heading))[:, None] * times
    return along_x, along_y


def _may_follow_lanes(types: tuple[str, ...], speed: FloatArray) -> BoolArray:
    """Which objects `_predicted` tries to keep to a lane: vehicles that move (the rest go straight)."""
    moving: BoolArray = (np.abs(speed) > _LANE_SPEED) & _vehicles(types)
    return moving


@functools.lru_cache(maxsize=256)
def _vehicles(types: tuple[str, ...]) -> BoolArray:
    """Which of ``types`` are no walkers (read-only): the simulator keeps one tuple for many ticks."""
    vehicle = np.array([t not in WALKERS for t in types], dtype=bool)
    vehicle.flags.writeable = False
    return vehicle


def _may_touch(
    world: World,
    times: FloatArray,
    ego_poses: tuple[FloatArray, FloatArray, FloatArray],
    ego_size: tuple[float, float],
) -> BoolArray:
    """Which objects the ego at ``ego_poses`` (``x, y, heading`` at ``times``) may touch, ``(n,)``.

    A sound pre-test for the cruise check, which then needs the exact predictions of these only.
    Each object is taken on its straight line; `_deviations` bounds how far (``shift``) and how much
    turned (``turn``) its exact prediction can be from there. So the exact box lies within the
    straight one grown by ``shift + turn * r`` (``r`` its half diagonal: a box turned by ``turn``
    about its centre moves its points at most ``turn * r``), and its bounding circle within the
    straight one grown by ``shift``. Both are checked as `_hits` checks the exact ones, circles first.
    """
    objects = world.objects
    touch = np.zeros(len(objects), dtype=bool)
    bounds = _deviations(world, float(times[-1]))
    if bounds is None:
        return ~touch
    shift, turn = bounds
    x, y = _straight_on(objects, None, times)
    ex, ey, eh = ego_poses
    half_diagonal = 0.5 * np.hypot(objects.length, objects.width)
    reach = 0.5 * math.hypot(*ego_size) + half_diagonal + (shift + _ROUNDING)
    dx, dy = x - ex, y - ey
    i, j = (dx * dx + dy * dy <= (reach * reach)[:, None]).nonzero()
    if len(i) == 0:
        return touch
    grow = 2.0 * (shift[i] + turn[i] * half_diagonal[i] + _ROUNDING)
    overlap = boxes_overlap(
        (ex[j], ey[j], eh[j], ego_size[0], ego_size[1]),
        (x[i, j], y[i, j], objects.heading[i], objects.length[i] + grow, objects.width[i] + grow),
    )
    touch[i[overlap]] = True
    return touch


_TURN_SLACK = 1e-9
"""Added (rad) to a lane's turn taken as a difference of running sums: far above their rounding."""

_STATION_SLACK = 1e-6
"""Added (m) to how far along its lane a prediction can get: far above the rounding of its stations."""


_FEW_LANE_POINTS = 32
"""Up to this many located lane points, `_deviations` works in plain floats (cheaper than numpy)."""


def _deviations(world: World, horizon: float) -> tuple[FloatArray, FloatArray] | None:
    """`_deviations_reference` for the few lane points of a tick, in plain floats: the same
    arithmetic element by element (and numpy's ``hypot`` in one call), so the same bounds.
    Agreement test: ``tests/behaviors/prediction/test_collision.py``."""
    frame, on = world.lanes, world.object_lanes
    if frame is None or on is None:
        return None
    count = len(on.point)
    if count == 0 or count > _FEW_LANE_POINTS:
        return _deviations_reference(world, horizon)
    objects = world.objects
    stations, xs, ys, cos_k, sin_k, tail, first, last, running = _frame_lists(frame)
    points, lanes = on.point.tolist(), on.lane.tolist()
    located, offsets = on.station.tolist(), on.offset.tolist()
    ox, oy, velocity = objects.x.tolist(), objects.y.tolist(), objects.velocity.tolist()
    dx: list[float] = []
    dy: list[float] = []
    spans: list[tuple[float, float]] = []
    for p, lane, station, offset in zip(points, lanes, located, offsets, strict=True):
        low, high = first[lane], last[lane]
        k = bisect.bisect_right(tail, station, low, high)  # clamped to the lane's segments
        along = station - stations[k]
        dx.append(xs[k] + along * cos_k[k] - offset * sin_k[k] - ox[p])
        dy.append(ys[k] + along * sin_k[k] + offset * cos_k[k] - oy[p])
        travel = abs(velocity[p]) * horizon
        lo = bisect.bisect_right(tail, station - travel - _STATION_SLACK, low, high)
        hi = bisect.bisect_right(tail, station + travel + _STATION_SLACK, low, high)
        spans.append((running[hi] - running[lo] + _TURN_SLACK, abs(offset) + 2.0 * travel))
    off_start = np.hypot(np.array(dx), np.array(dy)).tolist()
    bounds = [start + reach * turned for start, (turned, reach) in zip(off_start, spans, strict=True)]
    if not math.isfinite(sum(bounds)):  # none is negative: finite exactly when all are
        return None  # as `_deviation`'s bound: not finite, so nothing is ruled out
    shift = [0.0] * len(objects)
    turn = [0.0] * len(objects)
    for p, bound, (turned, _) in zip(points, bounds, spans, strict=True):
        if bound > shift[p]:
            shift[p] = bound
        if turned > turn[p]:
            turn[p] = turned
    follows = _may_follow_lanes(objects.obstacle_types, objects.velocity).tolist()
    return (
        np.array([value if kept else 0.0 for value, kept in zip(shift, follows, strict=True)]),
        np.array([value if kept else 0.0 for value, kept in zip(turn, follows, strict=True)]),
    )


_Floats = list[float]
_FrameLists = tuple[_Floats, _Floats, _Floats, _Floats, _Floats, _Floats, list[int], list[int], _Floats]


@functools.lru_cache(maxsize=64)
def _frame_lists(frame: LaneFrame) -> _FrameLists:
    """The frame's columns `_deviations` reads, as plain lists: stations, segment start points,
    their cosines and sines (numpy's), and `_turn_sums`."""
    running, tail, first, last = _turn_sums(frame)
    return (
        frame.stations.tolist(),
        frame.points[:, 0].tolist(),
        frame.points[:, 1].tolist(),
        np.cos(frame.segment_heading).tolist(),  # as `LaneFrame.pose` has them
        np.sin(frame.segment_heading).tolist(),
        tail.tolist(),
        first.tolist(),
        last.tolist(),
        running.tolist(),
    )


def _deviations_reference(world: World, horizon: float) -> tuple[FloatArray, FloatArray] | None:
    """`_deviation` per object, ``(n,)`` each: the same bound, but each object's own, over the
    segments its prediction can reach within ``horizon``; ``None`` without a lane frame or where a
    bound is not finite (no bound).

    Objects `_predicted` takes straight on (walkers, standing ones) deviate by nothing. A vehicle
    keeps to one of its lanes of the frame at most: its bound is the worst over its lane points.
    On a lane point at station ``s`` its prediction's station stays within ``|v| * horizon`` of
    ``s``, so only the turns between the segments there count (`_deviation` takes the lane's whole
    turn): the same argument, on the part of the lane it can drive.
    """
    frame, on = world.lanes, world.object_lanes
    if frame is None or on is None:
        return None
    objects = world.objects
    shift = np.zeros(len(objects))
    turn = np.zeros(len(objects))
    if len(on.point) == 0:
        return shift, turn
    point, lane, station, offset = on.point, on.lane, on.station, on.offset
    start_x, start_y, _ = frame.pose(station, lane, offset)
    off_start = np.hypot(start_x - objects.x[point], start_y - objects.y[point])
    travel = np.abs(objects.velocity[point]) * horizon
    running, tail, first, last = _turn_sums(frame)
    lo = tail.searchsorted(station - travel - _STATION_SLACK, side="right")
    hi = tail.searchsorted(station + travel + _STATION_SLACK, side="right")
    lo = np.minimum(np.maximum(lo, first[lane]), last[lane])
    hi = np.minimum(np.maximum(hi, first[lane]), last[lane])
    turned = running[hi] - running[lo] + _TURN_SLACK
    bound = off_start + (np.abs(offset) + 2.0 * travel) * turned
    if not math.isfinite(float(bound.sum())):
        return None  # as `_deviation`'s bound: not finite, so nothing is ruled out
    np.maximum.at(shift, point, bound)
    np.maximum.at(turn, point, turned)
    follows = _may_follow_lanes(objects.obstacle_types, objects.velocity)
    shift *= follows
    turn *= follows
    return shift, turn


@functools.lru_cache(maxsize=64)
def _turn_sums(frame: LaneFrame) -> tuple[FloatArray, FloatArray, IntArray, IntArray]:
    """The frame's running sum of the absolute heading changes from segment to segment (entry ``k``:
    up to segment ``k``), its stations without the first (for `LaneFrame.pose`'s segment look-up),
    and each lane's first and last segment (read-only)."""
    change = np.abs((np.diff(frame.segment_heading) + math.pi) % (2.0 * math.pi) - math.pi)
    running = np.concatenate(([0.0], np.cumsum(change)))
    tail = np.ascontiguousarray(frame.stations[1:])
    first = frame.lane_first_vertex.copy()
    last = frame.lane_last_vertex - 1
    for array in (running, tail, first, last):
        array.flags.writeable = False
    return running, tail, first, last


def _deviation(world: World, horizon: float) -> tuple[float, float]:
    """How far (m) and how much turned (rad) `_predicted` can take any object from its straight line.

    Within ``horizon`` (s). Walkers and standing objects go straight. Vehicles may follow a lane of
    the lane frame (without a frame, lanes of the map: no bound is derived for those, inf). A lane
    of the frame is a chain of straight segments; a prediction holds the speed along and across it,
    and takes the heading of its segment plus its start's heading off the lane. Within a segment it
    moves as the straight line does, turned by the lane's turn since its start: that pulls it away
    at most at ``|v| * turn`` (``|R(a) - I| = 2 |sin(a / 2)| <= |a|``, and turns add up). Onto the
    next segment its lateral offset ``d`` jumps round by the turn there: at most ``|d| * turn``,
    with ``|d|`` growing at most at ``|v|``. It starts at the frame's pose of its located station
    and offset, which can be off the object's position (beyond a lane's end). Any of an object's
    lanes may be the one it keeps to: the worst of all of them counts, each with its whole turn.
    """
    frame, on = world.lanes, world.object_lanes
    if frame is None or on is None:
        return math.inf, math.inf
    if len(on.point) == 0:
        return 0.0, 0.0
    objects = world.objects
    start_x, start_y, _ = frame.pose(on.station, on.lane, on.offset)
    off_start = np.hypot(start_x - objects.x[on.point], start_y - objects.y[on.point])
    travel = np.abs(objects.velocity[on.point]) * horizon
    turn = _lane_turning(frame)[on.lane]
    shift = off_start + (np.abs(on.offset) + 2.0 * travel) * turn
    return float(shift.max()), float(turn.max())


@functools.lru_cache(maxsize=64)
def _lane_turning(frame: LaneFrame) -> FloatArray:
    """Per lane of the frame, the sum of the absolute heading changes between its segments (rad)."""
    turning = np.zeros(frame.lane_count)
    for lane in range(frame.lane_count):
        heading = frame.segment_heading[
            int(frame.lane_first_vertex[lane]) : int(frame.lane_last_vertex[lane])
        ]
        turning[lane] = np.abs((np.diff(heading) + math.pi) % (2.0 * math.pi) - math.pi).sum()
    turning.flags.writeable = False
    return turning


def _hits(ego: _Boxes, objects: _Boxes) -> BoolArray:
    """Overlap of the ego's boxes (``m`` profiles) with every object's, ``(m, n, k)``.

    Bounding circles first: the exact oriented-box test runs only where they meet.
    """
    return _hits_among(ego, objects, _near(ego, objects))


def _near(ego: _Boxes, objects: _Boxes) -> npt.NDArray[np.intp]:
    """The objects `_hits` checks for the profiles ``ego``: with one profile all of them (the circle
    test is cheaper than a box test before it), with more those that come near the box around all
    ego poses of some step (the rest are done with)."""
    x, y, _, length, width = ego
    ox, oy, _, ol, ow = objects
    some = np.arange(len(ol))
    if x.shape[0] > 1 and len(ol):
        grow = float((0.5 * np.hypot(length, width)).max())
        lo_x, hi_x = x.min(axis=0) - grow, x.max(axis=0) + grow
        lo_y, hi_y = y.min(axis=0) - grow, y.max(axis=0) + grow
        r = (0.5 * np.hypot(ol, ow))[:, None]
        near = (ox + r >= lo_x) & (ox - r <= hi_x) & (oy + r >= lo_y) & (oy - r <= hi_y)
        some = near.any(axis=1).nonzero()[0]
    return some


def _hits_among(ego: _Boxes, objects: _Boxes, some: npt.NDArray[np.intp]) -> BoolArray:
    """`_hits` of the objects ``some`` (every other one touches nothing). Each profile's row is
    decided by its own poses alone, so rows of one set of profiles can be checked apart given the
    same ``some`` (`_Pending` does)."""
    x, y, heading, length, width = ego
    ox, oy, oh, ol, ow = objects
    m, k = x.shape
    n = len(ol)
    result = np.zeros((m, n, k), dtype=bool)
    if n == 0 or m == 0 or len(some) == 0:
        return result
    ego_radius = 0.5 * np.hypot(length, width)
    radius = 0.5 * np.hypot(ol, ow)
    dx = ox[some][None, :, :] - x[:, None, :]
    dy = oy[some][None, :, :] - y[:, None, :]
    reach = ego_radius[:, None] + radius[some][None, :]
    close = dx * dx + dy * dy <= (reach * reach)[:, :, None]
    p, q, j = close.nonzero()
    if len(p) == 0:
        return result
    i = some[q]
    result[p, i, j] = boxes_overlap(
        (x[p, j], y[p, j], heading[p, j], length[p], width[p]),
        (ox[i, j], oy[i, j], oh[i, j], ol[i], ow[i]),
    )
    return result


def _first_contact(
    hits: BoolArray, speed: FloatArray, heading: FloatArray, obj: _Objects
) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp], FloatArray, FloatArray]:
    """Per profile: first contact step (``k`` if none), partner (-1), impact speed and damage there.

    The partner is the most damaging object touched at that step; impact speed is the magnitude of
    the relative velocity of ego and partner.
    """
    m, _, k = hits.shape
    any_hit = cast(BoolArray, hits.any(axis=1))
    collides = cast(BoolArray, any_hit.any(axis=1))
    if not collides.any():
        return np.full(m, k, dtype=np.intp), np.full(m, -1, dtype=np.intp), np.zeros(m), np.zeros(m)
    step = np.where(collides, any_hit.argmax(axis=1), k)
    at = np.minimum(step, k - 1)
    rows = np.arange(m)
    touched = hits[rows, :, at] & collides[:, None]
    v, h = speed[rows, at], heading[rows, at]
    # Velocity along the predicted heading: the prediction holds each object's speed.
    object_heading = obj.heading[:, at].T
    ovx, ovy = obj.speed * np.cos(object_heading), obj.speed * np.sin(object_heading)
    rel = np.hypot(v[:, None] * np.cos(h)[:, None] - ovx, v[:, None] * np.sin(h)[:, None] - ovy)
    rel = np.where(rel < IMPACT_RESOLUTION, 0.0, rel)
    harm = np.where(touched, obj.severity[None, :] * rel * rel, -1.0)
    best = harm.argmax(axis=1)
    partner = np.where(collides, best, -1)
    impact = np.where(collides, rel[rows, best], 0.0)
    damage = np.where(collides, harm[rows, best], 0.0)
    return step, partner, impact, damage


# --- the assessment --------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class CollisionAssessment:
    """What the last-resort maneuvers need to know about the predicted collision, if any.

    ``time_to_collision`` (s) is when the ego, keeping its speed along its lane, first touches an
    object's predicted box (``inf``: no contact within the horizon); ``object_id`` and
    ``obstacle_type`` name that object. ``required_deceleration`` (m/s^2) is the least braking found
    that avoids every predicted contact (0 without a collision, ``inf`` if not even full braking
    does). ``imminent``: comfortable braking cannot avoid it (``required_deceleration`` above
    `IMMINENT_DECELERATION`, or ``time_to_collision`` below `IMMINENT_TTC`). ``avoidable_by_braking``:
    full braking (`full_braking`, friction-limited) avoids it. ``evadable``: a lateral offset to
    ``evade_side`` avoids it with `EVADE_CLEARANCE` to spare, within the lanelets, braking moderately;
    ``evadable_left`` / ``evadable_right`` per side. ``evade_side``, ``evade_offset`` (m, left > 0)
    and ``evade_length`` (m) describe the best drivable evasive path (even when it does not fully
    avoid the collision; ``None``/0 when there is none). ``damage_stop`` and ``damage_evade`` are the
    expected damage of EmergencyStop and EvadeObject (severity times impact speed squared;
    ``inf`` for an infeasible option), ``impact_speed_stop`` / ``impact_speed_evade`` (m/s) the
    relative speeds at their first contact (0 if none).
    """

    time_to_collision: float = math.inf
    object_id: int | None = None
    obstacle_type: str | None = None
    required_deceleration: float = 0.0
    imminent: bool = False
    avoidable_by_braking: bool = True
    evadable: bool = False
    evadable_left: bool = False
    evadable_right: bool = False
    evade_side: Side | None = None
    evade_offset: float = 0.0
    evade_length: float = 0.0
    damage_stop: float = 0.0
    damage_evade: float = math.inf
    impact_speed_stop: float = 0.0
    impact_speed_evade: float = 0.0
    horizon: float = DEFAULT_HORIZON

    @property
    def collision_predicted(self) -> bool:
        """Whether a contact is predicted within the horizon at constant speed."""
        return math.isfinite(self.time_to_collision)


def _drivable(network: RoadNetwork, x: FloatArray, y: FloatArray) -> BoolArray:
    """Which points lie in (or on the border of) a lanelet a car may evade onto."""
    inside = np.zeros(x.shape, dtype=bool)
    if len(network) == 0 or x.size == 0:
        return inside
    area = shapely.box(float(x.min()), float(y.min()), float(x.max()), float(y.max()))
    for lid in network.lanelets_intersecting(area):
        if EVASION_SURFACE_EXCLUDED.intersection(network.types(lid)):
            continue
        pending = ~inside
        if not pending.any():
            break
        inside[pending] = shapely.intersects_xy(network.polygon(lid), x[pending], y[pending])
    return inside


def _corners(x: FloatArray, y: FloatArray, heading: FloatArray, length: float, width: float) -> FloatArray:
    """Corners ``(..., 4, 2)`` of boxes at the given poses."""
    c, s = np.cos(heading)[..., None], np.sin(heading)[..., None]
    along = np.array([0.5, -0.5, -0.5, 0.5]) * length
    across = np.array([0.5, 0.5, -0.5, -0.5]) * width
    cx = x[..., None] + along * c - across * s
    cy = y[..., None] + along * s + across * c
    return np.stack([cx, cy], axis=-1)


def assess_collision(
    world: World,
    horizon: float = DEFAULT_HORIZON,
    *,
    step: float = ASSESSMENT_STEP,
    vehicle: VehicleParameters = BMW_320I,
) -> CollisionAssessment:
    """Predict the ego's first collision and how braking and evading would fare (module docstring).

    The result is kept in the world's slot for the tick, so the situation and the commands share it.
    """
    slot = world.slot(_Assessments)
    key = (horizon, step, vehicle)
    found = slot.by_parameters.get(key)
    if found is None:
        started: CollisionAssessment | _Braked | None = slot.pending.pop(key, None)
        if started is None:
            started = _assess_braking(world, horizon, step, vehicle)
        found = slot.by_parameters[key] = _finished(started)
    return found


def collision_outlook(world: World) -> tuple[float, bool, bool]:
    """The default assessment's time to collision (``inf``: none), whether the collision is
    imminent, and whether it is imminent and evadable: what the situation reads every tick.

    Whether a predicted collision can be evaded matters only once it is imminent, and most
    predicted ones are not (a slower leader caught up with). So the evasive profiles are checked
    only then, or when the whole assessment is asked for (`assess_collision`, `latest_assessment`):
    the braking half waits in the tick's slot and is finished as it would have been at once.
    """
    slot = world.slot(_Assessments)
    found = slot.by_parameters.get(_DEFAULT_KEY)
    if found is None:
        started: CollisionAssessment | _Braked | None = slot.pending.get(_DEFAULT_KEY)
        if started is None:
            started = _assess_braking(world, DEFAULT_HORIZON, ASSESSMENT_STEP, BMW_320I)
        if isinstance(started, _Braked) and started.calm:
            slot.pending[_DEFAULT_KEY] = started
            return started.contact.ttc, False, False
        slot.pending.pop(_DEFAULT_KEY, None)
        found = slot.by_parameters[_DEFAULT_KEY] = _finished(started)
    return found.time_to_collision, found.imminent, found.imminent and found.evadable


@dataclass(slots=True)
class _Assessments:
    """This module's per-tick slot of a world: the assessments made, by their parameters, and those
    whose evasion is still to be checked (`collision_outlook`)."""

    by_parameters: dict[tuple[float, float, VehicleParameters], CollisionAssessment] = field(
        default_factory=dict
    )
    pending: dict[tuple[float, float, VehicleParameters], _Braked] = field(default_factory=dict)


_DEFAULT_KEY = (DEFAULT_HORIZON, ASSESSMENT_STEP, BMW_320I)


def latest_assessment(world: World) -> CollisionAssessment | None:
    """The assessment with the default parameters if this tick made one (the situation's)."""
    slot = world.slot(_Assessments)
    found = slot.by_parameters.get(_DEFAULT_KEY)
    if found is None:
        started = slot.pending.pop(_DEFAULT_KEY, None)
        if started is not None:
            found = slot.by_parameters[_DEFAULT_KEY] = _finished(started)
    return found


@functools.lru_cache(maxsize=16)
def _no_collision(horizon: float) -> CollisionAssessment:
    """The assessment of a tick without a predicted contact (immutable, so it is shared)."""
    return CollisionAssessment(horizon=horizon)


@dataclass(frozen=True, slots=True, eq=False)
class _Contact:
    """A contact predicted at constant speed (``ttc``, with ``obj``'s row ``who``) and the braking
    profiles to check against ``obj``, one per deceleration of ``grid``."""

    world: World
    horizon: float
    path: EgoPath
    times: FloatArray
    speed: float
    ttc: float
    who: int
    obj: _Objects
    grid: FloatArray
    braking: _Boxes
    velocity: FloatArray


def _contact(
    world: World, horizon: float, step: float, vehicle: VehicleParameters
) -> CollisionAssessment | _Contact:
    """Step 1 of the assessment and the profiles of step 2; the assessment itself where no contact
    is predicted."""
    ego = world.ego
    speed = abs(ego.velocity)
    a_max = full_braking(vehicle)
    extent = max(horizon, min(speed / IMMINENT_DECELERATION, MAX_EXTENT))
    times = np.arange(0.0, extent + 1e-9, step)
    reach = speed * extent + ego.length + EVADE_MIN_LENGTH
    path = ego_path(world, reach)
    # 1. Constant speed: is a contact predicted within the horizon, when, with whom? Most ticks end
    # here: a sound pre-test rules objects out before the exact predictions, and those go beyond
    # the horizon only once a contact is found.
    within = times[times <= horizon + 1e-9]
    x, y, h = path.pose(speed * within, path.d0)
    touch = _may_touch(world, within, (x, y, h), (ego.length, ego.width))
    none = _no_collision(horizon)
    if not touch.any():
        return none
    lateral_reach = abs(path.d0) + max(EVADE_OFFSETS) + EVADE_CLEARANCE
    index = _relevant(world, path, extent, lateral_reach, _deviation(world, extent)[0])
    near = touch[index].nonzero()[0]
    if len(near) == 0:
        return none
    obj = _predicted(world, index[near], within, extent)
    x, y, h = x[None, :], y[None, :], h[None, :]
    cruise = _hits((x, y, h, np.array([ego.length]), np.array([ego.width])), obj.boxes)
    if not cruise.any():
        return none
    first, partner, _, _ = _first_contact(cruise, np.full(h.shape, speed), h, obj)
    ttc = float(times[int(first[0])])
    who = int(near[partner[0]])  # its row in ``index``
    obj = _predicted(world, index, times, extent)
    # 2. Braking at a grid of decelerations (full braking last).
    grid = np.array([a for a in BRAKING_GRID if a < a_max] + [a_max])
    travel, velocity = _braking(speed, grid, times)
    x, y, h = path.pose(travel, path.d0)
    lengths = np.full(len(grid), ego.length)
    widths = np.full(len(grid), ego.width)
    return _Contact(
        world, horizon, path, times, speed, ttc, who, obj, grid, (x, y, h, lengths, widths), velocity
    )


def _profiles(contact: _Contact) -> tuple[_Boxes, FloatArray, _Candidates | None]:
    """Every profile of steps 2 and 3 with its speeds: braking (the first rows), then, when
    driving forwards, evading to either side at each offset braking moderately (`_candidates`)."""
    if not contact.world.ego.velocity >= 1e-3:  # backwards, standing or not a number
        return contact.braking, contact.velocity, None
    ego = contact.world.ego
    candidates = _candidates(contact.path, contact.times, contact.speed, contact.ttc)
    x, y, h, lengths, widths = contact.braking
    grown = len(candidates.offsets)
    profiles = (
        np.vstack([x, candidates.x]),
        np.vstack([y, candidates.y]),
        np.vstack([h, candidates.heading]),
        np.concatenate([lengths, np.full(grown, ego.length + 2.0 * EVADE_CLEARANCE)]),
        np.concatenate([widths, np.full(grown, ego.width + 2.0 * EVADE_CLEARANCE)]),
    )
    return profiles, np.vstack([contact.velocity, candidates.velocity]), candidates


@dataclass(frozen=True, slots=True)
class _Verdict:
    """What braking achieves: the least deceleration of the grid that avoids every contact (``inf``:
    none does), whether the collision is imminent, whether full braking avoids it."""

    required: float
    imminent: bool
    avoidable: bool


def _verdict(contact: _Contact, partners: npt.NDArray[np.intp]) -> _Verdict:
    """The braking verdict from the braking profiles' partners (-1: no contact)."""
    braking = partners[: len(contact.grid)] >= 0
    required = float(contact.grid[np.argmin(braking)]) if not braking.all() else math.inf
    imminent = required > IMMINENT_DECELERATION or contact.ttc < IMMINENT_TTC
    return _Verdict(required, bool(imminent), not bool(braking[-1]))


def _assessment(
    contact: _Contact,
    candidates: _Candidates | None,
    partners: npt.NDArray[np.intp],
    impact: FloatArray,
    damage: FloatArray,
) -> CollisionAssessment:
    """The assessment from every profile's first-contact partner, impact speed and damage."""
    verdict = _verdict(contact, partners)
    obj, who, braked = contact.obj, contact.who, len(contact.grid)
    evade = _Evasion()
    if candidates is not None:
        tail = slice(braked, None)
        evade = _evasion(
            contact.world, contact.path, candidates, partners[tail], impact[tail], damage[tail], obj, who
        )
    avoidable = verdict.avoidable
    return CollisionAssessment(
        time_to_collision=contact.ttc,
        object_id=int(obj.ids[who]),
        obstacle_type=obj.types[who],
        required_deceleration=verdict.required,
        imminent=verdict.imminent,
        avoidable_by_braking=avoidable,
        evadable=evade.left or evade.right,
        evadable_left=evade.left,
        evadable_right=evade.right,
        evade_side=evade.side,
        evade_offset=evade.offset,
        evade_length=evade.length,
        damage_stop=0.0 if avoidable else float(damage[braked - 1]),
        damage_evade=evade.damage,
        impact_speed_stop=0.0 if avoidable else float(impact[braked - 1]),
        impact_speed_evade=evade.impact,
        horizon=contact.horizon,
    )


def _assess(world: World, horizon: float, step: float, vehicle: VehicleParameters) -> CollisionAssessment:
    """The assessment the plain way, every profile checked in one box check: the reference of
    `_assess_braking` and `_finished`. Agreement test: ``tests/behaviors/prediction``."""
    contact = _contact(world, horizon, step, vehicle)
    if isinstance(contact, CollisionAssessment):
        return contact
    profiles, velocity, candidates = _profiles(contact)
    hits = _hits(profiles, contact.obj.boxes)
    _, partners, impact, damage = _first_contact(hits, velocity, profiles[2], contact.obj)
    return _assessment(contact, candidates, partners, impact, damage)


_ROOMY_COORDINATES = 1e9
"""Below this (m, ``|x| + |y|`` of the ego) the poses' rounding is far below the half metre by which
the all-profile pre-filter outreaches a braking box (`_assess_braking`)."""


@dataclass(frozen=True, slots=True, eq=False)
class _Braked:
    """An assessment with a contact predicted whose profiles are checked only as far as imminence
    needs: the braking rows ``checked`` (their first-contact partners, impact speeds and damages,
    in that order); ``calm``: the collision is known not to be imminent, so the rest can wait
    (false where it is imminent or that was not worked out)."""

    contact: _Contact
    checked: tuple[int, ...]
    partners: npt.NDArray[np.intp]
    impact: FloatArray
    damage: FloatArray
    calm: bool


def _check_rows(contact: _Contact, rows: list[int]) -> tuple[npt.NDArray[np.intp], FloatArray, FloatArray]:
    """First-contact partners, impact speeds and damages of the braking ``rows``, every object
    checked (see `_assess_braking` for why that is what `_assess` finds)."""
    x, y, h, lengths, widths = contact.braking
    obj = contact.obj
    boxes = (x[rows], y[rows], h[rows], lengths[rows], widths[rows])
    hits = _hits_among(boxes, obj.boxes, np.arange(len(obj.ids)))
    _, partners, impact, damage = _first_contact(hits, contact.velocity[rows], h[rows], obj)
    return partners, impact, damage


def _assess_braking(
    world: World, horizon: float, step: float, vehicle: VehicleParameters
) -> CollisionAssessment | _Braked:
    """`_assess` as far as whether the collision is imminent; the rest waits for `_finished`.

    Imminent means a time to collision below `IMMINENT_TTC` or no deceleration of the grid up to
    `IMMINENT_DECELERATION` avoiding the contact, so the hardest of those is tried first, then the
    others (most predicted contacts are avoided by it, and one profile decides).

    A profile's row of `_hits` depends on its own poses and on which objects the pre-filter keeps
    (`_near`) only. Here every object is checked (no pre-filter), which gives the rows `_assess`
    gets: an object whose bounding circle meets a braking box at some step lies in `_near`'s box of
    all profiles at that step with room to spare (that box is grown by the largest profile's
    radius, an evasive box's, at least half a metre more than a braking box's), so the reference
    checks it exactly as here; any other object touches no braking box in either. Without evasive
    profiles (not driving forwards) there is no such room, nor where the coordinates are so large
    (`_ROOMY_COORDINATES`) that their rounding could eat it: then nothing is checked ahead.
    """
    contact = _contact(world, horizon, step, vehicle)
    if isinstance(contact, CollisionAssessment):
        return contact
    gentle = [row for row, a in enumerate(contact.grid.tolist()) if a <= IMMINENT_DECELERATION]
    ego = world.ego
    if (
        not ego.velocity >= 1e-3
        or not abs(ego.x) + abs(ego.y) < _ROOMY_COORDINATES
        or contact.ttc < IMMINENT_TTC
        or not gentle
    ):
        return _Braked(contact, (), np.zeros(0, dtype=np.intp), np.zeros(0), np.zeros(0), calm=False)
    checked = [gentle[-1]]
    partners, impact, damage = _check_rows(contact, checked)
    if partners[0] >= 0 and len(gentle) > 1:
        rest = gentle[:-1]
        more_partners, more_impact, more_damage = _check_rows(contact, rest)
        checked += rest
        partners = np.concatenate([partners, more_partners])
        impact = np.concatenate([impact, more_impact])
        damage = np.concatenate([damage, more_damage])
    calm = bool((partners < 0).any())
    return _Braked(contact, tuple(checked), partners, impact, damage, calm)


def _finished(started: CollisionAssessment | _Braked) -> CollisionAssessment:
    """The whole assessment: the profiles a `_Braked` one left unchecked are checked against the
    objects `_near` keeps for all profiles, as `_assess` checks them."""
    if isinstance(started, CollisionAssessment):
        return started
    contact = started.contact
    profiles, velocity, candidates = _profiles(contact)
    count = len(profiles[3])
    done = set(started.checked)
    rest = [row for row in range(count) if row not in done]
    partners = np.empty(count, dtype=np.intp)
    impact, damage = np.empty(count), np.empty(count)
    checked = list(started.checked)
    partners[checked], impact[checked], damage[checked] = started.partners, started.impact, started.damage
    if rest:
        x, y, h, lengths, widths = profiles
        boxes = contact.obj.boxes
        rows = (x[rest], y[rest], h[rest], lengths[rest], widths[rest])
        hits = _hits_among(rows, boxes, _near(profiles, boxes))
        _, found, hit_speed, harm = _first_contact(hits, velocity[rest], h[rest], contact.obj)
        partners[rest], impact[rest], damage[rest] = found, hit_speed, harm
    return _assessment(contact, candidates, partners, impact, damage)


@dataclass(frozen=True, slots=True, eq=False)
class _Candidates:
    """Evasive profiles, both sides and every offset: signed offsets, ramp lengths, poses ``(c, k)``."""

    offsets: FloatArray
    lengths: FloatArray
    x: FloatArray
    y: FloatArray
    heading: FloatArray
    velocity: FloatArray
    moving: BoolArray


def _candidates(path: EgoPath, times: FloatArray, speed: float, ttc: float) -> _Candidates:
    offsets = np.concatenate([EVADE_OFFSETS, -np.asarray(EVADE_OFFSETS)])
    available = speed * ttc
    lengths = np.array([evasive_length(speed, float(o), available) for o in offsets])
    travel, velocity = _braking(speed, np.array([EVADE_DECELERATION]), times)
    s = np.broadcast_to(travel, (len(offsets), len(times)))
    lateral, gradient = evasive_lateral(s, path.d0, offsets[:, None], lengths[:, None], path.slope)
    x, y, h = path.pose(s, lateral)
    moving = np.concatenate(([False], np.diff(travel[0]) > 1e-6))  # where it is now is given
    return _Candidates(
        offsets=offsets,
        lengths=lengths,
        x=x,
        y=y,
        heading=h + np.arctan(gradient),
        velocity=np.broadcast_to(velocity, s.shape),
        moving=moving,
    )


@dataclass(frozen=True, slots=True)
class _Evasion:
    left: bool = False
    right: bool = False
    side: Side | None = None
    offset: float = 0.0
    length: float = 0.0
    damage: float = math.inf
    impact: float = 0.0


def _evasion(
    world: World,
    path: EgoPath,
    candidates: _Candidates,
    contact: npt.NDArray[np.intp],
    impact: FloatArray,
    damage: FloatArray,
    obj: _Objects,
    who: int,
) -> _Evasion:
    """Which evasive candidates are free and drivable, and the best of them."""
    ego = world.ego
    offsets = candidates.offsets
    # The corners on the side the ego moves to are the ones that can leave the road; every other sample.
    keep = candidates.moving.copy()
    keep[::2] = False
    keep[np.nonzero(candidates.moving)[0][-1:]] = True  # where it comes to rest
    corners = _corners(
        candidates.x[:, keep],
        candidates.y[:, keep],
        candidates.heading[:, keep],
        ego.length,
        ego.width + 2.0 * DRIVABLE_MARGIN,
    )
    left_side = offsets > 0
    chosen = np.where(left_side[:, None, None, None], corners[:, :, :2, :], corners[:, :, 2:, :])
    inside = _drivable(world.network, chosen[..., 0], chosen[..., 1])
    drivable: BoolArray = np.all(inside.reshape(len(offsets), -1), axis=1)
    if path.slope != 0.0:
        # Heading the other way first, the ego swings out on its other side before it turns.
        back = np.nonzero(np.sign(offsets) * path.slope < 0.0)[0]
        trailing = np.where(
            left_side[back, None, None, None], corners[back, :, 2:, :], corners[back, :, :2, :]
        )
        behind = _drivable(world.network, trailing[..., 0], trailing[..., 1])
        drivable[back] &= behind.reshape(len(back), -1).all(axis=1)
    free = contact < 0
    ok = free & drivable
    left = bool(ok[left_side].any())
    right = bool(ok[~left_side].any())
    if not drivable.any():
        return _Evasion(left, right)
    cost = np.where(drivable, EVASION_RISK + np.where(free, 0.0, damage), np.inf)
    # Least damage; among equals the smallest offset, then away from the obstacle's side.
    lateral_obstacle = _lateral_of(path, obj, who, ego.x, ego.y)
    away = np.where(np.sign(offsets) * lateral_obstacle <= 0.0, 0.0, 0.5)
    order = np.lexsort((away, np.abs(offsets), cost))
    best = int(order[0])
    side: Side = "left" if offsets[best] > 0 else "right"
    return _Evasion(
        left=left,
        right=right,
        side=side,
        offset=float(offsets[best]),
        length=float(candidates.lengths[best]),
        damage=float(cost[best]),
        impact=float(impact[best]),
    )


def _lateral_of(path: EgoPath, obj: _Objects, who: int, x: float, y: float) -> float:
    """Which side of the ego (left > 0) the collision partner is on now, relative to its path."""
    h = float(path.headings[0])
    return float(-(obj.x[who, 0] - x) * math.sin(h) + (obj.y[who, 0] - y) * math.cos(h))
