"""Immutable value types of a CommonRoad scenario.

Names follow ``commonroad-io`` where it has one. Polylines are read-only ``(n, 2)`` float arrays,
id tables are read-only mappings; equality compares arrays by value, so a scenario read, written and
read again compares equal to the first one.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field, fields
from itertools import repeat
from operator import call
from typing import Any, Literal, TypeAlias, TypeVar, cast

import numpy as np
import numpy.typing as npt
import shapely
from shapely.geometry.base import BaseGeometry

from scenario_library.commonroad.errors import ScenarioWarning

__all__ = [
    "MAX_SPEED_SIGN_IDS",
    "PLACEHOLDER_DATE",
    "SCENARIO_TAGS",
    "STATE_QUANTITIES",
    "Circle",
    "Environment",
    "ExactOrInterval",
    "FrozenMap",
    "GeoTransformation",
    "Intersection",
    "IntersectionIncoming",
    "Interval",
    "Lanelet",
    "LaneletSet",
    "Location",
    "Obstacle",
    "ObstacleKind",
    "Occupancy",
    "PlanningProblem",
    "Polygon",
    "Position",
    "Rectangle",
    "Scenario",
    "Shape",
    "ShapeGroup",
    "SignalState",
    "State",
    "StopLine",
    "TimeStep",
    "TrafficLight",
    "TrafficLightCycleElement",
    "TrafficSign",
    "TrafficSignElement",
    "Vertices",
    "as_vertices",
    "lanelet_polygons",
    "polygon_geometries",
    "unchecked",
    "unchecked_one",
]

Vertices: TypeAlias = npt.NDArray[np.float64]
"""A read-only ``(n, 2)`` float array (a polyline or polygon outline), or ``(2,)`` for a point."""

K = TypeVar("K")
V = TypeVar("V")

ObstacleKind: TypeAlias = Literal["static", "dynamic", "environment", "phantom"]

PLACEHOLDER_DATE = "1970-01-01"
"""A scenario's ``date`` where the file gave none: the writer writes it (the schema requires a date),
and the reader reads a file without one as it, so that such a file survives a round trip."""

SCENARIO_TAGS: frozenset[str] = frozenset(
    {
        "interstate",
        "highway",
        "urban",
        "comfort",
        "critical",
        "evasive",
        "cut_in",
        "illegal_cutin",
        "intersection",
        "lane_change",
        "lane_following",
        "merging_lanes",
        "multi_lane",
        "no_oncoming_traffic",
        "oncoming_traffic",
        "parallel_lanes",
        "race_track",
        "roundabout",
        "rural",
        "simulated",
        "single_lane",
        "slip_road",
        "speed_limit",
        "traffic_jam",
        "turn_left",
        "turn_right",
        "two_lane",
        "emergency_braking",
    }
)
"""The scenario tags CommonRoad 2020a knows."""

MAX_SPEED_SIGN_IDS: frozenset[str] = frozenset(
    {"274", "R2-1", "r301", "B14", "C43", "B31", "R15", "3.24", "\u03a1-32"}
)
"""Maximum-speed sign element ids (Germany, Zamunda, China, Italy: 274; USA: R2-1; Spain: r301;
France: B14; Belgium: C43; Croatia: B31; Argentina: R15; Russia: 3.24; Greece); the sign's first
value is the limit in m/s."""


def as_vertices(values: object, *, point: bool = False) -> Vertices:
    """Return ``values`` as a read-only float64 array of shape ``(n, 2)``, or ``(2,)`` if ``point``.

    Examples
    --------
    >>> as_vertices([[0, 0], [1, 0]]).shape
    (2, 2)
    """
    array = np.array(values, dtype=np.float64)
    expected = (2,) if point else None
    if point and array.shape != expected:
        raise ValueError(f"a point needs shape (2,), got {array.shape}")
    if not point and (array.ndim != 2 or array.shape[1] != 2):
        raise ValueError(f"vertices need shape (n, 2), got {array.shape}")
    array.flags.writeable = False
    return array


def _frozen_array(value: object, *, point: bool = False) -> Vertices:
    if isinstance(value, np.ndarray) and value.dtype == np.float64 and not value.flags.writeable:
        if point and value.shape != (2,):
            raise ValueError(f"a point needs shape (2,), got {value.shape}")
        if not point and (value.ndim != 2 or value.shape[1] != 2):
            raise ValueError(f"vertices need shape (n, 2), got {value.shape}")
        return value
    return as_vertices(value, point=point)


def _equal(a: object, b: object) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return (
            isinstance(a, np.ndarray)
            and isinstance(b, np.ndarray)
            and a.shape == b.shape
            and bool(np.array_equal(a, b))
        )
    if isinstance(a, tuple) and isinstance(b, tuple):
        return len(a) == len(b) and all(_equal(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, Mapping) and isinstance(b, Mapping):
        return a.keys() == b.keys() and all(_equal(a[k], b[k]) for k in a)
    return bool(a == b)


def _hashable(value: object) -> object:
    if isinstance(value, np.ndarray):
        return (value.shape, value.tobytes())
    if isinstance(value, tuple):
        return tuple(_hashable(v) for v in value)
    if isinstance(value, Mapping):
        return frozenset((k, _hashable(v)) for k, v in value.items())
    return value


class _Value:
    """Base of the value types: field-wise equality and hashing that understand numpy arrays."""

    __slots__ = ()

    @classmethod
    def _compared_fields(cls) -> tuple[str, ...]:
        names: tuple[str, ...] | None = cls.__dict__.get("_compared_cache")
        if names is None:
            names = tuple(f.name for f in fields(cls) if f.compare)  # type: ignore[arg-type]
            type.__setattr__(cls, "_compared_cache", names)
        return names

    def __eq__(self, other: object) -> bool:
        if other.__class__ is not self.__class__:
            return NotImplemented
        return all(_equal(getattr(self, name), getattr(other, name)) for name in self._compared_fields())

    def __hash__(self) -> int:
        return hash(
            (
                self.__class__.__name__,
                *(_hashable(getattr(self, name)) for name in self._compared_fields()),
            )
        )


def _complete(value: object, **fields: object) -> None:
    """Set fields of a frozen value while it is being built (normalised arrays, a derived centre
    line, the cached polygon): the one place where a frozen value's field is written."""
    for name, given in fields.items():
        object.__setattr__(value, name, given)


