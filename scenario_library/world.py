"""The environment model behaviors see (paper section III-A).

A lanelet map (the scenario's road network), the planned route, the ego motion state and the other
objects with a decoupled constant-velocity prediction over a horizon. Built afresh each tick from the
scenario and the simulator's state; objects are kept as parallel numpy arrays so that selecting the
relevant ones for a maneuver is vectorised.
"""

from __future__ import annotations

import bisect
import functools
import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal, TypeVar

import numpy as np
import numpy.typing as npt
import shapely
from shapely.geometry.base import BaseGeometry

from scenario_library.commands import ObjectRole, PredictedObject
from scenario_library.commonroad.model import PlanningProblem, Scenario
from scenario_library.lane_frame import LaneFrame, LanePoints
from scenario_library.network import LanePosition, RoadNetwork
from scenario_library.routing import Route

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]

__all__ = [
    "DEFAULT_HORIZON",
    "DEFAULT_PREDICTION_STEP",
    "EgoState",
    "Gap",
    "Lead",
    "Objects",
    "TrackedObject",
    "TurnSignal",
    "World",
]

DEFAULT_HORIZON = 5.0
"""How far (s) object predictions reach."""

DEFAULT_PREDICTION_STEP = 0.5
"""Spacing (s) of predicted states."""


SlotT = TypeVar("SlotT")


@dataclass(slots=True)
class _LaneIndex:
    """The world's own per-tick slot: objects per lane of the frame, sorted by station, for `gap`."""

    index: dict[int, tuple[list[float], list[int]]] | None = None


@functools.lru_cache(maxsize=16)
def _times(horizon: float, step: float) -> FloatArray:
    times = np.arange(0.0, horizon + 1e-9, step)
    times.flags.writeable = False
    return times


@dataclass(frozen=True, slots=True)
class EgoState:
    """Ego motion state: box centre, heading, signed velocity, acceleration, steering, size."""

    x: float
    y: float
    heading: float
    velocity: float
    acceleration: float = 0.0
    steering: float = 0.0
    length: float = 4.508
    width: float = 1.61

    @property
    def box(self) -> tuple[float, float, float, float, float]:
        """``(x, y, heading, length, width)`` for the collision checks."""
        return self.x, self.y, self.heading, self.length, self.width

    def polygon(self) -> BaseGeometry:
        """The ego's outline as a shapely polygon (the situation and the metrics both ask per tick)."""
        return _outline(self.x, self.y, self.heading, self.length, self.width)


@functools.lru_cache(maxsize=8)
def _outline(x: float, y: float, heading: float, length: float, width: float) -> BaseGeometry:
    """The outline of a box, kept by value: an `EgoState` stays immutable and still builds it once."""
    c, s = math.cos(heading), math.sin(heading)
    ax, ay = 0.5 * length * c, 0.5 * length * s
    bx, by = -0.5 * width * s, 0.5 * width * c
    ring = np.array(
        (
            (x + ax + bx, y + ay + by),
            (x - ax + bx, y - ay + by),
            (x - ax - bx, y - ay - by),
            (x + ax - bx, y + ay - by),
        )
    )
    polygon = shapely.polygons(ring)
    assert isinstance(polygon, shapely.Polygon)
    return polygon


@dataclass(frozen=True, slots=True)
class TrackedObject:
    """One other road user as the environment model knows it (box centre pose)."""

    object_id: int
    kind: str
    obstacle_type: str
    x: float
    y: float
    heading: float
    velocity: float
    length: float
    width: float


