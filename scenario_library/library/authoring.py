"""Tools to author road networks and traffic for the built-in scenarios.

Roads are drawn as a reference line (the right edge of a carriageway, built from straight pieces and
circular arcs) with lanes at lateral offsets to its left, so lane bounds of consecutive sections meet
exactly and adjacent lanes share their boundary. The `MapBuilder` collects lanelets as mutable
drafts, links them (successors, same-direction adjacency, line markings, speed-limit signs) and
freezes everything into the immutable CommonRoad model at the end.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from scenario_library.commonroad.model import (
    Intersection,
    IntersectionIncoming,
    Lanelet,
    Obstacle,
    Rectangle,
    State,
    TrafficSign,
    TrafficSignElement,
)
from scenario_library.geometry import FloatArray, arc, arc_lengths, interpolate, straight

__all__ = [
    "LANE_WIDTH",
    "MAX_SPEED_SIGN",
    "MapBuilder",
    "Pose",
    "RoadPath",
    "Section",
    "kmh",
    "vehicle",
]

LANE_WIDTH = 3.5
"""Width (m) of every authored lane."""

MAX_SPEED_SIGN = "274"
"""German (and CommonRoad's Zamunda) maximum-speed sign; its value is in m/s."""


def kmh(speed: float) -> float:
    """A speed given in km/h, in m/s: the one place the library converts from km/h."""
    return speed / 3.6


@dataclass(frozen=True, slots=True)
class Pose:
    """A point with a heading (rad)."""

    x: float
    y: float
    heading: float

    @property
    def point(self) -> FloatArray:
        """The position as an array."""
        return np.array([self.x, self.y])

    def ahead(self, distance: float, left: float = 0.0) -> Pose:
        """The pose moved ``distance`` forward and ``left`` sideways (same heading)."""
        c, s = math.cos(self.heading), math.sin(self.heading)
        return Pose(self.x + distance * c - left * s, self.y + distance * s + left * c, self.heading)


@dataclass(frozen=True, slots=True)
class _Piece:
    start: Pose
    length: float
    radius: float | None
    angle: float
    step: float

    def points(self, left: float) -> FloatArray:
        """Samples of the piece shifted ``left``: exact parallels, so joints of pieces match."""
        if self.radius is None:
            shifted = self.start.ahead(0.0, left)
            count = max(1, math.ceil(self.length / self.step))
            return straight(shifted.point, shifted.heading, self.length, count=count)
        sign = 1.0 if self.angle > 0 else -1.0
        radius = self.radius - sign * left
        count = max(2, math.ceil(self.radius * abs(self.angle) / self.step))
        shifted = self.start.ahead(0.0, left)
        return arc(shifted.point, shifted.heading, radius, self.angle, count=count)


class RoadPath:
    """A reference line drawn piece by piece (straights and circular arcs) from a start pose.

    Its parallels (`points` with an offset) are exact, so lane bounds derived from one path and
    from a path starting at its `end` meet exactly.

    Examples
    --------
    >>> p = RoadPath(Pose(0.0, 0.0, 0.0)).straight(10.0).turn(20.0, -90.0)
    >>> end = p.end
    >>> round(end.x, 6), round(end.y, 6), round(math.degrees(end.heading), 6)
    (30.0, -20.0, -90.0)
    """

    def __init__(self, start: Pose) -> None:
        self._pieces: list[_Piece] = []
        self._start = start
        self._end = start

    @property
    def start(self) -> Pose:
        """Where the path starts."""
        return self._start

    @property
    def end(self) -> Pose:
        """Where the path ends now."""
        return self._end

    @property
    def length(self) -> float:
        """Length of the path (m)."""
        return sum(p.length for p in self._pieces)

    def straight(self, length: float, step: float = 5.0) -> RoadPath:
        """Append a straight piece of ``length`` metres."""
        self._pieces.append(_Piece(self._end, length, None, 0.0, step))
        self._end = self._end.ahead(length)
        return self

    def turn(self, radius: float, degrees: float, step: float = 1.0) -> RoadPath:
        """Append a circular arc of ``radius`` metres; ``degrees`` > 0 turns left."""
        angle = math.radians(degrees)
        sign = 1.0 if angle > 0 else -1.0
        e = self._end
        cx = e.x - sign * radius * math.sin(e.heading)
        cy = e.y + sign * radius * math.cos(e.heading)
        phi = e.heading - sign * math.pi / 2 + angle
        heading = math.atan2(math.sin(e.heading + angle), math.cos(e.heading + angle))
        self._pieces.append(_Piece(e, radius * abs(angle), radius, angle, step))
        self._end = Pose(cx + radius * math.cos(phi), cy + radius * math.sin(phi), heading)
        return self

    def points(self, left: float = 0.0) -> FloatArray:
        """The path shifted ``left`` metres (right if negative), as an ``(N, 2)`` array."""
        if not self._pieces:
            raise ValueError("an empty path has no points")
        parts = [self._pieces[0].points(left)]
        parts.extend(piece.points(left)[1:] for piece in self._pieces[1:])
        return np.vstack(parts)


@dataclass(slots=True)
class _Draft:
    """A lanelet under construction (mutable until `MapBuilder.freeze`)."""

    lanelet_id: int
    left: FloatArray
    right: FloatArray
    types: tuple[str, ...]
    speed_sign: int | None = None
    successors: list[int] = field(default_factory=list)
    predecessors: list[int] = field(default_factory=list)
    left_neighbour: int | None = None
    right_neighbour: int | None = None
    left_same_direction: bool = True
    signs: list[int] = field(default_factory=list)


@dataclass(frozen=True, slots=True)
class Section:
    """The lanelets of one road section, keyed by lane index (0 = rightmost lane of the road)."""

    lanes: dict[int, int]
    path: RoadPath

    def __getitem__(self, lane: int) -> int:
        return self.lanes[lane]

    @property
    def end(self) -> Pose:
        """End pose of the section's reference line (its right edge)."""
        return self.path.end

    def pose(self, lane: int, s: float, lateral: float = 0.0) -> Pose:
        """Pose on lane ``lane``'s center line, ``s`` metres from the section's start."""
        center = self.path.points((lane + 0.5) * LANE_WIDTH + lateral)
        total = float(arc_lengths(center)[-1])
        here = min(max(s, 0.0), total)
        point = interpolate(center, here)
        ahead = interpolate(center, min(here + 0.5, total))
        behind = interpolate(center, max(min(here + 0.5, total) - 1.0, 0.0))
        heading = math.atan2(float(ahead[1] - behind[1]), float(ahead[0] - behind[0]))
        return Pose(float(point[0]), float(point[1]), heading)


class MapBuilder:
    """Collects lanelets, signs and intersections, then freezes them into model objects."""

    def __init__(self, first_id: int = 100) -> None:
        self._next = first_id
        self._drafts: dict[int, _Draft] = {}
        self._signs: dict[int, TrafficSign] = {}
        self._speed_signs: dict[float, int] = {}
        self._intersections: list[Intersection] = []

    def new_id(self) -> int:
        """A fresh id, unique across every element of the scenario (ids given explicitly are skipped)."""
        while self._next in self._drafts:
            self._next += 1
        value = self._next
        self._next += 1
        return value

    def speed_sign(self, speed: float, position: FloatArray | None = None) -> int:
        """Add a max-speed sign for ``speed`` (m/s); without a position it is virtual."""
        sign_id = self.new_id()
        element = TrafficSignElement(MAX_SPEED_SIGN, (_number(speed),))
        where = None if position is None else _rounded(np.asarray(position).reshape(1, 2))[0]
        self._signs[sign_id] = TrafficSign(sign_id, (element,), where, virtual=position is None)
        return sign_id

    def sign(self, sign_code: str, position: FloatArray, lanelet_ids: list[int]) -> int:
        """Add a traffic sign (e.g. ``"205"`` yield, ``"306"`` priority road) on lanelets."""
        sign_id = self.new_id()
        self._signs[sign_id] = TrafficSign(
            sign_id, (TrafficSignElement(sign_code),), np.asarray(position, dtype=np.float64)
        )
        for lid in lanelet_ids:
            self._drafts[lid].signs.append(sign_id)
        return sign_id

    def lanelet(
        self,
        left: FloatArray,
        right: FloatArray,
        types: tuple[str, ...] = ("urban",),
        sign: int | None = None,
        lanelet_id: int | None = None,
    ) -> int:
        """Add one lanelet from its bounds (equal point counts); ``sign`` is its max-speed sign.

        ``lanelet_id`` fixes the id (it must be unused) instead of drawing the next one.
        """
        if lanelet_id is not None and lanelet_id in self._drafts:
            raise ValueError(f"lanelet id {lanelet_id} is already used")
        lid = self.new_id() if lanelet_id is None else lanelet_id
        self._drafts[lid] = _Draft(lid, np.asarray(left), np.asarray(right), types, sign)
        return lid

    def section(
        self,
        path: RoadPath,
        lanes: range | list[int],
        types: tuple[str, ...] = ("urban",),
        speed: float | None = None,
        sign: int | None = None,
        lane_types: dict[int, tuple[str, ...]] | None = None,
    ) -> Section:
        """Lanelets for lanes ``lanes`` (0 = at the reference line) of one road section.

        Lane ``k`` lies between offsets ``k * LANE_WIDTH`` and ``(k + 1) * LANE_WIDTH`` to the left
        of the reference; lanes with consecutive indices become same-direction neighbours. A
        ``speed`` puts a max-speed sign at the section's start on the right roadside; ``sign``
        reuses an existing one (a limit that goes on).
        """
        if speed is not None:
            sign = self.speed_sign(speed, path.start.ahead(0.0, -1.5).point)
        ids: dict[int, int] = {}
        for k in lanes:
            right = path.points(k * LANE_WIDTH)
            left = path.points((k + 1) * LANE_WIDTH)
            lane_type = (lane_types or {}).get(k, types)
            ids[k] = self.lanelet(left, right, lane_type, sign)
        for k in lanes:
            if k + 1 in ids:
                self.adjacent(ids[k + 1], ids[k])
        return Section(ids, path)

    def limit(self, lanelet_ids: list[int], speed: float) -> int:
        """Give lanelets that have no max-speed sign a virtual one for ``speed`` (m/s)."""
        sign_id = self.speed_sign(speed)
        for lid in lanelet_ids:
            draft = self._drafts[lid]
            if draft.speed_sign is not None:
                raise ValueError(f"lanelet {lid} already has the max-speed sign {draft.speed_sign}")
            draft.speed_sign = sign_id
        return sign_id

    def sign_of(self, lanelet_id: int) -> int | None:
        """The max-speed sign of a draft lanelet."""
        return self._drafts[lanelet_id].speed_sign

    def adjacent(self, left: int, right: int) -> None:
        """Make ``left`` the same-direction left neighbour of ``right``."""
        self._drafts[left].right_neighbour = right
        self._drafts[right].left_neighbour = left

    def oncoming(self, path: RoadPath, lane: int, sign: int | None = None) -> int:
        """A lane of opposite direction left of lane ``lane - 1`` of ``path`` (a two-way road).

        Its bounds are those of lane ``lane`` reversed; it and its neighbour on the other side of
        the center line are each other's left neighbours with opposite driving direction.
        """
        left = path.points(lane * LANE_WIDTH)[::-1]
        right = path.points((lane + 1) * LANE_WIDTH)[::-1]
        lid = self.lanelet(left, right, ("urban",), sign)
        return lid

    def opposite(self, one: int, other: int) -> None:
        """Make two lanelets that share their left bound each other's opposite-direction neighbour."""
        for a, b in ((one, other), (other, one)):
            self._drafts[a].left_neighbour = b
            self._drafts[a].left_same_direction = False

    def connect(self, first: int, then: int) -> None:
        """``then`` succeeds ``first``; their touching ends must coincide."""
        a, b = self._drafts[first], self._drafts[then]
        gap = max(float(np.hypot(*(a.left[-1] - b.left[0]))), float(np.hypot(*(a.right[-1] - b.right[0]))))
        if gap > 1e-6:
            raise ValueError(f"lanelets {first} and {then} do not meet (gap {gap:.3f} m)")
        b.left = b.left.copy()
        b.right = b.right.copy()
        b.left[0], b.right[0] = a.left[-1], a.right[-1]
        a.successors.append(then)
        b.predecessors.append(first)

    def link(self, before: Section, after: Section, lanes: dict[int, int]) -> None:
        """Connect lane ``k`` of ``before`` to lane ``lanes[k]`` of ``after``."""
        for k, j in lanes.items():
            self.connect(before[k], after[j])

    def intersection(self, incomings: list[dict[str, list[int]]]) -> int:
        """Add an intersection; each incoming maps ``incoming``/``right``/``straight``/``left``."""
        intersection_id = self.new_id()
        parts = tuple(
            IntersectionIncoming(
                incoming_id=self.new_id(),
                incoming_lanelets=tuple(spec["incoming"]),
                successors_right=tuple(spec.get("right", ())),
                successors_straight=tuple(spec.get("straight", ())),
                successors_left=tuple(spec.get("left", ())),
            )
            for spec in incomings
        )
        self._intersections.append(Intersection(intersection_id, parts))
        return intersection_id

    def bounds(self, lanelet_id: int) -> tuple[FloatArray, FloatArray]:
        """Left and right bound of a draft lanelet."""
        draft = self._drafts[lanelet_id]
        return draft.left, draft.right

    def freeze(
        self,
    ) -> tuple[dict[int, Lanelet], dict[int, TrafficSign], dict[int, Intersection]]:
        """The lanelets, traffic signs and intersections as model objects."""
        lanelets: dict[int, Lanelet] = {}
        for lid, d in self._drafts.items():
            refs = ([d.speed_sign] if d.speed_sign is not None else []) + d.signs
            limit = None if d.speed_sign is None else self._signs[d.speed_sign].max_speed
            lanelets[lid] = Lanelet(
                lanelet_id=lid,
                left_vertices=_rounded(d.left),
                right_vertices=_rounded(d.right),
                predecessors=tuple(d.predecessors),
                successors=tuple(d.successors),
                adjacent_left=d.left_neighbour,
                adjacent_left_same_direction=None if d.left_neighbour is None else d.left_same_direction,
                adjacent_right=d.right_neighbour,
                adjacent_right_same_direction=None if d.right_neighbour is None else True,
                line_marking_left_vertices="dashed" if d.left_neighbour is not None else "solid",
                line_marking_right_vertices="dashed" if d.right_neighbour is not None else "solid",
                lanelet_types=d.types,
                traffic_signs=tuple(refs),
                speed_limit=limit,
            )
        signs = {sid: self._signs[sid] for sid in sorted(self._signs)}
        return lanelets, signs, {i.intersection_id: i for i in self._intersections}


def _number(value: float) -> str:
    """A decimal string that reads back to the same float."""
    return repr(float(value))


def _rounded(points: FloatArray) -> FloatArray:
    """Coordinates to the millimetre's thousandth: short files, exact round trips."""
    return np.asarray(np.round(np.asarray(points, dtype=np.float64), 6), dtype=np.float64)


def vehicle(
    obstacle_id: int,
    states: list[tuple[float, float, float, float]],
    *,
    obstacle_type: str = "car",
    length: float = 4.5,
    width: float = 1.8,
) -> Obstacle:
    """A dynamic obstacle from ``(x, y, heading, speed)`` samples, one per time step from 0.

    The schema requires at least one trajectory state after the initial one.
    """
    if len(states) < 2:
        raise ValueError(f"obstacle {obstacle_id}: needs an initial state and a trajectory state")

    def state(step: int, sample: tuple[float, float, float, float]) -> State:
        x, y, heading, speed = sample
        return State(
            time_step=step,
            position=np.array([round(x, 6), round(y, 6)]),
            orientation=round(heading, 6),
            velocity=round(speed, 6),
        )

    return Obstacle(
        obstacle_id=obstacle_id,
        kind="dynamic",
        obstacle_type=obstacle_type,
        shape=Rectangle(length=length, width=width),
        initial_state=state(0, states[0]),
        trajectory=tuple(state(i, s) for i, s in enumerate(states) if i > 0),
    )