class FrozenMap(Mapping[K, V]):
    """A read-only, hashable, picklable mapping (id tables of a scenario).

    Examples
    --------
    >>> m = FrozenMap({1: "a"})
    >>> m[1], len(m), m == {1: "a"}
    ('a', 1, True)
    """

    __slots__ = ("_data",)
    _data: dict[K, V]

    def __init__(self, data: Mapping[K, V] | Iterable[tuple[K, V]] = ()) -> None:
        _complete(self, _data=dict(data))

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError("FrozenMap is read-only")

    def __getitem__(self, key: K) -> V:
        return self._data[key]

    def __iter__(self) -> Iterator[K]:
        return iter(self._data)

    def __len__(self) -> int:
        return len(self._data)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Mapping):
            return NotImplemented
        return _equal(self, other) if isinstance(other, FrozenMap) else _equal(self._data, other)

    def __hash__(self) -> int:
        return hash(_hashable(self._data))

    def __repr__(self) -> str:
        return f"FrozenMap({self._data!r})"

    def __reduce__(self) -> tuple[object, ...]:
        return (FrozenMap, (self._data,))


def _freeze_map(value: Mapping[K, V]) -> FrozenMap[K, V]:
    kind = type(value)  # the common cases first, without the abstract base class's isinstance
    if kind is FrozenMap:
        return cast(FrozenMap[K, V], value)
    if kind is dict:
        return FrozenMap(value)
    return value if isinstance(value, FrozenMap) else FrozenMap(value)


# --- values ---------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True, eq=False)
class Interval(_Value):
    """A closed interval ``[start, end]``; CommonRoad's ``intervalStart``/``intervalEnd``.

    Examples
    --------
    >>> Interval(1.0, 2.0).contains(1.5)
    True
    """

    start: float
    end: float

    def __post_init__(self) -> None:
        if not self.start <= self.end:
            raise ValueError(f"interval start {self.start} exceeds end {self.end}")

    def contains(self, value: float) -> bool:
        """Whether ``value`` lies in the interval (bounds included)."""
        return self.start <= value <= self.end

    @property
    def length(self) -> float:
        """Width of the interval."""
        return self.end - self.start

    @property
    def midpoint(self) -> float:
        """Centre of the interval, a representative exact value."""
        return (self.start + self.end) / 2.0