@dataclass(frozen=True, slots=True, eq=False)
class Objects:
    """All other road users now, as parallel arrays; ``kind`` is agent, replay, static or pedestrian."""

    ids: IntArray
    kinds: tuple[str, ...]
    obstacle_types: tuple[str, ...]
    x: FloatArray
    y: FloatArray
    heading: FloatArray
    velocity: FloatArray
    length: FloatArray
    width: FloatArray

    @staticmethod
    def empty() -> Objects:
        """No objects."""
        z = np.zeros(0)
        return Objects(np.zeros(0, dtype=np.int64), (), (), z, z, z, z, z, z)

    @staticmethod
    def concatenate(parts: list[Objects]) -> Objects:
        """Several object lists as one, in order."""
        return Objects(
            ids=np.concatenate([p.ids for p in parts]),
            kinds=tuple(k for p in parts for k in p.kinds),
            obstacle_types=tuple(t for p in parts for t in p.obstacle_types),
            x=np.concatenate([p.x for p in parts]),
            y=np.concatenate([p.y for p in parts]),
            heading=np.concatenate([p.heading for p in parts]),
            velocity=np.concatenate([p.velocity for p in parts]),
            length=np.concatenate([p.length for p in parts]),
            width=np.concatenate([p.width for p in parts]),
        )

    def __len__(self) -> int:
        return len(self.ids)

    def __getitem__(self, index: int) -> TrackedObject:
        return TrackedObject(
            int(self.ids[index]),
            self.kinds[index],
            self.obstacle_types[index],
            float(self.x[index]),
            float(self.y[index]),
            float(self.heading[index]),
            float(self.velocity[index]),
            float(self.length[index]),
            float(self.width[index]),
        )

    def __iter__(self) -> Iterator[TrackedObject]:
        return (self[i] for i in range(len(self)))

    def index_of(self, object_id: int) -> int:
        """Position of an object in the arrays; `KeyError` naming the id if it is not there."""
        found = np.nonzero(self.ids == object_id)[0]
        if len(found) == 0:
            raise KeyError(f"no object with id {object_id} in the environment model")
        return int(found[0])

    def prediction_times(
        self, horizon: float = DEFAULT_HORIZON, step: float = DEFAULT_PREDICTION_STEP
    ) -> FloatArray:
        """Times (s from now) at which predictions are given, starting at 0 (read-only)."""
        return _times(horizon, step)

    def predict(self, horizon: float = DEFAULT_HORIZON, step: float = DEFAULT_PREDICTION_STEP) -> FloatArray:
        """Constant-velocity prediction of every object: positions of shape ``(n, k, 2)``."""
        times = self.prediction_times(horizon, step)
        vx = self.velocity * np.cos(self.heading)
        vy = self.velocity * np.sin(self.heading)
        px = self.x[:, None] + vx[:, None] * times[None, :]
        py = self.y[:, None] + vy[:, None] * times[None, :]
        return np.stack([px, py], axis=-1)

    def predicted(
        self,
        index: int,
        *,
        role: ObjectRole = "leading",
        acc: bool = False,
        horizon: float = DEFAULT_HORIZON,
        step: float = DEFAULT_PREDICTION_STEP,
    ) -> PredictedObject:
        """One object with its constant-velocity prediction, ready for a driving command."""
        return self.predictions([index], role=role, acc=(acc,), horizon=horizon, step=step)[0]

    def predictions(
        self,
        indices: Sequence[int],
        *,
        role: ObjectRole = "leading",
        acc: Sequence[bool] = (),
        horizon: float = DEFAULT_HORIZON,
        step: float = DEFAULT_PREDICTION_STEP,
    ) -> tuple[PredictedObject, ...]:
        """Several objects with their constant-velocity predictions (see `predicted`), computed
        together: a corridor command takes the few closest each tick. ``acc[k]`` flags the k-th."""
        times = self.prediction_times(horizon, step)
        rows = [int(i) for i in indices]
        # Plain floats read one by one (``item``: the same values, without numpy scalars); the few
        # objects a command takes cost more in array calls than in arithmetic.
        x_of, y_of, heading_of, speed_of = self.x.item, self.y.item, self.heading.item, self.velocity.item
        xs, ys = [x_of(i) for i in rows], [y_of(i) for i in rows]
        headings, speeds = [heading_of(i) for i in rows], [speed_of(i) for i in rows]
        lengths, widths = [self.length.item(i) for i in rows], [self.width.item(i) for i in rows]
        ids = [self.ids.item(i) for i in rows]
        motion = np.array(
            [
                [x, y, v * math.cos(h), v * math.sin(h)]
                for x, y, v, h in zip(xs, ys, speeds, headings, strict=True)
            ]
        ).reshape(len(rows), 1, 4)
        positions = motion[:, :, :2] + motion[:, :, 2:] * times[:, None]  # (n, k, 2)
        held = np.repeat(np.array([headings, speeds])[:, :, None], len(times), axis=2)
        positions.flags.writeable = False  # each object's rows are read-only views
        held.flags.writeable = False
        heading_rows, speed_rows = held[0], held[1]
        found: list[PredictedObject] = []
        for n, i in enumerate(rows):
            length, width = lengths[n], widths[n]
            fields = (
                ids[n],
                self.obstacle_types[i],
                length,
                width,
                times,
                positions[n],
                heading_rows[n],
                speed_rows[n],
                role,
                n < len(acc) and acc[n],
            )
            ok = math.isfinite(xs[n] + ys[n] + headings[n] + speeds[n])
            if ok and length > 0 and width > 0:
                found.append(PredictedObject(*fields))
            else:
                found.append(PredictedObject.of(*fields))  # the checked constructor names what is wrong
        return tuple(found)

    def inside(self, area: BaseGeometry) -> BoolArray:
        """Which objects have their centre inside ``area`` (a corridor polygon, say)."""
        if len(self) == 0:
            return np.zeros(0, dtype=bool)
        result: BoolArray = np.asarray(shapely.contains_xy(area, self.x, self.y), dtype=bool)
        return result


