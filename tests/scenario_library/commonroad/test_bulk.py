"""The fast paths (``_bulk``) agree with the reference reader on every real file and on mutated
documents, they are the ones taken on regular files, and they step aside for anything irregular."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from lxml import etree

from scenario_library.commonroad import Lanelet, Scenario, ScenarioFormatError, _bulk, read_bytes
from scenario_library.commonroad import reader as reader_module
from scenario_library.commonroad.plausibility import MAX_COORDINATE
from scenario_library.commonroad.safe_xml import parse_safely

from .documents import document as doc
from .documents import dynamic_obstacle, lanelet, planning_problem, point, state
from .support import SCENARIO_DIR, shared_file_params
from .test_fuzz import mutated_documents


def _reference(data: bytes, source: str = "test.xml") -> Scenario:
    """The document read element by element, without the fast paths."""
    return reader_module._Reader(source, False, fast=False).scenario(parse_safely(data, source))


def _outcome(read: object) -> object:
    """A reading's result as comparable values: the scenario and its warnings, or the error."""
    try:
        scenario = read()  # type: ignore[operator]
    except ScenarioFormatError as error:
        return ("error", str(error))
    return ("scenario", scenario, [str(w) for w in scenario.warnings])


@pytest.mark.parametrize("path", shared_file_params())
def test_fast_and_reference_reading_agree_on_real_files(path: Path) -> None:
    data = path.read_bytes()
    fast = _outcome(lambda: read_bytes(data, source="test.xml"))
    reference = _outcome(lambda: _reference(data))
    assert fast == reference
    assert fast[0] == "scenario"


def _values(value: object) -> list[object]:
    """Every value object in ``value`` (a model value, a tuple or a mapping of them), nested ones
    included."""
    found: list[object] = []
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        found.append(value)
        for each in dataclasses.fields(value):
            found += _values(getattr(value, each.name))
    elif isinstance(value, tuple | list):
        for each in value:
            found += _values(each)
    elif hasattr(value, "values") and not isinstance(value, np.ndarray):
        for each in value.values():  # type: ignore[attr-defined]
            found += _values(each)
    return found


@pytest.mark.parametrize("path", shared_file_params())
def test_values_built_unchecked_are_as_their_constructors_leave_them(path: Path) -> None:
    """The reader builds checked values without ``__init__`` (``model.unchecked``, ``unchecked_one``): built
    again by the constructor, each is equal and keeps its very arrays (already read-only float
    arrays of the right shape, which ``__post_init__`` would otherwise have made)."""
    scenario = read_bytes(path.read_bytes(), source="test.xml")
    values = _values(
        tuple(scenario.lanelets.values())
        + tuple(scenario.traffic_signs.values())
        + tuple(scenario.obstacles.values())
        + tuple(scenario.planning_problems.values())
    )
    assert values
    for value in values:
        rebuilt = dataclasses.replace(value)  # type: ignore[type-var]
        assert rebuilt == value
        for each in dataclasses.fields(value):  # type: ignore[arg-type]
            given = getattr(value, each.name)
            if isinstance(given, np.ndarray):
                assert getattr(rebuilt, each.name) is given and not given.flags.writeable


