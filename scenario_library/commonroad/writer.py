"""Writing the model as CommonRoad 2020a XML.

What is written reads back to an equal model and validates against the official 2020a schema
whenever the model itself satisfies the schema (a dynamic obstacle without trajectory, say, cannot).
Numbers are written in the shortest positional form that reads back to the same float, because
``xs:decimal`` has no exponent notation. Nothing the reader would refuse is written: the document is
read back before it is returned or written, and what cannot be expressed (a control character, a
non-finite number, a time step that is not positive) is a ``ScenarioWriteError`` naming the element.

``write`` replaces its target with `scenario_library.temporary_files.replace_atomically`: a regular
file atomically through a temporary file that keeps its permissions (nameless while written where
the system allows, so even a killed process leaves none behind), a symlink's target with the link
kept, a hard-linked file in place, a FIFO or device directly; a directory is refused. A path naming
an open descriptor (``/dev/stdout``, ``/dev/fd/N``) is written through that descriptor.
"""

from __future__ import annotations

import contextlib
import math
import os
import re
from collections.abc import Iterable, Iterator
from decimal import Decimal

import numpy as np
from lxml import etree

from scenario_library.commonroad.errors import ScenarioFormatError, ScenarioWriteError
from scenario_library.commonroad.model import (
    PLACEHOLDER_DATE,
    STATE_QUANTITIES,
    Circle,
    ExactOrInterval,
    Intersection,
    Interval,
    Lanelet,
    LaneletSet,
    Location,
    Obstacle,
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
    TrafficSign,
    Vertices,
)
from scenario_library.commonroad.reader import read_bytes
from scenario_library.temporary_files import replace_atomically

__all__ = [
    "decimal_text",
    "to_bytes",
    "to_element",
    "write",
]


_Element = etree._Element
_sub = etree.SubElement

_SIGNAL_ORDER = (
    ("horn", "horn"),
    ("indicator_left", "indicatorLeft"),
    ("indicator_right", "indicatorRight"),
    ("braking_lights", "brakingLights"),
    ("hazard_warning_lights", "hazardWarningLights"),
    ("flashing_blue_lights", "flashingBlueLights"),
)
_OBSTACLE_ELEMENTS = {
    "static": "staticObstacle",
    "dynamic": "dynamicObstacle",
    "phantom": "phantomObstacle",
    "environment": "environmentObstacle",
}


def decimal_text(value: float) -> str:
    """The shortest positional decimal that reads back as ``value`` (``xs:decimal`` form).

    Examples
    --------
    >>> decimal_text(0.1), decimal_text(1e-7), decimal_text(2.0)
    ('0.1', '0.0000001', '2.0')
    """
    number = float(value)
    if not math.isfinite(number):
        raise ScenarioWriteError(f"cannot write the non-finite number {number!r}")
    text = repr(number)
    if "e" in text or "E" in text:
        text = format(Decimal(text), "f")
        if "." not in text:
            text += ".0"
    return text


def write(scenario: Scenario, path: str | os.PathLike[str], *, pretty: bool = True) -> None:
    """Write ``scenario`` as a CommonRoad 2020a file at ``path`` (see the module for how each kind
    of target is treated).

    Parameters
    ----------
    scenario:
        The scenario to write.
    path:
        The target; the directory of a new file must exist.
    pretty:
        Indent the XML (as the CommonRoad tools do).

    Raises
    ------
    ScenarioWriteError
        If the model holds something CommonRoad cannot express or the reader would refuse; nothing
        is written then.
    OSError
        If the file cannot be written; a regular file replaced atomically is then left as it was.
    """
    data = to_bytes(scenario, pretty=pretty)
    name = os.fspath(path)
    descriptor = _open_descriptor(name)
    if descriptor is not None:
        _write_all(descriptor, data)
        return
    with replace_atomically(name) as handle:
        handle.write(data)


