"""Maneuver corridors (paper Fig. 1 and 6): left and right bound, reference line with speeds.

A corridor is what a corridor-based driving command hands to the planner. It is built from map data:
along consecutive lanelets of one lane (``FollowEgoLane``), or across two adjacent lanes for a lane
change, where the ego lane is cut after ``d_max_lane_change`` so that the change must happen within
that distance (``ChangeLane``). Its length is what the paper's urban cost uses to estimate the
expected travel speed ``v_hat``.
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt
import shapely
from shapely.geometry.base import BaseGeometry

from scenario_library.errors import ScenarioLibraryError
from scenario_library.geometry import (
    FloatArray,
    arc_lengths,
    concatenate,
    curvature,
    cut,
    interpolate,
    project,
)
from scenario_library.network import LanePosition, RoadNetwork
from scenario_library.routing import Route

__all__ = [
    "DEFAULT_HORIZON",
    "DEFAULT_SPEED",
    "MAX_LATERAL_ACCELERATION",
    "Corridor",
    "CorridorError",
    "LaneBand",
    "follow_lane_corridor",
    "lane_band",
    "lane_change_corridor",
    "lane_corridor",
    "lane_sequence",
    "two_lane_corridor",
]

DEFAULT_SPEED = 50.0 / 3.6
"""Velocity objective (m/s) on lanelets without a known speed limit: the urban default."""

MAX_LATERAL_ACCELERATION = 2.0
"""Lateral acceleration (m/s^2) that velocity objectives keep to in curves: comfortable driving."""

DEFAULT_HORIZON = 250.0
"""How far ahead (m) a corridor reaches when nothing ends it earlier."""

_MIN_LENGTH = 0.05


class CorridorError(ScenarioLibraryError, ValueError):
    """A corridor that cannot be built: no lane in that direction, or nothing left to drive."""


@dataclass(frozen=True, slots=True, eq=False)
class Corridor:
    """A maneuver corridor as numpy polylines, with shapely views.

    ``speed_limits[i]`` is the legal limit (m/s) from reference point ``i`` to the next one and
    ``velocity_objectives[i]`` the speed to aim for there: the limit, lowered where the curvature
    would exceed a comfortable lateral acceleration. ``lanelet_ids`` are the lanelets the corridor
    covers, in driving order.

    Examples
    --------
    >>> from scenario_library.commonroad.model import Lanelet
    >>> net = RoadNetwork({1: Lanelet(1, [[0, 3.5], [100, 3.5]], [[0, 0], [100, 0]])})
    >>> c = lane_corridor(net, [1], start_s=10.0, length=50.0)
    >>> c.length, round(c.polygon.area, 6), c.lanelet_ids
    (50.0, 175.0, (1,))
    """

    left: FloatArray
    right: FloatArray
    reference: FloatArray
    speed_limits: FloatArray
    velocity_objectives: FloatArray
    lanelet_ids: tuple[int, ...]

    @property
    def stations(self) -> FloatArray:
        """Arc length of each reference point from the corridor's start."""
        return arc_lengths(self.reference)

    @property
    def length(self) -> float:
        """Length of the reference line (m): the paper's corridor length."""
        return float(self.stations[-1])

    @property
    def left_line(self) -> shapely.LineString:
        """Left bound as a shapely line."""
        return shapely.LineString(self.left)

    @property
    def right_line(self) -> shapely.LineString:
        """Right bound as a shapely line."""
        return shapely.LineString(self.right)

    @property
    def reference_line(self) -> shapely.LineString:
        """Reference line as a shapely line."""
        return shapely.LineString(self.reference)

    @property
    def polygon(self) -> BaseGeometry:
        """The drivable area between the bounds."""
        polygon = shapely.Polygon(np.vstack((self.left, self.right[::-1])))
        return polygon if polygon.is_valid else shapely.make_valid(polygon)

    def speed_at(self, s: npt.ArrayLike) -> FloatArray:
        """Velocity objective (m/s) at arc lengths ``s`` along the reference line."""
        stations = self.stations
        index = np.clip(np.searchsorted(stations, np.asarray(s), side="right") - 1, 0, None)
        return np.asarray(self.velocity_objectives[np.minimum(index, len(stations) - 1)])

    def travel_time(self, stop_deceleration: float | None = None) -> float:
        """Time (s) to drive the corridor at its velocity objectives.

        With ``stop_deceleration`` (m/s^2) the vehicle must stand still at the corridor's end, which
        costs an extra ``v / (2 a)`` for braking from the last objective ``v``.
        """
        steps = np.diff(self.stations)
        time = float(np.sum(steps / np.maximum(self.speed_limits[:-1], 1e-3)))
        if stop_deceleration is not None:
            time += float(self.speed_limits[-1]) / (2.0 * stop_deceleration)
        return time

    def mean_speed(self, stop_deceleration: float | None = None) -> float:
        """Expected average speed (m/s) on the corridor, the paper's ``v_hat``; see `travel_time`.

        Examples
        --------
        >>> from scenario_library.commonroad.model import Lanelet
        >>> net = RoadNetwork({1: Lanelet(1, [[0, 3.5], [100, 3.5]], [[0, 0], [100, 0]])})
        >>> c = lane_corridor(net, [1], default_speed=10.0)
        >>> c.mean_speed(), c.mean_speed(stop_deceleration=1.0)
        (10.0, 6.666666666666667)
        """
        return self.length / self.travel_time(stop_deceleration)


