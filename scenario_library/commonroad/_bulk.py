"""The reader's fast paths: the bulk of a CommonRoad file (lanelets, bounds, polygons, trajectories)
at once.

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
by column (``model.unchecked``), with the columns' reading compiled once per state structure;
the trajectories of one document and structure make one table (``trajectories``). A regular
lanelet is read whole from its serialization (``lanelet_reads``): its bounds' structure checked
in C on their skeleton, the rest by one regular expression, all coordinates converted at once.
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
    StopLine,
    Vertices,
    unchecked,
)
from scenario_library.commonroad.plausibility import MAX_COORDINATE

__all__ = [
    "Bounds",
    "LaneletRead",
    "bound",
    "bounds",
    "decimals",
    "lanelet_reads",
    "lanelets",
    "polygon",
    "polygons",
    "referring",
    "trajectory",
]

_Element = etree._Element
Column = list[Any]
"""One quantity of all states, in state order."""
Builder = Callable[["_Table"], Column | None]

_LANELET_FIELDS = tuple((each.name, each.default) for each in fields(Lanelet))
_STATE_FIELDS = {xml_name: name for name, xml_name in STATE_QUANTITIES}
_FIELD_ORDER = tuple(_STATE_FIELDS.values())
_DECLARATIONS = re.compile(r'(?: xmlns:[A-Za-z_][A-Za-z0-9_.-]*="[^"<&]*")+')
_TEXT_RUNS = re.compile(">([^<]+)<")
"""The texts of a serialization (which escapes ``<`` and ``>`` in texts and attributes)."""
_WHITESPACE = (b" ", b"\t", b"\n", b"\r")
_NUMBERS_APART = bytes(byte if byte in DECIMAL_CHARACTERS else ord(" ") for byte in range(256))
"""Maps every byte a number may not hold to a space: splitting the result gives the runs of
number characters."""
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


class LaneletRead(NamedTuple):
    """A lanelet read from its serialization (``lanelet_reads``), as ``reader`` would read it."""

    identifier: int
    fields: dict[str, Any]
    """``Lanelet``'s keyword arguments as the reader gathers them (its centre line included)."""
    speed_limit_text: str | None
    """A 2018b ``speedLimit``'s text (the reader turns it into a sign)."""
    refs: tuple[tuple[_Element, str, int, int], ...]
    """The references in document order, as the reader notes them: the lanelet element, what
    they refer to, the id, and the place of the referring element in ``referring``."""


_LANELET_HEAD = re.compile(
    r'<lanelet(?: xmlns:[A-Za-z_][A-Za-z0-9_.-]*="[^"<&]*")* id="([0-9]{1,100})"><leftBound>'
)
"""A lanelet's start tag and its first child's: its id, and nothing but namespace declarations
that serializing a part of a document copies from its ancestors (a default namespace would
rename the children)."""
_ID = "[0-9]{1,100}"
"""An id or reference: longer ones are left to the reader (``int`` refuses more than a few
thousand digits, which the reader reports where it meets them)."""
_NAME = "[A-Za-z0-9_]+"
"""A lanelet type: then its text, stripped, is its serialization."""
_DECIMAL = "[+-]?(?:[0-9]+(?:[.][0-9]*)?|[.][0-9]+)"


def _refs(name: str, tag: str) -> str:
    return f'(?P<{name}>(?:<{tag} ref="{_ID}"/>)*)'


def _texts_of(name: str, tag: str, least: str = "*") -> str:
    return f"(?P<{name}>(?:<{tag}>{_NAME}</{tag}>){least})"


def _adjacent(side: str) -> str:
    """Either order of the attributes (both are seen in real files)."""
    ref, direction = _ID, "same|opposite"
    return (
        f'(?:<adjacent{side} ref="(?P<{side}_ref>{ref})" drivingDir="(?P<{side}_dir>{direction})"/>'
        f'|<adjacent{side} drivingDir="(?P<{side}_dir2>{direction})" ref="(?P<{side}_ref2>{ref})"/>)?'
    )


def _stop_point(name: str) -> str:
    return f"<point><x>(?P<{name}_x>{_DECIMAL})</x><y>(?P<{name}_y>{_DECIMAL})</y></point>"