_DESCRIPTOR_PATH = re.compile(r"/(?:dev/fd|proc/self/fd)/(\d+)|/dev/(stdout|stderr)")


def _open_descriptor(name: str) -> int | None:
    """The descriptor a path like ``/dev/stdout`` or ``/dev/fd/3`` names, if it is open: written
    through directly, so that output to a redirected stdout lands where the shell put it."""
    match = _DESCRIPTOR_PATH.fullmatch(name)
    if match is None:
        return None
    number = int(match.group(1)) if match.group(1) else {"stdout": 1, "stderr": 2}[match.group(2)]
    try:
        os.fstat(number)
    except OSError:
        return None
    return number


def _write_all(descriptor: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(descriptor, view) :]


def to_bytes(scenario: Scenario, *, pretty: bool = True) -> bytes:
    """The scenario as a CommonRoad 2020a document (UTF-8 bytes with XML declaration).

    Raises
    ------
    ScenarioWriteError
        If the model holds something CommonRoad cannot express, or the document would be refused
        by the reader (``read_bytes``, lenient), which reads it back to make sure.
    """
    try:
        data: bytes = etree.tostring(
            to_element(scenario), xml_declaration=True, encoding="UTF-8", pretty_print=pretty
        )
    except (ValueError, UnicodeError) as error:
        if isinstance(error, ScenarioWriteError):
            raise
        raise ScenarioWriteError(f"cannot serialise the scenario: {error}") from error
    try:
        read_bytes(data, source="<the document being written>")
    except ScenarioFormatError as error:
        raise ScenarioWriteError(f"the reader would refuse what would be written: {error}") from error
    return data


def to_element(scenario: Scenario) -> _Element:
    """The scenario as an lxml ``<commonRoad>`` element tree.

    Raises
    ------
    ScenarioWriteError
        For what CommonRoad cannot express, naming the element: a string with a character XML
        cannot hold, a non-finite number, a time step size or state time step out of range.
    """
    if not scenario.time_step > 0:
        raise ScenarioWriteError(f"the time step size must be positive, not {scenario.time_step!r}")
    root = etree.Element("commonRoad")
    root.set("timeStepSize", decimal_text(scenario.time_step))
    root.set("commonRoadVersion", "2020a")
    for attribute, value in (
        ("author", scenario.author),
        ("affiliation", scenario.affiliation),
        ("source", scenario.source),
        ("benchmarkID", scenario.benchmark_id),
        ("date", scenario.date or PLACEHOLDER_DATE),
    ):
        root.set(attribute, _xml_string(value, f"scenario {attribute}"))
    _location(_sub(root, "location"), scenario.location or Location())
    tags = _sub(root, "scenarioTags")
    for tag in scenario.tags:
        try:
            _sub(tags, tag)
        except ValueError as error:
            raise ScenarioWriteError(f"scenario tag {tag!r} is not an XML element name") from error
    for lanelet in scenario.lanelets.values():
        with _naming(f"lanelet {lanelet.lanelet_id}"):
            _lanelet(_sub(root, "lanelet"), lanelet)
    for sign in scenario.traffic_signs.values():
        with _naming(f"traffic sign {sign.traffic_sign_id}"):
            _traffic_sign(_sub(root, "trafficSign"), sign)
    for light in scenario.traffic_lights.values():
        with _naming(f"traffic light {light.traffic_light_id}"):
            _traffic_light(_sub(root, "trafficLight"), light)
    for intersection in scenario.intersections.values():
        with _naming(f"intersection {intersection.intersection_id}"):
            _intersection(_sub(root, "intersection"), intersection)
    for kind in ("static", "dynamic", "phantom", "environment"):
        for obstacle in scenario.obstacles.values():
            if obstacle.kind == kind:
                with _naming(f"obstacle {obstacle.obstacle_id}"):
                    _obstacle(_sub(root, _OBSTACLE_ELEMENTS[kind]), obstacle)
    for problem in scenario.planning_problems.values():
        with _naming(f"planning problem {problem.planning_problem_id}"):
            _planning_problem(_sub(root, "planningProblem"), problem)
    return root


