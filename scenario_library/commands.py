"""Driving commands, the output of behaviors (paper section III-B).

Two representations: a corridor-based command for structured roads (left and right bound, a
reference line with velocity objectives, the objects relevant to the maneuver with their predictions,
virtual stop objects and the maneuver variant) and a trajectory-based command for unstructured
areas such as parking lots, which may drive backwards. Both are immutable values; the simulator's
tracking controller executes them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal, TypeAlias

import numpy as np
import numpy.typing as npt
import shapely
from shapely.geometry.base import BaseGeometry

from scenario_library.corridor import Corridor
from scenario_library.errors import ScenarioLibraryError

FloatArray = npt.NDArray[np.float64]

ObjectRole: TypeAlias = Literal["leading", "following", "crossing", "oncoming", "static", "other"]
"""How an object relates to the maneuver; ``leading`` objects are the usual ACC targets."""

__all__ = [
    "CommandError",
    "CorridorCommand",
    "DrivingCommand",
    "ManeuverVariant",
    "ObjectRole",
    "PredictedObject",
    "TrajectoryCommand",
    "VirtualStop",
    "corridor_command",
]


class CommandError(ScenarioLibraryError, ValueError):
    """A driving command whose geometry or profile is unusable; the message names the field."""


def _array(values: npt.ArrayLike, name: str, shape: tuple[int | None, ...]) -> FloatArray:
    if (
        isinstance(values, np.ndarray)
        and values.dtype == np.float64
        and not values.flags.writeable
        and values.ndim == len(shape)
    ):
        # A frozen float array was checked where it was frozen (the reader, another command).
        if any(want is not None and got != want for got, want in zip(values.shape, shape, strict=True)):
            raise CommandError(f"{name}: expected shape {shape}, got {values.shape}")
        return values
    array = np.array(values, dtype=np.float64)
    if array.ndim != len(shape) or any(
        want is not None and got != want for got, want in zip(array.shape, shape, strict=True)
    ):
        raise CommandError(f"{name}: expected shape {shape}, got {array.shape}")
    if not np.isfinite(array).all():
        raise CommandError(f"{name}: contains non-finite values")
    if array.flags.writeable:
        array.flags.writeable = False
    return array


_FLOAT64 = np.dtype(np.float64)


def _fits(got: tuple[int, ...], shape: tuple[int | None, ...]) -> bool:
    """Whether an array shape ``got`` is ``shape`` (``None``: any size), unrolled for one or two axes."""
    if len(got) != len(shape):
        return False
    if len(shape) == 1:
        return shape[0] is None or got[0] == shape[0]
    if len(shape) == 2:
        return (shape[0] is None or got[0] == shape[0]) and (shape[1] is None or got[1] == shape[1])
    return all(want is None or size == want for size, want in zip(got, shape, strict=True))


def _checked(values: object, name: str, shape: tuple[int | None, ...]) -> FloatArray:
    """``values`` if it is a read-only float64 array of ``shape`` (as `_array` returns), else an error.

    The constructors of the command types take checked arrays only; their ``of`` class methods build
    them from anything array-like. (Every command a tick builds passes here several times.)
    """
    if (
        isinstance(values, np.ndarray)
        and (values.dtype is _FLOAT64 or values.dtype == np.float64)
        and not values.flags.writeable
        and _fits(values.shape, shape)
    ):
        return values
    found: object = values.shape if isinstance(values, np.ndarray) else type(values).__name__
    raise CommandError(f"{name}: needs a read-only float64 array of shape {shape}, got {found} (see .of)")


_NO_STATIONS: FloatArray = np.empty(0)
_NO_STATIONS.flags.writeable = False
"""The stations a constructor call without them gets: of the wrong length, so it is refused."""


def _stations(line: FloatArray) -> FloatArray:
    steps = np.hypot(*np.diff(line, axis=0).T)
    stations = np.concatenate(([0.0], np.cumsum(steps)))
    stations.flags.writeable = False
    return stations


@dataclass(frozen=True, slots=True, eq=False)
class PredictedObject:
    """An object relevant to a maneuver with its prediction (positions at ``times`` from now).

    ``acc`` flags the object as one the ego follows in ACC (paper: "flagged as ACC objects in the
    maneuver variant"). Positions are box centres.
    """

    object_id: int
    obstacle_type: str
    length: float
    width: float
    times: FloatArray
    positions: FloatArray
    headings: FloatArray
    velocities: FloatArray
    role: ObjectRole = "leading"
    acc: bool = False

    def __post_init__(self) -> None:
        n = len(_checked(self.times, f"object {self.object_id} times", (None,)))
        _checked(self.positions, f"object {self.object_id} positions", (n, 2))
        _checked(self.headings, f"object {self.object_id} headings", (n,))
        _checked(self.velocities, f"object {self.object_id} velocities", (n,))

    @classmethod
    def of(
        cls,
        object_id: int,
        obstacle_type: str,
        length: float,
        width: float,
        times: npt.ArrayLike,
        positions: npt.ArrayLike,
        headings: npt.ArrayLike,
        velocities: npt.ArrayLike,
        role: ObjectRole = "leading",
        acc: bool = False,
    ) -> PredictedObject:
        """An object from any array-like prediction, checked: matching lengths, increasing times,
        finite values, positive size. The constructor itself takes arrays built so (read-only float
        arrays of matching lengths) and checks only their shapes, as the environment model builds
        a few per tick."""
        checked_times = _array(times, f"object {object_id} times", (None,))
        n = len(checked_times)
        if n == 0:
            raise CommandError(f"object {object_id}: the prediction has no states")
        if n > 1 and not (checked_times[1:] > checked_times[:-1]).all():
            raise CommandError(f"object {object_id}: prediction times must increase")
        checked_positions = _array(positions, f"object {object_id} positions", (n, 2))
        checked_headings = _array(headings, f"object {object_id} headings", (n,))
        checked_velocities = _array(velocities, f"object {object_id} velocities", (n,))
        if not (length > 0 and width > 0):
            raise CommandError(f"object {object_id}: length and width must be positive")
        return cls(
            object_id,
            obstacle_type,
            length,
            width,
            checked_times,
            checked_positions,
            checked_headings,
            checked_velocities,
            role,
            acc,
        )

    @property
    def position(self) -> FloatArray:
        """Position now (the first predicted state)."""
        result: FloatArray = self.positions[0]
        return result

    @property
    def velocity(self) -> float:
        """Velocity now."""
        return float(self.velocities[0])


@dataclass(frozen=True, slots=True)
class VirtualStop:
    """A virtual object the ego's front must stop at: ``station`` metres along the reference line.

    Stop lines, red lights, the end of a lane before a needed lane change, a yielding point.
    """

    station: float
    reason: str = "stop"

    def __post_init__(self) -> None:
        if not math.isfinite(self.station):
            raise CommandError(f"virtual stop ({self.reason}): station must be finite")


@dataclass(frozen=True, slots=True)
class ManeuverVariant:
    """The chosen maneuver and homotopy class: which side each object is passed on.

    ``name`` is e.g. ``follow_lane``, ``change_left``, ``change_right``, ``stop``, ``evade_left``;
    ``passing`` holds ``(object_id, side)`` with side ``left``, ``right``, ``behind`` or ``ahead``.
    ``target_lanelets`` are the lanelets the maneuver ends in (a lane change is complete once the
    full ego shape lies within them).
    """

    name: str = "follow_lane"
    passing: tuple[tuple[int, str], ...] = ()
    target_lanelets: tuple[int, ...] = ()

    @property
    def is_lane_change(self) -> bool:
        """Whether the maneuver moves the ego into a neighbouring lane."""
        return self.name in ("change_left", "change_right")

    @property
    def signal(self) -> Literal["left", "right"] | None:
        """The side the turn signal flashes on during this maneuver (``None``: off): while indicating
        an intention (``indicate_*``) and through a lane change."""
        if self.name in ("indicate_left", "change_left"):
            return "left"
        if self.name in ("indicate_right", "change_right"):
            return "right"
        return None


@dataclass(frozen=True, slots=True, eq=False)
class CorridorCommand:
    """Corridor-based driving command for structured environments (paper Fig. 1).

    ``velocities[i]`` is the velocity objective at ``reference[i]`` (m/s, from speed limits and
    curvature). Unless ``open_end``, the end of the reference line acts as a virtual stop: the
    ego never drives out of its corridor. ``max_deceleration`` bounds the braking the controller
    uses for comfort; virtual stops and ACC objects may demand more, up to the vehicle's limit.
    ``occupied_limit`` is the speed limit binding the ego where the command is given (m/s; inf
    where none is known; `RoadNetwork.binding_speed_limit`): a corridor starts at the ego, so a
    limit still under its rear, or in the lane a change leaves, is on no point of it; the
    controller does not aim above it.
    """

    left_bound: FloatArray
    right_bound: FloatArray
    reference: FloatArray
    velocities: FloatArray
    objects: tuple[PredictedObject, ...] = ()
    stops: tuple[VirtualStop, ...] = ()
    variant: ManeuverVariant = field(default_factory=ManeuverVariant)
    lanelet_ids: tuple[int, ...] = ()
    open_end: bool = False
    max_deceleration: float = 3.0
    _stations: FloatArray = field(default_factory=lambda: _NO_STATIONS, repr=False)
    occupied_limit: float = math.inf

    def __post_init__(self) -> None:
        if not self.occupied_limit >= 0:
            raise CommandError(f"occupied_limit must be a speed >= 0, got {self.occupied_limit}")
        _checked(self.left_bound, "left_bound", (None, 2))
        _checked(self.right_bound, "right_bound", (None, 2))
        n = len(_checked(self.reference, "reference", (None, 2)))
        _checked(self.velocities, "velocities", (n,))
        _checked(self._stations, "stations", (n,))

    @classmethod
    def of(
        cls,
        left_bound: npt.ArrayLike,
        right_bound: npt.ArrayLike,
        reference: npt.ArrayLike,
        velocities: npt.ArrayLike,
        objects: tuple[PredictedObject, ...] = (),
        stops: tuple[VirtualStop, ...] = (),
        variant: ManeuverVariant | None = None,
        lanelet_ids: tuple[int, ...] = (),
        open_end: bool = False,
        max_deceleration: float = 3.0,
    ) -> CorridorCommand:
        """A command from any array-like geometry, checked: at least two points per line, finite
        values, non-negative velocity objectives, a reference line without repeated points."""
        bounds = []
        for name, bound in (("left_bound", left_bound), ("right_bound", right_bound)):
            checked = _array(bound, name, (None, 2))
            if len(checked) < 2:
                raise CommandError(f"{name}: a bound needs at least two points")
            bounds.append(checked)
        line = _array(reference, "reference", (None, 2))
        if len(line) < 2:
            raise CommandError("reference: the reference line needs at least two points")
        objectives = _array(velocities, "velocities", (len(line),))
        if np.any(objectives < 0):
            raise CommandError("velocities: velocity objectives must not be negative")
        stations = _stations(line)
        if np.any(np.diff(stations) <= 0):
            raise CommandError("reference: consecutive points must differ")
        if not max_deceleration > 0:
            raise CommandError("max_deceleration must be positive")
        return cls(
            bounds[0],
            bounds[1],
            line,
            objectives,
            tuple(objects),
            tuple(stops),
            variant if variant is not None else ManeuverVariant(),
            lanelet_ids,
            open_end,
            max_deceleration,
            stations,
        )

    @property
    def stations(self) -> FloatArray:
        """Arc length of the reference line at each of its points."""
        return self._stations

    def derive(
        self,
        *,
        objects: tuple[PredictedObject, ...] | None = None,
        stops: tuple[VirtualStop, ...] | None = None,
        variant: ManeuverVariant | None = None,
        velocities: npt.ArrayLike | None = None,
        occupied_limit: float | None = None,
    ) -> CorridorCommand:
        """The same corridor with other objects, stops, variant, velocity objectives or occupied
        limit, sharing the checked geometry (only new velocities are checked, as `of` checks them).

        Behaviors that keep a corridor over several ticks refresh only what changes each tick.
        """
        objectives = self.velocities
        if velocities is not None:
            objectives = _array(velocities, "velocities", (len(self.reference),))
            if np.any(objectives < 0):
                raise CommandError("velocities: velocity objectives must not be negative")
        return type(self)(  # the constructor, not dataclasses.replace: a tick derives several
            self.left_bound,
            self.right_bound,
            self.reference,
            objectives,
            self.objects if objects is None else tuple(objects),
            self.stops if stops is None else tuple(stops),
            self.variant if variant is None else variant,
            self.lanelet_ids,
            self.open_end,
            self.max_deceleration,
            self._stations,
            self.occupied_limit if occupied_limit is None else occupied_limit,
        )

    @property
    def length(self) -> float:
        """Length of the reference line (m)."""
        return float(self._stations[-1])

    def velocity_at(self, station: npt.ArrayLike) -> FloatArray:
        """Velocity objective at arc lengths along the reference line (clamped at its ends)."""
        where = np.asarray(station, dtype=np.float64)
        result: FloatArray = np.asarray(np.interp(where, self._stations, self.velocities))
        return result

    @property
    def acc_objects(self) -> tuple[PredictedObject, ...]:
        """The objects flagged for ACC."""
        return tuple(o for o in self.objects if o.acc)

    def all_stops(self) -> tuple[VirtualStop, ...]:
        """The virtual stops including the corridor end (unless ``open_end``), nearest first."""
        stops = list(self.stops)
        if not self.open_end:
            stops.append(VirtualStop(self.length, "corridor end"))
        return tuple(sorted(stops, key=lambda s: s.station))

    def polygon(self) -> BaseGeometry:
        """The corridor area: left bound, then right bound reversed."""
        outline = np.concatenate([self.left_bound, self.right_bound[::-1]])
        shape = shapely.Polygon(outline)
        return shape if shape.is_valid else shapely.make_valid(shape)


@dataclass(frozen=True, slots=True, eq=False)
class TrajectoryCommand:
    """Trajectory-based driving command for unstructured areas (parking, leaving a garage).

    Box-centre poses with signed velocities: a negative velocity drives backwards. The path is
    followed slowly; the vehicle stops at its last point.
    """

    positions: FloatArray
    headings: FloatArray
    velocities: FloatArray
    variant: ManeuverVariant = field(default_factory=lambda: ManeuverVariant("trajectory"))
    objects: tuple[PredictedObject, ...] = ()
    max_deceleration: float = 2.0
    _stations: FloatArray = field(default_factory=lambda: _NO_STATIONS, repr=False)

    def __post_init__(self) -> None:
        n = len(_checked(self.positions, "positions", (None, 2)))
        _checked(self.headings, "headings", (n,))
        _checked(self.velocities, "velocities", (n,))
        _checked(self._stations, "stations", (n,))

    @classmethod
    def of(
        cls,
        positions: npt.ArrayLike,
        headings: npt.ArrayLike,
        velocities: npt.ArrayLike,
        variant: ManeuverVariant | None = None,
        objects: tuple[PredictedObject, ...] = (),
        max_deceleration: float = 2.0,
    ) -> TrajectoryCommand:
        """A command from any array-like poses, checked: at least two distinct consecutive poses,
        finite values, matching lengths, a positive deceleration bound."""
        poses = _array(positions, "positions", (None, 2))
        if len(poses) < 2:
            raise CommandError("positions: a trajectory needs at least two poses")
        n = len(poses)
        checked_headings = _array(headings, "headings", (n,))
        checked_velocities = _array(velocities, "velocities", (n,))
        stations = _stations(poses)
        if np.any(np.diff(stations) <= 0):
            raise CommandError("positions: consecutive poses must differ")
        if not max_deceleration > 0:
            raise CommandError("max_deceleration must be positive")
        return cls(
            poses,
            checked_headings,
            checked_velocities,
            variant if variant is not None else ManeuverVariant("trajectory"),
            tuple(objects),
            max_deceleration,
            stations,
        )

    @property
    def stations(self) -> FloatArray:
        """Arc length along the path at each pose."""
        return self._stations

    @property
    def length(self) -> float:
        """Length of the path (m)."""
        return float(self._stations[-1])

    @property
    def reverse(self) -> bool:
        """Whether any part of the trajectory is driven backwards."""
        return bool(np.any(self.velocities < 0))


DrivingCommand: TypeAlias = CorridorCommand | TrajectoryCommand


def corridor_command(
    corridor: Corridor,
    *,
    objects: tuple[PredictedObject, ...] = (),
    stops: tuple[VirtualStop, ...] = (),
    variant: ManeuverVariant | None = None,
    open_end: bool = False,
    max_deceleration: float = 3.0,
) -> CorridorCommand:
    """A corridor command on a maneuver corridor built from the map (`scenario_library.corridor`).

    The corridor's velocity objectives (speed limits, lowered in curves) become the command's.
    """
    return CorridorCommand.of(
        left_bound=corridor.left,
        right_bound=corridor.right,
        reference=corridor.reference,
        velocities=corridor.velocity_objectives,
        objects=objects,
        stops=stops,
        variant=variant if variant is not None else ManeuverVariant(),
        lanelet_ids=corridor.lanelet_ids,
        open_end=open_end,
        max_deceleration=max_deceleration,
    )