ExactOrInterval: TypeAlias = float | Interval
TimeStep: TypeAlias = int | Interval
"""A time step: an exact integer step or an ``Interval`` with integer bounds."""


# --- shapes ---------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True, eq=False)
class Rectangle(_Value):
    """A rectangle of ``length`` (along ``orientation``) and ``width`` around ``center``."""

    length: float
    width: float
    center: Vertices = field(default_factory=lambda: _frozen_array((0.0, 0.0), point=True))
    orientation: float = 0.0

    def __post_init__(self) -> None:
        _complete(self, center=_frozen_array(self.center, point=True))

    @property
    def vertices(self) -> Vertices:
        """The four corners, counter-clockwise, starting rear right."""
        c, s = math.cos(self.orientation), math.sin(self.orientation)
        hl, hw = self.length / 2.0, self.width / 2.0
        local = np.array([[-hl, -hw], [hl, -hw], [hl, hw], [-hl, hw]])
        rot = np.array([[c, -s], [s, c]])
        return as_vertices(local @ rot.T + self.center)

    def geometry(self) -> BaseGeometry:
        """The rectangle as a shapely polygon."""
        return shapely.Polygon(self.vertices)


@dataclass(frozen=True, slots=True, eq=False)
class Circle(_Value):
    """A circle of ``radius`` around ``center``."""

    radius: float
    center: Vertices = field(default_factory=lambda: _frozen_array((0.0, 0.0), point=True))

    def __post_init__(self) -> None:
        _complete(self, center=_frozen_array(self.center, point=True))

    def geometry(self) -> BaseGeometry:
        """The circle as a shapely polygon (buffered point)."""
        return shapely.Point(self.center).buffer(self.radius)


@dataclass(frozen=True, slots=True, eq=False)
class Polygon(_Value):
    """A polygon given by its outline vertices (not repeated at the end)."""

    vertices: Vertices

    def __post_init__(self) -> None:
        _complete(self, vertices=_frozen_array(self.vertices))

    def geometry(self) -> BaseGeometry:
        """The polygon as a shapely polygon."""
        return shapely.Polygon(self.vertices)


@dataclass(frozen=True, slots=True, eq=False)
class ShapeGroup(_Value):
    """Several shapes that together form one shape (an obstacle's or goal's union)."""

    shapes: tuple[Rectangle | Circle | Polygon, ...]

    def geometry(self) -> BaseGeometry:
        """The union of the shapes as shapely geometry."""
        return shapely.union_all([s.geometry() for s in self.shapes])


Shape: TypeAlias = Rectangle | Circle | Polygon | ShapeGroup


@dataclass(frozen=True, slots=True, eq=False)
class LaneletSet(_Value):
    """A position given as a set of lanelets (goal positions by lanelet reference)."""

    lanelet_ids: tuple[int, ...]


Position: TypeAlias = Vertices | Shape | LaneletSet
"""An exact point (``(2,)`` array), a shape (uncertain position) or lanelets."""


# --- states ---------------------------------------------------------------------------------


STATE_QUANTITIES: tuple[tuple[str, str], ...] = (
    ("orientation", "orientation"),
    ("velocity", "velocity"),
    ("acceleration", "acceleration"),
    ("yaw_rate", "yawRate"),
    ("slip_angle", "slipAngle"),
    ("steering_angle", "steeringAngle"),
    ("velocity_y", "velocityY"),
    ("jerk", "jerk"),
)
"""The quantities ``State`` has fields for: ``(field name, CommonRoad element name)``, in the order
of ``State``'s fields."""


@dataclass(frozen=True, slots=True, eq=False)
class State(_Value):
    """A state at a time step; every quantity exact (float) or an ``Interval``, ``None`` if absent.

    Besides the common quantities, the rarely used 2020a ones (roll, pitch, wheel speeds, ...) are
    kept in ``extra`` as ``(xml_name, value)`` pairs so that they survive a round trip.
    """

    time_step: TimeStep
    position: Position | None = None
    orientation: ExactOrInterval | None = None
    velocity: ExactOrInterval | None = None
    acceleration: ExactOrInterval | None = None
    yaw_rate: ExactOrInterval | None = None
    slip_angle: ExactOrInterval | None = None
    steering_angle: ExactOrInterval | None = None
    velocity_y: ExactOrInterval | None = None
    jerk: ExactOrInterval | None = None
    extra: tuple[tuple[str, ExactOrInterval], ...] = ()

    def __post_init__(self) -> None:
        if isinstance(self.position, np.ndarray | list | tuple):
            _complete(self, position=_frozen_array(self.position, point=True))

    @property
    def point(self) -> Vertices | None:
        """The exact position, or ``None`` if the position is a shape, lanelets or absent."""
        return self.position if isinstance(self.position, np.ndarray) else None