@contextlib.contextmanager
def _naming(place: str) -> Iterator[None]:
    """Prefix a ``ScenarioWriteError`` raised inside with the element being written."""
    try:
        yield
    except ScenarioWriteError as error:
        raise ScenarioWriteError(f"{place}: {error}") from error


_NOT_XML = re.compile("[^\t\n\r\x20-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")


def _xml_string(text: str, what: str) -> str:
    """``text`` if XML 1.0 can hold it (no control character, no lone surrogate, no U+FFFE)."""
    found = _NOT_XML.search(text)
    if found is not None:
        raise ScenarioWriteError(
            f"{what} holds the character U+{ord(found.group()):04X} at index {found.start()}, "
            "which XML cannot hold"
        )
    return text


# --- scalars and geometry -----------------------------------------------------------------


def _text(parent: _Element, tag: str, text: str) -> _Element:
    element = _sub(parent, tag)
    element.text = _xml_string(text, f"<{tag}>")
    return element


def _number(parent: _Element, tag: str, value: float) -> None:
    try:
        text = decimal_text(value)
    except ScenarioWriteError as error:
        raise ScenarioWriteError(f"<{tag}>: {error}") from error
    _text(parent, tag, text)


def _boolean(parent: _Element, tag: str, value: bool) -> None:
    _text(parent, tag, "true" if value else "false")


def _ref(parent: _Element, tag: str, ref: int) -> None:
    _sub(parent, tag).set("ref", str(ref))


def _refs(parent: _Element, tag: str, refs: Iterable[int]) -> None:
    for ref in refs:
        _ref(parent, tag, ref)


def _value(parent: _Element, tag: str, value: ExactOrInterval) -> None:
    element = _sub(parent, tag)
    if isinstance(value, Interval):
        _number(element, "intervalStart", value.start)
        _number(element, "intervalEnd", value.end)
    else:
        _number(element, "exact", value)


def _time(parent: _Element, value: TimeStep) -> None:
    element = _sub(parent, "time")
    if isinstance(value, Interval):
        _text(element, "intervalStart", str(_integer(value.start)))
        _text(element, "intervalEnd", str(_integer(value.end)))
    else:
        _text(element, "exact", str(_integer(value)))


def _integer(value: float) -> int:
    if not float(value).is_integer() or value < 0:
        raise ScenarioWriteError(f"a time step must be a non-negative integer, not {value!r}")
    return int(value)


def _point(parent: _Element, tag: str, point: Vertices) -> None:
    element = _sub(parent, tag)
    _number(element, "x", point[0])
    _number(element, "y", point[1])


def _points(parent: _Element, vertices: Vertices) -> None:
    for x, y in np.asarray(vertices).tolist():
        element = _sub(parent, "point")
        _number(element, "x", x)
        _number(element, "y", y)


def _simple_shape(parent: _Element, shape: Rectangle | Circle | Polygon) -> None:
    if isinstance(shape, Rectangle):
        element = _sub(parent, "rectangle")
        _number(element, "length", shape.length)
        _number(element, "width", shape.width)
        _number(element, "orientation", shape.orientation)
        _point(element, "center", shape.center)
    elif isinstance(shape, Circle):
        element = _sub(parent, "circle")
        _number(element, "radius", shape.radius)
        _point(element, "center", shape.center)
    else:
        _points(_sub(parent, "polygon"), shape.vertices)


def _shapes(parent: _Element, shape: Shape) -> None:
    for part in shape.shapes if isinstance(shape, ShapeGroup) else (shape,):
        _simple_shape(parent, part)


def _position(parent: _Element, position: Position) -> None:
    element = _sub(parent, "position")
    if isinstance(position, np.ndarray):
        _point(element, "point", position)
    elif isinstance(position, LaneletSet):
        _refs(element, "lanelet", position.lanelet_ids)
    else:
        _shapes(element, position)


