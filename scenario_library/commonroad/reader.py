"""Reading CommonRoad XML (2020a and 2018b) into the immutable model, with lxml only.

The reader is lenient with the breaches real files have (each one becomes a ``ScenarioWarning`` with
file, line and element; ``strict=True`` turns them into errors) and strict with everything that would
make the model wrong: every malformed input raises ``ScenarioFormatError``, and nothing else leaves
it. Parsing goes through ``safe_xml`` (no entities, no DTD, no network), and files above a size
limit are refused unread.

This module is the reference: it reads element by element and checks every value where it is
read, numbers against the schema's lexical forms (``lexical``) and the world against physical
plausibility (``plausibility``). Lanelets, bounds, polygons and trajectories are first offered to
the fast paths of ``_bulk``, which read whole regular elements at once or leave them out, and
what they leave is then read here; the agreement of the two is tested.

A file path may name a regular file or a pipe (a FIFO, ``/dev/stdin``): it is opened without
blocking, so a FIFO nobody writes to is refused at once instead of hanging, and a pipe is read in
chunks up to the size limit (linear in its length). Other kinds of files (directories, devices,
sockets) are refused with the kind named.
"""

from __future__ import annotations

import math
import os
import stat
from collections.abc import Callable
from dataclasses import replace
from typing import Any, NamedTuple, NoReturn

import numpy as np
from lxml import etree

from scenario_library.commonroad import _bulk
from scenario_library.commonroad.errors import ScenarioFormatError, ScenarioWarning
from scenario_library.commonroad.lexical import DECIMAL_CHARACTERS, is_decimal, is_integer
from scenario_library.commonroad.model import (
    PLACEHOLDER_DATE,
    SCENARIO_TAGS,
    STATE_QUANTITIES,
    Circle,
    Environment,
    ExactOrInterval,
    GeoTransformation,
    Intersection,
    IntersectionIncoming,
    Interval,
    Lanelet,
    LaneletSet,
    Location,
    Obstacle,
    ObstacleKind,
    Occupancy,
    PlanningProblem,
    Polygon,
    Position,
    Rectangle,
    Scenario,
    Shape,
    ShapeGroup,
    SignalState,
    State,
    StopLine,
    TimeStep,
    TrafficLight,
    TrafficLightCycleElement,
    TrafficSign,
    TrafficSignElement,
    Vertices,
    unchecked_one,
)
from scenario_library.commonroad.plausibility import (
    MAX_COORDINATE,
    MAX_TIME_STEP,
    MIN_TIME_STEP,
    crossing_segments,
    time_step_break,
    zero_lengths,
)
from scenario_library.commonroad.safe_xml import parse_safely

__all__ = ["MAX_FILE_SIZE", "SUPPORTED_VERSIONS", "read", "read_bytes"]

MAX_FILE_SIZE = 64 * 1024 * 1024
"""Files larger than this many bytes are refused (override with ``max_size``)."""

SUPPORTED_VERSIONS = ("2018b", "2020a")

_Element = etree._Element

_STATE_FIELDS = {xml_name: name for name, xml_name in STATE_QUANTITIES}
_QUANTITY_FIELDS = tuple(name for name, _ in STATE_QUANTITIES)
"""``State``'s quantity fields in field order (between ``position`` and ``extra``)."""
_STATE_EXTRA = frozenset(
    {
        "rollAngle",
        "rollRate",
        "pitchAngle",
        "pitchRate",
        "positionZ",
        "velocityZ",
        "rollAngleFront",
        "rollRateFront",
        "velocityYFront",
        "positionZFront",
        "velocityZFront",
        "rollAngleRear",
        "rollRateRear",
        "velocityYRear",
        "positionZRear",
        "velocityZRear",
        "leftFrontWheelAngularSpeed",
        "rightFrontWheelAngularSpeed",
        "leftRearWheelAngularSpeed",
        "rightRearWheelAngularSpeed",
        "deltaYFront",
        "deltaYRear",
        "curvature",
        "curvatureChange",
        "jounce",
    }
)
_SIGNALS = {
    "horn": "horn",
    "indicatorLeft": "indicator_left",
    "indicatorRight": "indicator_right",
    "brakingLights": "braking_lights",
    "hazardWarningLights": "hazard_warning_lights",
    "flashingBlueLights": "flashing_blue_lights",
}
_LANELET_ORDER = {
    tag: rank
    for rank, tag in enumerate(
        (
            "leftBound",
            "rightBound",
            "predecessor",
            "successor",
            "adjacentLeft",
            "adjacentRight",
            "speedLimit",
            "stopLine",
            "laneletType",
            "userOneWay",
            "userBidirectional",
            "trafficSignRef",
            "trafficLightRef",
        )
    )
}
"""The children of a lanelet in the schema's order; the rank also names the child in the reader."""
(
    _LEFT_BOUND,
    _RIGHT_BOUND,
    _PREDECESSOR,
    _SUCCESSOR,
    _ADJACENT_LEFT,
    _ADJACENT_RIGHT,
    _SPEED_LIMIT,
    _STOP_LINE,
    _LANELET_TYPE,
    _USER_ONE_WAY,
    _USER_BIDIRECTIONAL,
    _TRAFFIC_SIGN_REF,
    _TRAFFIC_LIGHT_REF,
) = range(len(_LANELET_ORDER))
_ROOT_ORDER_2020A = {
    "location": 0,
    "scenarioTags": 1,
    "lanelet": 2,
    "trafficSign": 3,
    "trafficLight": 4,
    "intersection": 5,
    "staticObstacle": 6,
    "dynamicObstacle": 7,
    "obstacle": 7,
    "phantomObstacle": 8,
    "environmentObstacle": 9,
    "planningProblem": 10,
}
_ROOT_ORDER_2018B = {"lanelet": 0, "obstacle": 1, "planningProblem": 2}
_ELEMENTS_2020A = frozenset(
    {
        "location",
        "scenarioTags",
        "trafficSign",
        "trafficLight",
        "intersection",
        "staticObstacle",
        "dynamicObstacle",
        "phantomObstacle",
        "environmentObstacle",
    }
)
_BOOLEANS = {"true": True, "1": True, "false": False, "0": False}

_ORIGIN = np.zeros(2)
_ORIGIN.flags.writeable = False
_DECIMAL_TEXT = DECIMAL_CHARACTERS.decode("ascii")
"""Stripping these leaves nothing of a text made of them alone: one C call instead of the regular
expression for the common case (``lexical.only_characters``)."""
_isfinite = math.isfinite