_SETTERS: dict[type, tuple[Callable[[Any, Any], None], ...]] = {}
_T = TypeVar("_T")
_consume: Callable[[Iterable[object]], None] = deque[object](maxlen=0).extend
"""Runs an iterator to its end (the ``consume`` recipe of ``itertools``)."""


def unchecked(cls: type[_T], n: int, *columns: Iterable[object]) -> list[_T]:
    """``n`` instances of the value type ``cls`` built from one column of values per field, in
    field order, without ``__init__`` or ``__post_init__`` (``unchecked_one`` builds a single one).

    For readers that have validated whole columns at once (finite numbers, read-only ``(2,)``
    float arrays as points, ordered intervals, positive sizes); each column holds at least ``n``
    values (``itertools.repeat`` for a constant). Each field is set on all instances in one pass.

    Examples
    --------
    >>> unchecked(Interval, 2, [0.0, 1.0], [1.0, 3.0])
    [Interval(start=0.0, end=1.0), Interval(start=1.0, end=3.0)]
    """
    setters = _SETTERS.get(cls)
    if setters is None:
        setters = _SETTERS[cls] = tuple(getattr(cls, f.name).__set__ for f in fields(cls))  # type: ignore[arg-type]
    if len(columns) != len(setters):
        raise TypeError(f"{cls.__name__} has {len(setters)} fields, got {len(columns)} columns")
    instances: list[_T] = list(map(object.__new__, repeat(cls, n)))
    for setter, column in zip(setters, columns, strict=True):
        _consume(map(setter, instances, column))
    return instances


def unchecked_one(cls: type[_T], *values: object) -> _T:
    """One instance of the value type ``cls`` from its field values in field order, unchecked as
    by ``unchecked``: for a reader that builds values one at a time and has already made sure of
    what ``__post_init__`` checks and normalises (a frozen value's ``__init__`` costs a call per
    field; this, one pass over the fields).

    Examples
    --------
    >>> unchecked_one(Interval, 0.0, 1.0)
    Interval(start=0.0, end=1.0)
    """
    setters = _SETTERS.get(cls)
    if setters is None:
        setters = _SETTERS[cls] = tuple(getattr(cls, f.name).__set__ for f in fields(cls))  # type: ignore[arg-type]
    if len(values) != len(setters):
        raise TypeError(f"{cls.__name__} has {len(setters)} fields, got {len(values)} values")
    instance: _T = object.__new__(cls)
    _consume(map(call, setters, repeat(instance), values))
    return instance


@dataclass(frozen=True, slots=True, eq=False)
class SignalState(_Value):
    """Signals of a vehicle at a time step; ``None`` means not given."""

    time_step: TimeStep
    horn: bool | None = None
    indicator_left: bool | None = None
    indicator_right: bool | None = None
    braking_lights: bool | None = None
    hazard_warning_lights: bool | None = None
    flashing_blue_lights: bool | None = None


@dataclass(frozen=True, slots=True, eq=False)
class Occupancy(_Value):
    """The area an obstacle occupies at a time step (set-based prediction)."""

    time_step: TimeStep
    shape: Shape


# --- road network ---------------------------------------------------------------------------


@dataclass(frozen=True, slots=True, eq=False)
class StopLine(_Value):
    """A stop line of a lanelet; without points it lies at the lanelet's end."""

    start: Vertices | None
    end: Vertices | None
    line_marking: str
    traffic_sign_refs: tuple[int, ...] = ()
    traffic_light_refs: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        if self.start is not None:
            _complete(self, start=_frozen_array(self.start, point=True))
        if self.end is not None:
            _complete(self, end=_frozen_array(self.end, point=True))