@dataclass(frozen=True, slots=True)
class Lead:
    """The closest object ahead in the ego's lane: bumper gap, closing speed, TTC and headway."""

    object_id: int
    distance: float
    velocity: float
    ttc: float
    headway: float


@dataclass(frozen=True, slots=True)
class Gap:
    """The closest objects ahead and behind in one lane; ``exists`` is false without such a lane."""

    exists: bool
    ahead: Lead | None
    behind: Lead | None


@dataclass(frozen=True, slots=True)
class TurnSignal:
    """The ego's turn signal: the side it flashes on (``None``: off) and for how long it has (s).

    The vehicle keeps it from step to step (`after`); the world of a tick shows it as the commands
    so far have set it, so a behavior can tell how long it has indicated.
    """

    side: Literal["left", "right"] | None = None
    duration: float = 0.0

    def after(self, side: Literal["left", "right"] | None, dt: float) -> TurnSignal:
        """The signal one step of ``dt`` later, ``side`` being what this step's command asks for."""
        if side is None:
            return _SIGNAL_OFF
        return TurnSignal(side, self.duration + dt if side == self.side else dt)

    def time_on(self, side: Literal["left", "right"]) -> float:
        """How long (s) it has flashed on ``side`` (0 when it is off or on the other side)."""
        return self.duration if side == self.side else 0.0


_SIGNAL_OFF = TurnSignal()


@dataclass(slots=True)
class _EgoLaneletsSlot:
    lanelets: tuple[int, ...] | None = None