_STOP_LINE = (
    f"(?P<stop><stopLine>(?:{_stop_point('start')}{_stop_point('end')})?"
    f"(?:<lineMarking>(?P<stop_marking>{_NAME})</lineMarking>)?"
    + _refs("stop_signs", "trafficSignRef")
    + _refs("stop_lights", "trafficLightRef")
    + "</stopLine>)?"
)
_AFTER_2018B = "".join(
    f"(?P<{name}>)"
    for name in (
        *("stop", "start_x", "start_y", "end_x", "end_y", "stop_marking", "stop_signs", "stop_lights"),
        *("types", "one_way", "bidirectional", "signs", "lights"),
    )
)
_REST = {
    version: re.compile(
        _refs("predecessors", "predecessor")
        + _refs("successors", "successor")
        + _adjacent("Left")
        + _adjacent("Right")
        + (
            f"(?:<speedLimit>(?P<speed>{_DECIMAL})</speedLimit>)?{_AFTER_2018B}"
            if version == "2018b"
            else "(?P<speed>)"  # a 2018b element, warned about in a 2020a file
            + _STOP_LINE
            + _texts_of("types", "laneletType", "+")
            + _texts_of("one_way", "userOneWay")
            + _texts_of("bidirectional", "userBidirectional")
            + _refs("signs", "trafficSignRef")
            + _refs("lights", "trafficLightRef")
        )
        + "</lanelet>"
    )
    for version in ("2018b", "2020a")
}
"""What follows a lanelet's bounds, in the schema's order, nothing repeated that may not be, no
element a file of the version is warned about (2020a ones in 2018b, ``speedLimit`` in 2020a, a
2020a lanelet without a type); a stop line of two points or none, its children in order. Both
versions' expressions have the same groups in the same order (``_read`` unpacks them; a group
that one version does not have matches nothing)."""
_BOUNDS_END = "</rightBound>"
_BOUND_SPLIT = "</leftBound><rightBound>"
_POINT_SKELETON = b"<point><x></x><y></y></point>"
_MARKING_END = b"</lineMarking>"
_MARKING = re.compile(b"<lineMarking>([A-Za-z_]+)</lineMarking>")
"""A line marking without number characters (which would split into coordinates)."""
_COORDINATES_APART = bytes(
    byte if byte in b"0123456789.+-" else ord("!") if byte in b" \t\n\r" else ord(" ") for byte in range(256)
)
"""Maps every byte a coordinate may not hold to a space, and whitespace to ``!``: splitting the
result gives the runs of number characters, and a coordinate with whitespace fails to convert."""
_QUOTED = '"'
_REF_IDS = re.compile('ref="([0-9]+)"')
_APART = "\x00"
"""Between the serialized bounds of two lanelets (no XML text holds it)."""
_APART_BYTE = _APART.encode("ascii")


def _point_count(side: bytes) -> tuple[int, str | None]:
    """The number of points of a bound's skeleton (its serialized children less every number
    character) and its line marking, if it is two or more points of exactly an ``x`` and a ``y``
    each, then at most a line marking; else ``(0, None)``."""
    marking = None
    if side.endswith(_MARKING_END):
        at = side.rfind(b"<lineMarking>")
        found = _MARKING.fullmatch(side, at) if at >= 0 else None
        if found is None:
            return 0, None
        marking = found[1].decode("ascii")
        side = side[:at]
    n = len(side) // len(_POINT_SKELETON)
    if n < 2 or side.count(_POINT_SKELETON) * len(_POINT_SKELETON) != len(side):
        return 0, None
    return n, marking


def _point(x: str, y: str) -> Vertices | None:
    """A stop line's point as ``reader.point`` reads it; ``None`` beyond ``MAX_COORDINATE``."""
    vertex = np.array((float(x), float(y)))
    if not np.abs(vertex).max() <= MAX_COORDINATE:
        return None
    vertex.setflags(write=False)
    return vertex


def _kinds(ids: list[int], links: int, stop_line: StopLine | None, at: int, signs_end: int) -> list[str]:
    """What each of a lanelet's references refers to, in document order: lanelets, then a stop
    line's signs and lights, then the lanelet's signs, then its lights."""
    kinds = ["lanelet"] * links
    if stop_line is not None:
        kinds += ["trafficSign"] * len(stop_line.traffic_sign_refs)
        kinds += ["trafficLight"] * len(stop_line.traffic_light_refs)
    return kinds + ["trafficSign"] * (signs_end - at) + ["trafficLight"] * (len(ids) - signs_end)