@dataclass(frozen=True, slots=True, eq=False)
class Lanelet(_Value):
    """A lanelet: a lane segment between a left and a right bound of equally many points.

    ``center_vertices`` defaults to the mean of the bounds; ``speed_limit`` (m/s) comes from a 2018b
    ``speedLimit`` or from a referenced maximum-speed traffic sign, ``None`` when unknown.
    """

    lanelet_id: int
    left_vertices: Vertices
    right_vertices: Vertices
    center_vertices: Vertices = None  # type: ignore[assignment]
    predecessors: tuple[int, ...] = ()
    successors: tuple[int, ...] = ()
    adjacent_left: int | None = None
    adjacent_left_same_direction: bool | None = None
    adjacent_right: int | None = None
    adjacent_right_same_direction: bool | None = None
    line_marking_left_vertices: str | None = None
    line_marking_right_vertices: str | None = None
    stop_line: StopLine | None = None
    lanelet_types: tuple[str, ...] = ()
    user_one_way: tuple[str, ...] = ()
    user_bidirectional: tuple[str, ...] = ()
    traffic_signs: tuple[int, ...] = ()
    traffic_lights: tuple[int, ...] = ()
    speed_limit: float | None = None
    _polygon: BaseGeometry | None = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        left = _frozen_array(self.left_vertices)
        right = _frozen_array(self.right_vertices)
        if left.shape != right.shape:
            raise ValueError(
                f"lanelet {self.lanelet_id}: left bound has {len(left)} points, right {len(right)}"
            )
        if len(left) < 2:
            raise ValueError(f"lanelet {self.lanelet_id}: a bound needs at least two points")
        given: object = self.center_vertices
        if given is None:
            center = left * 0.5 + right * 0.5  # halved first: no overflow near the largest float
            center.flags.writeable = False
        else:
            center = _frozen_array(given)
        _complete(self, left_vertices=left, right_vertices=right, center_vertices=center)

    @property
    def polygon(self) -> BaseGeometry:
        """The lanelet's area (left bound, then right bound reversed) as a shapely polygon."""
        cached = self._polygon
        if cached is None:
            outline = np.concatenate([self.left_vertices, self.right_vertices[::-1]])
            cached = shapely.Polygon(outline)
            if not cached.is_valid:
                cached = shapely.make_valid(cached)
            _complete(self, _polygon=cached)
        return cached


def _polygons(outlines: list[Vertices], sizes: list[int] | None = None) -> list[BaseGeometry]:
    """A shapely polygon per outline, all built in two shapely calls; the outlines may be given
    as consecutive parts (``sizes`` then holds each outline's number of points)."""
    if not outlines:
        return []
    if sizes is None:
        sizes = [len(outline) for outline in outlines]
    rings = shapely.linearrings(np.concatenate(outlines), indices=np.repeat(np.arange(len(sizes)), sizes))
    polygons: npt.NDArray[np.object_] = np.asarray(shapely.polygons(rings), dtype=object)
    built: list[BaseGeometry] = polygons.tolist()
    return built


def lanelet_polygons(lanelets: Iterable[Lanelet]) -> list[BaseGeometry]:
    """Each lanelet's ``polygon``, built for all lanelets in one pass (the same polygons, valid
    ones as they are, invalid ones made valid) and cached in each, as a network's spatial index
    needs them all at once.

    Examples
    --------
    >>> lanelet = Lanelet(1, [[0, 3], [10, 3]], [[0, 0], [10, 0]])
    >>> lanelet_polygons([lanelet])[0].area, lanelet.polygon is lanelet_polygons([lanelet])[0]
    (30.0, True)
    """
    lanelets = list(lanelets)
    missing = [lanelet for lanelet in lanelets if lanelet._polygon is None]
    if missing:
        parts = [part for each in missing for part in (each.left_vertices, each.right_vertices[::-1])]
        polygons = _polygons(parts, [2 * len(each.left_vertices) for each in missing])
        validity: list[bool] = shapely.is_valid(polygons).tolist()
        for lanelet, polygon, valid in zip(missing, polygons, validity, strict=True):
            _complete(lanelet, _polygon=polygon if valid else shapely.make_valid(polygon))
    return [lanelet.polygon for lanelet in lanelets]


