"""The reader's fast paths: the bulk of a CommonRoad file (bounds, polygons, trajectories) at once.

Each function reads one element the way the reference reader (``reader``) would, or returns
``None``: for anything irregular, any text outside the schema's lexical forms, any value the
reference would refuse or warn about (non-finite, beyond ``MAX_COORDINATE``, a non-positive size).
The reader then reads that element with the reference, which reports the exact place; the
agreement test (``tests/scenario_library/commonroad/test_bulk.py``) compares the two on every real
file and on mutated documents.

How: XPath collects the texts of bounds and polygons at once, one check covers their characters
(``lexical.only_characters``) and one numpy call converts them. A trajectory is checked and read
on its serialization instead (``trajectory``: no Python object per element, and linear where an
XPath over its texts is quadratic); when its states all have the first state's element structure
it is a table (row = state, column = leaf element), from which the value objects are built column
by column (``model.unchecked``), with the columns' reading compiled once per state structure.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable
from dataclasses import fields
from itertools import repeat
from typing import Any, NamedTuple, cast

import numpy as np
from lxml import etree

from scenario_library.commonroad.lexical import DECIMAL_CHARACTERS, INTEGER_CHARACTERS, only_characters
from scenario_library.commonroad.model import (
    STATE_QUANTITIES,
    Circle,
    Interval,
    Lanelet,
    Polygon,
    Rectangle,
    ShapeGroup,
    State,
    Vertices,
    unchecked,
)
from scenario_library.commonroad.plausibility import MAX_COORDINATE

__all__ = ["Bounds", "bound", "bounds", "decimals", "lanelets", "polygon", "polygons", "trajectory"]

_Element = etree._Element
Column = list[Any]
"""One quantity of all states, in state order."""
Builder = Callable[["_Table"], Column | None]

_LANELET_FIELDS = tuple((each.name, each.default) for each in fields(Lanelet))
_STATE_FIELDS = {xml_name: name for name, xml_name in STATE_QUANTITIES}
_FIELD_ORDER = tuple(_STATE_FIELDS.values())
_TEXT_RUNS = re.compile(">([^<]+)<")
"""The texts of a serialization (which escapes ``<`` and ``>`` in texts and attributes)."""
_X_TEXTS = etree.XPath("point/x/text()", smart_strings=False)
_Y_TEXTS = etree.XPath("point/y/text()", smart_strings=False)
_CROWDED = etree.XPath("boolean(point/*[3] | point/x[2] | point/y[2])")
"""A point with a third child, or with two ``x`` or two ``y`` (two of one in one point and two of
the other in another would leave the counts of ``x`` and ``y`` texts right)."""
_ORIGIN = np.zeros(2)
_ORIGIN.flags.writeable = False
_EXACT_INTEGERS = 2.0**53


def decimals(texts: list[str] | list[bytes]) -> np.ndarray | None:
    """The texts (``str``, or ASCII ``bytes``) as floats if every one is a finite ``xs:decimal``
    within ``MAX_COORDINATE``."""
    return _floats(texts) if _only_characters(texts, DECIMAL_CHARACTERS) else None


def _floats(texts: list[str] | list[bytes]) -> np.ndarray | None:
    """``decimals`` of texts known to hold number characters only."""
    try:
        numbers = np.array(texts, dtype=np.float64)
    except ValueError:
        return None
    if len(numbers) and not np.abs(numbers).max() <= MAX_COORDINATE:
        return None
    return numbers


def _points(element: _Element, n: int) -> Vertices | None:
    """The ``n`` points that are ``element``'s first children, each of exactly ``x`` and ``y``."""
    xs = cast(list[str], _X_TEXTS(element))
    ys = cast(list[str], _Y_TEXTS(element))
    if len(xs) != n or len(ys) != n or _CROWDED(element):
        return None
    numbers = decimals(xs + ys)
    if numbers is None:
        return None
    vertices = numbers.reshape(2, n).T.copy()
    vertices.setflags(write=False)
    return vertices


def bound(element: _Element) -> Vertices | None:
    """A ``leftBound``/``rightBound`` of two or more points and an optional last ``lineMarking``."""
    n = len(element)
    if n and element[n - 1].tag == "lineMarking":
        n -= 1
    return _points(element, n) if n >= 2 else None