def _read(
    element: _Element,
    identifier: int,
    rest: re.Match[str],
    markings: tuple[str | None, str | None],
    left: Vertices,
    right: Vertices,
    center: Vertices,
) -> LaneletRead | None:
    """The lanelet's fields and references, ``None`` for what the reader warns about or refuses
    (a reference to itself, a speed limit that is not positive or beyond the plausible, a stop
    line point beyond the plausible). The ids of all references are taken at once, in document
    order, and shared out by the count of each kind of reference element (two quotes each)."""
    (
        predecessor_refs,
        successor_refs,
        left_ref,
        left_direction,
        left_direction_2,
        left_ref_2,
        right_ref,
        right_direction,
        right_direction_2,
        right_ref_2,
        speed_limit_text,
        stop,
        start_x,
        start_y,
        end_x,
        end_y,
        stop_marking,
        stop_signs,
        stop_lights,
        type_texts,
        one_way_texts,
        bidirectional_texts,
        sign_refs,
        _light_refs,  # the rest of the ids
    ) = rest.groups()
    ids = list(map(int, _REF_IDS.findall(rest.string, rest.start())))
    before = predecessor_refs.count(_QUOTED) // 2
    links = before + successor_refs.count(_QUOTED) // 2
    adjacent_left = adjacent_right = left_same = right_same = None
    if left_ref or left_ref_2:
        adjacent_left, left_same = ids[links], (left_direction or left_direction_2) == "same"
        links += 1
    if right_ref or right_ref_2:
        adjacent_right, right_same = ids[links], (right_direction or right_direction_2) == "same"
        links += 1
    if identifier in ids[:links]:
        return None
    speed_limit = None
    speed_limit_text = speed_limit_text or None
    if speed_limit_text is not None:
        speed_limit = float(speed_limit_text)
        if not 0 < speed_limit <= MAX_COORDINATE:
            return None
    stop_line = None
    at = links
    if stop:
        start = end = None
        if start_x is not None:
            start, end = _point(start_x, start_y), _point(end_x, end_y)
            if start is None or end is None:
                return None
        signs_at = at + stop_signs.count(_QUOTED) // 2
        at = signs_at + stop_lights.count(_QUOTED) // 2
        stop_line = StopLine(
            start, end, stop_marking or "unknown", tuple(ids[links:signs_at]), tuple(ids[signs_at:at])
        )
    signs_end = at + sign_refs.count(_QUOTED) // 2
    if stop_line is None and signs_end == len(ids):  # to lanelets and signs only: kinds at once
        kinds: list[str] = [*repeat("lanelet", links), *repeat("trafficSign", signs_end - links)]
    else:
        kinds = _kinds(ids, links, stop_line, at, signs_end)
    fields: dict[str, Any] = {
        "lanelet_id": identifier,
        "left_vertices": left,
        "right_vertices": right,
        "center_vertices": center,
        "predecessors": tuple(ids[:before]),
        "successors": tuple(ids[before : before + successor_refs.count(_QUOTED) // 2]),
        "adjacent_left": adjacent_left,
        "adjacent_left_same_direction": left_same,
        "adjacent_right": adjacent_right,
        "adjacent_right_same_direction": right_same,
        "line_marking_left_vertices": markings[0],
        "line_marking_right_vertices": markings[1],
        "stop_line": stop_line,
        "lanelet_types": tuple(_TEXT_RUNS.findall(type_texts)) if type_texts else ("unknown",),
        "user_one_way": tuple(_TEXT_RUNS.findall(one_way_texts)) if one_way_texts else (),
        "user_bidirectional": tuple(_TEXT_RUNS.findall(bidirectional_texts)) if bidirectional_texts else (),
        "traffic_signs": tuple(ids[at:signs_end]),
        "traffic_lights": tuple(ids[signs_end:]),
        "speed_limit": speed_limit,
    }
    located = tuple(zip(repeat(element), kinds, ids, range(len(ids))))
    return LaneletRead(identifier, fields, speed_limit_text, located)


def referring(lanelet: _Element) -> list[_Element]:
    """The elements of a lanelet read by ``lanelet_reads`` that hold a reference, in document
    order (``LaneletRead.refs`` says what each refers to)."""
    return [element for element in lanelet.iter() if element.get("ref") is not None]


def lanelet_reads(root: _Element, version: str) -> dict[_Element, LaneletRead]:
    """The regular lanelets of the document ``root`` (of CommonRoad ``version``), each read from
    its serialization as the reader would read it element by element; the others are left to the
    reader (all of them if a coordinate is not a plain number within ``MAX_COORDINATE`` or a
    bound holds more than coordinates and its marking).

    Regular: the start tag (``_LANELET_HEAD``), a ``leftBound`` and a ``rightBound`` of equally
    many points of exactly an ``x`` and a ``y`` each, each bound then at most a line marking
    (``_point_count``), then what ``_REST`` matches. A serialization costs less than an XPath's
    text per coordinate and a Python object per element; the bounds of all lanelets are checked
    and split at once in C, only the short rest after them goes through a regular expression.

    The skeleton of the bounds (their serialization less every number character) must be their
    points' repeated, so each coordinate holds one run of number characters (an empty one
    serializes as ``<x/>``) and any other run (a number character in a tag name or a marking, a
    text between tags) is one more: the count of the runs proves there is none. Whitespace
    becomes ``!``, which no coordinate converts with.
    """
    rest = _REST["2018b" if version == "2018b" else "2020a"]
    candidates: list[tuple[_Element, int, re.Match[str]]] = []
    lefts: list[str] = []
    rights: list[str] = []
    for element in root.iterchildren("lanelet"):
        xml = etree.tostring(element, encoding="unicode", with_tail=False)
        head = _LANELET_HEAD.match(xml)
        end = xml.rfind(_BOUNDS_END)
        if head is None or end < 0 or not xml.isascii():
            continue
        middle = xml.find(_BOUND_SPLIT, head.end(), end)
        after = rest.fullmatch(xml, end + len(_BOUNDS_END))
        if middle >= 0 and after is not None:
            candidates.append((element, int(head[1]), after))
            lefts.append(xml[head.end() : middle])
            rights.append(xml[middle + len(_BOUND_SPLIT) : end])
    if not candidates:
        return {}
    sides = [_APART.join(texts).encode("ascii") for texts in (lefts, rights)]
    left_skeletons, right_skeletons = (
        side.translate(None, DECIMAL_CHARACTERS).split(_APART_BYTE) for side in sides
    )
    found: list[tuple[_Element, int, re.Match[str], tuple[str | None, str | None]]] = []
    sizes: list[int] = []
    kept: list[int] = []
    for index, (candidate, left, right) in enumerate(
        zip(candidates, left_skeletons, right_skeletons, strict=True)
    ):
        (n, left_marking), (right_n, right_marking) = _point_count(left), _point_count(right)
        if n and right_n == n:
            found.append((*candidate, (left_marking, right_marking)))
            sizes.append(n)
            kept.append(index)
    if not found:
        return {}
    if len(found) < len(candidates):  # the bounds of only those kept
        sides = [_APART.join(texts[index] for index in kept).encode("ascii") for texts in (lefts, rights)]
    total = sum(sizes)
    coordinates = [side.translate(_COORDINATES_APART).split() for side in sides]
    if len(coordinates[0]) != 2 * total or len(coordinates[1]) != 2 * total:
        return {}
    numbers = _floats(coordinates[0] + coordinates[1])
    if numbers is None:
        return {}
    rows = numbers.reshape(-1, 2)
    rows.setflags(write=False)
    left_table, right_table = rows[:total], rows[total:]
    center_table = left_table * 0.5 + right_table * 0.5  # as Lanelet derives it, halved first
    center_table.setflags(write=False)
    reads: dict[_Element, LaneletRead] = {}
    start = 0
    for (element, identifier, after, markings), n in zip(found, sizes, strict=True):
        span = slice(start, start + n)
        start += n
        read = _read(
            element, identifier, after, markings, left_table[span], right_table[span], center_table[span]
        )
        if read is not None:
            reads[element] = read
    return reads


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
    text; anything else is left to the reference. The prefixed namespace declarations that lxml
    copies onto the start tag of a serialized part of a document (from ``xmlns:xsi`` on the root,
    say) are taken out: they name no element of the part, whose elements' serialization does not
    repeat them (a prefixed name in the part would still be in the skeleton)."""
    xml = etree.tostring(element, with_tail=False, encoding="unicode")
    if not xml.isascii():
        return None
    start = len(str(element.tag)) + 1  # after "<tag"
    if xml.startswith(" xmlns:", start):  # declarations copied from the ancestors: not the element's
        declarations = _DECLARATIONS.match(xml, start)
        if declarations is None:
            return None
        xml = xml[:start] + xml[declarations.end() :]
    encoded = xml.encode("ascii")
    return xml, encoded, encoded.translate(None, DECIMAL_CHARACTERS)


def _only_characters(texts: list[str] | list[bytes], allowed: bytes) -> bool:
    """``lexical.only_characters`` for texts as ``str`` or as ASCII ``bytes``."""
    if texts and isinstance(texts[0], bytes):
        return not b"".join(texts).translate(None, allowed)
    return only_characters(cast(list[str], texts), allowed)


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