def read(path: str | os.PathLike[str], strict: bool = False, *, max_size: int = MAX_FILE_SIZE) -> Scenario:
    """Read a CommonRoad 2020a or 2018b XML file.

    Parameters
    ----------
    path:
        The file to read: a regular file or a pipe (see the module docstring).
    strict:
        Refuse the format breaches that are otherwise accepted with a warning.
    max_size:
        Largest accepted file size in bytes.

    Returns
    -------
    Scenario
        The scenario; ``scenario.warnings`` lists the accepted breaches.

    Raises
    ------
    ScenarioFormatError
        For any file that cannot be read (and for every breach when ``strict``); nothing else.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> xml = b'<commonRoad timeStepSize="0.1" commonRoadVersion="2020a" benchmarkID="X"/>'
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = pathlib.Path(d) / "s.xml"
    ...     _ = p.write_bytes(xml)
    ...     read(p).time_step
    0.1
    """
    name = os.fspath(path)
    try:
        data = _read_file(name, max_size)
    except ScenarioFormatError:
        raise
    except (OSError, ValueError) as error:
        raise ScenarioFormatError(f"cannot read file: {error}", path=name) from error
    return read_bytes(data, source=name, strict=strict, max_size=max_size)


_READ_CHUNK = 1024 * 1024