_SIDES = tuple(
    (
        etree.XPath(f"lanelet/{side}"),
        etree.XPath(f"lanelet/{side}/point/x/text()", smart_strings=False),
        etree.XPath(f"lanelet/{side}/point/y/text()", smart_strings=False),
    )
    for side in ("leftBound", "rightBound")
)
_DOCUMENT_POINTS_CROWDED = etree.XPath(
    "boolean(lanelet/leftBound/point/*[3] | lanelet/rightBound/point/*[3]"
    " | lanelet/leftBound/point/*/* | lanelet/rightBound/point/*/*"
    " | lanelet/leftBound/point/x[2] | lanelet/rightBound/point/x[2]"
    " | lanelet/leftBound/point/y[2] | lanelet/rightBound/point/y[2])"
)
_LANELET_COUNT = etree.XPath("count(lanelet)")


class Bounds(NamedTuple):
    """The bounds of a document's lanelets, read at once (``bounds``)."""

    vertices: dict[_Element, Vertices]
    """The points of every bound, by bound element (left bounds first, each side in document
    order)."""
    centers: dict[_Element, Vertices]
    """Each lanelet's centre line (``left * 0.5 + right * 0.5``, what ``Lanelet`` derives), by
    lanelet element, when every lanelet has exactly one bound of each side, each pair of equally
    many points; else empty."""


_NO_BOUNDS = Bounds({}, {})


def bounds(root: _Element) -> Bounds | None:
    """The points of every lanelet bound of the document ``root``, by bound element, if every bound
    is regular (two or more points, then at most a ``lineMarking``), no point has a third child or
    a coordinate with children, and all numbers are plain; else ``None``.

    Queries over the whole document instead of some per bound, each side (left, right) apart and
    without predicates (which cost libxml2 a test per node). The coordinates are taken by name,
    the x and the y texts apart, in document order, and each bound's share is its number of
    children (less a last line marking): an unknown child, a lost, renamed or moved coordinate then
    changes a count; swapped ones are still read right; a coordinate moved into another point gives
    that one a third child, a point with two ``x`` or two ``y`` is refused here (one point's ``y``
    renamed ``x`` and another's ``x`` renamed ``y`` would keep every count).
    """
    if root.find("lanelet") is None:
        return _NO_BOUNDS
    if _DOCUMENT_POINTS_CROWDED(root):
        return None
    texts: list[str] = []
    sides: list[tuple[list[_Element], list[int], int]] = []
    for elements_query, xs_query, ys_query in _SIDES:
        elements = cast(list[_Element], elements_query(root))
        counts: list[int] = []
        for element in elements:
            n = len(element)
            if n and element[n - 1].tag == "lineMarking":
                n -= 1
            if n < 2:
                return None
            counts.append(n)
        total = sum(counts)
        xs = cast(list[str], xs_query(root))
        ys = cast(list[str], ys_query(root))
        if len(xs) != total or len(ys) != total:
            return None
        texts += xs
        texts += ys
        sides.append((elements, counts, total))
    numbers = decimals(texts)
    if numbers is None:
        return None
    found: dict[_Element, Vertices] = {}
    tables: list[np.ndarray] = []
    start = 0
    for elements, counts, total in sides:
        table = numbers[start : start + 2 * total].reshape(2, total).T.copy()
        table.setflags(write=False)
        tables.append(table)
        start += 2 * total
        offset = 0
        for element, n in zip(elements, counts, strict=True):
            found[element] = table[offset : offset + n]
            offset += n
    return Bounds(found, _center_lines(root, sides, tables))


def _center_lines(
    root: _Element, sides: list[tuple[list[_Element], list[int], int]], tables: list[np.ndarray]
) -> dict[_Element, Vertices]:
    """Every lanelet's centre line at once, if the bounds pair up (see ``Bounds.centers``)."""
    (lefts, left_counts, _), (rights, right_counts, _) = sides
    if left_counts != right_counts or len(lefts) != len(rights) or _LANELET_COUNT(root) != len(lefts):
        return {}
    table = tables[0] * 0.5 + tables[1] * 0.5  # as Lanelet derives it, halved first
    table.setflags(write=False)
    centers: dict[_Element, Vertices] = {}
    offset = 0
    for left, right, n in zip(lefts, rights, left_counts, strict=True):
        parent = left.getparent()
        if parent is None or right.getparent() is not parent or parent in centers:
            return {}
        centers[parent] = table[offset : offset + n]
        offset += n
    return centers


