"""Column-wise reading of uniform trajectories, the bulk of most CommonRoad files.

When every state of a trajectory has the same element structure as the first one, the states'
numbers form a table: one XPath collects all texts, numpy converts them at once, and each quantity
becomes a column from which the value objects are built in one comprehension. Anything that is not
uniform, or any value that fails validation, returns ``None``; the reader then reads the trajectory
state by state, which reports the exact place of the problem.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from itertools import repeat
from typing import Any, cast

import numpy as np
from lxml import etree

from scenario_library.commonroad.model import (
    STATE_QUANTITIES,
    Circle,
    Interval,
    Polygon,
    Rectangle,
    ShapeGroup,
    State,
    trusted,
    trusted_many,
)

__all__ = [
    "Builder",
    "Column",
    "read_uniform_trajectory",
]

_Element = etree._Element
Column = list[Any]
"""One quantity of all states, in state order."""
Builder = Callable[["_Table"], Column | None]

_STATE_FIELDS = {xml_name: name for name, xml_name in STATE_QUANTITIES}
_FIELD_ORDER = tuple(_STATE_FIELDS.values())
_TEXTS = etree.XPath("state//text()", smart_strings=False)
_ORIGIN = np.zeros(2)
_ORIGIN.flags.writeable = False


class _Table:
    """The texts of all states as an ``(n, k)`` table: row = state, column = leaf element."""

    def __init__(self, texts: list[str], numbers: np.ndarray, n: int, k: int) -> None:
        self.texts = texts
        self.numbers = numbers
        self.n = n
        self.k = k

    def floats(self, column: int) -> np.ndarray:
        values: np.ndarray = self.numbers[:, column]
        return values

    def integers(self, column: int) -> list[int] | None:
        try:
            values = [int(text) for text in self.texts[column :: self.k]]
        except ValueError:
            return None
        return values if min(values) >= 0 else None

    def points(self, x: int, y: int) -> np.ndarray:
        points = np.ascontiguousarray(self.numbers[:, [x, y]])
        points.setflags(write=False)
        return points


class _Compiler:
    """Turns the first state's elements into column builders, numbering its leaves in document
    order (the order in which the XPath returns every state's texts)."""

    def __init__(self) -> None:
        self.leaves = 0

    def leaf(self, element: _Element) -> int | None:
        if len(element):
            return None
        index = self.leaves
        self.leaves += 1
        return index

    def value(self, element: _Element, *, integer: bool) -> Builder | None:
        tags = [child.tag for child in element]
        if tags == ["exact"]:
            column = self.leaf(element[0])
            if column is None:
                return None
            if integer:
                return lambda table: table.integers(column)
            return lambda table: table.floats(column).tolist()
        if sorted(tags) != ["intervalEnd", "intervalStart"]:
            return None
        columns = {tag: self.leaf(child) for tag, child in zip(tags, element, strict=True)}
        start, end = columns["intervalStart"], columns["intervalEnd"]
        if start is None or end is None:
            return None
        return lambda table: _intervals(table, start, end, integer=integer)

    def point(self, element: _Element) -> tuple[int, int] | None:
        columns: dict[str, int | None] = {}
        for child in element:
            if child.tag not in ("x", "y", "z") or child.tag in columns:
                return None
            columns[str(child.tag)] = self.leaf(child)
        x, y = columns.get("x"), columns.get("y")
        return None if x is None or y is None else (x, y)

    def shape(self, element: _Element) -> Builder | None:
        tag = element.tag
        if tag == "rectangle":
            return self.rectangle(element)
        if tag == "circle":
            return self.circle(element)
        if tag == "polygon":
            return self.polygon(element)
        return None

    def rectangle(self, element: _Element) -> Builder | None:
        parts: dict[str, Any] = {}
        for child in element:
            tag = child.tag
            if tag in parts or tag not in ("length", "width", "orientation", "center"):
                return None
            parts[str(tag)] = self.point(child) if tag == "center" else self.leaf(child)
            if parts[str(tag)] is None:
                return None
        if "length" not in parts or "width" not in parts:
            return None
        length, width = parts["length"], parts["width"]
        orientation, center = parts.get("orientation"), parts.get("center")

        def build(table: _Table) -> Column | None:
            lengths, widths = table.floats(length), table.floats(width)
            if not ((lengths > 0).all() and (widths > 0).all()):
                return None
            orientations = table.floats(orientation).tolist() if orientation is not None else repeat(0.0)
            return trusted_many(
                Rectangle, table.n, lengths.tolist(), widths.tolist(), _centers(table, center), orientations
            )

        return build

    def circle(self, element: _Element) -> Builder | None:
        parts: dict[str, Any] = {}
        for child in element:
            tag = child.tag
            if tag in parts or tag not in ("radius", "center"):
                return None
            parts[str(tag)] = self.point(child) if tag == "center" else self.leaf(child)
            if parts[str(tag)] is None:
                return None
        if "radius" not in parts:
            return None
        radius, center = parts["radius"], parts.get("center")

        def build(table: _Table) -> Column | None:
            radii = table.floats(radius)
            if not (radii > 0).all():
                return None
            return trusted_many(Circle, table.n, radii.tolist(), _centers(table, center))

        return build

    def polygon(self, element: _Element) -> Builder | None:
        points = []
        for child in element:
            if child.tag != "point":
                return None
            point = self.point(child)
            if point is None:
                return None
            points.append(point)
        if len(points) < 3:
            return None
        columns = [column for point in points for column in point]

        def build(table: _Table) -> Column:
            vertices = np.ascontiguousarray(table.numbers[:, columns]).reshape(table.n, -1, 2)
            vertices.setflags(write=False)
            return trusted_many(Polygon, table.n, vertices)

        return build

    def position(self, element: _Element) -> Builder | None:
        children = list(element)
        if len(children) == 1 and children[0].tag == "point":
            point = self.point(children[0])
            if point is None:
                return None
            x, y = point
            return lambda table: list(table.points(x, y))
        shapes = [self.shape(child) for child in children]
        if not shapes or any(shape is None for shape in shapes):
            return None
        builders = cast(list[Builder], shapes)
        if len(builders) == 1:
            return builders[0]

        def build(table: _Table) -> Column | None:
            columns = [builder(table) for builder in builders]
            if any(column is None for column in columns):
                return None
            return [
                trusted(ShapeGroup, tuple(parts)) for parts in zip(*cast(list[Column], columns), strict=True)
            ]

        return build


def _intervals(table: _Table, start: int, end: int, *, integer: bool) -> Column | None:
    if integer:
        starts, ends = table.integers(start), table.integers(end)
        if starts is None or ends is None:
            return None
    else:
        starts, ends = table.floats(start).tolist(), table.floats(end).tolist()
    if any(a > b for a, b in zip(starts, ends, strict=True)):
        return None
    return trusted_many(Interval, table.n, starts, ends)


def _centers(table: _Table, center: tuple[int, int] | None) -> Iterable[np.ndarray]:
    if center is None:
        return repeat(_ORIGIN)
    return table.points(*center)


def _structure(elements: Iterable[_Element]) -> list[tuple[object, int]]:
    """Tag and number of children of each element, in document order: for the descendants of a
    trajectory this describes the trees of all states in full, boundaries included (the numbers of
    children tell where each subtree ends), so equal to the first state's repeated means uniform."""
    return [(element.tag, len(element)) for element in elements]


def read_uniform_trajectory(element: _Element) -> list[State] | None:
    """The states of a ``<trajectory>`` whose states all share one structure, else ``None``.

    Parameters
    ----------
    element:
        The ``<trajectory>`` element.

    Returns
    -------
    list of State or None
        ``None`` when the states differ in structure, hold anything but exact or interval
        quantities, a point or shapes as position, or any value that the state-by-state reader
        would refuse or warn about.
    """
    n = len(element)
    if n == 0:
        return None
    first = element[0]
    if first.tag != "state" or _structure(element.iterdescendants()) != _structure(first.iter()) * n:
        return None

    compiler = _Compiler()
    builders: dict[str, Builder] = {}
    for child in first:
        tag = child.tag
        if tag in builders or (tag in _STATE_FIELDS and _STATE_FIELDS[str(tag)] in builders):
            return None
        if tag == "time":
            builder = compiler.value(child, integer=True)
        elif tag == "position":
            builder = compiler.position(child)
        elif tag in _STATE_FIELDS:
            builder = compiler.value(child, integer=False)
            tag = _STATE_FIELDS[str(tag)]
        else:
            return None
        if builder is None:
            return None
        builders[str(tag)] = builder
    if "time" not in builders or "position" not in builders:
        return None

    k = compiler.leaves
    texts = cast(list[str], _TEXTS(element))
    if len(texts) != n * k:
        return None
    try:
        numbers = np.array(texts, dtype=np.float64).reshape(n, k)
    except ValueError:
        return None
    if not np.isfinite(numbers).all():
        return None
    table = _Table(texts, numbers, n, k)
    columns = {name: builder(table) for name, builder in builders.items()}
    if any(column is None for column in columns.values()):
        return None
    absent = repeat(None)
    return trusted_many(
        State,
        n,
        cast(Column, columns["time"]),
        cast(Column, columns["position"]),
        *(cast(Column, columns.get(name, absent)) for name in _FIELD_ORDER),
        repeat(()),
    )
