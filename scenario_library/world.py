"""The environment model behaviors see (paper section III-A).

A lanelet map (the scenario's road network), the planned route, the ego motion state and the other
objects with a decoupled constant-velocity prediction over a horizon. Built afresh each tick from the
scenario and the simulator's state; objects are kept as parallel numpy arrays so that selecting the
relevant ones for a maneuver is vectorised.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
import shapely
from shapely.geometry.base import BaseGeometry

from scenario_library.commands import ObjectRole, PredictedObject
from scenario_library.commonroad.model import PlanningProblem, Scenario
from scenario_library.network import LanePosition, RoadNetwork
from scenario_library.routing import Route

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]

__all__ = [
    "DEFAULT_HORIZON",
    "DEFAULT_PREDICTION_STEP",
    "EgoState",
    "Lead",
    "Objects",
    "TrackedObject",
    "World",
]

DEFAULT_HORIZON = 5.0
"""How far (s) object predictions reach."""

DEFAULT_PREDICTION_STEP = 0.5
"""Spacing (s) of predicted states."""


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
        """The ego's outline as a shapely polygon."""
        c, s = math.cos(self.heading), math.sin(self.heading)
        hl, hw = 0.5 * self.length, 0.5 * self.width
        corners = np.array([(hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw)])
        ring = np.column_stack(
            [self.x + corners[:, 0] * c - corners[:, 1] * s, self.y + corners[:, 0] * s + corners[:, 1] * c]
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
        times = self.prediction_times(horizon, step)
        heading = float(self.heading[index])
        v = float(self.velocity[index])
        positions = np.empty((len(times), 2))
        positions[:, 0] = self.x[index] + v * math.cos(heading) * times
        positions[:, 1] = self.y[index] + v * math.sin(heading) * times
        headings = np.full(len(times), heading)
        velocities = np.full(len(times), v)
        for array in (positions, headings, velocities):
            array.flags.writeable = False
        return PredictedObject(
            object_id=int(self.ids[index]),
            obstacle_type=self.obstacle_types[index],
            length=float(self.length[index]),
            width=float(self.width[index]),
            times=times,
            positions=positions,
            headings=headings,
            velocities=velocities,
            role=role,
            acc=acc,
        )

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


@dataclass(frozen=True, slots=True, eq=False)
class World:
    """The environment model at one tick (paper III-A).

    ``lane_position`` locates the ego's centre on the map; ``lead`` is the closest object ahead in
    its lane (``None`` on a free lane).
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
    extras: dict[str, object] = field(default_factory=dict)

    @property
    def map(self) -> RoadNetwork:
        """The lanelet map (paper: "lanelet map")."""
        return self.network

    @property
    def ego_lanelet(self) -> int | None:
        """The lanelet the ego's centre lies in, ``None`` off the road."""
        p = self.lane_position
        return p.lanelet_id if p is not None and p.inside else None

    @property
    def on_route(self) -> bool:
        """Whether the ego's lanelet belongs to the route's corridor."""
        lanelet = self.ego_lanelet
        return self.route is not None and lanelet is not None and lanelet in self.route

    def predict(self) -> FloatArray:
        """Constant-velocity prediction of all objects over the horizon, ``(n, k, 2)``."""
        return self.objects.predict(self.prediction_horizon)