def lanelets(read: list[dict[str, Any]]) -> list[Lanelet]:
    """The lanelets of the reader's fields (``Lanelet``'s keyword arguments), built field by field
    for all at once (``model.unchecked``) instead of one ``__init__`` each.

    The reader has already made sure of what ``Lanelet.__post_init__`` checks and normalises: both
    bounds are read-only float arrays of shape ``(n, 2)``, ``n >= 2``, the same ``n`` on both sides
    (``reader.bound``, ``reader.points``, ``_bulk.bounds``); a centre line not given (``Bounds``)
    is derived here as ``Lanelet`` derives it.
    """
    if not read:
        return []
    for each in read:
        if each.get("center_vertices") is None:
            center = each["left_vertices"] * 0.5 + each["right_vertices"] * 0.5
            center.flags.writeable = False
            each["center_vertices"] = center
    columns = [list(map(dict.get, read, repeat(name), repeat(default))) for name, default in _LANELET_FIELDS]
    return unchecked(Lanelet, len(read), *columns)


def polygon(element: _Element) -> Vertices | None:
    """A ``polygon`` of three or more points and nothing else."""
    n = len(element)
    return _points(element, n) if n >= 3 else None


_POLYGONS = "*/shape/polygon | */occupancySet/occupancy/shape/polygon"
"""The polygons of obstacle shapes and occupancies, where a document has most of its polygons."""
_POLYGON_ELEMENTS = etree.XPath(_POLYGONS)
_POLYGON_XS = etree.XPath(" | ".join(f"{path}/point/x/text()" for path in _POLYGONS.split(" | ")))
_POLYGON_YS = etree.XPath(" | ".join(f"{path}/point/y/text()" for path in _POLYGONS.split(" | ")))
_POLYGONS_IRREGULAR = etree.XPath(
    "boolean("
    + " | ".join(
        f"{path}/*[not(self::point)] | {path}/point/*[3] | {path}/point/x[2] | {path}/point/y[2]"
        f" | {path}/point/*/* | {path}/point/*/node()[2]"
        for path in _POLYGONS.split(" | ")
    )
    + ")"
)


def polygons(root: _Element) -> dict[_Element, Vertices]:
    """The vertices of every obstacle shape and occupancy polygon of the document ``root`` (as
    ``polygon`` reads one), by polygon element, in three queries for all of them instead of three
    per polygon; empty if there is none or any is irregular (each is then read on its own).

    Regular: every polygon has three or more children, all of them points; no point has a third
    child, a second ``x`` or a second ``y``; no coordinate has an element child or a second node.
    Then as many ``x`` texts as points (and as many ``y`` texts) means that every point holds
    exactly one ``x`` and one ``y``, each with one text, so that each polygon's share of the texts,
    in document order, is its number of children. (A union's nodes come in document order, and a
    polygon is never inside another one.)
    """
    elements = cast(list[_Element], _POLYGON_ELEMENTS(root))
    if not elements:
        return {}
    counts = [len(element) for element in elements]
    if min(counts) < 3 or _POLYGONS_IRREGULAR(root):
        return {}
    total = sum(counts)
    xs = cast(list[str], _POLYGON_XS(root))
    ys = cast(list[str], _POLYGON_YS(root))
    if len(xs) != total or len(ys) != total:
        return {}
    numbers = decimals(xs + ys)
    if numbers is None:
        return {}
    table = numbers.reshape(2, total).T.copy()
    table.setflags(write=False)
    found: dict[_Element, Vertices] = {}
    offset = 0
    for element, n in zip(elements, counts, strict=True):
        found[element] = table[offset : offset + n]
        offset += n
    return found