def _read_file(name: str, max_size: int) -> bytes:
    """The bytes of a regular file or a pipe, at most ``max_size`` plus one (``read_bytes`` refuses
    more).

    Opened with ``O_NONBLOCK``, so that opening a FIFO never waits for a writer; a FIFO nobody has
    opened for writing reads as end of file at once and is refused as such. Then the descriptor
    blocks again and is read in chunks gathered in a list (linear; a regular file larger than the
    limit is refused before any read).
    """
    fd = os.open(name, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_BINARY", 0))
    try:
        info = os.fstat(fd)
        if stat.S_ISREG(info.st_mode):
            if info.st_size > max_size:
                raise ScenarioFormatError(
                    f"file has {info.st_size} bytes, more than the limit of {max_size}", path=name
                )
            first = info.st_size + 1
        elif stat.S_ISFIFO(info.st_mode):
            try:
                first_chunk = os.read(fd, _READ_CHUNK)
            except BlockingIOError:  # a writer is there and has not written yet
                first_chunk = None
            if first_chunk == b"":
                raise ScenarioFormatError("a pipe with no writer (or nothing written to it)", path=name)
            os.set_blocking(fd, True)
            return _read_chunks(fd, [first_chunk] if first_chunk else [], max_size)
        else:
            raise ScenarioFormatError(f"not a regular file or a pipe but a {_kind(info.st_mode)}", path=name)
        os.set_blocking(fd, True)
        return _read_chunks(fd, [os.read(fd, min(first, max_size + 1))], max_size)
    finally:
        os.close(fd)


def _read_chunks(fd: int, chunks: list[bytes], max_size: int) -> bytes:
    """Read on until end of file or one byte past ``max_size``, joining the chunks once."""
    total = sum(map(len, chunks))
    while total <= max_size:
        chunk = os.read(fd, min(max_size + 1 - total, _READ_CHUNK))
        if not chunk:
            break
        chunks.append(chunk)
        total += len(chunk)
    return b"".join(chunks)


def _kind(mode: int) -> str:
    for test, kind in (
        (stat.S_ISDIR, "directory"),
        (stat.S_ISCHR, "character device"),
        (stat.S_ISBLK, "block device"),
        (stat.S_ISSOCK, "socket"),
    ):
        if test(mode):
            return kind
    return "special file"


def read_bytes(
    data: bytes, *, source: str = "<bytes>", strict: bool = False, max_size: int = MAX_FILE_SIZE
) -> Scenario:
    """Read a CommonRoad document from memory; ``source`` names it in warnings and errors.

    See ``read`` for the parameters and the errors raised.
    """
    if len(data) > max_size:
        raise ScenarioFormatError(f"document has more than the limit of {max_size} bytes", path=source)
    try:
        root = parse_safely(data, source)
        return _scenario(root, source, strict)
    except ScenarioFormatError:
        raise
    except RecursionError as error:
        raise ScenarioFormatError("document nested too deeply", path=source) from error
    except Exception as error:  # the promise: nothing but ScenarioFormatError leaves the reader
        raise ScenarioFormatError(f"unexpected {type(error).__name__}: {error}", path=source) from error


def _scenario(root: _Element, source: str, strict: bool) -> Scenario:
    return _Reader(source, strict).scenario(root)


def _find(element: _Element, tag: str) -> _Element | None:
    """The first child with ``tag``, ``None`` if there is none."""
    for child in element:
        if child.tag == tag:
            return child
    return None


def _children(element: _Element) -> dict[str, _Element]:
    """The children by tag, the first of each tag winning (one pass instead of one per tag)."""
    parts: dict[str, _Element] = {}
    for child in element:
        parts.setdefault(child.tag, child)
    return parts


def _states(trajectory: _Element) -> list[_Element]:
    return [child for child in trajectory if child.tag == "state"]


def _line(element: _Element | None) -> int | None:
    line: object = None if element is None else element.sourceline
    return line if isinstance(line, int) else None


def _tag(element: _Element | None) -> str | None:
    if element is None:
        return None
    tag = element.tag
    return tag if isinstance(tag, str) else None


class _PendingLanelet(NamedTuple):
    """A lanelet read but not yet built: its speed limit may come from signs read after it."""

    element: _Element
    fields: dict[str, Any]
    speed_limit_text: str | None


class _Reader:
    """One reading: the file's name, strictness, the warnings so far and the references to check."""

    def __init__(self, path: str, strict: bool, *, fast: bool = True) -> None:
        self.path = path
        self.strict = strict
        self.fast = fast  # offer bounds, polygons and trajectories to ``_bulk`` first
        # Values whose fields the reader has checked are built unchecked; the reference reading
        # builds them with their checking constructors (the agreement tests compare the two).
        self.make: Callable[..., Any] = unchecked_one if fast else _checked
        self.bounds = _bulk.Bounds({}, {})  # all of the document's, if ``_bulk`` could
        self.polygons: dict[_Element, Vertices] = {}  # obstacles' and occupancies', likewise
        self.trajectories: dict[_Element, list[State] | None] = {}  # obstacles', likewise
        self.lanelet_reads: dict[_Element, _bulk.LaneletRead] = {}  # regular lanelets, likewise
        self.version = "2020a"
        self.warnings: list[ScenarioWarning] = []
        self.warned: dict[tuple[str, str], int] = {}
        self.repeats: dict[int, int] = {}
        self.ids: dict[int, tuple[str, _Element]] = {}
        self.refs: list[tuple[_Element, str, int, int]] = []
        """Each reference: its element, kind, id and ``-1``; or, read by ``_bulk.lanelet_reads``,
        its lanelet and its place in ``_bulk.referring`` (found only if it is to be reported)."""

    # --- reporting --------------------------------------------------------------------------

    def error(self, element: _Element | None, reason: str) -> NoReturn:
        raise ScenarioFormatError(reason, path=self.path, line=_line(element), element=_tag(element))

    def warn(self, element: _Element, reason: str, *, once: str | None = None, alike: bool = False) -> None:
        """Record a breach; with ``once``, only the first breach of that kind and reason per file
        is kept and the others are counted (``reported_warnings`` adds the count); with ``alike``
        too, reasons that differ (in the value they quote) count as one."""
        if self.strict:
            self.error(element, f"{reason} (refused by strict reading)")
        if once is not None:
            key = (once, "" if alike else reason)
            index = self.warned.get(key)
            if index is not None:
                self.repeats[index] = self.repeats.get(index, 1) + 1
                return
            self.warned[key] = len(self.warnings)
        self.warnings.append(ScenarioWarning(self.path, _line(element), _tag(element) or "", reason))

    def reported_warnings(self) -> tuple[ScenarioWarning, ...]:
        warnings = list(self.warnings)
        for index, count in self.repeats.items():
            warning = warnings[index]
            warnings[index] = replace(
                warning, message=f"{warning.message} ({count} times in the file; the first is shown)"
            )
        return tuple(warnings)

    # --- scalars ----------------------------------------------------------------------------

    def text(self, element: _Element) -> str:
        text = element.text
        stripped = text.strip() if text is not None else ""
        if not stripped:
            self.error(element, "missing text")
        return stripped

    def number(self, element: _Element) -> float:
        text = element.text
        if text is None:
            self.error(element, "missing number")
        try:
            value = float(text)
        except ValueError:
            self.error(element, f"not a number: {text.strip()[:40]!r}")
        if not _isfinite(value):
            self.error(element, f"non-finite number {text.strip()[:40]!r}")
        if text.strip(_DECIMAL_TEXT) and not is_decimal(text):  # within these characters, what
            self.lexical(element, text, "decimal")  # ``float`` accepts is an xs:decimal (lexical)
        return value

    def lexical(self, element: _Element, text: str, kind: str) -> None:
        self.warn(
            element,
            f"{text.strip()[:40]!r} is not written as an xs:{kind} (read as the number it converts to)",
            once=f"lexical {kind}",
            alike=True,
        )

    def coordinate(self, element: _Element) -> float:
        value = self.number(element)
        if abs(value) > MAX_COORDINATE:
            reason = f"coordinate {value} beyond the plausible {MAX_COORDINATE:g} m"
            self.warn(element, reason, once="far", alike=True)
        return value

    def positive(self, element: _Element) -> float:
        """A size (length, width, radius, speed limit): positive, within ``MAX_COORDINATE``."""
        value = self.number(element)
        if value <= 0:
            self.error(element, f"must be positive, got {value}")
        if value > MAX_COORDINATE:
            reason = f"size {value} beyond the plausible {MAX_COORDINATE:g}"
            self.warn(element, reason, once="size", alike=True)
        return value

    def integer(self, element: _Element) -> int:
        text = element.text
        if text is None:
            self.error(element, "missing integer")
        try:
            value = int(text.strip())
        except ValueError:
            self.error(element, f"not an integer: {text.strip()[:40]!r}")
        if not is_integer(text):
            self.lexical(element, text, "integer")
        return value

    def boolean(self, element: _Element) -> bool:
        text = (element.text or "").strip()
        try:
            return _BOOLEANS[text]
        except KeyError:
            self.error(element, f"not a boolean: {text[:40]!r}")

    def attribute_int(self, element: _Element, name: str) -> int:
        text = element.get(name)
        if text is not None and text.isdigit() and text.isascii():  # the common case, plainly valid
            return int(text)
        if text is None:
            self.error(element, f"missing attribute {name!r}")
        try:
            value = int(text)
        except ValueError:
            self.error(element, f"attribute {name!r} is not an integer: {text[:40]!r}")
        if not is_integer(text):
            self.lexical(element, text, "integer")
        return value

    def child(self, element: _Element, tag: str) -> _Element:
        found = _find(element, tag)
        if found is None:
            self.error(element, f"missing <{tag}>")
        return found

    def value(self, element: _Element) -> ExactOrInterval:
        if len(element) == 1:
            only = element[0]
            if only.tag == "exact":
                return self.number(only)
        parts = _children(element)
        exact = parts.get("exact")
        if exact is not None:
            return self.number(exact)
        start, end = parts.get("intervalStart"), parts.get("intervalEnd")
        if start is None or end is None:
            self.error(element, "needs <exact> or <intervalStart> and <intervalEnd>")
        low, high = self.number(start), self.number(end)
        if low > high:
            self.error(element, f"interval start {low} exceeds end {high}")
        interval: Interval = self.make(Interval, low, high)
        return interval

    def time(self, element: _Element) -> TimeStep:
        parts = _children(element)
        exact = parts.get("exact")
        if exact is not None:
            step = self.integer(exact)
            if step < 0:
                self.error(exact, f"negative time step {step}")
            return step
        start, end = parts.get("intervalStart"), parts.get("intervalEnd")
        if start is None or end is None:
            self.error(element, "needs <exact> or <intervalStart> and <intervalEnd>")
        low, high = self.integer(start), self.integer(end)
        if low < 0:
            self.error(start, f"negative time step {low}")
        if low > high:
            self.error(element, f"interval start {low} exceeds end {high}")
        interval: Interval = self.make(Interval, low, high)
        return interval

    def reference(self, element: _Element, kind: str) -> int:
        text = element.get("ref")
        if text is not None and text.isdigit() and text.isascii():  # as attribute_int's common case
            ref = int(text)
        else:
            ref = self.attribute_int(element, "ref")
        self.refs.append((element, kind, ref, -1))
        return ref

    def register(self, element: _Element, kind: str, identifier: int) -> None:
        """Note an id; the same id twice in one table is an error, across tables a breach."""
        previous = self.ids.get(identifier)
        if previous is None:
            self.ids[identifier] = (kind, element)
            return
        other_kind, other = previous
        if other_kind == kind:
            self.error(element, f"duplicate {kind} id {identifier} (first at line {other.sourceline})")
        self.warn(
            element,
            f"id {identifier} also used by <{other.tag}> at line {other.sourceline}",
        )

    def identifier(self, element: _Element, kind: str) -> int:
        identifier = self.attribute_int(element, "id")
        self.register(element, kind, identifier)
        return identifier

    # --- geometry ---------------------------------------------------------------------------

    def point(self, element: _Element) -> Vertices:
        x: _Element | None
        y: _Element | None
        if len(element) == 2:
            x, y = element
            if x.tag != "x" or y.tag != "y":
                x, y = _find(element, "x"), _find(element, "y")
        else:
            x, y = _find(element, "x"), _find(element, "y")
        if x is None or y is None:
            self.error(element, "a point needs <x> and <y>")
        array = np.array((self.coordinate(x), self.coordinate(y)))
        array.setflags(write=False)
        return array

    def polygon(self, element: _Element) -> Polygon:
        vertices = self.polygons.get(element)
        if vertices is None and self.fast:
            vertices = _bulk.polygon(element)
        polygon: Polygon = self.make(Polygon, vertices if vertices is not None else self.points(element, 3))
        return polygon

    def points(self, element: _Element, minimum: int) -> Vertices:
        rows = [self.point(p) for p in element.iterchildren("point")]
        if len(rows) < minimum:
            self.error(element, f"needs at least {minimum} points, has {len(rows)}")
        array = np.array(rows, dtype=np.float64)
        array.flags.writeable = False
        return array

    def required(self, parent: _Element, parts: dict[str, _Element], tag: str) -> _Element:
        found = parts.get(tag)
        if found is None:
            self.error(parent, f"missing <{tag}>")
        return found

    def rectangle(self, element: _Element) -> Rectangle:
        parts = _children(element)
        center = parts.get("center")
        orientation = parts.get("orientation")
        rectangle: Rectangle = self.make(
            Rectangle,
            self.positive(self.required(element, parts, "length")),
            self.positive(self.required(element, parts, "width")),
            self.point(center) if center is not None else _ORIGIN,
            self.number(orientation) if orientation is not None else 0.0,
        )
        return rectangle

    def circle(self, element: _Element) -> Circle:
        parts = _children(element)
        center = parts.get("center")
        circle: Circle = self.make(
            Circle,
            self.positive(self.required(element, parts, "radius")),
            self.point(center) if center is not None else _ORIGIN,
        )
        return circle

    def simple_shape(self, element: _Element) -> Rectangle | Circle | Polygon | None:
        tag = element.tag
        if tag == "rectangle":
            return self.rectangle(element)
        if tag == "circle":
            return self.circle(element)
        if tag == "polygon":
            return self.polygon(element)
        return None

    def shape(self, element: _Element) -> Shape:
        shapes = []
        for child in element:
            shape = self.simple_shape(child)
            if shape is None:
                self.warn(child, f"unknown shape <{child.tag}> ignored")
            else:
                shapes.append(shape)
        if not shapes:
            self.error(element, "empty shape")
        return shapes[0] if len(shapes) == 1 else ShapeGroup(tuple(shapes))

    def position(self, element: _Element) -> Position:
        children = list(element)
        if not children:
            self.error(element, "empty position")
        first = children[0].tag
        if first == "point":
            if len(children) > 1:
                self.warn(children[1], "a point position has further elements; ignored")
            return self.point(children[0])
        if first == "lanelet":
            refs = []
            for child in children:
                if child.tag != "lanelet":
                    self.error(child, "a lanelet position mixes lanelets and shapes")
                refs.append(self.reference(child, "lanelet"))
            return LaneletSet(tuple(refs))
        return self.shape(element)

    # --- states -----------------------------------------------------------------------------

    def state(self, element: _Element) -> State:
        time: TimeStep | None = None
        position: Position | None = None
        values: dict[str, ExactOrInterval] = {}
        extra: list[tuple[str, ExactOrInterval]] = []
        for child in element:
            tag = child.tag
            if tag == "time":
                time = self.time(child)
            elif tag == "position":
                position = self.position(child)
            elif tag in _STATE_FIELDS:
                values[_STATE_FIELDS[tag]] = self.value(child)
            elif tag in _STATE_EXTRA:
                extra.append((str(tag), self.value(child)))
            else:
                self.warn(child, f"unknown state element <{tag}> ignored", once="state")
        if time is None:
            self.error(element, "missing <time>")
        # the position is a read-only (2,) float array (``point``), a shape or lanelets
        state: State = self.make(State, time, position, *map(values.get, _QUANTITY_FIELDS), tuple(extra))
        return state

    def signal_state(self, element: _Element) -> SignalState:
        time: TimeStep | None = None
        values: dict[str, bool] = {}
        for child in element:
            tag = child.tag
            if tag == "time":
                time = self.time(child)
            elif tag in _SIGNALS:
                values[_SIGNALS[tag]] = self.boolean(child)
            else:
                self.warn(child, f"unknown signal <{tag}> ignored", once="signal")
        if time is None:
            self.error(element, "missing <time>")
        return SignalState(time, **values)

    def occupancies(self, element: _Element) -> tuple[Occupancy, ...]:
        result = []
        for occupancy in element:
            if occupancy.tag != "occupancy":
                self.warn(occupancy, f"unknown element <{occupancy.tag}> ignored")
                continue
            result.append(
                self.make(
                    Occupancy,
                    self.time(self.child(occupancy, "time")),
                    self.shape(self.child(occupancy, "shape")),
                )
            )
        if not result:
            self.error(element, "empty occupancy set")
        return tuple(result)

    # --- road network -----------------------------------------------------------------------

    def bound(self, element: _Element) -> tuple[Vertices, str | None]:
        """A bound's points and its line marking, if any."""
        vertices = self.bounds.vertices.get(element)
        if vertices is None and self.fast:
            vertices = _bulk.bound(element)
        if vertices is not None:  # a regular bound: a line marking can only be its last child
            last = element[len(element) - 1]
            return vertices, self.text(last) if last.tag == "lineMarking" else None
        marking = _find(element, "lineMarking")
        line_marking = self.text(marking) if marking is not None else None
        for child in element:
            if child.tag not in ("point", "lineMarking"):
                self.warn(child, f"unknown element <{child.tag}> in a bound ignored")
        return self.points(element, 2), line_marking

    def stop_line(self, element: _Element) -> StopLine:
        points = [self.point(p) for p in element.iterchildren("point")]
        if len(points) not in (0, 2):
            self.error(element, f"a stop line has 0 or 2 points, not {len(points)}")
        marking = _find(element, "lineMarking")
        return StopLine(
            points[0] if points else None,
            points[1] if points else None,
            self.text(marking) if marking is not None else "unknown",
            tuple(self.reference(r, "trafficSign") for r in element.iterchildren("trafficSignRef")),
            tuple(self.reference(r, "trafficLight") for r in element.iterchildren("trafficLightRef")),
        )

    def adjacent(self, element: _Element) -> tuple[int, bool]:
        ref = self.reference(element, "lanelet")
        direction = element.get("drivingDir")
        if direction not in ("same", "opposite"):
            self.error(element, f"drivingDir must be 'same' or 'opposite', not {direction!r}")
        return ref, direction == "same"

    def lanelet(self, element: _Element) -> _PendingLanelet:
        """The lanelet's fields (``finish_lanelets`` builds it once the signs are known).

        The children are dispatched by their rank in the schema's order (the same number also finds
        elements out of order). A lanelet ``_bulk.lanelet_reads`` has read is only registered."""
        read = self.lanelet_reads.get(element)
        if read is not None:
            self.register(element, "lanelet", read.identifier)
            self.refs += read.refs
            return _PendingLanelet(element, read.fields, read.speed_limit_text)
        identifier = self.identifier(element, "lanelet")
        fields: dict[str, Any] = {"lanelet_id": identifier}
        speed_limit_text: str | None = None
        predecessors: list[int] = []
        successors: list[int] = []
        types: list[str] = []
        one_way: list[str] = []
        bidirectional: list[str] = []
        signs: list[int] = []
        lights: list[int] = []
        declared_2018b = self.version == "2018b"
        rank = -1
        for child in element:
            tag = child.tag
            order = _LANELET_ORDER.get(tag)
            if order is None:
                self.warn(child, f"unknown lanelet element <{tag}> ignored", once="lanelet")
                continue
            if order < rank:
                self.warn(child, f"<{tag}> out of order in <lanelet>", once="lanelet-order")
            rank = order
            if order > _SPEED_LIMIT and declared_2018b:
                self.warn(child, f"2020a element <{tag}> in a file declared 2018b", once="2020a")
            if order == _SUCCESSOR:
                successors.append(self.reference(child, "lanelet"))
            elif order == _PREDECESSOR:
                predecessors.append(self.reference(child, "lanelet"))
            elif order == _LEFT_BOUND:
                fields["left_vertices"], fields["line_marking_left_vertices"] = self.bound(child)
            elif order == _RIGHT_BOUND:
                fields["right_vertices"], fields["line_marking_right_vertices"] = self.bound(child)
            elif order == _LANELET_TYPE:
                types.append(self.text(child))
            elif order == _ADJACENT_LEFT:
                fields["adjacent_left"], fields["adjacent_left_same_direction"] = self.adjacent(child)
            elif order == _TRAFFIC_SIGN_REF:
                signs.append(self.reference(child, "trafficSign"))
            elif order == _ADJACENT_RIGHT:
                fields["adjacent_right"], fields["adjacent_right_same_direction"] = self.adjacent(child)
            elif order == _TRAFFIC_LIGHT_REF:
                lights.append(self.reference(child, "trafficLight"))
            elif order == _STOP_LINE:
                fields["stop_line"] = self.stop_line(child)
            elif order == _SPEED_LIMIT:
                if not declared_2018b:
                    self.warn(child, "2018b <speedLimit> in a 2020a lanelet", once="speedLimit")
                fields["speed_limit"] = self.positive(child)
                speed_limit_text = self.text(child)
            elif order == _USER_ONE_WAY:
                one_way.append(self.text(child))
            elif order == _USER_BIDIRECTIONAL:
                bidirectional.append(self.text(child))
        left = fields.get("left_vertices")
        if left is None:
            self.error(element, "missing <leftBound>")
        right = fields.get("right_vertices")
        if right is None:
            self.error(element, "missing <rightBound>")
        if len(left) != len(right):
            self.error(
                element,
                f"left bound has {len(left)} points, right bound {len(right)}; they must match",
            )
        if (
            identifier in successors
            or identifier in predecessors
            or fields.get("adjacent_left") == identifier
            or fields.get("adjacent_right") == identifier
        ):
            self.self_references(element, fields, successors, predecessors)
        if not types:
            if not declared_2018b:
                self.warn(element, "lanelet without <laneletType>; taken as unknown", once="type")
            types.append("unknown")
        center = self.bounds.centers.get(element)
        if center is not None:  # what Lanelet derives from these bounds, all lanelets' at once
            fields["center_vertices"] = center
        fields["predecessors"] = tuple(predecessors)
        fields["successors"] = tuple(successors)
        fields["lanelet_types"] = tuple(types)
        fields["user_one_way"] = tuple(one_way)
        fields["user_bidirectional"] = tuple(bidirectional)
        fields["traffic_signs"] = tuple(signs)
        fields["traffic_lights"] = tuple(lights)
        return _PendingLanelet(element, fields, speed_limit_text)

    def self_references(
        self, element: _Element, fields: dict[str, Any], successors: list[int], predecessors: list[int]
    ) -> None:
        """Warn about a lanelet that refers to itself (the rare case, checked apart)."""
        identifier = fields["lanelet_id"]
        for name, refs in (("successor", successors), ("predecessor", predecessors)):
            if identifier in refs:
                self.warn(element, f"lanelet {identifier} is its own {name}", once="self-reference")
        for side in ("left", "right"):
            if fields.get(f"adjacent_{side}") == identifier:
                reason = f"lanelet {identifier} is adjacent to itself ({side})"
                self.warn(element, reason, once="self-reference")

    def traffic_sign(self, element: _Element) -> TrafficSign:
        identifier = self.identifier(element, "trafficSign")
        elements: list[TrafficSignElement] = []
        position: Vertices | None = None
        virtual = False
        seen_virtual = False
        for child in element:
            tag = child.tag
            if tag == "trafficSignElement":
                sign_id = self.text(self.child(child, "trafficSignID"))
                values = tuple((v.text or "").strip() for v in child.iterchildren("additionalValue"))
                elements.append(self.make(TrafficSignElement, sign_id, values))
            elif tag == "position":
                position = self.point(self.child(child, "point"))
            elif tag == "virtual":
                value = self.boolean(child)
                if not seen_virtual:
                    virtual, seen_virtual = value, True
            else:
                self.warn(child, f"unknown traffic sign element <{tag}> ignored", once="sign")
        if not elements:
            self.error(element, "missing <trafficSignElement>")
        sign: TrafficSign = self.make(TrafficSign, identifier, tuple(elements), position, virtual)
        return sign

    def traffic_light(self, element: _Element) -> TrafficLight:
        identifier = self.identifier(element, "trafficLight")
        cycle_element = self.child(element, "cycle")
        cycle = []
        offset = 0
        for child in cycle_element:
            if child.tag == "cycleElement":
                duration = self.integer(self.child(child, "duration"))
                if duration <= 0:
                    self.error(child, f"cycle duration must be positive, got {duration}")
                cycle.append(TrafficLightCycleElement(self.text(self.child(child, "color")), duration))
            elif child.tag == "timeOffset":
                offset = self.integer(child)
                if offset < 0:
                    self.error(child, f"negative time offset {offset}")
            else:
                self.warn(child, f"unknown cycle element <{child.tag}> ignored", once="cycle")
        if not cycle:
            self.error(cycle_element, "empty traffic light cycle")
        position_element = _find(element, "position")
        direction = _find(element, "direction")
        active = _find(element, "active")
        return TrafficLight(
            identifier,
            tuple(cycle),
            offset,
            self.point(self.child(position_element, "point")) if position_element is not None else None,
            self.text(direction) if direction is not None else "all",
            self.boolean(active) if active is not None else True,
        )

    def intersection(self, element: _Element) -> Intersection:
        identifier = self.identifier(element, "intersection")
        incomings = []
        crossings: list[int] = []
        for child in element:
            if child.tag == "incoming":
                incomings.append(self.incoming(child))
            elif child.tag == "crossing":
                crossings.extend(self.reference(r, "lanelet") for r in child.iterchildren("crossingLanelet"))
            else:
                self.warn(child, f"unknown intersection element <{child.tag}> ignored")
        if not incomings:
            self.error(element, "an intersection needs at least one <incoming>")
        return Intersection(identifier, tuple(incomings), tuple(crossings))

    def incoming(self, element: _Element) -> IntersectionIncoming:
        identifier = self.identifier(element, "incoming")
        groups: dict[str, list[int]] = {
            "incomingLanelet": [],
            "successorsRight": [],
            "successorsStraight": [],
            "successorsLeft": [],
        }
        left_of: int | None = None
        for child in element:
            tag = child.tag
            if tag in groups:
                groups[str(tag)].append(self.reference(child, "lanelet"))
            elif tag == "isLeftOf":
                left_of = self.reference(child, "incoming")
            else:
                self.warn(child, f"unknown incoming element <{tag}> ignored", once="incoming")
        if not groups["incomingLanelet"]:
            self.error(element, "an incoming needs at least one <incomingLanelet>")
        return IntersectionIncoming(
            identifier,
            tuple(groups["incomingLanelet"]),
            tuple(groups["successorsRight"]),
            tuple(groups["successorsStraight"]),
            tuple(groups["successorsLeft"]),
            left_of,
        )

    # --- obstacles and problems ------------------------------------------------------------

    def obstacle(self, element: _Element, kind: ObstacleKind | None) -> Obstacle:
        identifier = self.identifier(element, "obstacle")
        parts: dict[str, _Element] = {}
        for child in element:
            tag = child.tag
            if tag in (
                "role",
                "type",
                "shape",
                "initialState",
                "initialSignalState",
                "trajectory",
                "occupancySet",
                "signalSeries",
            ):
                if tag in parts:
                    self.error(child, f"second <{tag}> in one obstacle")
                parts[str(tag)] = child
            else:
                self.warn(child, f"unknown obstacle element <{tag}> ignored", once="obstacle")
        if kind is None:
            role = self.text(self.child(element, "role"))
            if role not in ("static", "dynamic"):
                self.error(parts["role"], f"obstacle role must be static or dynamic, not {role!r}")
            kind = "static" if role == "static" else "dynamic"
        elif "role" in parts:
            self.warn(parts["role"], "2018b <role> in a 2020a obstacle ignored", once="role")
        obstacle_type = self.text(parts["type"]) if "type" in parts else "unknown"
        if "type" not in parts and kind != "phantom":
            self.error(element, "missing <type>")
        shape = None
        if kind != "phantom":
            shape = self.shape(self.required(element, parts, "shape"))
        initial_state = None
        if kind in ("static", "dynamic"):
            initial_state = self.state(self.required(element, parts, "initialState"))
            if initial_state.position is None:
                self.error(parts["initialState"], "missing <position>")
        trajectory: tuple[State, ...] = ()
        if "trajectory" in parts:
            trajectory = self.trajectory(parts["trajectory"], identifier, initial_state)
        occupancy_set: tuple[Occupancy, ...] = ()
        if "occupancySet" in parts:
            occupancy_set = self.occupancies(parts["occupancySet"])
        if kind == "phantom" and not occupancy_set:
            self.error(element, "missing <occupancySet>")
        if kind == "dynamic" and not trajectory and not occupancy_set:
            self.warn(
                element,
                "dynamic obstacle without trajectory or occupancy set (stays at its initial state)",
                once="no-trajectory",
            )
        if kind in ("static", "environment") and (trajectory or occupancy_set):
            self.warn(element, f"{kind} obstacle with a prediction", once="static-prediction")
        initial_signal = (
            self.signal_state(parts["initialSignalState"]) if "initialSignalState" in parts else None
        )
        series = (
            tuple(self.signal_state(s) for s in parts["signalSeries"].iterchildren("signalState"))
            if "signalSeries" in parts
            else ()
        )
        obstacle: Obstacle = self.make(
            Obstacle,
            identifier,
            kind,
            obstacle_type,
            shape,
            initial_state,
            trajectory,
            occupancy_set,
            initial_signal,
            series,
        )
        return obstacle

    def trajectory(self, element: _Element, identifier: int, initial: State | None) -> tuple[State, ...]:
        states = None
        if self.fast:
            states = self.trajectories[element] if element in self.trajectories else _bulk.trajectory(element)
        if states is None:
            states = self.states(element)
        steps = [state.time_step for state in states]
        exact = [step for step in steps if isinstance(step, int)]
        if len(exact) != len(steps):
            index = next(i for i, step in enumerate(steps) if not isinstance(step, int))
            self.warn(
                _states(element)[index],
                f"obstacle {identifier}: a trajectory state with an interval time step",
                once="trajectory-interval",
            )
            return tuple(states)
        start = initial.time_step if initial is not None else None
        if isinstance(start, int) and exact[0] != start + 1:
            self.warn(
                _states(element)[0],
                f"trajectory starts at time step {exact[0]}, not right after the initial state ({start})",
                once="trajectory-start",
            )
        broken = time_step_break(exact)
        if broken is not None:
            index, kind = broken
            step, previous = exact[index], exact[index - 1]
            how = {"unsorted": "comes after", "repeated": "repeats", "gap": "skips ahead from"}[kind]
            self.warn(
                _states(element)[index],
                f"obstacle {identifier}: trajectory time step {step} {how} {previous} "
                "(time steps must be sorted, unique and contiguous)",
                once="trajectory-steps",
            )
        return tuple(states)

    def states(self, element: _Element) -> list[State]:
        states = []
        for child in element:
            if child.tag != "state":
                self.warn(child, f"unknown trajectory element <{child.tag}> ignored")
                continue
            state = self.state(child)
            if state.position is None:
                self.error(child, "missing <position>")
            states.append(state)
        if not states:
            self.error(element, "empty trajectory")
        return states

    def planning_problem(self, element: _Element) -> PlanningProblem:
        identifier = self.identifier(element, "planningProblem")
        initial_element = self.child(element, "initialState")
        initial = self.state(initial_element)
        if not isinstance(initial.position, np.ndarray):
            self.error(initial_element, "the initial state needs an exact <point> position")
        for name, tag in (("velocity", "velocity"), ("orientation", "orientation")):
            if getattr(initial, name) is None:
                self.error(initial_element, f"missing <{tag}>")
        goals = []
        for child in element:
            if child.tag == "goalState":
                goals.append(self.state(child))
            elif child.tag != "initialState":
                self.warn(child, f"unknown planning problem element <{child.tag}> ignored")
        if not goals:
            self.warn(element, "planning problem without <goalState>")
        return PlanningProblem(identifier, initial, tuple(goals))

    # --- scenario ---------------------------------------------------------------------------

    def location(self, element: _Element) -> Location:
        values: dict[str, Any] = {}
        for child in element:
            tag = child.tag
            if tag == "geoNameId":
                values["geo_name_id"] = self.integer(child)
            elif tag == "gpsLatitude":
                values["gps_latitude"] = self.number(child)
            elif tag == "gpsLongitude":
                values["gps_longitude"] = self.number(child)
            elif tag == "geoTransformation":
                values["geo_transformation"] = self.geo_transformation(child)
            elif tag == "environment":
                values["environment"] = Environment(
                    **{
                        name: (found.text or "").strip()
                        for name, tag_name in (
                            ("time", "time"),
                            ("time_of_day", "timeOfDay"),
                            ("weather", "weather"),
                            ("underground", "underground"),
                        )
                        if (found := _find(child, tag_name)) is not None
                    }
                )
            else:
                self.warn(child, f"old or unknown location field <{tag}> ignored", once="location")
        return Location(**values)

    def geo_transformation(self, element: _Element) -> GeoTransformation:
        reference = _find(element, "geoReference")
        values: dict[str, Any] = {
            "geo_reference": (reference.text or "").strip() if reference is not None else None
        }
        additional = _find(element, "additionalTransformation")
        if additional is not None:
            for name, tag in (
                ("x_translation", "xTranslation"),
                ("y_translation", "yTranslation"),
                ("z_rotation", "zRotation"),
                ("scaling", "scaling"),
            ):
                found = _find(additional, tag)
                if found is not None:
                    values[name] = self.number(found)
        return GeoTransformation(**values)

    def scenario(self, root: _Element) -> Scenario:
        if root.tag != "commonRoad":
            self.error(root, f"the root element must be <commonRoad>, not <{root.tag}>")
        version = (root.get("commonRoadVersion") or "").strip()
        if version not in SUPPORTED_VERSIONS:
            self.warn(root, f"unsupported commonRoadVersion {version!r}; read as 2020a")
            version = "2020a"
        self.version = version
        if self.fast:
            self.lanelet_reads = _bulk.lanelet_reads(root, version)
            if not self.lanelet_reads:  # else the few lanelets left are read bound by bound
                self.bounds = _bulk.bounds(root) or self.bounds
            self.polygons = _bulk.polygons(root)
            self.trajectories = _bulk.trajectories(root)
        time_step_text = root.get("timeStepSize")
        if time_step_text is None:
            self.error(root, "missing attribute 'timeStepSize'")
        try:
            time_step = float(time_step_text)
        except ValueError:
            self.error(root, f"timeStepSize is not a number: {time_step_text[:40]!r}")
        if not math.isfinite(time_step) or time_step <= 0:
            self.error(root, f"timeStepSize must be a positive number, got {time_step_text!r}")
        if not is_decimal(time_step_text):
            self.lexical(root, time_step_text, "decimal")
        if not MIN_TIME_STEP <= time_step <= MAX_TIME_STEP:
            self.warn(
                root,
                f"timeStepSize {time_step_text.strip()[:40]} s outside the plausible range "
                f"[{MIN_TIME_STEP:g}, {MAX_TIME_STEP:g}] s",
            )

        lanelet_fields: list[_PendingLanelet] = []
        signs: dict[int, TrafficSign] = {}
        lights: dict[int, TrafficLight] = {}
        intersections: dict[int, Intersection] = {}
        obstacles: dict[int, Obstacle] = {}
        problems: dict[int, PlanningProblem] = {}
        location: Location | None = None
        tags: list[str] = (root.get("tags") or "").split()
        order = _ROOT_ORDER_2018B if version == "2018b" else _ROOT_ORDER_2020A
        rank = -1

        def add_sign(element: _Element) -> None:
            sign = self.traffic_sign(element)
            signs[sign.traffic_sign_id] = sign

        def add_light(element: _Element) -> None:
            light = self.traffic_light(element)
            lights[light.traffic_light_id] = light

        def add_intersection(element: _Element) -> None:
            intersection = self.intersection(element)
            intersections[intersection.intersection_id] = intersection

        def add_problem(element: _Element) -> None:
            problem = self.planning_problem(element)
            problems[problem.planning_problem_id] = problem

        handlers: dict[str, Callable[[_Element], None]] = {
            "lanelet": lambda element: lanelet_fields.append(self.lanelet(element)),
            "trafficSign": add_sign,
            "trafficLight": add_light,
            "intersection": add_intersection,
            "planningProblem": add_problem,
        }
        for element in root:
            tag = element.tag
            position = order.get(tag)
            if position is None and version == "2018b" and tag in _ELEMENTS_2020A:
                self.warn(element, f"2020a element <{tag}> in a file declared 2018b", once="2020a")
                position = _ROOT_ORDER_2020A[tag]
            if position is not None:
                if position < rank:
                    self.warn(element, f"<{tag}> out of order", once="root-order")
                rank = max(rank, position)
            if tag in handlers:
                handlers[tag](element)
            elif tag == "obstacle":
                if version != "2018b":
                    self.warn(element, "2018b <obstacle> in a 2020a file", once="obstacle-2018b")
                obstacle = self.obstacle(element, None)
                obstacles[obstacle.obstacle_id] = obstacle
            elif tag in ("staticObstacle", "dynamicObstacle", "environmentObstacle"):
                kind: ObstacleKind = tag[: -len("Obstacle")]  # type: ignore[assignment]
                obstacle = self.obstacle(element, kind)
                obstacles[obstacle.obstacle_id] = obstacle
            elif tag == "phantomObstacle":
                obstacle = self.obstacle(element, "phantom")
                obstacles[obstacle.obstacle_id] = obstacle
            elif tag == "location":
                if location is not None:
                    self.error(element, "second <location>")
                location = self.location(element)
            elif tag == "scenarioTags":
                tags.extend(str(t.tag) for t in element if isinstance(t.tag, str))
            else:
                self.warn(element, f"unknown element <{tag}> ignored", once="root")
        if not problems:
            self.warn(root, "no <planningProblem> in the file")

        if root.get("date") is None:
            self.warn(root, f"missing attribute 'date' (the schema requires one); read as {PLACEHOLDER_DATE}")
        dangling = self.check_references(lanelet_fields, signs, lights)
        lanelets = self.finish_lanelets(lanelet_fields, signs, dangling)
        return Scenario(
            time_step=time_step,
            benchmark_id=root.get("benchmarkID", ""),
            lanelets=lanelets,
            traffic_signs=signs,
            traffic_lights=lights,
            intersections=intersections,
            obstacles=obstacles,
            planning_problems=problems,
            location=location or Location(),
            tags=self.known_tags(root, tags),
            author=root.get("author", ""),
            affiliation=root.get("affiliation", ""),
            source=root.get("source", ""),
            date=root.get("date", PLACEHOLDER_DATE),
            version=version,
            warnings=self.reported_warnings(),
        )

    def known_tags(self, root: _Element, tags: list[str]) -> tuple[str, ...]:
        for tag in tags:
            if tag not in SCENARIO_TAGS:
                self.warn(root, f"unknown scenario tag {tag!r} dropped")
        return tuple(dict.fromkeys(tag for tag in tags if tag in SCENARIO_TAGS))

    def finish_lanelets(
        self,
        pending: list[_PendingLanelet],
        signs: dict[int, TrafficSign],
        dangling: set[tuple[str, int]],
    ) -> dict[int, Lanelet]:
        """Build the lanelets once the signs are known: speed limits come from the signs.

        A 2018b ``speedLimit`` becomes a virtual maximum-speed sign (one per distinct value) that
        the lanelet references, so the limit survives writing as 2020a. Then the geometry of all
        lanelets is checked at once (``plausibility``).
        """
        if not pending:
            return {}
        next_id = max(self.ids, default=0) + 1
        limit_signs: dict[str, int] = {}
        max_speeds = {sign_id: sign.max_speed for sign_id, sign in signs.items()}
        for _, fields, text in pending:
            if dangling:
                _drop_dangling(fields, dangling)
            if text is not None:
                sign_id = limit_signs.get(text)
                if sign_id is None:
                    sign_id = limit_signs[text] = next_id
                    next_id += 1
                    signs[sign_id] = TrafficSign(sign_id, (TrafficSignElement("274", (text,)),), None, True)
                fields["traffic_signs"] += (sign_id,)
            elif max_speeds:
                limits = [
                    limit for ref in fields["traffic_signs"] if (limit := max_speeds.get(ref)) is not None
                ]
                if limits:
                    fields["speed_limit"] = min(limits)
        every = [fields for _, fields, _ in pending]
        built = _bulk.lanelets(every) if self.fast else [Lanelet(**fields) for fields in every]
        lanelets = {lanelet.lanelet_id: lanelet for lanelet in built}
        crossings = crossing_segments([b.left_vertices for b in built], [b.right_vertices for b in built])
        flat = zero_lengths([b.center_vertices for b in built])
        for (element, _, _), lanelet, crossing, zero in zip(pending, built, crossings, flat, strict=True):
            if crossing is not None:
                self.warn(
                    element,
                    f"lanelet {lanelet.lanelet_id}: left and right bounds cross between points "
                    f"{crossing + 1} and {crossing + 2}",
                    once="crossing",
                )
            if zero:
                self.warn(element, f"lanelet {lanelet.lanelet_id} has zero length", once="zero-length")
        return lanelets

    def check_references(
        self,
        lanelet_fields: list[_PendingLanelet],
        signs: dict[int, TrafficSign],
        lights: dict[int, TrafficLight],
    ) -> set[tuple[str, int]]:
        """Refuse references to undefined elements; those to undefined signs and lights (seen in
        real files) are a breach: warned about and dropped, so that what is written is valid."""
        tables: dict[str, Any] = {
            "lanelet": {pending.fields["lanelet_id"] for pending in lanelet_fields},
            "trafficSign": signs,
            "trafficLight": lights,
            "incoming": {i for i, (kind, _) in self.ids.items() if kind == "incoming"},
        }
        dangling: set[tuple[str, int]] = set()
        for element, kind, ref, index in self.refs:
            if ref in tables[kind]:
                continue
            if index >= 0:
                element = _bulk.referring(element)[index]
            if kind in ("trafficSign", "trafficLight") and element.getparent() is not None:
                self.warn(element, f"reference to undefined {kind} {ref} dropped")
                dangling.add((kind, ref))
            else:
                self.error(element, f"reference to undefined {kind} {ref}")
        return dangling


def _checked(cls: Callable[..., Any], *values: object) -> Any:
    """The value built by its own constructor, with every check (the reference reading)."""
    return cls(*values)


def _drop_dangling(fields: dict[str, Any], dangling: set[tuple[str, int]]) -> None:
    fields["traffic_signs"] = tuple(r for r in fields["traffic_signs"] if ("trafficSign", r) not in dangling)
    fields["traffic_lights"] = tuple(
        r for r in fields["traffic_lights"] if ("trafficLight", r) not in dangling
    )
    stop_line = fields.get("stop_line")
    if stop_line is not None:
        fields["stop_line"] = replace(
            stop_line,
            traffic_sign_refs=tuple(
                r for r in stop_line.traffic_sign_refs if ("trafficSign", r) not in dangling
            ),
            traffic_light_refs=tuple(
                r for r in stop_line.traffic_light_refs if ("trafficLight", r) not in dangling
            ),
        )