def polygon_geometries(polygons: Iterable[Polygon]) -> list[BaseGeometry]:
    """Each polygon's ``geometry()``, built for all at once (obstacle shapes and occupancies of a
    scenario: one shapely call for all instead of one each).

    Examples
    --------
    >>> triangle = Polygon([[0, 0], [2, 0], [0, 2]])
    >>> polygon_geometries([triangle])[0].equals(triangle.geometry())
    True
    """
    return _polygons([polygon.vertices for polygon in polygons])


@dataclass(frozen=True, slots=True, eq=False)
class TrafficSignElement(_Value):
    """One sign of a traffic sign post: its national id (e.g. ``"274"``) and values."""

    traffic_sign_element_id: str
    additional_values: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True, eq=False)
class TrafficSign(_Value):
    """A traffic sign post; ``virtual`` signs hold rules without a physical sign."""

    traffic_sign_id: int
    traffic_sign_elements: tuple[TrafficSignElement, ...]
    position: Vertices | None = None
    virtual: bool = False

    def __post_init__(self) -> None:
        if self.position is not None:
            _complete(self, position=_frozen_array(self.position, point=True))

    @property
    def max_speed(self) -> float | None:
        """The maximum speed (m/s) this sign sets, or ``None`` if it sets none."""
        for element in self.traffic_sign_elements:
            if element.traffic_sign_element_id in MAX_SPEED_SIGN_IDS and element.additional_values:
                try:
                    value = float(element.additional_values[0])
                except ValueError:
                    continue
                if math.isfinite(value) and value > 0:
                    return value
        return None


@dataclass(frozen=True, slots=True, eq=False)
class TrafficLightCycleElement(_Value):
    """A phase of a traffic light cycle: a colour for ``duration`` time steps."""

    state: str
    duration: int


@dataclass(frozen=True, slots=True, eq=False)
class TrafficLight(_Value):
    """A traffic light with its repeating cycle, started ``time_offset`` steps before time 0."""

    traffic_light_id: int
    cycle: tuple[TrafficLightCycleElement, ...]
    time_offset: int = 0
    position: Vertices | None = None
    direction: str = "all"
    active: bool = True

    def __post_init__(self) -> None:
        if self.position is not None:
            _complete(self, position=_frozen_array(self.position, point=True))

    def state_at(self, time_step: int) -> str:
        """The colour shown at ``time_step`` (``"inactive"`` for an inactive light)."""
        if not self.active or not self.cycle:
            return "inactive"
        period = sum(e.duration for e in self.cycle)
        t = (time_step + self.time_offset) % period
        for element in self.cycle:
            if t < element.duration:
                return element.state
            t -= element.duration
        return self.cycle[-1].state


@dataclass(frozen=True, slots=True, eq=False)
class IntersectionIncoming(_Value):
    """An incoming of an intersection: its lanelets and where they lead."""

    incoming_id: int
    incoming_lanelets: tuple[int, ...]
    successors_right: tuple[int, ...] = ()
    successors_straight: tuple[int, ...] = ()
    successors_left: tuple[int, ...] = ()
    left_of: int | None = None


@dataclass(frozen=True, slots=True, eq=False)
class Intersection(_Value):
    """An intersection: incomings and the crossing (e.g. crosswalk) lanelets."""

    intersection_id: int
    incomings: tuple[IntersectionIncoming, ...]
    crossings: tuple[int, ...] = ()


# --- obstacles and problems -----------------------------------------------------------------


@dataclass(frozen=True, slots=True, eq=False)
class Obstacle(_Value):
    """An obstacle of any kind.

    ``static`` and ``dynamic`` obstacles have a shape and an initial state; dynamic ones a
    ``trajectory`` (states after the initial one) or an ``occupancy_set``; ``environment``
    obstacles only a shape; ``phantom`` obstacles only an occupancy set.
    """

    obstacle_id: int
    kind: ObstacleKind
    obstacle_type: str
    shape: Shape | None = None
    initial_state: State | None = None
    trajectory: tuple[State, ...] = ()
    occupancy_set: tuple[Occupancy, ...] = ()
    initial_signal_state: SignalState | None = None
    signal_series: tuple[SignalState, ...] = ()

    @property
    def obstacle_shape(self) -> Shape | None:
        """``commonroad-io``'s name for ``shape``."""
        return self.shape

    def state_at_time(self, time_step: int) -> State | None:
        """The exact state at ``time_step`` (initial state or trajectory), ``None`` if unknown."""
        initial = self.initial_state
        if initial is not None and initial.time_step == time_step:
            return initial
        if self.kind == "static":
            return initial
        if not self.trajectory:
            return None
        first = self.trajectory[0].time_step
        if isinstance(first, int):
            index = time_step - first
            if 0 <= index < len(self.trajectory):
                candidate = self.trajectory[index]
                if candidate.time_step == time_step:
                    return candidate
        for state in self.trajectory:
            if state.time_step == time_step:
                return state
        return None

    @property
    def final_time_step(self) -> int | None:
        """The last exact time step known for this obstacle."""
        steps = [s.time_step for s in self.trajectory if isinstance(s.time_step, int)]
        if steps:
            return max(steps)
        if self.initial_state is not None and isinstance(self.initial_state.time_step, int):
            return self.initial_state.time_step
        return None