class _Table:
    """The texts of all states as an ``(n, k)`` table: row = state, column = leaf element."""

    def __init__(self, texts: list[str] | list[bytes], numbers: np.ndarray, n: int, k: int) -> None:
        self.texts = texts
        self.numbers = numbers
        self.n = n
        self.k = k

    def floats(self, column: int) -> np.ndarray:
        values: np.ndarray = self.numbers[:, column]
        return values

    def integers(self, column: int) -> list[int] | None:
        if not _only_characters(self.texts[column :: self.k], INTEGER_CHARACTERS):
            return None
        # Each text converted as a float (``decimals``), so it is an xs:integer, whose float is
        # exactly its value below 2**53.
        values = self.numbers[:, column]
        if not ((values >= 0).all() and values.max() < _EXACT_INTEGERS):
            return None
        integers: list[int] = values.astype(np.int64).tolist()
        return integers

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
            return unchecked(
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
            return unchecked(Circle, table.n, radii.tolist(), _centers(table, center))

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
            return unchecked(Polygon, table.n, vertices)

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
            groups = [tuple(parts) for parts in zip(*cast(list[Column], columns), strict=True)]
            return unchecked(ShapeGroup, table.n, groups)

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
    return unchecked(Interval, table.n, starts, ends)


def _centers(table: _Table, center: tuple[int, int] | None) -> Iterable[np.ndarray]:
    if center is None:
        return repeat(_ORIGIN)
    return table.points(*center)


_MIN_STATES = 8
"""Fewer states than this are left to the reference, which reads a handful as quickly."""


class _Plan(NamedTuple):
    """How to read every state of one element structure: compiled once per structure."""

    builders: dict[str, Builder]
    leaves: int
    """Leaf elements (texts) per state."""


_PLANS: dict[bytes, _Plan | None] = {}
"""Plans by the skeleton of a state (see ``trajectory``); cleared when it grows past ``_MAX_PLANS``."""
_MAX_PLANS = 256


def _skeleton(element: _Element) -> tuple[str, bytes, bytes] | None:
    """The element serialized (no tail), as ``str`` and as ASCII bytes, and its skeleton: the
    serialization less every character a number may hold, which leaves the tags and their order
    and, of every leaf, ``<x></x>`` for a number (an empty leaf serializes as ``<x/>``); ``None``
    if the serialization is not ASCII.

    Serialized to a ``str`` (quicker than to ASCII bytes), which for an ASCII document is the same
    text; anything else is left to the reference."""
    xml = etree.tostring(element, with_tail=False, encoding="unicode")
    if not xml.isascii():
        return None
    encoded = xml.encode("ascii")
    return xml, encoded, encoded.translate(None, DECIMAL_CHARACTERS)


def _only_characters(texts: list[str] | list[bytes], allowed: bytes) -> bool:
    """``lexical.only_characters`` for texts as ``str`` or as ASCII ``bytes``."""
    if texts and isinstance(texts[0], bytes):
        return not b"".join(texts).translate(None, allowed)
    return only_characters(cast(list[str], texts), allowed)


_WHITESPACE = (b" ", b"\t", b"\n", b"\r")
_NUMBERS_APART = bytes(byte if byte in DECIMAL_CHARACTERS else ord(" ") for byte in range(256))
"""Maps every byte a number may not hold to a space: splitting the result gives the runs of
number characters."""


def _texts(
    xml: str, encoded: bytes, skeleton: bytes, state: bytes, count: int
) -> list[str] | list[bytes] | None:
    """The ``count`` texts of a trajectory's serialization whose skeleton is its first state's
    (``state``) repeated, or ``None`` if there are not exactly ``count`` (a text outside a leaf,
    a number character in a tag name).

    Without whitespace and without an empty element (``/>``) in the skeleton, every leaf holds one
    run of number characters (anything else in it would be in the skeleton), so the runs are the
    leaves' texts and any run elsewhere (a tail, a number character in a tag name) is one more: a
    split of the serialization at every other character (C speed) gives them. Otherwise the runs
    of text between tags, their number showing that none lies outside a leaf and their length that
    the characters taken out of the serialization were all theirs (none was in a tag name)."""
    if b"/>" not in state and not any(space in encoded for space in _WHITESPACE):
        runs = encoded.translate(_NUMBERS_APART).split()
        return runs if len(runs) == count else None
    texts = cast(list[str], _TEXT_RUNS.findall(xml))
    if len(texts) != count or sum(map(len, texts)) != len(xml) - len(skeleton):
        return None
    return texts


def _plan(state: _Element) -> _Plan | None:
    """Compile the first state: its quantities into column builders, ``None`` if any element is
    one the fast path does not read."""
    compiler = _Compiler()
    builders: dict[str, Builder] = {}
    for child in state:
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
    return _Plan(builders, compiler.leaves)


def _build(plan: _Plan, texts: list[str] | list[bytes], numbers: np.ndarray, n: int) -> list[State] | None:
    """The ``n`` states of a regular trajectory from its texts and their values, in document
    order; ``None`` if a value is one the reference would refuse or warn about."""
    table = _Table(texts, numbers.reshape(n, plan.leaves), n, plan.leaves)
    columns = {name: builder(table) for name, builder in plan.builders.items()}
    if any(column is None for column in columns.values()):
        return None
    absent = repeat(None)
    return unchecked(
        State,
        n,
        cast(Column, columns["time"]),
        cast(Column, columns["position"]),
        *(cast(Column, columns.get(name, absent)) for name in _FIELD_ORDER),
        repeat(()),
    )


def trajectory(element: _Element) -> list[State] | None:
    """The states of a ``<trajectory>`` whose states all share one structure, else ``None``.

    Parameters
    ----------
    element:
        The ``<trajectory>`` element.

    Returns
    -------
    list of State or None
        ``None`` for fewer than ``_MIN_STATES`` states, when the states differ in structure,
        hold anything but exact or interval quantities, a point or shapes as position, or any
        value that the state-by-state reader would refuse or warn about (the time steps' order is
        the reader's to check).

    How: the structure is checked on the serialization, not element by element (which costs a
    Python object per element). The trajectory's skeleton (``_skeleton``) must be the first
    state's repeated: the serialization of the trajectory's children parses uniquely into
    elements, so every state then has the first one's tags in the same nesting and order, each
    leaf holding only number characters, modulo such characters in tag names. The texts are then
    taken from the serialization (``_texts``; linear in its length, where an XPath over the
    states' texts takes time quadratic in their number), their number showing that none lies
    outside a leaf.
    """
    prepared = _prepared(element)
    return None if prepared is None else _states(*prepared, len(element))


def _prepared(element: _Element) -> tuple[_Plan, list[str] | list[bytes]] | None:
    """A trajectory's plan and texts, if its structure is regular (``trajectory``)."""
    n = len(element)
    if n < _MIN_STATES:
        return None
    first = element[0]
    if first.tag != "state":
        return None
    serialized, first_serialized = _skeleton(element), _skeleton(first)
    if serialized is None or first_serialized is None:
        return None
    xml, encoded, skeleton = serialized
    state = first_serialized[2]
    if skeleton != b"<trajectory>" + state * n + b"</trajectory>":
        return None
    if state not in _PLANS:
        if len(_PLANS) >= _MAX_PLANS:
            _PLANS.clear()
        _PLANS[state] = _plan(first)
    plan = _PLANS[state]
    if plan is None:
        return None
    texts = _texts(xml, encoded, skeleton, state, n * plan.leaves)
    return None if texts is None else (plan, texts)


def _states(plan: _Plan, texts: list[str] | list[bytes], n: int) -> list[State] | None:
    """The ``n`` states of the plan's structure whose texts these are, in turn."""
    # runs split apart (bytes) hold number characters only; runs between tags may hold any
    numbers = _floats(texts) if isinstance(texts[0], bytes) else decimals(texts)
    return None if numbers is None else _build(plan, texts, numbers, n)


_TRAJECTORIES = etree.XPath("*/trajectory")


def trajectories(root: _Element) -> dict[_Element, list[State] | None]:
    """Every trajectory of an obstacle of the document ``root``, read as ``trajectory`` reads
    one (``None`` where it would return ``None``), by trajectory element.

    The states of all trajectories of one state structure are built together, in one table
    (their columns converted and their states made in one pass each instead of one per
    trajectory, whose fixed cost a trajectory of some tens of states feels); if a value of one is
    one the reader must judge, each of them is built on its own.
    """
    groups: dict[tuple[int, bool], tuple[_Plan, list[tuple[_Element, list[str] | list[bytes]]]]] = {}
    found: dict[_Element, list[State] | None] = {}
    for element in cast(list[_Element], _TRAJECTORIES(root)):
        prepared = _prepared(element)
        if prepared is None:
            found[element] = None
            continue
        plan, texts = prepared
        key = (id(plan), isinstance(texts[0], bytes))
        groups.setdefault(key, (plan, []))[1].append((element, texts))
    for plan, members in groups.values():
        states = None
        if len(members) > 1:
            every: list[Any] = [text for _, texts in members for text in texts]
            states = _states(plan, every, len(every) // plan.leaves)
        if states is None:
            for element, texts in members:
                found[element] = _states(plan, texts, len(element))
            continue
        start = 0
        for element, _ in members:
            n = len(element)
            found[element] = states[start : start + n]
            start += n
    return found