def _state(parent: _Element, tag: str, state: State) -> None:
    element = _sub(parent, tag)
    if state.position is not None:
        _position(element, state.position)
    _time(element, state.time_step)
    for name, xml_name in STATE_QUANTITIES:
        value = getattr(state, name)
        if value is not None:
            _value(element, xml_name, value)
    for xml_name, value in state.extra:
        _value(element, xml_name, value)


def _signal_state(parent: _Element, tag: str, state: SignalState) -> None:
    element = _sub(parent, tag)
    _time(element, state.time_step)
    for name, xml_name in _SIGNAL_ORDER:
        value = getattr(state, name)
        if value is not None:
            _boolean(element, xml_name, value)


# --- elements -----------------------------------------------------------------------------


def _location(element: _Element, location: Location) -> None:
    _text(element, "geoNameId", str(location.geo_name_id))
    _number(element, "gpsLatitude", location.gps_latitude)
    _number(element, "gpsLongitude", location.gps_longitude)
    transformation = location.geo_transformation
    if transformation is not None:
        geo = _sub(element, "geoTransformation")
        if transformation.geo_reference is not None:
            _text(geo, "geoReference", transformation.geo_reference)
        values = (
            ("xTranslation", transformation.x_translation),
            ("yTranslation", transformation.y_translation),
            ("zRotation", transformation.z_rotation),
            ("scaling", transformation.scaling),
        )
        if any(value is not None for _, value in values):
            additional = _sub(geo, "additionalTransformation")
            for tag, value in values:
                if value is not None:
                    _number(additional, tag, value)
    environment = location.environment
    if environment is not None:
        env = _sub(element, "environment")
        for tag, text in (
            ("time", environment.time),
            ("timeOfDay", environment.time_of_day),
            ("weather", environment.weather),
            ("underground", environment.underground),
        ):
            if text is not None:
                _text(env, tag, text)


def _bound(parent: _Element, tag: str, vertices: Vertices, marking: str | None) -> None:
    element = _sub(parent, tag)
    _points(element, vertices)
    if marking is not None:
        _text(element, "lineMarking", marking)


def _stop_line(parent: _Element, stop_line: StopLine) -> None:
    element = _sub(parent, "stopLine")
    if stop_line.start is not None and stop_line.end is not None:
        _point(element, "point", stop_line.start)
        _point(element, "point", stop_line.end)
    _text(element, "lineMarking", stop_line.line_marking)
    _refs(element, "trafficSignRef", stop_line.traffic_sign_refs)
    _refs(element, "trafficLightRef", stop_line.traffic_light_refs)


def _lanelet(element: _Element, lanelet: Lanelet) -> None:
    element.set("id", str(lanelet.lanelet_id))
    _bound(element, "leftBound", lanelet.left_vertices, lanelet.line_marking_left_vertices)
    _bound(element, "rightBound", lanelet.right_vertices, lanelet.line_marking_right_vertices)
    _refs(element, "predecessor", lanelet.predecessors)
    _refs(element, "successor", lanelet.successors)
    for tag, neighbour, same in (
        ("adjacentLeft", lanelet.adjacent_left, lanelet.adjacent_left_same_direction),
        ("adjacentRight", lanelet.adjacent_right, lanelet.adjacent_right_same_direction),
    ):
        if neighbour is not None:
            adjacent = _sub(element, tag)
            adjacent.set("ref", str(neighbour))
            adjacent.set("drivingDir", "opposite" if same is False else "same")
    if lanelet.stop_line is not None:
        _stop_line(element, lanelet.stop_line)
    for lanelet_type in lanelet.lanelet_types or ("unknown",):
        _text(element, "laneletType", lanelet_type)
    for user in lanelet.user_one_way:
        _text(element, "userOneWay", user)
    for user in lanelet.user_bidirectional:
        _text(element, "userBidirectional", user)
    _refs(element, "trafficSignRef", lanelet.traffic_signs)
    _refs(element, "trafficLightRef", lanelet.traffic_lights)