@dataclass(frozen=True, slots=True, eq=False)
class World:
    """The environment model at one tick (paper III-A).

    ``lane_position`` locates the ego's centre on the map; ``lead`` is the closest object ahead in
    its lane (``None`` on a free lane). ``lanes`` lays the lanes on one station axis,
    ``object_lanes`` places every object on it (point ``i`` is ``objects[i]``; an object may lie on
    two lanes) and ``ego_lane`` is the ego's ``(lane, station)``; `gap` uses them. ``turn_signal`` is
    the ego's indicator as the commands so far have set it. `slot` gives each
    package typed per-tick storage of its own: features computed for the situation can be reused by
    the commands.
    """

    scenario: Scenario
    network: RoadNetwork
    route: Route | None
    problem: PlanningProblem | None
    time: float
    step: int
    dt: float
    ego: EgoState
    objects: Objects
    lane_position: LanePosition | None = None
    lead: Lead | None = None
    prediction_horizon: float = DEFAULT_HORIZON
    lanes: LaneFrame | None = None
    object_lanes: LanePoints | None = None
    ego_lane: tuple[int, float] | None = None
    turn_signal: TurnSignal = _SIGNAL_OFF
    # Not an argument: a world derived with dataclasses.replace starts with empty slots of its own.
    _slots: dict[type[Any], Any] = field(default_factory=dict, init=False, repr=False, compare=False)

    def slot(self, kind: type[SlotT]) -> SlotT:
        """This tick's one instance of ``kind``, made by ``kind()`` on first use.

        ``kind`` is a small mutable dataclass of named, typed fields that one module owns (the
        collision assessment's, the situation's): what it derives from this world is kept for the
        rest of the tick without string keys, and `World` needs to know nothing of it.
        """
        found = self._slots.get(kind)
        if found is None:
            found = self._slots[kind] = kind()
        return found

    @property
    def map(self) -> RoadNetwork:
        """The lanelet map (paper: "lanelet map")."""
        return self.network

    @property
    def ego_lanelet(self) -> int | None:
        """The lanelet the ego's centre lies in, ``None`` off the road."""
        p = self.lane_position
        return p.lanelet_id if p is not None and p.inside else None

    def ego_lanelets(self) -> tuple[int, ...]:
        """The lanelets the ego's outline overlaps, looked up once per world: the behaviors' binding
        speed limit and the step's metrics both read them."""
        slot = self.slot(_EgoLaneletsSlot)
        if slot.lanelets is None:
            slot.lanelets = self.network.lanelets_intersecting(self.ego.polygon())
        return slot.lanelets

    @property
    def on_route(self) -> bool:
        """Whether the ego's lanelet belongs to the route's corridor."""
        lanelet = self.ego_lanelet
        return self.route is not None and lanelet is not None and lanelet in self.route

    def predict(self) -> FloatArray:
        """Constant-velocity prediction of all objects over the horizon, ``(n, k, 2)``."""
        return self.objects.predict(self.prediction_horizon)

    def _lane_index(self) -> dict[int, tuple[list[float], list[int]]]:
        """Per lane of the frame, the stations of the objects on it in increasing order (ties in the
        order the objects were placed) and the objects' indices; built once per tick for `gap`."""
        scratch = self.slot(_LaneIndex)
        if scratch.index is not None:
            return scratch.index
        index: dict[int, tuple[list[float], list[int]]] = {}
        on = self.object_lanes
        if on is not None:
            order = np.lexsort((on.station, on.lane))  # stable: equal stations keep their order
            for lane, station, point in zip(
                on.lane[order].tolist(), on.station[order].tolist(), on.point[order].tolist(), strict=True
            ):
                stations, points = index.setdefault(lane, ([], []))
                stations.append(station)
                points.append(point)
        scratch.index = index
        return index

    def gap(self, side: Literal["left", "ego", "right"] = "ego") -> Gap:
        """The closest objects ahead of and behind the ego in its lane or a neighbouring one.

        Distances are bumper to bumper along the lane; TTC ahead uses the ego's closing speed on
        the object ahead, TTC behind the object's closing speed on the ego.
        """
        if self.lanes is None or self.object_lanes is None or self.ego_lane is None:
            return Gap(False, None, None)
        lane, station = self.ego_lane
        if side != "ego":
            lanes, stations = self.lanes.adjacent_station(np.array([station]), 1 if side == "left" else -1)
            lane, station = int(lanes[0]), float(stations[0])
            if lane < 0:
                return Gap(False, None, None)
        placed, points = self._lane_index().get(lane, ([], []))
        heading = float(self.lanes.segment_heading[self.lanes.segment_at(station, lane)])
        v_ego = self.ego.velocity * math.cos(self.ego.heading - heading)
        found: list[Lead | None] = []
        first_ahead = bisect.bisect_right(placed, station)
        for ahead in (True, False):
            k = first_ahead if ahead else first_ahead - 1
            if not 0 <= k < len(placed):
                found.append(None)
                continue
            if not ahead:
                k = bisect.bisect_left(placed, placed[k])  # of equal stations, the first placed
            i = points[k]
            distance = abs(placed[k] - station) - 0.5 * (self.ego.length + float(self.objects.length[i]))
            v_obj = float(self.objects.velocity[i] * math.cos(self.objects.heading[i] - heading))
            closing = v_ego - v_obj if ahead else v_obj - v_ego
            ttc = distance / closing if closing > 1e-9 else math.inf
            ttc = 0.0 if distance <= 0 else ttc
            follower_speed = v_ego if ahead else v_obj
            headway = max(distance, 0.0) / follower_speed if follower_speed > 1e-9 else math.inf
            found.append(Lead(int(self.objects.ids[i]), distance, v_obj, ttc, headway))
        return Gap(True, found[0], found[1])