def _speeds(network: RoadNetwork, lanelet_id: int, default_speed: float) -> float:
    limit = network.speed_limit(lanelet_id)
    return default_speed if limit is None else limit


@dataclass(frozen=True, slots=True, eq=False)
class LaneBand:
    """One lane of consecutive lanelets joined: its three lines with their arc lengths, and where
    each lanelet starts along it. Read-only and cached per network and lanelet sequence: behaviors
    lay corridors on the same lanelets again and again as the ego moves along them."""

    reference: FloatArray
    left: FloatArray
    right: FloatArray
    reference_stations: FloatArray
    left_stations: FloatArray
    right_stations: FloatArray
    lane_starts: FloatArray


@functools.lru_cache(maxsize=1024)
def lane_band(network: RoadNetwork, lanelet_ids: tuple[int, ...]) -> LaneBand:
    """The lane along ``lanelet_ids`` (consecutive) joined into one `LaneBand`, cached."""
    pieces = [network.lanelet(lid) for lid in lanelet_ids]
    reference = concatenate([np.asarray(p.center_vertices) for p in pieces])
    left = concatenate([np.asarray(p.left_vertices) for p in pieces])
    right = concatenate([np.asarray(p.right_vertices) for p in pieces])
    lane_starts = np.cumsum([0.0] + [network.length(lid) for lid in lanelet_ids[:-1]])
    stations = (arc_lengths(reference), arc_lengths(left), arc_lengths(right))
    for array in (reference, left, right, *stations, lane_starts):
        array.flags.writeable = False
    return LaneBand(reference, left, right, stations[0], stations[1], stations[2], lane_starts)


def _cut_bound(bound: FloatArray, along: FloatArray, band: LaneBand, s0: float, s1: float) -> FloatArray:
    """Cut a bound where the normals of the reference at ``s0`` and ``s1`` meet it."""
    ends = interpolate(band.reference, np.array([s0, s1]), stations=band.reference_stations)
    stations = project(bound, ends, stations=along).s
    return cut(bound, float(stations[0]), float(stations[1]), stations=along)