def _traffic_sign(element: _Element, sign: TrafficSign) -> None:
    element.set("id", str(sign.traffic_sign_id))
    for sign_element in sign.traffic_sign_elements:
        part = _sub(element, "trafficSignElement")
        _text(part, "trafficSignID", sign_element.traffic_sign_element_id)
        for value in sign_element.additional_values:
            _text(part, "additionalValue", value)
    if sign.position is not None:
        _point(_sub(element, "position"), "point", sign.position)
    _boolean(element, "virtual", sign.virtual)


def _traffic_light(element: _Element, light: TrafficLight) -> None:
    element.set("id", str(light.traffic_light_id))
    cycle = _sub(element, "cycle")
    for phase in light.cycle:
        part = _sub(cycle, "cycleElement")
        _text(part, "duration", str(phase.duration))
        _text(part, "color", phase.state)
    if light.time_offset:
        _text(cycle, "timeOffset", str(light.time_offset))
    if light.position is not None:
        _point(_sub(element, "position"), "point", light.position)
    _text(element, "direction", light.direction)
    _boolean(element, "active", light.active)


def _intersection(element: _Element, intersection: Intersection) -> None:
    element.set("id", str(intersection.intersection_id))
    for incoming in intersection.incomings:
        part = _sub(element, "incoming")
        part.set("id", str(incoming.incoming_id))
        for tag, refs in (
            ("incomingLanelet", incoming.incoming_lanelets),
            ("successorsRight", incoming.successors_right),
            ("successorsStraight", incoming.successors_straight),
            ("successorsLeft", incoming.successors_left),
        ):
            _refs(part, tag, refs)
        if incoming.left_of is not None:
            _ref(part, "isLeftOf", incoming.left_of)
    if intersection.crossings:
        crossing = _sub(element, "crossing")
        _refs(crossing, "crossingLanelet", intersection.crossings)


def _occupancies(parent: _Element, occupancies: tuple[Occupancy, ...]) -> None:
    element = _sub(parent, "occupancySet")
    for occupancy in occupancies:
        part = _sub(element, "occupancy")
        _shapes(_sub(part, "shape"), occupancy.shape)
        _time(part, occupancy.time_step)


def _obstacle(element: _Element, obstacle: Obstacle) -> None:
    element.set("id", str(obstacle.obstacle_id))
    if obstacle.kind != "phantom":
        _text(element, "type", obstacle.obstacle_type)
        if obstacle.shape is None:
            raise ScenarioWriteError(f"obstacle {obstacle.obstacle_id}: a shape is required")
        _shapes(_sub(element, "shape"), obstacle.shape)
    if obstacle.kind in ("static", "dynamic"):
        if obstacle.initial_state is None:
            raise ScenarioWriteError(f"obstacle {obstacle.obstacle_id}: an initial state is required")
        _state(element, "initialState", obstacle.initial_state)
    if obstacle.kind == "dynamic":
        if obstacle.initial_signal_state is not None:
            _signal_state(element, "initialSignalState", obstacle.initial_signal_state)
        if obstacle.trajectory:
            trajectory = _sub(element, "trajectory")
            for state in obstacle.trajectory:
                _state(trajectory, "state", state)
    if obstacle.occupancy_set:
        _occupancies(element, obstacle.occupancy_set)
    if obstacle.kind == "dynamic" and obstacle.signal_series:
        series = _sub(element, "signalSeries")
        for signal in obstacle.signal_series:
            _signal_state(series, "signalState", signal)


def _planning_problem(element: _Element, problem: PlanningProblem) -> None:
    element.set("id", str(problem.planning_problem_id))
    _state(element, "initialState", problem.initial_state)
    for goal in problem.goal_states:
        _state(element, "goalState", goal)