@settings(max_examples=150, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(mutated_documents())
def test_fast_and_reference_reading_agree_on_mutated_documents(data: bytes) -> None:
    try:
        parse_safely(data, "test.xml")
    except ScenarioFormatError:
        return
    assert _outcome(lambda: read_bytes(data, source="test.xml")) == _outcome(lambda: _reference(data))


@pytest.mark.parametrize(
    "name",
    ["USA_US101-3_3_T-1.xml", "DEU_A9-3_1_T-1.xml", "ZAM_Tjunction-1_18_T-1.xml", "ZAM_Zip-2_1_T-1.xml"],
)
def test_regular_files_take_the_fast_paths(name: str) -> None:
    root = parse_safely((SCENARIO_DIR / name).read_bytes(), name)
    bounds = root.xpath("lanelet/leftBound | lanelet/rightBound")
    trajectories = [t for t in root.iter("trajectory") if len(t) >= _bulk._MIN_STATES]
    assert bounds and trajectories
    assert all(_bulk.bound(bound) is not None for bound in bounds)
    document = _bulk.bounds(root)
    assert document is not None and set(document.vertices) == set(bounds)
    assert set(document.centers) == set(root.iterchildren("lanelet"))
    assert all(_bulk.trajectory(trajectory) is not None for trajectory in trajectories)
    together = _bulk.trajectories(root)
    assert all(together[trajectory] is not None for trajectory in trajectories)


@pytest.mark.parametrize(
    "text", ["1_000", "\uff11", "1e5", "nan", "inf", "", "0x10", "1.2.3", "\u00a01", "1" + "0" * 400]
)
def test_decimals_step_aside_for_texts_outside_the_lexical_form(text: str) -> None:
    assert _bulk.decimals(["1.5", text]) is None


def test_decimals_step_aside_beyond_the_plausible_coordinate() -> None:
    assert _bulk.decimals(["1", str(MAX_COORDINATE)]) is not None
    assert _bulk.decimals(["1", str(MAX_COORDINATE * 1.01)]) is None
    assert _bulk.decimals(["1", f"-{MAX_COORDINATE * 1.01}"]) is None


def _bound(points: str) -> etree._Element:
    return etree.fromstring(f"<leftBound>{points}</leftBound>")


def test_bound_reads_a_regular_bound_and_steps_aside_otherwise() -> None:
    regular = _bulk.bound(_bound(point(0, 1) + point(2, 3) + "<lineMarking>solid</lineMarking>"))
    assert regular is not None and regular.tolist() == [[0.0, 1.0], [2.0, 3.0]]
    assert not regular.flags.writeable
    for irregular in (
        point(0, 1),
        point(0, 1) + "<junk/>" + point(2, 3),
        point(0, 1) + "<point><x>2</x><y>3</y><z>0</z></point>",
        point(0, 1) + "<point><x>2</x></point>",
        point(0, 1) + point(2, "1_0"),
    ):
        assert _bulk.bound(_bound(irregular)) is None, irregular


def test_document_bounds_step_aside_when_one_bound_is_irregular() -> None:
    regular = doc(lanelet(1), lanelet(2, left=((10, 3), (20, 3)), right=((10, 0), (20, 0))))
    root = parse_safely(regular, "test.xml")
    document = _bulk.bounds(root)
    assert document is not None and len(document.vertices) == 4 and len(document.centers) == 2
    found = document.vertices
    assert found[root.xpath("lanelet[2]/leftBound")[0]].tolist() == [[10.0, 3.0], [20.0, 3.0]]
    for irregular in (
        regular.replace(b"<leftBound>", b"<leftBound><junk/>", 1),
        regular.replace(b"<x>10</x><y>3</y>", b"<x>10</x><y>3</y><y>3</y>", 1),
        regular.replace(b"<x>10</x><y>3</y>", b"<x><b/>10</x><y>3</y>", 1),
        regular.replace(b"<x>10</x>", b"<x>1_0</x>", 1),
        regular.replace(
            b"</leftBound>", b"<lineMarking>solid</lineMarking><point><x>1</x><y>2</y></point></leftBound>", 1
        ),
        # two x in one point, two y in the next: every count is kept
        regular.replace(
            b"<point><x>10</x><y>3</y></point><point><x>20</x><y>3</y></point>",
            b"<point><x>10</x><x>20</x></point><point><y>3</y><y>3</y></point>",
            1,
        ),
    ):
        assert _bulk.bounds(parse_safely(irregular, "test.xml")) is None, irregular
    swapped = _bulk.bounds(parse_safely(regular.replace(b"<x>10</x><y>3</y>", b"<y>3</y><x>10</x>", 1), "t"))
    assert swapped is not None and [v.tolist() for v in swapped.vertices.values()] == [
        v.tolist() for v in found.values()
    ]


def test_centre_lines_are_the_lanelets_own_and_only_for_bounds_that_pair_up() -> None:
    regular = doc(lanelet(1), lanelet(2, left=((10, 3), (20, 3)), right=((10, 1), (20, -1))))
    root = parse_safely(regular, "test.xml")
    document = _bulk.bounds(root)
    assert document is not None
    for element in root.iterchildren("lanelet"):
        derived = Lanelet(1, document.vertices[element[0]], document.vertices[element[1]]).center_vertices
        assert document.centers[element].tolist() == derived.tolist()
        assert not document.centers[element].flags.writeable
    unpaired = (
        doc(lanelet(1, right=((0, 0), (5, 0), (10, 0)))),  # bounds of unequal length
        regular.replace(b"<rightBound>", b"<rightBound><point><x>0</x><y>0</y></point>", 1),
        doc(
            lanelet(1),
            lanelet(2).replace("<rightBound>", "<leftBound>").replace("</rightBound>", "</leftBound>"),
        ),
        doc(lanelet(1).replace("</lanelet>", lanelet(1)[len('<lanelet id="1">') :]), '<lanelet id="2"/>'),
    )
    for data in unpaired:
        found = _bulk.bounds(parse_safely(data, "test.xml"))
        assert found is not None and found.vertices and not found.centers, data


def test_polygon_needs_three_plain_points() -> None:
    square = etree.fromstring(f"<polygon>{point(0, 0)}{point(1, 0)}{point(1, 1)}</polygon>")
    vertices = _bulk.polygon(square)
    assert vertices is not None and vertices.shape == (3, 2)
    assert _bulk.polygon(etree.fromstring(f"<polygon>{point(0, 0)}{point(1, 0)}</polygon>")) is None


def _static_polygon(obstacle_id: int, points: str) -> str:
    return (
        f'<staticObstacle id="{obstacle_id}"><type>parkedVehicle</type><shape><polygon>{points}</polygon>'
        "</shape>" + state(0, tag="initialState") + "</staticObstacle>"
    )


_TRIANGLE = point(0, 0) + point(4, 0) + point(4, 2)


@pytest.mark.parametrize("path", shared_file_params())
def test_document_polygons_are_those_read_one_by_one(path: Path) -> None:
    root = parse_safely(path.read_bytes(), path.name)
    found = _bulk.polygons(root)
    assert set(found) <= set(root.xpath(_bulk._POLYGONS))
    for element, vertices in found.items():
        alone = _bulk.polygon(element)
        assert alone is not None and alone.tolist() == vertices.tolist() and not vertices.flags.writeable
    if path.name == "ZAM_Loading_Bay-1_1_T.xml":
        assert len(found) == 67


@pytest.mark.parametrize(
    "irregular",
    [
        point(0, 0) + point(4, 0),  # two points
        _TRIANGLE + "<junk/>",
        _TRIANGLE.replace("<y>2</y>", "<y>2</y><z>1</z>"),
        _TRIANGLE.replace("<x>0</x><y>0</y>", "<x>0</x><x>0</x>"),
        # two x in one point, two y in the next: the counts cancel out
        _TRIANGLE.replace("<x>0</x><y>0</y>", "<x>0</x><x>0</x>").replace(
            "<x>4</x><y>0</y>", "<y>4</y><y>0</y>"
        ),
        _TRIANGLE.replace("<x>4</x>", "<x>4<b/></x>"),
        _TRIANGLE.replace("<x>4</x>", "<x/>"),
        _TRIANGLE.replace("<x>4</x>", "<x>1e3</x>"),
        _TRIANGLE.replace("<x>4</x>", f"<x>{MAX_COORDINATE * 2}</x>"),
    ],
)
def test_document_polygons_step_aside_when_one_is_irregular(irregular: str) -> None:
    data = doc(lanelet(1), _static_polygon(20, _TRIANGLE), _static_polygon(21, irregular), planning_problem())
    root = parse_safely(data, "test.xml")
    assert _bulk.polygons(root) == {}
    assert _outcome(lambda: read_bytes(data, source="test.xml")) == _outcome(lambda: _reference(data))
    regular = doc(
        lanelet(1), _static_polygon(20, _TRIANGLE), _static_polygon(21, _TRIANGLE), planning_problem()
    )
    assert len(_bulk.polygons(parse_safely(regular, "test.xml"))) == 2


def _trajectory(*last: str) -> etree._Element:
    """A trajectory of regular states at 1 ... 9, then ``last``."""
    regular = "".join(state(step, float(step)) for step in range(1, 10))
    return etree.fromstring(f"<trajectory>{regular}{''.join(last)}</trajectory>")


def test_trajectory_steps_aside_for_what_the_reference_must_judge() -> None:
    assert _bulk.trajectory(_trajectory(state(10, 3.0))) is not None
    for irregular in (
        state("\uff12", 3.0),
        state(10, "1_0"),
        state(10, 3e7),
        state(-2, 3.0),
        state(10, 3.0).replace("<velocity>", "<junk/><velocity>"),
        state(10, 3.0).replace("<x>3.0</x>", "<x1>3.0</x1>"),  # the same skeleton less digits
        state(10, 3.0).replace("<velocity>", "<velo-city>").replace("</velocity>", "</velo-city>"),
        state(10, 3.0).replace("</x>", "</x>7"),  # a text outside a leaf
        state(10, 3.0).replace("<x>3.0</x>", "<x/>"),
        state(10, 3.0).replace("<state>", '<state id="1">'),
    ):
        assert _bulk.trajectory(_trajectory(irregular)) is None, irregular


def test_trajectory_with_a_tag_differing_in_number_characters_agrees_with_the_reference() -> None:
    states = "".join(state(step, float(step)) for step in range(1, 10))
    renamed = state(10, 3.0).replace("<velocity>", "<velocity1>").replace("</velocity>", "</velocity1>")
    data = doc(
        lanelet(1),
        planning_problem(),
        dynamic_obstacle(trajectory=f"<trajectory>{states}{renamed}</trajectory>"),
    )
    fast = _outcome(lambda: read_bytes(data, source="test.xml"))
    assert fast == _outcome(lambda: _reference(data))
    assert fast[0] == "scenario" and any("velocity1" in w for w in fast[2])  # type: ignore[index]


def test_a_handful_of_states_is_left_to_the_reference() -> None:
    few = "".join(state(step, float(step)) for step in range(1, _bulk._MIN_STATES))
    assert _bulk.trajectory(etree.fromstring(f"<trajectory>{few}</trajectory>")) is None


@pytest.mark.parametrize(
    ("name", "shape"),
    [("ZAM_Zip-2_1_T-1.xml", "point"), ("DEU_A9-3_1_T-1.xml", "rectangle")],
    ids=["point", "rectangle"],
)
def test_a_state_child_moved_to_the_state_before_is_refused_as_by_reference(name: str, shape: str) -> None:
    """Moving the position of one state to the end of the state before leaves the sequence of all
    state children unchanged; the fast path must still see that a state lacks its position."""
    root = etree.fromstring((SCENARIO_DIR / name).read_bytes())
    trajectory = next(
        t for t in root.iter("trajectory") if t.find(f"state/position/{shape}") is not None and len(t) > 4
    )
    position = trajectory[4].find("position")
    assert position is not None
    trajectory[3].append(position)
    data = etree.tostring(root)
    fast = _outcome(lambda: read_bytes(data, source="test.xml"))
    assert fast[0] == "error" and "missing <position>" in str(fast[1])
    assert fast == _outcome(lambda: _reference(data))


def test_a_far_point_in_one_bound_warns_in_that_bound_only() -> None:
    far = lanelet(2, left=((10, 3), (4e7, 3)), right=((10, 0), (20, 0)))
    data = doc(lanelet(1), far, planning_problem(), dynamic_obstacle())
    scenario = read_bytes(data, source="test.xml")
    (warning,) = [w for w in scenario.warnings if "beyond the plausible" in w.message]
    assert warning.element == "x" and "40000000.0" in warning.message
    assert np.asarray(scenario.lanelets[2].left_vertices)[1, 0] == 4e7
    assert _outcome(lambda: read_bytes(data, source="test.xml")) == _outcome(lambda: _reference(data))


def test_lanelets_built_at_once_equal_those_built_one_by_one() -> None:
    left, right = np.array([[0.0, 3.0], [10.0, 3.0]]), np.array([[0.0, 0.0], [10.0, 1.0]])
    for array in (left, right):
        array.flags.writeable = False
    read = [
        {"lanelet_id": 1, "left_vertices": left, "right_vertices": right, "successors": (2,)},
        {"lanelet_id": 2, "left_vertices": left, "right_vertices": right, "speed_limit": 13.9},
        {"lanelet_id": 3, "left_vertices": left, "right_vertices": right, "center_vertices": left},
    ]
    expected = [Lanelet(**fields) for fields in read]
    built = _bulk.lanelets([dict(fields) for fields in read])
    assert built == expected
    for one, other in zip(built, expected, strict=True):
        assert repr(one) == repr(other) and one.center_vertices.tolist() == other.center_vertices.tolist()
        assert not one.center_vertices.flags.writeable and one._polygon is None


def test_two_x_in_one_bound_point_and_two_y_in_the_next_are_refused_as_by_the_reference() -> None:
    regular = doc(lanelet(1), lanelet(2, left=((10, 3), (20, 3)), right=((10, 0), (20, 0))))
    cancelled = regular.replace(
        b"<point><x>10</x><y>3</y></point><point><x>20</x><y>3</y></point>",
        b"<point><x>10</x><x>20</x></point><point><y>3</y><y>3</y></point>",
        1,
    )
    assert cancelled != regular
    with pytest.raises(ScenarioFormatError) as fast:
        read_bytes(cancelled, source="cancelled.xml")
    with pytest.raises(ScenarioFormatError) as plain:
        _reference(cancelled, "cancelled.xml")
    assert str(fast.value) == str(plain.value)


def _states(*last: str, first: int = 1) -> str:
    return "".join(state(step, float(step)) for step in range(first, 10)) + "".join(last)


def _agree(trajectory: str) -> object:
    data = doc(
        lanelet(1), planning_problem(), dynamic_obstacle(trajectory=f"<trajectory>{trajectory}</trajectory>")
    )
    fast = _outcome(lambda: read_bytes(data, source="test.xml"))
    assert fast == _outcome(lambda: _reference(data))
    return fast


def test_trajectory_texts_are_split_apart_without_whitespace_and_run_by_run_with_it() -> None:
    """Both ways of taking the texts (``_bulk._texts``) read the same states."""
    compact = _bulk.trajectory(_trajectory(state(10, 3.0)))
    spaced = _bulk.trajectory(_trajectory(state(10, " 3.0\n")))
    assert compact is not None and spaced is not None and compact == spaced
    element = _trajectory(state(10, 3.0))
    serialized = _bulk._skeleton(element)
    first = _bulk._skeleton(element[0])
    assert serialized is not None and first is not None
    texts = _bulk._texts(*serialized, first[2], 10 * 5)
    assert texts is not None and isinstance(texts[0], bytes)
    assert texts == [text.encode() for text in _bulk._TEXT_RUNS.findall(serialized[0])]


@pytest.mark.parametrize(
    "last",
    [
        state(10, "3.0").replace("<x>3.0</x>", "<x>3<!-- c -->.0</x>"),  # a comment in a number
        state(10, "3.0").replace("<x>3.0</x>", "<x>3<![CDATA[.0]]></x>"),
        state(10, "3.0").replace("<x>3.0</x>", "<x>&#51;.0</x>"),  # a character reference
        state(10, "3.0").replace("<x>3.0</x>", "<x>3 .0</x>"),
        state(10, "3.0").replace("<x>3.0</x>", "<x>\t3.0 </x>"),
        state(10, "3.0").replace("<x>3.0</x>", "<x>3.0</x><x>4.0</x>"),  # duplicated
        state(10, "3.0").replace("<x>3.0</x><y>1.5</y>", "<y>1.5</y><x>3.0</x>"),  # swapped
        state(10, "3.0").replace("<velocity>", "<veloc1ty>").replace("</velocity>", "</veloc1ty>"),
        state(10, "3.0").replace("<x>3.0</x>", "<x>3.0</x>5"),  # a number outside a leaf
        state(10, "3.0").replace("<state>", "<state>5"),
        state(10, "3.0") + "5",
        state(10, "3.0").replace("<time>", '<time unit="s">'),
        state(10, "3.0").replace("<exact>10</exact>", "<exact>1-0</exact>"),
        state(10, "3.0").replace("<exact>10</exact>", "<exact>10.0</exact>"),
    ],
)
def test_irregular_trajectory_texts_agree_with_the_reference(last: str) -> None:
    _agree(_states(last))


def test_an_empty_leaf_in_every_state_is_not_filled_by_numbers_beside_the_states() -> None:
    """Each state's empty orientation and a number after each state keep the count of texts."""
    states = [
        state(step, float(step)).replace("<orientation><exact>0.0</exact>", "<orientation><exact/>") + "7"
        for step in range(1, 11)
    ]
    element = etree.fromstring(f"<trajectory>{''.join(states)}</trajectory>")
    assert _bulk.trajectory(element) is None
    assert _agree("".join(states))[0] == "error"


@pytest.mark.parametrize("step", ["+5", "007", "-0", "9007199254740993", "5.0", "5.", "-1", "1e1"])
def test_trajectory_time_steps_taken_from_their_floats_agree_with_the_reference(step: str) -> None:
    """The time steps are the texts' floats when every text is an integer below 2**53 (exactly
    its value); beyond, or not an integer, the states are left to the reference."""
    first = int(step) if step.lstrip("+-").isdigit() else None
    states = _states(state(step, 3.0), first=1)
    if first is not None and 0 <= first < 2**53:
        assert _bulk.trajectory(etree.fromstring(f"<trajectory>{states}</trajectory>")) is not None
    else:
        assert _bulk.trajectory(etree.fromstring(f"<trajectory>{states}</trajectory>")) is None
    _agree(states)


@pytest.mark.parametrize("path", shared_file_params())
def test_trajectories_built_together_are_those_built_one_by_one(path: Path) -> None:
    root = parse_safely(path.read_bytes(), path.name)
    together = _bulk.trajectories(root)
    assert set(together) == set(root.xpath("*/trajectory"))
    for element, states in together.items():
        assert states == _bulk.trajectory(element)


def _obstacles(*trajectories: str) -> bytes:
    return doc(
        lanelet(1),
        planning_problem(),
        *(
            dynamic_obstacle(obstacle_id, f"<trajectory>{states}</trajectory>")
            for obstacle_id, states in enumerate(trajectories, start=10)
        ),
    )


@pytest.mark.parametrize(
    "odd",
    [
        state(10, "1_0"),  # refused by the reader: the others are still read together
        state(10, 3e7),  # far: warned about
        state(10, " 3.0 "),  # whitespace: texts taken run by run, another group
        state(10, 3.0).replace("<velocity>", "<acceleration><exact>1</exact></acceleration><velocity>"),
        state(-10, 3.0),
        "",
    ],
)
def test_trajectories_of_one_structure_with_one_irregular_agree_with_the_reference(odd: str) -> None:
    regular = _states(state(10, 3.0))
    data = _obstacles(
        regular, _states(odd) if odd else _states(), regular.replace("<x>2.0</x>", "<x>2.5</x>")
    )
    root = parse_safely(data, "test.xml")
    together = _bulk.trajectories(root)
    elements = root.xpath("*/trajectory")
    assert together[elements[0]] is not None and together[elements[2]] is not None
    assert [together[element] for element in elements] == [_bulk.trajectory(e) for e in elements]
    assert _outcome(lambda: read_bytes(data, source="test.xml")) == _outcome(lambda: _reference(data))


_SIGN = (
    '<trafficSign id="50"><trafficSignElement><trafficSignID>274</trafficSignID>'
    "<additionalValue>13.9</additionalValue></trafficSignElement></trafficSign>"
)
_LIGHT = (
    '<trafficLight id="60"><cycle><cycleElement><duration>5</duration><color>red</color>'
    "</cycleElement></cycle></trafficLight>"
)
_FULL = (
    '<predecessor ref="2"/><successor ref="3"/><successor ref="2"/>'
    '<adjacentLeft ref="2" drivingDir="same"/><adjacentRight drivingDir="opposite" ref="3"/>'
    f"<stopLine>{point(10, 3)}{point(10, 0)}<lineMarking>solid</lineMarking>"
    '<trafficSignRef ref="50"/><trafficLightRef ref="60"/></stopLine>'
)
_FULL_TYPES = (
    "<laneletType>urban</laneletType><laneletType>mainCarriageWay</laneletType>"
    "<userOneWay>vehicle</userOneWay><userBidirectional>bicycle</userBidirectional>"
    '<trafficSignRef ref="50"/><trafficLightRef ref="60"/>'
)


def _lanelets(
    first_extra: str = _FULL, first_types: str = _FULL_TYPES, *, header: str | None = None
) -> bytes:
    marked = ((0, 3), (10, 3))
    first = lanelet(1, left=marked, extra=first_extra, types=first_types).replace(
        "</leftBound>", "<lineMarking>dashed</lineMarking></leftBound>", 1
    )
    others = (
        lanelet(2, left=((0, 6), (10, 6)), right=((0, 3), (10, 3))),
        lanelet(3, left=((10, 3), (20, 3)), right=((10, 0), (20, 0.5))),
    )
    parts = (first, *others, _SIGN, _LIGHT, planning_problem())
    return doc(*parts) if header is None else doc(*parts, header=header)


def _lanelets_agree(data: bytes) -> tuple[object, int]:
    """The outcomes of both readings (asserted equal) and how many lanelets the fast path read."""
    fast = _outcome(lambda: read_bytes(data, source="test.xml"))
    assert fast == _outcome(lambda: _reference(data))
    try:
        root = parse_safely(data, "test.xml")
    except ScenarioFormatError:
        return fast, 0
    return fast, len(_bulk.lanelet_reads(root, (root.get("commonRoadVersion") or "").strip()))


def test_lanelet_expressions_of_both_versions_have_the_same_groups() -> None:
    groups = [
        sorted(pattern.groupindex, key=pattern.groupindex.__getitem__) for pattern in _bulk._REST.values()
    ]
    assert groups[0] == groups[1]


@pytest.mark.parametrize(
    "name",
    [
        "DEU_Cologne-9_6_I-1.cr.xml",
        "USA_Peach-4_8_T-1.xml",
        "DEU_A9-3_1_T-1.xml",
        "test_reading_complex_tl.xml",
    ],
)
def test_regular_lanelets_of_real_files_are_read_from_their_serialization(name: str) -> None:
    root = parse_safely((SCENARIO_DIR / name).read_bytes(), name)
    reads = _bulk.lanelet_reads(root, root.get("commonRoadVersion") or "")
    assert set(reads) == set(root.iterchildren("lanelet"))


def test_a_lanelet_with_every_child_is_read_from_its_serialization() -> None:
    outcome, read = _lanelets_agree(_lanelets())
    assert outcome[0] == "scenario" and read == 3  # type: ignore[index]
    scenario = outcome[1]  # type: ignore[index]
    first = scenario.lanelets[1]
    assert (
        first.successors == (3, 2) and first.adjacent_right == 3 and not first.adjacent_right_same_direction
    )
    assert first.stop_line is not None and first.stop_line.traffic_light_refs == (60,)
    assert first.line_marking_left_vertices == "dashed" and first.speed_limit == 13.9


_MUTATIONS = [
    ("<successor ref", "<succesor ref"),  # renamed
    ('<successor ref="3"/><successor ref="2"/>', '<successor ref="3"/>'),
    ('<predecessor ref="2"/><successor ref="3"/>', '<successor ref="3"/><predecessor ref="2"/>'),  # moved
    ("<adjacentLeft", '<adjacentLeft ref="2" drivingDir="same"/><adjacentLeft'),  # duplicated
    ("<stopLine>", "<stopLine><point><x>1</x><y>2</y></point>"),  # three points
    (f"{point(10, 0)}<lineMarking>solid</lineMarking>", ""),  # one point, no marking
    (f"<stopLine>{point(10, 3)}{point(10, 0)}", "<stopLine>"),  # no points
    ('<trafficSignRef ref="50"/><trafficLightRef ref="60"/></stopLine>', "</stopLine>"),
    ('drivingDir="same"', 'drivingDir="Same"'),
    ('<predecessor ref="2"/>', '<predecessor ref="1"/>'),  # itself
    ('<adjacentLeft ref="2"', '<adjacentLeft ref="1"'),
    ('<predecessor ref="2"/>', '<predecessor ref="9"/>'),  # undefined
    ('<predecessor ref="2"/>', '<predecessor ref=" 2"/>'),
    ('<predecessor ref="2"/>', '<predecessor ref="+2"/>'),
    ('<predecessor ref="2"/>', '<predecessor ref="2" note="x"/>'),
    ('<trafficLightRef ref="60"/></stopLine>', '<trafficLightRef ref="61"/></stopLine>'),  # dangling
    ('<trafficSignRef ref="50"/><trafficLightRef ref="60"/></lanelet>', "</lanelet>"),
    (
        '<trafficSignRef ref="50"/><trafficLightRef ref="60"/></lanelet>',
        '<trafficSignRef ref="50"/></lanelet>',
    ),
    (
        '<trafficSignRef ref="50"/><trafficLightRef ref="60"/></stopLine>',
        '<trafficLightRef ref="50"/></stopLine>',
    ),
    (
        '<trafficSignRef ref="50"/><trafficLightRef ref="60"/></stopLine>',
        '<trafficSignRef ref="60"/></stopLine>',
    ),
    ("<x>10</x><y>3</y></point><lineMarking>", "<x>1<!-- c -->0</x><y>3</y></point><lineMarking>"),
    ("<x>10</x><y>3</y></point><lineMarking>", "<x><![CDATA[10]]></x><y>3</y></point><lineMarking>"),
    ("<x>10</x><y>3</y></point><lineMarking>", "<x>&#49;0</x><y>3</y></point><lineMarking>"),
    ("<x>10</x><y>3</y></point><lineMarking>", "<x> 10 </x><y>3</y></point><lineMarking>"),
    ("<x>10</x><y>3</y></point><lineMarking>", "<x>\n10</x><y>3</y></point><lineMarking>"),
    ("<x>10</x><y>3</y></point><lineMarking>", "<x> </x><y>3</y></point><lineMarking>"),
    ("<x>10</x><y>3</y></point><lineMarking>", "<x/><y>3</y></point><lineMarking>"),
    ("<x>10</x><y>3</y></point><lineMarking>", "<x1>10</x1><y>3</y></point><lineMarking>"),
    ("<x>10</x><y>3</y></point><lineMarking>", "<y>3</y><x>10</x></point><lineMarking>"),  # swapped
    ("<x>10</x><y>3</y></point><lineMarking>", "<x>10</x><y>3</y><z>1</z></point><lineMarking>"),
    ("<x>10</x><y>3</y></point><lineMarking>", "<x>10</x><y>3</y></point>5<lineMarking>"),
    ("<x>10</x><y>3</y></point><lineMarking>", "<x>1e1</x><y>3</y></point><lineMarking>"),
    ("<x>10</x><y>3</y></point><lineMarking>", "<x>1_0</x><y>3</y></point><lineMarking>"),
    ("<x>10</x><y>3</y></point><lineMarking>", "<x>3e7</x><y>3</y></point><lineMarking>"),
    ("<x>10</x><y>3</y></point><lineMarking>", "<x>30000000</x><y>3</y></point><lineMarking>"),
    (
        "<x>10</x><y>3</y></point><lineMarking>",
        '<x>10</x><y>3</y></point><point a="1"><x>1</x><y>1</y></point><lineMarking>',
    ),
    ("<lineMarking>dashed", "<lineMarking> dashed"),
    ("<lineMarking>dashed", "<lineMarking>dash3d"),
    ("<lineMarking>dashed", "<lineMarking>broad-dashed"),
    (
        "<lineMarking>dashed</lineMarking>",
        "<lineMarking>dashed</lineMarking><lineMarking>solid</lineMarking>",
    ),
    ("<lineMarking>dashed</lineMarking></leftBound>", "</leftBound><lineMarking>dashed</lineMarking>"),
    ("<laneletType>urban</laneletType>", "<laneletType>urb&amp;an</laneletType>"),
    ("<laneletType>urban</laneletType>", "<laneletType>urb\u00e4n</laneletType>"),
    ("<laneletType>urban</laneletType>", "<laneletType> urban</laneletType>"),
    ("<laneletType>urban</laneletType><laneletType>mainCarriageWay</laneletType>", ""),  # no type
    ("<userOneWay>vehicle</userOneWay>", "<userOneWay>vehicle</userOneWay><speedLimit>10</speedLimit>"),
    ("<userOneWay>vehicle</userOneWay>", "<userOneWay>vehicle</userOneWay><junk/>"),
    ('<lanelet id="1">', '<lanelet id="1" note="x">'),
    ('<lanelet id="1">', '<lanelet id="01">'),
    ('<lanelet id="1">', '<lanelet id="2">'),  # a duplicate id
    ('<lanelet id="1">', '<lanelet id="50">'),  # the sign's id
    ("<rightBound><point><x>0</x><y>0</y></point>", "<rightBound>"),  # one point
    ("<rightBound><point><x>0</x><y>0</y></point>", "<rightBound><point><x>0</x><y>0</y></point>" * 2),
]


@pytest.mark.parametrize(("old", "new"), _MUTATIONS)
def test_mutated_lanelets_agree_with_the_reference(old: str, new: str) -> None:
    data = _lanelets()
    assert old.encode() in data
    _lanelets_agree(data.replace(old.encode(), new.encode(), 1))


def test_lanelets_under_a_namespace_declaration_are_read_from_their_serialization() -> None:
    data = _lanelets().replace(
        b"<commonRoad ", b'<commonRoad xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" ', 1
    )
    assert _lanelets_agree(data)[1] == 3
    default = _lanelets().replace(b"<commonRoad ", b'<commonRoad xmlns="urn:x" ', 1)
    assert _lanelets_agree(default)[1] == 0


@pytest.mark.parametrize(
    ("extra", "types"),
    [
        ("<speedLimit>13.9</speedLimit>", ""),
        ('<adjacentLeft ref="2" drivingDir="same"/><speedLimit>+13.9</speedLimit>', ""),
        ("<speedLimit>0</speedLimit>", ""),
        ("<speedLimit>3e7</speedLimit>", ""),
        ("<speedLimit>30000000</speedLimit>", ""),
        ("<speedLimit> 13.9</speedLimit>", ""),
        ("", "<laneletType>urban</laneletType>"),  # a 2020a element in 2018b
        ("<stopLine/>", ""),
    ],
)
def test_2018b_lanelets_agree_with_the_reference(extra: str, types: str) -> None:
    from .documents import HEADER_2018B

    data = _lanelets(extra, types, header=HEADER_2018B)
    outcome, read = _lanelets_agree(data)
    if extra == "<speedLimit>13.9</speedLimit>":
        # the other two have a type, a 2020a element: left to the reference
        assert read == 1 and outcome[1].lanelets[1].speed_limit == 13.9  # type: ignore[index]


@pytest.mark.parametrize(
    "stop_refs",
    ['<trafficLightRef ref="60"/>', '<trafficLightRef ref="61"/>', '<trafficSignRef ref="51"/>', ""],
)
def test_stop_line_references_keep_their_kinds_without_the_lanelets_own(stop_refs: str) -> None:
    """A stop line's light is a light even when the lanelet refers to no sign or light itself."""
    data = _lanelets().replace(
        b'<trafficSignRef ref="50"/><trafficLightRef ref="60"/></lanelet>', b"</lanelet>", 1
    )
    data = data.replace(
        b'<trafficSignRef ref="50"/><trafficLightRef ref="60"/></stopLine>',
        f"{stop_refs}</stopLine>".encode(),
        1,
    )
    outcome, read = _lanelets_agree(data)
    assert read == 3
    if stop_refs == '<trafficLightRef ref="60"/>':
        assert outcome[0] == "scenario" and not outcome[2]  # type: ignore[index]


@pytest.mark.parametrize(
    "declaration",
    [
        'xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"',
        'xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xmlns:a="urn:a"',
    ],
)
def test_trajectories_under_namespace_declarations_take_the_fast_path(declaration: str) -> None:
    states = _states(state(10, 3.0))
    data = doc(
        lanelet(1), planning_problem(), dynamic_obstacle(trajectory=f"<trajectory>{states}</trajectory>")
    )
    declared = data.replace(b"<commonRoad ", f"<commonRoad {declaration} ".encode(), 1)
    root = parse_safely(declared, "test.xml")
    (trajectory,) = root.xpath("*/trajectory")
    assert _bulk.trajectory(trajectory) is not None
    assert _bulk.trajectory(trajectory) == _bulk.trajectory(parse_safely(data, "t").xpath("*/trajectory")[0])
    assert _outcome(lambda: read_bytes(declared, source="test.xml")) == _outcome(lambda: _reference(declared))
    prefixed = declared.replace(b"<velocity>", b"<a:velocity>").replace(b"</velocity>", b"</a:velocity>")
    if b"xmlns:a" in prefixed:  # a prefixed element in a state: left to the reference
        root = parse_safely(prefixed, "test.xml")
        assert _bulk.trajectory(root.xpath("*/trajectory")[0]) is None
        assert _outcome(lambda: read_bytes(prefixed, source="test.xml")) == _outcome(
            lambda: _reference(prefixed)
        )


@pytest.mark.parametrize("where", ['<lanelet id="1">', '<predecessor ref="2"/>', '<adjacentLeft ref="2"'])
def test_an_id_too_long_for_int_is_reported_where_the_reader_meets_it(
    where: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``int`` refuses thousands of digits; a fast path must not meet such an id before the
    reader has met what it reports first (here an invalid time step size)."""
    long_id = where.replace('="1"', f'="{"7" * 5000}"').replace('="2"', f'="{"7" * 5000}"')
    data = _lanelets().replace(where.encode(), long_id.encode(), 1)
    for document in (data, data.replace(b'timeStepSize="0.1"', b'timeStepSize="abc"', 1)):
        fast = _outcome(lambda document=document: read_bytes(document, source="test.xml"))
        with monkeypatch.context() as patched:  # the reference, behind read_bytes's promise
            patched.setattr(
                reader_module, "_scenario", lambda root, source, strict: _reference_of(root, source, strict)
            )
            reference = _outcome(lambda document=document: read_bytes(document, source="test.xml"))
        assert fast == reference and fast[0] == "error"


def _reference_of(root: etree._Element, source: str, strict: bool) -> Scenario:
    return reader_module._Reader(source, strict, fast=False).scenario(root)