def lane_corridor(
    network: RoadNetwork,
    lanelet_ids: Sequence[int],
    *,
    start_s: float = 0.0,
    length: float | None = None,
    default_speed: float = DEFAULT_SPEED,
    max_lateral_acceleration: float = MAX_LATERAL_ACCELERATION,
) -> Corridor:
    """Corridor along consecutive lanelets of one lane, from ``start_s`` on the first one.

    Raises
    ------
    CorridorError
        If fewer than 5 cm remain or the lanelets are not consecutive.
    """
    if not lanelet_ids:
        raise CorridorError("a corridor needs at least one lanelet")
    for here, nxt in itertools.pairwise(lanelet_ids):
        if nxt not in network.successors(here):
            raise CorridorError(f"lanelet {nxt} does not succeed lanelet {here}")
    band = lane_band(network, tuple(lanelet_ids))
    reference = band.reference
    total = float(band.reference_stations[-1])
    s0 = max(0.0, start_s)
    s1 = total if length is None else min(total, s0 + max(0.0, length))
    if s1 - s0 < _MIN_LENGTH:
        raise CorridorError(
            f"nothing left to drive on lanelets {list(lanelet_ids)}: from {s0:.2f} m of {total:.2f} m"
        )
    ref = cut(reference, s0, s1, stations=band.reference_stations)
    stations = s0 + arc_lengths(ref)
    owner = np.clip(np.searchsorted(band.lane_starts, stations, side="right") - 1, 0, len(lanelet_ids) - 1)
    owner[-1] = owner[-2] if len(owner) > 1 else owner[-1]
    speeds = np.array([_speeds(network, lid, default_speed) for lid in lanelet_ids])
    limits = speeds[owner]
    bend = np.abs(curvature(ref)) if len(ref) > 2 else np.zeros(len(ref))
    with np.errstate(divide="ignore"):
        comfortable = np.sqrt(max_lateral_acceleration / bend)
    first, last = int(owner[0]), int(owner[-1])
    return Corridor(
        left=_cut_bound(band.left, band.left_stations, band, s0, s1),
        right=_cut_bound(band.right, band.right_stations, band, s0, s1),
        reference=ref,
        speed_limits=limits,
        velocity_objectives=np.minimum(limits, comfortable),
        lanelet_ids=tuple(lanelet_ids[first : last + 1]),
    )


def lane_sequence(
    network: RoadNetwork,
    lanelet_id: int,
    length: float,
    route: Route | None = None,
) -> tuple[int, ...]:
    """Lanelets of the lane starting at ``lanelet_id`` covering at least ``length`` metres.

    Inside a route's corridor the lane follows the route (`LaneStatus.next_lanelet`) and ends where
    the route leaves this lane; elsewhere it takes the first successor not yet visited.
    """
    ids = [lanelet_id]
    covered = network.length(lanelet_id)
    while covered < length:
        here = ids[-1]
        if route is not None and here in route:
            nxt = route.status(here).next_lanelet
        else:
            options = [s for s in network.successors(here) if s not in ids]
            nxt = options[0] if options else None
        if nxt is None or nxt in ids:
            break
        ids.append(nxt)
        covered += network.length(nxt)
    return tuple(ids)


def _beside(
    network: RoadNetwork,
    lanelet_id: int,
    target_lane: Sequence[int],
    direction: Literal["left", "right"],
    length: float,
) -> tuple[int, ...]:
    """The ego lane from ``lanelet_id``, preferring successors that run beside the target lane."""
    targets = set(target_lane)
    ids = [lanelet_id]
    covered = network.length(lanelet_id)
    while covered < length:
        options = [s for s in network.successors(ids[-1]) if s not in ids]
        if not options:
            break
        beside = [s for s in options if network.neighbour(s, direction) in targets]
        ids.append((beside or options)[0])
        covered += network.length(ids[-1])
    return tuple(ids)


def follow_lane_corridor(
    network: RoadNetwork,
    where: LanePosition,
    route: Route | None = None,
    *,
    horizon: float = DEFAULT_HORIZON,
    default_speed: float = DEFAULT_SPEED,
) -> Corridor:
    """``FollowEgoLane``'s corridor: the ego lane ahead of ``where``.

    On a route it ends where the last needed lane change is still possible, or at the route's end
    (Fig. 6: 74 m at point E); it never reaches further than ``horizon``.
    """
    reach = horizon
    if route is not None and where.lanelet_id in route:
        reach = min(horizon, route.distance_left(where.lanelet_id, where.s))
    ids = lane_sequence(network, where.lanelet_id, where.s + reach, route)
    return lane_corridor(network, ids, start_s=where.s, length=reach, default_speed=default_speed)


