"""Lanes as one global arc-length coordinate, so that traffic on all lanes is stepped in one go.

Lanelets are chained into lanes along their successors; every lane's centre line is laid out on one
global axis, each lane after the previous one with a wide gap. An agent is then just a float (its
global station) plus a lateral offset, the vehicle ahead of every agent is found by one sort, and
positions of all agents are computed by one ``searchsorted``.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import shapely
from shapely import STRtree

from scenario_library.commonroad.model import Lanelet
from scenario_library.errors import ScenarioLibraryError

__all__ = [
    "LANE_GAP",
    "LaneFrame",
    "LaneFrameError",
    "LanePoints",
]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

#: Space left between lanes on the global axis; larger than any look-ahead.
LANE_GAP = 1.0e5
#: Cell size (m) of the grid that finds the lane segments near a point.
_GRID_CELL = 20.0
#: Reach (m) beyond the lane width that the grid covers; wider queries scan every segment.
_GRID_MARGIN = 3.0
#: Segments whose widened box spans more grid cells than this are kept in an R-tree instead.
_GRID_MAX_CELLS = 64.0
#: Up to this many point-segment pairs, locating runs in plain floats rather than numpy.
_SMALL = 48
#: Margin (m) added to the segment boxes `_locate_few` rejects points by: far above rounding.
_BOX_SLACK = 1e-6
#: Up to this many points, the grid cells are looked up in plain lists rather than numpy.
_FEW_POINTS = 8


#: `LaneFrame._locate_few`'s look-up of one segment (see where it is built).
_SegmentRow = tuple[float, float, float, float, float, float, float, float, float, int, int]


class LaneFrameError(ScenarioLibraryError, ValueError):
    """A road network that cannot be laid out as lanes (e.g. no lanelets)."""


@dataclass(frozen=True, slots=True)
class LanePoints:
    """Points located on lanes: lane index, global station, lateral offset (left positive)."""

    point: IntArray
    lane: IntArray
    station: FloatArray
    offset: FloatArray
    heading: FloatArray


def _check_finite(lanelet: Lanelet) -> None:
    """`LaneFrameError` naming the lanelet when one of its vertices is not a finite number."""
    for name in ("left_vertices", "right_vertices", "center_vertices"):
        if not np.isfinite(np.asarray(getattr(lanelet, name), dtype=float)).all():
            raise LaneFrameError(f"lanelet {lanelet.lanelet_id}: {name} contains non-finite values")


def _chains(lanelets: Mapping[int, Lanelet]) -> list[list[int]]:
    """Lanelet ids grouped into lanes: each lane follows the first unclaimed successor."""
    claimed: set[int] = set()
    chains: list[list[int]] = []
    starts = [i for i in sorted(lanelets) if not any(p in lanelets for p in lanelets[i].predecessors)]
    for start in [*starts, *sorted(lanelets)]:
        if start in claimed:
            continue
        chain = [start]
        claimed.add(start)
        current = start
        while True:
            following = [s for s in lanelets[current].successors if s in lanelets and s not in claimed]
            if not following:
                break
            current = following[0]
            chain.append(current)
            claimed.add(current)
        chains.append(chain)
    return chains


class LaneFrame:
    """The lanes of a lanelet network on one global station axis (see the module docstring)."""

    def __init__(
        self,
        lanelets: Mapping[int, Lanelet],
        speed_limits: Mapping[int, float | None] | None = None,
    ) -> None:
        if not lanelets:
            raise LaneFrameError("the scenario has no lanelets to drive on")
        chains = _chains(lanelets)
        xs: list[FloatArray] = []
        ss: list[FloatArray] = []
        half_widths: list[FloatArray] = []
        self.lanelet_ids: tuple[int, ...] = tuple(i for chain in chains for i in chain)
        index = {lid: k for k, lid in enumerate(self.lanelet_ids)}
        n_lanelets = len(self.lanelet_ids)
        self.lanelet_lane = np.zeros(n_lanelets, dtype=np.int64)
        self.lanelet_start = np.zeros(n_lanelets)
        self.lanelet_length = np.zeros(n_lanelets)
        self.lane_start = np.zeros(len(chains))
        self.lane_end = np.zeros(len(chains))
        self.lane_first_vertex = np.zeros(len(chains), dtype=np.int64)
        self.lane_last_vertex = np.zeros(len(chains), dtype=np.int64)
        self.lane_first_lanelet = np.zeros(len(chains), dtype=np.int64)
        self.lane_successor = np.full(len(chains), -1, dtype=np.int64)
        origin = 0.0
        vertex = 0
        for lane, chain in enumerate(chains):
            points: list[FloatArray] = []
            widths: list[FloatArray] = []
            self.lane_start[lane] = origin
            self.lane_first_vertex[lane] = vertex
            self.lane_first_lanelet[lane] = index[chain[0]]
            local = 0.0
            for lid in chain:
                lanelet = lanelets[lid]
                center = np.asarray(lanelet.center_vertices, dtype=float)
                _check_finite(lanelet)
                width = 0.5 * np.hypot(
                    *(np.asarray(lanelet.left_vertices) - np.asarray(lanelet.right_vertices)).T
                )
                if points:
                    # The first vertex repeats the previous lanelet's last one.
                    center, width = center[1:], width[1:]
                points.append(center)
                widths.append(width)
                k = index[lid]
                self.lanelet_lane[k] = lane
                self.lanelet_start[k] = origin + local
                step = np.hypot(*np.diff(np.asarray(lanelet.center_vertices), axis=0).T)
                self.lanelet_length[k] = float(step.sum())
                local += self.lanelet_length[k]
            line = np.concatenate(points)
            keep = np.concatenate(([True], np.hypot(*np.diff(line, axis=0).T) > 1e-9))
            line = line[keep]
            width_line = np.concatenate(widths)[keep]
            if len(line) < 2:
                line = np.vstack([line[:1], line[:1] + np.array([1e-6, 0.0])])
                width_line = np.repeat(width_line[:1], 2)
            steps = np.hypot(*np.diff(line, axis=0).T)
            station = origin + np.concatenate(([0.0], np.cumsum(steps)))
            xs.append(line)
            ss.append(station)
            half_widths.append(width_line)
            self.lane_end[lane] = station[-1]
            vertex += len(line)
            self.lane_last_vertex[lane] = vertex - 1
            origin = station[-1] + LANE_GAP
        for lane, chain in enumerate(chains):
            successors = [s for s in lanelets[chain[-1]].successors if s in index]
            if successors:
                self.lane_successor[lane] = index[successors[0]]
        self.points = np.concatenate(xs)
        self.stations = np.concatenate(ss)
        if not np.isfinite(self.stations).all():
            raise LaneFrameError("lanelets too long to lay out on one axis: a length overflows")
        self.half_widths = np.concatenate(half_widths)
        delta = np.diff(self.points, axis=0)
        self.segment_heading = np.arctan2(delta[:, 1], delta[:, 0])
        self.segment_length = np.maximum(np.hypot(delta[:, 0], delta[:, 1]), 1e-12)
        vertex_lane = np.repeat(np.arange(len(chains)), [len(x) for x in xs])
        # Segment k joins vertices k and k + 1; those between two lanes are not part of any lane.
        self._real_segment = vertex_lane[:-1] == vertex_lane[1:]
        self.segment_lane = vertex_lane[:-1]
        self._seg_start = self.points[:-1][self._real_segment]
        self._seg_delta = delta[self._real_segment]
        self._seg_len2 = np.maximum(np.einsum("ij,ij->i", self._seg_delta, self._seg_delta), 1e-12)
        self._seg_index = np.nonzero(self._real_segment)[0]
        self.lanelet_left = np.full(n_lanelets, -1, dtype=np.int64)
        self.lanelet_right = np.full(n_lanelets, -1, dtype=np.int64)
        limits = np.full(n_lanelets, np.inf)
        for lid, k in index.items():
            lanelet = lanelets[lid]
            if lanelet.adjacent_left in index and lanelet.adjacent_left_same_direction:
                self.lanelet_left[k] = index[lanelet.adjacent_left]
            if lanelet.adjacent_right in index and lanelet.adjacent_right_same_direction:
                self.lanelet_right[k] = index[lanelet.adjacent_right]
            limit = lanelet.speed_limit if speed_limits is None else speed_limits.get(lid)
            if limit is not None:
                limits[k] = limit
        self.lanelet_speed_limit = limits
        self.index = index
        self._grid, self._long, self._long_tree = self._build_grid()
        self._grid_lists: dict[tuple[int, int], list[int]] = {
            key: value.tolist() for key, value in self._grid.items()
        }
        # searchsorted on all but the first start gives the clamped index of the lanelet (segment)
        # in one call: a station before the first start counts as on the first.
        self._lanelet_start_tail = self.lanelet_start[1:]
        self._station_tail = self.stations[1:]
        self._lane_first_segment = self.lane_first_vertex
        self._lane_last_segment = self.lane_last_vertex - 1
        self._segment_cos = np.cos(self.segment_heading)
        self._segment_sin = np.sin(self.segment_heading)
        self._point_x = self.points[:, 0].copy()
        self._point_y = self.points[:, 1].copy()
        self._safe_length = np.maximum(self.lanelet_length, 1e-9)
        self._neighbours = {side: self._neighbour_table(side) for side in (1, -1)}
        self._lane_first_list: list[int] = self.lane_first_vertex.tolist()
        self._lane_last_list: list[int] = self.lane_last_vertex.tolist()
        self._lanelet_length_list: list[float] = self.lanelet_length.tolist()
        self._lanelet_start_list: list[float] = self.lanelet_start.tolist()
        self._station_list: list[float] = self.stations.tolist()
        # Per real segment, for `_locate_few`: its bounding box widened by the larger half width
        # (and a slack far above rounding), start, direction, squared length, index and lane.
        seg = self._seg_index
        end = self._seg_start + self._seg_delta
        widen = (np.maximum(self.half_widths[seg], self.half_widths[seg + 1]) + _BOX_SLACK)[:, None]
        low = np.minimum(self._seg_start, end) - widen
        high = np.maximum(self._seg_start, end) + widen
        columns = (*low.T, *high.T, *self._seg_start.T, *self._seg_delta.T, self._seg_len2, seg)
        self._segment_table: list[_SegmentRow] = list(
            zip(*(column.tolist() for column in columns), self.segment_lane[seg].tolist(), strict=True)
        )
        self._half_list: list[float] = self.half_widths.tolist()
        self._length_list: list[float] = self.segment_length.tolist()
        self._heading_list: list[float] = self.segment_heading.tolist()

    @property
    def lane_count(self) -> int:
        """Number of lanes (chains of lanelets)."""
        return len(self.lane_start)

    def lanelet_at(self, station: npt.ArrayLike) -> IntArray:
        """Index (into ``lanelet_ids``) of the lanelet at each global station."""
        result: IntArray = self._lanelet_start_tail.searchsorted(station, side="right")
        return result

    def lanelet_of(self, station: float) -> tuple[int, float]:
        """Index of the lanelet at one global station and that lanelet's start (scalar, fast)."""
        k = max(bisect.bisect_right(self._lanelet_start_list, station) - 1, 0)
        return k, self._lanelet_start_list[k]

    def segment_at(self, station: float, lane: int) -> int:
        """Index of the segment of ``lane`` at one global station (scalar, fast)."""
        k = bisect.bisect_right(self._station_list, station) - 1
        return min(max(k, self._lane_first_list[lane]), self._lane_last_list[lane] - 1)

    def half_width_at(self, station: float, lane: int) -> float:
        """Half the lane width at one global station (scalar, fast)."""
        k = self.segment_at(station, lane)
        t = (station - self._station_list[k]) / self._length_list[k]
        t = 0.0 if t < 0.0 else 1.0 if t > 1.0 else t
        return self._half_list[k] * (1.0 - t) + self._half_list[k + 1] * t

    def _segment(self, station: FloatArray, lane: IntArray) -> IntArray:
        k = self._station_tail.searchsorted(station, side="right")
        result: IntArray = np.minimum(
            np.maximum(k, self._lane_first_segment[lane]), self._lane_last_segment[lane]
        )
        return result

    def pose(
        self, station: FloatArray, lane: IntArray, offset: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Position and lane heading at global stations with lateral offsets (vectorised)."""
        k = self._segment(station, lane)
        along = station - self.stations[k]
        cos, sin = self._segment_cos[k], self._segment_sin[k]
        x = self._point_x[k] + along * cos - offset * sin
        y = self._point_y[k] + along * sin + offset * cos
        return x, y, self.segment_heading[k]

    def heading(self, station: FloatArray, lane: IntArray) -> FloatArray:
        """The lane heading `pose` gives at global stations, without the positions (vectorised)."""
        heading: FloatArray = self.segment_heading[self._segment(station, lane)]
        return heading

    def half_width(self, station: FloatArray, lane: IntArray) -> FloatArray:
        """Half the lane width at global stations."""
        k = self._segment(station, lane)
        t = np.minimum(np.maximum((station - self.stations[k]) / self.segment_length[k], 0.0), 1.0)
        result: FloatArray = self.half_widths[k] * (1.0 - t) + self.half_widths[k + 1] * t
        return result

    def locate(self, x: npt.ArrayLike, y: npt.ArrayLike, reach: npt.ArrayLike = 0.0) -> LanePoints:
        """Every lane each point lies on: lateral offset within the half width plus ``reach``.

        A point can lie on several lanes (a car changing lanes occupies both); for each point and
        lane, the closest location on that lane is returned. Entries are sorted by point, then lane.
        """
        px = np.atleast_1d(np.asarray(x, dtype=float))
        py = np.atleast_1d(np.asarray(y, dtype=float))
        reach_array = np.asarray(reach, dtype=float)
        margin = reach_array if reach_array.shape == px.shape else np.broadcast_to(reach_array, px.shape)
        if 0 < len(px) <= _FEW_POINTS:
            return self.locate_floats(px.tolist(), py.tolist(), margin.tolist())
        pp, col = self._candidates(px, py, margin)
        return self._locate_pairs(px, py, margin, pp, col)

    def locate_floats(self, xs: list[float], ys: list[float], reach: list[float]) -> LanePoints:
        """`locate` for a few points given as plain floats (the simulator's ego, every step)."""
        if not xs or self._scans_all(len(xs), max(reach)):
            px, py, margin = (
                np.array(xs, dtype=float),
                np.array(ys, dtype=float),
                np.array(reach, dtype=float),
            )
            pp, col = self._candidates(px, py, margin)
            return self._locate_pairs(px, py, margin, pp, col)
        pairs, cols = self._grid_pairs(xs, ys)
        if len(pairs) > _SMALL:
            pairs, cols = self._boxed_pairs(xs, ys, reach, pairs, cols)
        if len(pairs) <= _SMALL:
            return self._locate_few(xs, ys, reach, pairs, cols)
        return self._locate_pairs(
            np.array(xs),
            np.array(ys),
            np.array(reach),
            np.array(pairs, dtype=np.int64),
            np.array(cols, dtype=np.int64),
        )

    def _locate_pairs(
        self, px: FloatArray, py: FloatArray, margin: FloatArray, pp: IntArray, col: IntArray
    ) -> LanePoints:
        """`locate` over candidate point-segment pairs (point ``pp[i]``, real segment ``col[i]``)."""
        empty_i = np.zeros(0, dtype=np.int64)
        empty = LanePoints(empty_i, empty_i, np.zeros(0), np.zeros(0), np.zeros(0))
        if len(pp) == 0:
            return empty
        if len(pp) <= _SMALL:
            return self._locate_few(px.tolist(), py.tolist(), margin.tolist(), pp.tolist(), col.tolist())
        delta = self._seg_delta[col]
        rx = px[pp] - self._seg_start[col, 0]
        ry = py[pp] - self._seg_start[col, 1]
        t = np.minimum(np.maximum((rx * delta[:, 0] + ry * delta[:, 1]) / self._seg_len2[col], 0.0), 1.0)
        fx = rx - t * delta[:, 0]
        fy = ry - t * delta[:, 1]
        dist2 = fx * fx + fy * fy
        seg = self._seg_index[col]
        limit = self.half_widths[seg] * (1.0 - t) + self.half_widths[seg + 1] * t + margin[pp]
        hit = np.nonzero(dist2 <= limit * limit)[0]
        if len(hit) == 0:
            return empty
        point = pp[hit]
        lane = self.segment_lane[seg[hit]]
        order = np.lexsort((dist2[hit], lane, point))
        hit, point, lane = hit[order], point[order], lane[order]
        first = np.ones(len(point), dtype=bool)
        first[1:] = (point[1:] != point[:-1]) | (lane[1:] != lane[:-1])
        hit, point, lane = hit[first], point[first], lane[first]
        k = seg[hit]
        station = self.stations[k] + t[hit] * self.segment_length[k]
        cross = delta[hit, 0] * fy[hit] - delta[hit, 1] * fx[hit]
        offset = cross / np.sqrt(self._seg_len2[col[hit]])
        return LanePoints(
            point.astype(np.int64), lane.astype(np.int64), station, offset, self.segment_heading[k]
        )

    def _boxed_pairs(
        self, xs: list[float], ys: list[float], reach: list[float], pairs: list[int], cols: list[int]
    ) -> tuple[list[int], list[int]]:
        """Of the candidate pairs, those whose point lies in the segment's widened box plus its reach:
        `_locate_few`'s own pre-filter, so a grid cell crowded with segments (a junction) leaves few
        pairs for the exact test. The dropped pairs are no hits in `_locate_pairs` either."""
        table = self._segment_table
        kept_pairs: list[int] = []
        kept_cols: list[int] = []
        for p, c in zip(pairs, cols, strict=True):
            row = table[c]
            x, y, margin = xs[p], ys[p], reach[p]
            # Kept only when inside (a NaN reach keeps nothing, as `_locate_pairs` finds nothing).
            if row[0] - margin <= x <= row[2] + margin and row[1] - margin <= y <= row[3] + margin:
                kept_pairs.append(p)
                kept_cols.append(c)
        return kept_pairs, kept_cols

    def _locate_few(
        self, px: list[float], py: list[float], margin: list[float], pp: list[int], cols: list[int]
    ) -> LanePoints:
        """`locate` for a handful of point-segment pairs, in plain floats (cheaper than numpy)."""
        best: dict[tuple[int, int], tuple[float, float, float, int]] = {}
        table = self._segment_table
        half = self._half_list
        for p, c in zip(pp, cols, strict=True):
            x0, y0, x1, y1, sx, sy, dx, dy, length2, k, lane = table[c]
            x, y, reach = px[p], py[p], margin[p]
            if x < x0 - reach or x > x1 + reach or y < y0 - reach or y > y1 + reach:
                continue  # farther from the segment than any half width plus reach
            rx, ry = x - sx, y - sy
            t = (rx * dx + ry * dy) / length2
            t = 0.0 if t < 0.0 else 1.0 if t > 1.0 else t
            fx, fy = rx - t * dx, ry - t * dy
            dist2 = fx * fx + fy * fy
            limit = half[k] * (1.0 - t) + half[k + 1] * t + reach
            if dist2 > limit * limit:
                continue
            key = (p, lane)
            if key not in best or dist2 < best[key][0]:
                best[key] = (dist2, t, (dx * fy - dy * fx) / math.sqrt(length2), k)
        if not best:
            empty_i = np.zeros(0, dtype=np.int64)
            return LanePoints(empty_i, empty_i, np.zeros(0), np.zeros(0), np.zeros(0))
        stations, lengths, headings = self._station_list, self._length_list, self._heading_list
        rows = [
            (p, lane, stations[k] + t * lengths[k], offset, headings[k])
            for (p, lane), (_, t, offset, k) in sorted(best.items())
        ]
        point, lane_of, station, offset_of, heading = zip(*rows, strict=True)
        return LanePoints(
            np.array(point, dtype=np.int64),
            np.array(lane_of, dtype=np.int64),
            np.array(station),
            np.array(offset_of),
            np.array(heading),
        )

    def _candidates(self, px: FloatArray, py: FloatArray, margin: FloatArray) -> tuple[IntArray, IntArray]:
        """Point-segment pairs worth an exact test: from the grid cell of each point."""
        n_seg = len(self._seg_index)
        if self._scans_all(len(px), float(margin.max()) if len(margin) else 0.0):
            pp = np.repeat(np.arange(len(px)), n_seg)
            return pp, np.tile(np.arange(n_seg), len(px))
        points: list[IntArray] = []
        cols: list[IntArray] = []
        cells = zip(np.floor(px / _GRID_CELL).tolist(), np.floor(py / _GRID_CELL).tolist(), strict=True)
        for i, (cx, cy) in enumerate(cells):
            if not (math.isfinite(cx) and math.isfinite(cy)):
                continue  # a point at infinity or NaN lies on no lane
            found = self._grid.get((int(cx), int(cy)))
            if found is not None:
                cols.append(found)
                points.append(np.full(len(found), i, dtype=np.int64))
        long_points, long_cols = self._long_candidates(px, py)
        if len(long_cols):
            points.append(long_points)
            cols.append(long_cols)
        if not cols:
            empty = np.zeros(0, dtype=np.int64)
            return empty, empty
        return np.concatenate(points), np.concatenate(cols)

    def _scans_all(self, n_points: int, widest: float) -> bool:
        """Whether to test every segment: there are few, or a reach is wider than the grid covers."""
        return n_points * len(self._seg_index) <= 256 or widest > _GRID_MARGIN

    def _grid_pairs(self, xs: list[float], ys: list[float]) -> tuple[list[int], list[int]]:
        """`_candidates` for a few points, in plain lists."""
        pairs: list[int] = []
        cols: list[int] = []
        for i, (x, y) in enumerate(zip(xs, ys, strict=True)):
            if not (math.isfinite(x) and math.isfinite(y)):
                continue  # a point at infinity or NaN lies on no lane
            found = self._grid_lists.get((math.floor(x / _GRID_CELL), math.floor(y / _GRID_CELL)))
            if found is not None:
                cols.extend(found)
                pairs.extend([i] * len(found))
        if self._long_tree is not None:
            long_points, long_cols = self._long_candidates(np.array(xs), np.array(ys))
            pairs.extend(long_points.tolist())
            cols.extend(long_cols.tolist())
        return pairs, cols

    def _build_grid(self) -> tuple[dict[tuple[int, int], IntArray], IntArray, STRtree | None]:
        """Segments by the grid cells their (widened) bounding boxes touch; long ones in a tree.

        A segment whose box spans more than `_GRID_MAX_CELLS` cells (a long straight, or a typo of
        40 km) goes into an R-tree of boxes instead, so that building costs time and memory linear
        in the number of segments, whatever the coordinates.
        """
        cells: dict[tuple[int, int], list[int]] = {}
        start = self._seg_start
        end = start + self._seg_delta
        seg = self._seg_index
        widen = (np.maximum(self.half_widths[seg], self.half_widths[seg + 1]) + _GRID_MARGIN)[:, None]
        box_low = np.minimum(start, end) - widen
        box_high = np.maximum(start, end) + widen
        low = np.floor(box_low / _GRID_CELL)
        high = np.floor(box_high / _GRID_CELL)
        span = (high - low + 1.0).prod(axis=1) if len(seg) else np.zeros(0)
        short = span <= _GRID_MAX_CELLS
        for j in np.nonzero(short)[0].tolist():
            (x0, y0), (x1, y1) = low[j].astype(np.int64).tolist(), high[j].astype(np.int64).tolist()
            for gx in range(x0, x1 + 1):
                for gy in range(y0, y1 + 1):
                    cells.setdefault((gx, gy), []).append(j)
        grid = {key: np.array(value, dtype=np.int64) for key, value in cells.items()}
        long = np.nonzero(~short)[0].astype(np.int64)
        if not len(long):
            return grid, long, None
        boxes = shapely.box(box_low[long, 0], box_low[long, 1], box_high[long, 0], box_high[long, 1])
        return grid, long, STRtree(boxes)

    def _long_candidates(self, px: FloatArray, py: FloatArray) -> tuple[IntArray, IntArray]:
        """Point-segment pairs from the tree of long segments (point index, real segment)."""
        if self._long_tree is None:
            empty = np.zeros(0, dtype=np.int64)
            return empty, empty
        pairs = self._long_tree.query(shapely.points(px, py), predicate="intersects")
        return pairs[0].astype(np.int64), self._long[pairs[1]]

    def _neighbour_table(self, side: int) -> _Neighbours:
        """Per lanelet: the neighbour's lane (-1 if none), its start and length (lanelet 0's if none)."""
        neighbour = self.lanelet_left if side > 0 else self.lanelet_right
        nb = np.where(neighbour >= 0, neighbour, 0)
        lane = np.where(neighbour >= 0, self.lanelet_lane[nb], -1).astype(np.int64)
        start = self.lanelet_start[nb]
        length = self.lanelet_length[nb]
        return _Neighbours(lane, start, length, lane.tolist(), start.tolist(), length.tolist())

    def adjacent_station(self, station: FloatArray, side: int) -> tuple[IntArray, FloatArray]:
        """Lane and station on the same-direction neighbour (``side`` +1 left, -1 right) or -1.

        The station keeps its fraction along the lanelet, which is exact for parallel lanelets.
        """
        table = self._neighbours[1 if side > 0 else -1]
        if station.shape == (1,):
            # The situation asks about the ego alone every tick: plain floats are cheaper.
            s = float(station[0])
            one, first = self.lanelet_of(s)
            fraction = (s - first) / max(self._lanelet_length_list[one], 1e-9)
            target = table.start_list[one] + fraction * table.length_list[one]
            return np.array([table.lane_list[one]], dtype=np.int64), np.array([target])
        k = self.lanelet_at(station)
        along = (station - self.lanelet_start[k]) / self._safe_length[k]
        result: FloatArray = table.start[k] + along * table.length[k]
        return table.lane[k], result


@dataclass(frozen=True, slots=True)
class _Neighbours:
    """`LaneFrame.adjacent_station`'s look-up of one side, as arrays and as lists."""

    lane: IntArray
    start: FloatArray
    length: FloatArray
    lane_list: list[int]
    start_list: list[float]
    length_list: list[float]