@dataclass(frozen=True, slots=True, eq=False)
class PlanningProblem(_Value):
    """A planning problem: the ego vehicle's exact initial state and the goal states, any of which
    counts as reached (each goal state has an interval time step and optional position, orientation
    and velocity intervals)."""

    planning_problem_id: int
    initial_state: State
    goal_states: tuple[State, ...]


# --- scenario -------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True, eq=False)
class GeoTransformation(_Value):
    """How the scenario's coordinates relate to the world (2020a ``geoTransformation``)."""

    geo_reference: str | None = None
    x_translation: float | None = None
    y_translation: float | None = None
    z_rotation: float | None = None
    scaling: float | None = None


@dataclass(frozen=True, slots=True, eq=False)
class Environment(_Value):
    """Time of day, weather and road surface (2020a ``environment``)."""

    time: str | None = None
    time_of_day: str | None = None
    weather: str | None = None
    underground: str | None = None


@dataclass(frozen=True, slots=True, eq=False)
class Location(_Value):
    """Where the scenario is; CommonRoad writes ``-999`` and ``999`` coordinates for unknown."""

    geo_name_id: int = -999
    gps_latitude: float = 999.0
    gps_longitude: float = 999.0
    geo_transformation: GeoTransformation | None = None
    environment: Environment | None = None


@dataclass(frozen=True, slots=True, eq=False)
class Scenario(_Value):
    """A CommonRoad scenario.

    ``time_step`` is the duration of one time step in seconds; an unknown ``location`` is
    CommonRoad's ``Location()`` (``None`` is taken as that). ``warnings`` lists the format
    breaches accepted while reading, and ``version`` the version the source file declared; neither
    takes part in equality, so a round trip through the writer compares equal.
    """

    time_step: float
    benchmark_id: str = ""
    lanelets: Mapping[int, Lanelet] = field(default_factory=FrozenMap)
    traffic_signs: Mapping[int, TrafficSign] = field(default_factory=FrozenMap)
    traffic_lights: Mapping[int, TrafficLight] = field(default_factory=FrozenMap)
    intersections: Mapping[int, Intersection] = field(default_factory=FrozenMap)
    obstacles: Mapping[int, Obstacle] = field(default_factory=FrozenMap)
    planning_problems: Mapping[int, PlanningProblem] = field(default_factory=FrozenMap)
    location: Location | None = None
    tags: tuple[str, ...] = ()
    author: str = ""
    affiliation: str = ""
    source: str = ""
    date: str = ""
    version: str = field(default="2020a", compare=False)
    warnings: tuple[ScenarioWarning, ...] = field(default=(), compare=False)

    def __post_init__(self) -> None:
        _complete(
            self,
            location=self.location if self.location is not None else Location(),
            lanelets=_freeze_map(self.lanelets),
            traffic_signs=_freeze_map(self.traffic_signs),
            traffic_lights=_freeze_map(self.traffic_lights),
            intersections=_freeze_map(self.intersections),
            obstacles=_freeze_map(self.obstacles),
            planning_problems=_freeze_map(self.planning_problems),
        )

    @property
    def dt(self) -> float:
        """``commonroad-io``'s name for ``time_step``."""
        return self.time_step

    def obstacles_of_kind(self, kind: ObstacleKind) -> tuple[Obstacle, ...]:
        """The obstacles of one kind, in id order of the file."""
        return tuple(o for o in self.obstacles.values() if o.kind == kind)