def two_lane_corridor(
    network: RoadNetwork,
    ego_lane: Sequence[int],
    target_lane: Sequence[int],
    direction: Literal["left", "right"],
    position: npt.ArrayLike,
    *,
    d_max_lane_change: float,
    length: float,
    default_speed: float = DEFAULT_SPEED,
) -> Corridor:
    """Corridor over the ego lane and the adjacent target lane, ego lane cut after ``d_max``.

    The outer bound on the target side and the reference line follow the target lane. On the ego
    side the bound follows the ego lane's outer bound for ``d_max_lane_change`` metres, then steps
    onto the shared boundary (Fig. 1): beyond that point only the target lane is left.
    """
    xy = np.asarray(position, dtype=np.float64).reshape(1, 2)
    ego_ref = concatenate([network.center(lid) for lid in ego_lane])
    target_ref = concatenate([network.center(lid) for lid in target_lane])
    s_ego = max(0.0, float(project(ego_ref, xy).s[0]))
    s_target = max(0.0, float(project(target_ref, xy).s[0]))
    target = lane_corridor(network, target_lane, start_s=s_target, length=length, default_speed=default_speed)
    if float(arc_lengths(ego_ref)[-1]) - s_ego < _MIN_LENGTH:
        return target  # the ego lane ends here (an acceleration lane): only the target lane is left
    ego = lane_corridor(
        network,
        ego_lane,
        start_s=s_ego,
        length=min(d_max_lane_change, target.length),
        default_speed=default_speed,
    )
    outer_ego = ego.left if direction == "right" else ego.right
    inner_target = target.left if direction == "right" else target.right
    cut_at = float(project(inner_target, outer_ego[-1:]).s[0])
    inner_length = float(arc_lengths(inner_target)[-1])
    if cut_at < inner_length - _MIN_LENGTH:
        rest = cut(inner_target, cut_at, inner_length)
        stepped = np.vstack((outer_ego, rest))
    else:
        stepped = outer_ego
    left, right = (stepped, target.right) if direction == "right" else (target.left, stepped)
    covered = tuple(dict.fromkeys((*ego.lanelet_ids, *target.lanelet_ids)))
    return Corridor(
        left=left,
        right=right,
        reference=target.reference,
        speed_limits=target.speed_limits,
        velocity_objectives=target.velocity_objectives,
        lanelet_ids=covered,
    )


def lane_change_corridor(
    network: RoadNetwork,
    where: LanePosition,
    direction: Literal["left", "right"],
    route: Route | None = None,
    *,
    d_max_lane_change: float = 60.0,
    horizon: float = DEFAULT_HORIZON,
    default_speed: float = DEFAULT_SPEED,
) -> Corridor:
    """``ChangeLane(direction)``'s corridor from ``where`` into the adjacent lane on that side.

    The target lane runs as far as the route allows from there (`follow_lane_corridor`'s rule),
    capped by ``horizon``.

    Raises
    ------
    CorridorError
        If the ego lanelet has no same-direction neighbour on that side.
    """
    target_id = network.neighbour(where.lanelet_id, direction)
    if target_id is None:
        raise CorridorError(f"lanelet {where.lanelet_id} has no adjacent lane on the {direction}")
    ego_center = network.center(where.lanelet_id)
    position = interpolate(ego_center, where.s) + where.d * np.array(
        [-np.sin(where.heading), np.cos(where.heading)]
    )
    s_target = float(project(network.center(target_id), position.reshape(1, 2)).s[0])
    reach = horizon
    if route is not None and target_id in route:
        reach = min(horizon, route.distance_left(target_id, s_target))
    target_lane = lane_sequence(network, target_id, max(s_target, 0.0) + reach, route)
    ego_reach = where.s + d_max_lane_change
    ego_lane = _beside(network, where.lanelet_id, target_lane, direction, ego_reach)
    return two_lane_corridor(
        network,
        ego_lane,
        target_lane,
        direction,
        position,
        d_max_lane_change=d_max_lane_change,
        length=reach,
        default_speed=default_speed,
    )
