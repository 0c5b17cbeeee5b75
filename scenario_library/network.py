"""The road network: a lanelet graph with geometry, for locating vehicles and following lanes.

Built once per scenario from its lanelets (and traffic signs, for speed limits). The graph has
successor edges and *same-direction* left/right adjacency only: an adjacent lanelet of opposite
direction is no lane to change into. Locating is vectorised over points with a shapely STRtree,
since the simulator locates every vehicle at every step.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import shapely
from shapely.geometry.base import BaseGeometry

from scenario_library.commonroad.model import Lanelet, Scenario, TrafficSign
from scenario_library.errors import ScenarioLibraryError
from scenario_library.geometry import FloatArray, arc_lengths, project

__all__ = [
    "DRIVABLE_EXCLUDED_TYPES",
    "EmptyNetworkError",
    "LanePosition",
    "Locations",
    "RoadNetwork",
    "UnknownLaneletError",
]

DRIVABLE_EXCLUDED_TYPES: frozenset[str] = frozenset(
    {"sidewalk", "crosswalk", "bicycleLane", "parking", "border", "restricted", "restricted_area"}
)
"""Lanelet types that a car does not route along (a parking lot is driven unstructured)."""

_ALONG = math.pi / 4
"""How far (rad) a lanelet's direction may turn from a vehicle's heading for its limit to bind it."""

_COVER_TOLERANCE = 1e-6
"""Area (m^2) of a shape that may stick out of lanelets and still count as covered (slivers)."""


class UnknownLaneletError(ScenarioLibraryError, KeyError):
    """A lanelet id that the network does not have."""

    def __init__(self, lanelet_id: int) -> None:
        self.lanelet_id = lanelet_id
        super().__init__(f"no lanelet with id {lanelet_id} in the road network")


class EmptyNetworkError(ScenarioLibraryError, LookupError):
    """A question (locating a point) that a road network without lanelets cannot answer."""


@dataclass(frozen=True, slots=True)
class LanePosition:
    """Where a point lies on a lanelet.

    ``s`` is the arc length along the lanelet's center line (m), ``d`` the signed lateral offset
    from it (left > 0), ``heading`` the center line's direction there (rad) and ``inside`` whether
    the point lies within the lanelet's polygon (otherwise the lanelet is merely the closest one).
    """

    lanelet_id: int
    s: float
    d: float
    heading: float
    inside: bool


@dataclass(frozen=True, slots=True)
class Locations:
    """Many located points as parallel arrays (index ``i`` is point ``i``); see `LanePosition`."""

    lanelet_id: npt.NDArray[np.int64]
    s: FloatArray
    d: FloatArray
    heading: FloatArray
    inside: npt.NDArray[np.bool_]

    def __len__(self) -> int:
        return len(self.lanelet_id)

    def __getitem__(self, index: int) -> LanePosition:
        return LanePosition(
            lanelet_id=int(self.lanelet_id[index]),
            s=float(self.s[index]),
            d=float(self.d[index]),
            heading=float(self.heading[index]),
            inside=bool(self.inside[index]),
        )


def _wrap(angle: FloatArray) -> FloatArray:
    return np.asarray((angle + np.pi) % (2.0 * np.pi) - np.pi, dtype=np.float64)


def _speed_limit(lanelet: Lanelet, signs: Mapping[int, TrafficSign]) -> float | None:
    limits = [
        limit for ref in lanelet.traffic_signs if ref in signs and (limit := signs[ref].max_speed) is not None
    ]
    if limits:
        return min(limits)
    return lanelet.speed_limit


class RoadNetwork:
    """Lanelet graph with geometry; read-only after construction.

    Examples
    --------
    >>> from scenario_library.commonroad.model import Lanelet
    >>> a = Lanelet(1, [[0, 3.5], [50, 3.5]], [[0, 0], [50, 0]], successors=(2,))
    >>> b = Lanelet(2, [[50, 3.5], [90, 3.5]], [[50, 0], [90, 0]], predecessors=(1,))
    >>> net = RoadNetwork({1: a, 2: b})
    >>> net.successors(1), net.length(2)
    ((2,), 40.0)
    >>> p = net.locate(60.0, 1.0)
    >>> p.lanelet_id, round(p.s, 6), round(p.d, 6), p.inside
    (2, 10.0, -0.75, True)
    """

    __slots__ = (
        "_adjacent_left",
        "_adjacent_right",
        "_areas",
        "_centers",
        "_ids",
        "_index",
        "_lanelets",
        "_lengths",
        "_polygons",
        "_predecessors",
        "_speed_limits",
        "_successors",
        "_tree",
    )

    def __init__(
        self,
        lanelets: Mapping[int, Lanelet],
        traffic_signs: Mapping[int, TrafficSign] | None = None,
    ) -> None:
        signs = traffic_signs or {}
        self._lanelets: dict[int, Lanelet] = dict(lanelets)
        self._ids: tuple[int, ...] = tuple(self._lanelets)
        self._index = {lid: i for i, lid in enumerate(self._ids)}
        self._areas: dict[frozenset[int], BaseGeometry] = {}
        known = set(self._ids)
        self._successors: dict[int, tuple[int, ...]] = {}
        self._predecessors: dict[int, list[int]] = {lid: [] for lid in self._ids}
        self._adjacent_left: dict[int, int | None] = {}
        self._adjacent_right: dict[int, int | None] = {}
        for lid, lanelet in self._lanelets.items():
            self._successors[lid] = tuple(s for s in lanelet.successors if s in known)
            self._adjacent_left[lid] = (
                lanelet.adjacent_left
                if lanelet.adjacent_left in known and lanelet.adjacent_left_same_direction
                else None
            )
            self._adjacent_right[lid] = (
                lanelet.adjacent_right
                if lanelet.adjacent_right in known and lanelet.adjacent_right_same_direction
                else None
            )
        for lid, lanelet in self._lanelets.items():
            for pred in lanelet.predecessors:
                if pred in known and lid not in self._successors[pred]:
                    # A predecessor link the other side does not state still connects them.
                    self._successors[pred] = (*self._successors[pred], lid)
        for lid in self._ids:
            for succ in self._successors[lid]:
                self._predecessors[succ].append(lid)
        self._lengths = {
            lid: float(arc_lengths(np.asarray(lanelet.center_vertices))[-1])
            for lid, lanelet in self._lanelets.items()
        }
        self._speed_limits = {lid: _speed_limit(lanelet, signs) for lid, lanelet in self._lanelets.items()}
        self._polygons = np.array([self._lanelets[lid].polygon for lid in self._ids], dtype=object)
        self._centers = np.array(
            [shapely.LineString(self._lanelets[lid].center_vertices) for lid in self._ids],
            dtype=object,
        )
        self._tree = shapely.STRtree(self._polygons)

    @classmethod
    def from_scenario(cls, scenario: Scenario) -> RoadNetwork:
        """The road network of a scenario (its lanelets and traffic signs)."""
        return cls(scenario.lanelets, scenario.traffic_signs)

    # --- graph ------------------------------------------------------------------------------

    @property
    def ids(self) -> tuple[int, ...]:
        """All lanelet ids, in the scenario's order."""
        return self._ids

    def __contains__(self, lanelet_id: object) -> bool:
        return lanelet_id in self._lanelets

    def __len__(self) -> int:
        return len(self._ids)

    def lanelet(self, lanelet_id: int) -> Lanelet:
        """The model lanelet with this id."""
        try:
            return self._lanelets[lanelet_id]
        except KeyError:
            raise UnknownLaneletError(lanelet_id) from None

    def successors(self, lanelet_id: int) -> tuple[int, ...]:
        """Lanelets that continue this one (both sides' links merged)."""
        self._check(lanelet_id)
        return self._successors[lanelet_id]

    def predecessors(self, lanelet_id: int) -> tuple[int, ...]:
        """Lanelets that lead into this one."""
        self._check(lanelet_id)
        return tuple(self._predecessors[lanelet_id])

    def left(self, lanelet_id: int) -> int | None:
        """The adjacent lanelet on the left with the same driving direction, if any."""
        self._check(lanelet_id)
        return self._adjacent_left[lanelet_id]

    def right(self, lanelet_id: int) -> int | None:
        """The adjacent lanelet on the right with the same driving direction, if any."""
        self._check(lanelet_id)
        return self._adjacent_right[lanelet_id]

    def neighbour(self, lanelet_id: int, direction: str) -> int | None:
        """`left` or `right` by name (``"left"`` / ``"right"``)."""
        if direction == "left":
            return self.left(lanelet_id)
        if direction == "right":
            return self.right(lanelet_id)
        raise ValueError(f"direction must be 'left' or 'right', got {direction!r}")

    def lanes_across(self, lanelet_id: int) -> tuple[int, ...]:
        """All same-direction lanelets side by side with this one, from leftmost to rightmost."""
        leftmost = lanelet_id
        seen = {lanelet_id}
        while (nxt := self.left(leftmost)) is not None and nxt not in seen:
            seen.add(nxt)
            leftmost = nxt
        row = [leftmost]
        while (nxt := self.right(row[-1])) is not None and nxt not in row:
            row.append(nxt)
        return tuple(row)

    def length(self, lanelet_id: int) -> float:
        """Length of the lanelet's center line (m)."""
        self._check(lanelet_id)
        return self._lengths[lanelet_id]

    def speed_limit(self, lanelet_id: int) -> float | None:
        """Speed limit (m/s) from the lanelet's max-speed signs or own value, else ``None``."""
        self._check(lanelet_id)
        return self._speed_limits[lanelet_id]

    def binding_speed_limit(self, lanelet_ids: Iterable[int], x: float, y: float, heading: float) -> float:
        """The lowest known speed limit (m/s; inf if none) of ``lanelet_ids`` (the lanelets a
        vehicle overlaps) that run along ``heading`` at ``(x, y)``: within `_ALONG` of it, on the
        centre line's nearest place. A crossing road's lanelets in a junction box, or an oncoming
        lane, do not bind a vehicle; where none of them runs along, every one does.
        """
        known = [(lid, limit) for lid in lanelet_ids if (limit := self.speed_limit(lid)) is not None]
        if not known:
            return math.inf
        lowest = min(limit for _, limit in known)
        if all(limit == lowest for _, limit in known):
            return lowest  # no direction to look at
        along = [limit for lid, limit in known if self._runs_along(lid, x, y, heading)]
        return min(along) if along else lowest

    def _runs_along(self, lanelet_id: int, x: float, y: float, heading: float) -> bool:
        tangent = float(project(self.center(lanelet_id), ((x, y),)).heading[0])
        return math.cos(tangent - heading) >= math.cos(_ALONG)

    def types(self, lanelet_id: int) -> tuple[str, ...]:
        """The lanelet's CommonRoad types (``urban``, ``highway``, ``parking``, ...)."""
        return self.lanelet(lanelet_id).lanelet_types

    def is_drivable(self, lanelet_id: int) -> bool:
        """Whether a car may route along this lanelet (no type in `DRIVABLE_EXCLUDED_TYPES`)."""
        return not DRIVABLE_EXCLUDED_TYPES.intersection(self.types(lanelet_id))

    def ids_of_type(self, lanelet_type: str) -> tuple[int, ...]:
        """Ids of the lanelets that carry ``lanelet_type`` (e.g. ``"parking"``)."""
        return tuple(lid for lid in self._ids if lanelet_type in self._lanelets[lid].lanelet_types)

    def center(self, lanelet_id: int) -> FloatArray:
        """Center line of the lanelet, ``(N, 2)``."""
        return np.asarray(self.lanelet(lanelet_id).center_vertices)

    def polygon(self, lanelet_id: int) -> BaseGeometry:
        """Area of the lanelet as a shapely polygon."""
        self._check(lanelet_id)
        return self._polygons[self._index[lanelet_id]]  # type: ignore[no-any-return]

    def _check(self, lanelet_id: int) -> None:
        if lanelet_id not in self._lanelets:
            raise UnknownLaneletError(lanelet_id)

    # --- locating ---------------------------------------------------------------------------

    def locate_many(self, points: npt.ArrayLike, headings: npt.ArrayLike | None = None) -> Locations:
        """Locate points on the network (vectorised).

        A point inside several lanelets (overlaps at intersections, shared bounds) goes to the one
        whose direction best matches ``headings`` (if given), then to the one whose center line is
        closest. A point inside none gets the closest lanelet with ``inside`` false.

        Examples
        --------
        >>> from scenario_library.commonroad.model import Lanelet
        >>> net = RoadNetwork({7: Lanelet(7, [[0, 2], [10, 2]], [[0, -2], [10, -2]])})
        >>> loc = net.locate_many([[5.0, 1.0], [5.0, 9.0]])
        >>> loc.lanelet_id.tolist(), loc.inside.tolist(), loc.d.tolist()
        ([7, 7], [True, False], [1.0, 9.0])
        """
        xy = np.atleast_2d(np.asarray(points, dtype=np.float64))[:, :2]
        count = len(xy)
        if not self._ids:
            raise EmptyNetworkError("cannot locate points on a road network without lanelets")
        geoms = np.asarray(shapely.points(xy), dtype=object)
        wanted = (
            None if headings is None else np.broadcast_to(np.asarray(headings, dtype=np.float64), (count,))
        )
        point_idx, tree_idx = self._tree.query(geoms, predicate="intersects")
        inside_points = np.zeros(count, dtype=bool)
        inside_points[point_idx] = True
        missing = np.flatnonzero(~inside_points)
        if len(missing):
            near_point, near_tree = self._tree.query_nearest(geoms[missing], all_matches=False)
            point_idx = np.concatenate((point_idx, missing[near_point]))
            tree_idx = np.concatenate((tree_idx, near_tree))
        s, d, heading = self._project_pairs(xy[point_idx], tree_idx)
        score = np.abs(d)
        if wanted is not None:
            misalignment = np.abs(_wrap(wanted[point_idx] - heading))
            score = score + 100.0 * misalignment
        order = np.lexsort((score, point_idx))
        first = order[np.concatenate(([True], np.diff(point_idx[order]) != 0))]
        ids = np.asarray(self._ids, dtype=np.int64)
        return Locations(
            lanelet_id=ids[tree_idx[first]],
            s=s[first],
            d=d[first],
            heading=heading[first],
            inside=inside_points[point_idx[first]],
        )

    def locate(self, x: float, y: float, heading: float | None = None) -> LanePosition:
        """Locate one point; see `locate_many`."""
        return self.locate_many([[x, y]], None if heading is None else [heading])[0]

    def project(self, lanelet_id: int, points: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Arc length ``s`` and lateral offset ``d`` of points on one lanelet's center line."""
        self._check(lanelet_id)
        xy = np.atleast_2d(np.asarray(points, dtype=np.float64))[:, :2]
        index = np.full(len(xy), self._index[lanelet_id])
        s, d, _ = self._project_pairs(xy, index)
        return s, d

    def _project_pairs(
        self, xy: FloatArray, tree_idx: npt.NDArray[np.intp]
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        lines = self._centers[tree_idx]
        pts = shapely.points(xy)
        s = shapely.line_locate_point(lines, pts)
        length = shapely.length(lines)
        ahead = np.minimum(s + 0.05, length)
        behind = np.maximum(ahead - 0.1, 0.0)
        a = shapely.get_coordinates(shapely.line_interpolate_point(lines, behind))
        b = shapely.get_coordinates(shapely.line_interpolate_point(lines, ahead))
        foot = shapely.get_coordinates(shapely.line_interpolate_point(lines, s))
        tangent = b - a
        norm = np.maximum(np.hypot(tangent[:, 0], tangent[:, 1]), 1e-12)
        rel = xy - foot
        d = (tangent[:, 0] * rel[:, 1] - tangent[:, 1] * rel[:, 0]) / norm
        heading = np.arctan2(tangent[:, 1], tangent[:, 0])
        return np.asarray(s, dtype=np.float64), d, heading

    def lanelets_at(self, x: float, y: float) -> tuple[int, ...]:
        """Ids of all lanelets whose area contains (or touches) the point."""
        hits = self._tree.query(shapely.Point(x, y), predicate="intersects")
        return tuple(self._ids[i] for i in sorted(hits))

    # --- shapes -----------------------------------------------------------------------------

    def lanelets_intersecting(self, shape: BaseGeometry) -> tuple[int, ...]:
        """Ids of the lanelets that a shape overlaps."""
        hits = self._tree.query(shape, predicate="intersects")
        return tuple(self._ids[i] for i in sorted(hits))

    def lanelets_containing(self, shape: BaseGeometry) -> tuple[int, ...]:
        """Ids of the lanelets that each alone fully contain a shape (e.g. a vehicle's outline)."""
        return tuple(lid for lid in self.lanelets_intersecting(shape) if self.is_covered(shape, (lid,)))

    def lane_covers(self, lanelet_id: int, shape: BaseGeometry) -> bool:
        """Whether the lane of ``lanelet_id`` there (it with its predecessors and successors) covers
        a shape: a car passing from a lanelet to its successor is still within one lane."""
        lane = (lanelet_id, *self.successors(lanelet_id), *self.predecessors(lanelet_id))
        return self.is_covered(shape, lane)

    def is_covered(self, shape: BaseGeometry, lanelet_ids: Iterable[int]) -> bool:
        """Whether the union of the given lanelets covers a shape (a lane of several lanelets, say).

        Examples
        --------
        >>> from scenario_library.commonroad.model import Lanelet
        >>> a = Lanelet(1, [[0, 3.5], [50, 3.5]], [[0, 0], [50, 0]], successors=(2,))
        >>> b = Lanelet(2, [[50, 3.5], [90, 3.5]], [[50, 0], [90, 0]])
        >>> car = shapely.box(48.0, 1.0, 52.0, 2.5)
        >>> RoadNetwork({1: a, 2: b}).is_covered(car, [1, 2])
        True
        """
        key = frozenset(lanelet_ids)
        if not key:
            return False
        area = self._areas.get(key)
        if area is None:
            # Lanes are asked about every simulation step: their union is built once and prepared.
            polygons = [self.polygon(lid) for lid in sorted(key)]
            area = polygons[0] if len(polygons) == 1 else shapely.union_all(polygons)
            shapely.prepare(area)
            if len(self._areas) > 4096:
                self._areas.clear()
            self._areas[key] = area
        if area.covers(shape):
            return True
        return bool(shape.difference(area).area <= _COVER_TOLERANCE)
