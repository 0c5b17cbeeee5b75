"""Reader: content, the tolerated breaches (warnings, or errors when strict) and malformed input."""

from __future__ import annotations

import contextlib
import os
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from scenario_library.commonroad import (
    Interval,
    LaneletSet,
    Location,
    ScenarioFormatError,
    read,
    read_bytes,
)
from scenario_library.commonroad import reader as reader_module

from .documents import (
    HEADER_2018B,
    HEADER_2020A,
    dynamic_obstacle,
    exact,
    lanelet,
    planning_problem,
    point,
    state,
    valid_2020a,
)
from .documents import document as doc
from .support import shared_file_params


def _error(data: bytes, **kwargs: object) -> ScenarioFormatError:
    with pytest.raises(ScenarioFormatError) as info:
        read_bytes(data, source="test.xml", **kwargs)  # type: ignore[arg-type]
    return info.value


# --- content ------------------------------------------------------------------------------


def test_small_document_is_read_completely() -> None:
    scenario = read_bytes(valid_2020a(), source="test.xml")
    assert scenario.time_step == 0.1
    assert scenario.benchmark_id == "ZAM_Test-1_1_T-1"
    assert scenario.tags == ("urban",)
    assert scenario.location == Location()
    assert scenario.warnings == ()
    lanelet_1 = scenario.lanelets[1]
    assert lanelet_1.left_vertices.tolist() == [[0.0, 3.0], [10.0, 3.0]]
    assert lanelet_1.center_vertices.tolist() == [[0.0, 1.5], [10.0, 1.5]]
    assert lanelet_1.lanelet_types == ("urban",)
    assert not lanelet_1.left_vertices.flags.writeable
    obstacle = scenario.obstacles[10]
    assert obstacle.kind == "dynamic" and obstacle.obstacle_type == "car"
    assert [s.time_step for s in obstacle.trajectory] == [1, 2]
    assert obstacle.trajectory[1].position.tolist() == [3.0, 1.5]  # type: ignore[union-attr]
    assert obstacle.trajectory[1].velocity == 10.0
    problem = scenario.planning_problems[100]
    assert problem.initial_state.velocity == 10.0
    goal = problem.goal_states[0]
    assert goal.time_step == Interval(10, 50)
    assert goal.position == LaneletSet((1,))


def test_fast_and_state_by_state_trajectories_agree() -> None:
    regular = f"<trajectory>{state(1, 2.0)}{state(2, 3.0)}</trajectory>"
    shuffled = (
        "<trajectory>"
        + state(1, 2.0)
        + "<state>"
        + exact("velocity", 10.0)
        + exact("time", 2)
        + f"<position>{point(3.0, 1.5)}</position>"
        + exact("orientation", 0.0)
        + "</state></trajectory>"
    )
    first = read_bytes(doc(lanelet(), dynamic_obstacle(trajectory=regular), planning_problem()))
    second = read_bytes(doc(lanelet(), dynamic_obstacle(trajectory=shuffled), planning_problem()))
    assert first == second


def test_2018b_speed_limit_becomes_lanelet_limit_and_virtual_sign() -> None:
    data = doc(
        lanelet(1, extra="<speedLimit>13.89</speedLimit>", types=""),
        lanelet(2, extra="<speedLimit>13.89</speedLimit>", types=""),
        header=HEADER_2018B,
        location="",
    )
    scenario = read_bytes(data)
    assert scenario.version == "2018b"
    assert scenario.lanelets[1].speed_limit == 13.89
    assert scenario.lanelets[1].lanelet_types == ("unknown",)
    (sign,) = scenario.traffic_signs.values()
    assert sign.virtual and sign.max_speed == 13.89
    assert scenario.lanelets[1].traffic_signs == scenario.lanelets[2].traffic_signs == (sign.traffic_sign_id,)
    assert sign.traffic_sign_id not in (1, 2)


def test_2020a_speed_limit_comes_from_a_referenced_sign() -> None:
    sign = (
        '<trafficSign id="5"><trafficSignElement><trafficSignID>274</trafficSignID>'
        "<additionalValue>8.33</additionalValue></trafficSignElement></trafficSign>"
    )
    data = doc(
        lanelet(1, extra="", types='<laneletType>urban</laneletType><trafficSignRef ref="5"/>'),
        lanelet(2),
        sign,
        planning_problem(),
    )
    scenario = read_bytes(data)
    assert scenario.lanelets[1].speed_limit == 8.33
    assert scenario.lanelets[2].speed_limit is None


def test_read_takes_a_path(tmp_path: Path) -> None:
    path = tmp_path / "small.xml"
    path.write_bytes(valid_2020a())
    assert read(path) == read_bytes(valid_2020a())
    assert read(str(path)) == read(path)


# --- breaches: warnings, or errors when strict ---------------------------------------------


def _obstacle_with_steps(*steps: int | str) -> str:
    """A dynamic obstacle (initial state at 0) whose trajectory has the given time steps."""
    states = "".join(state(step, 2.0 + index) for index, step in enumerate(steps))
    return dynamic_obstacle(trajectory=f"<trajectory>{states}</trajectory>")


BREACHES = {
    "trajectory at time 0": (
        doc(
            lanelet(),
            dynamic_obstacle(trajectory=f"<trajectory>{state(0)}{state(1)}</trajectory>"),
            planning_problem(),
        ),
        "trajectory starts at time step 0",
        "state",
    ),
    "duplicate id between problem and obstacle": (
        doc(lanelet(), dynamic_obstacle(7), planning_problem(7)),
        "id 7 also used by <dynamicObstacle>",
        "planningProblem",
    ),
    "dynamic obstacle without trajectory": (
        doc(lanelet(), dynamic_obstacle(trajectory=""), planning_problem()),
        "without trajectory or occupancy set",
        "dynamicObstacle",
    ),
    "no planning problem": (
        doc(lanelet()),
        "no <planningProblem>",
        "commonRoad",
    ),
    "element order swap": (
        doc(lanelet(), planning_problem(), dynamic_obstacle()),
        "<dynamicObstacle> out of order",
        "dynamicObstacle",
    ),
    "2020a element in a 2018b file": (
        doc(
            lanelet(types=""),
            '<trafficSign id="5"><trafficSignElement><trafficSignID>274</trafficSignID>'
            "</trafficSignElement></trafficSign>",
            planning_problem(),
            header=HEADER_2018B,
            location="",
        ),
        "2020a element <trafficSign> in a file declared 2018b",
        "trafficSign",
    ),
    "2020a lanelet element in a 2018b file": (
        doc(lanelet(), planning_problem(), header=HEADER_2018B, location=""),
        "2020a element <laneletType> in a file declared 2018b",
        "laneletType",
    ),
    "old location field": (
        doc(
            lanelet(),
            planning_problem(),
            location="<location><geoNameId>1</geoNameId><gpsLatitude>1</gpsLatitude>"
            "<gpsLongitude>2</gpsLongitude><country>DEU</country></location>"
            "<scenarioTags/>",
        ),
        "old or unknown location field <country>",
        "country",
    ),
    "undefined traffic sign reference": (
        doc(
            lanelet(types='<laneletType>urban</laneletType><trafficSignRef ref="99"/>'),
            planning_problem(),
        ),
        "reference to undefined trafficSign 99 dropped",
        "trafficSignRef",
    ),
    "missing date": (
        doc(lanelet(), planning_problem(), header=HEADER_2020A.replace(' date="2024-01-01"', "")),
        "missing attribute 'date'",
        "commonRoad",
    ),
    "unknown scenario tag": (
        doc(lanelet(), planning_problem(), location="<scenarioTags><nonsense/></scenarioTags>"),
        "unknown scenario tag 'nonsense'",
        "commonRoad",
    ),
    # Plausibility: well-formed, schema-shaped and absurd.
    "unsorted trajectory time steps": (
        doc(lanelet(), _obstacle_with_steps(1, 3, 2), planning_problem()),
        "obstacle 10: trajectory time step 2 comes after 3",
        "state",
    ),
    "duplicated trajectory time step": (
        doc(lanelet(), _obstacle_with_steps(1, 2, 2, 3), planning_problem()),
        "obstacle 10: trajectory time step 2 repeats 2",
        "state",
    ),
    "gap in the trajectory time steps": (
        doc(lanelet(), _obstacle_with_steps(1, 3), planning_problem()),
        "obstacle 10: trajectory time step 3 skips ahead from 1",
        "state",
    ),
    "trajectory starting after a gap": (
        doc(lanelet(), _obstacle_with_steps(3, 4), planning_problem()),
        "trajectory starts at time step 3, not right after the initial state (0)",
        "state",
    ),
    "number written with an underscore": (
        doc(lanelet(left=((0, 3), ("1_0", 3))), planning_problem()),
        "'1_0' is not written as an xs:decimal",
        "x",
    ),
    "number written with full-width digits": (
        doc(lanelet(right=((0, "\uff10"), (10, 0))), planning_problem()),
        "is not written as an xs:decimal",
        "y",
    ),
    "number written with an exponent": (
        doc(lanelet(right=((0, 0), ("1e1", 0))), planning_problem()),
        "'1e1' is not written as an xs:decimal",
        "x",
    ),
    "integer written with full-width digits": (
        doc(lanelet(), _obstacle_with_steps(1, "\uff12"), planning_problem()),
        "is not written as an xs:integer",
        "exact",
    ),
    "self-successor": (
        doc(lanelet(1, extra='<successor ref="1"/>'), planning_problem()),
        "lanelet 1 is its own successor",
        "lanelet",
    ),
    "lanelet adjacent to itself": (
        doc(lanelet(1, extra='<adjacentLeft ref="1" drivingDir="same"/>'), planning_problem()),
        "lanelet 1 is adjacent to itself (left)",
        "lanelet",
    ),
    "crossing bounds": (
        doc(lanelet(1, left=((0, 3), (10, 3)), right=((0, 0), (10, 6))), planning_problem()),
        "lanelet 1: left and right bounds cross between points 1 and 2",
        "lanelet",
    ),
    "zero-length lanelet": (
        doc(lanelet(1, left=((5, 3), (5, 3)), right=((5, 3), (5, 3))), planning_problem()),
        "lanelet 1 has zero length",
        "lanelet",
    ),
    "coordinate typed 1e15": (
        doc(lanelet(1, left=((0, 3), ("1000000000000000", 3))), planning_problem()),
        "coordinate 1000000000000000.0 beyond the plausible 1e+07 m",
        "x",
    ),
    "huge obstacle": (
        doc(lanelet(), dynamic_obstacle().replace("<length>4.5</length>", "<length>40000000.5</length>")),
        "size 40000000.5 beyond the plausible 1e+07",
        "length",
    ),
    "time step of 1e-300 s": (
        doc(lanelet(), planning_problem(), header=HEADER_2020A.replace('"0.1"', '"0.' + "0" * 299 + '1"')),
        "outside the plausible range [0.001, 10] s",
        "commonRoad",
    ),
    "time step of 1e300 s": (
        doc(lanelet(), planning_problem(), header=HEADER_2020A.replace('"0.1"', '"1' + "0" * 300 + '"')),
        "outside the plausible range [0.001, 10] s",
        "commonRoad",
    ),
}


@pytest.mark.parametrize("name", BREACHES)
def test_breach_is_a_warning_with_place(name: str) -> None:
    data, message, element = BREACHES[name]
    scenario = read_bytes(data, source="breach.xml")
    matching = [w for w in scenario.warnings if message in w.message]
    assert matching, [str(w) for w in scenario.warnings]
    warning = matching[0]
    assert warning.path == "breach.xml"
    assert warning.element == element
    assert isinstance(warning.line, int) and warning.line >= 1
    assert "breach.xml" in str(warning) and f"line {warning.line}" in str(warning)


@pytest.mark.parametrize("name", BREACHES)
def test_breach_is_an_error_when_strict(name: str) -> None:
    data, message, element = BREACHES[name]
    error = _error(data, strict=True)
    assert message in str(error) and "strict" in str(error)
    assert error.path == "test.xml" and error.element == element and error.line


def test_valid_document_reads_strictly() -> None:
    assert read_bytes(valid_2020a(), strict=True).warnings == ()


def test_missing_date_reads_as_the_writers_placeholder() -> None:
    data, _, _ = BREACHES["missing date"]
    assert read_bytes(data).date == "1970-01-01"


def test_a_gap_in_a_trajectory_is_kept_as_read_with_the_warning() -> None:
    data, _, _ = BREACHES["gap in the trajectory time steps"]
    obstacle = read_bytes(data).obstacles[10]
    assert [s.time_step for s in obstacle.trajectory] == [1, 3]
    assert obstacle.state_at_time(2) is None


@pytest.mark.parametrize("text", ["1_000", "\uff11\uff10\uff10\uff10", "1e3", "\u00a01000", "+1000.", "1000"])
def test_numbers_outside_the_lexical_form_read_as_their_value(text: str) -> None:
    scenario = read_bytes(doc(lanelet(left=((0, 3), (text, 3))), planning_problem()))
    assert scenario.lanelets[1].left_vertices[1, 0] == 1000.0
    breach = [w for w in scenario.warnings if "is not written as an xs:decimal" in w.message]
    assert len(breach) == (0 if text in ("+1000.", "1000") else 1)


def test_many_numbers_outside_the_lexical_form_are_one_counted_warning() -> None:
    data = doc(lanelet(left=(("1_0", 3), ("2_0", 3)), right=(("1_0", 0), ("2_0", 0))), planning_problem())
    (warning,) = read_bytes(data).warnings
    assert "'1_0' is not written" in warning.message and "4 times in the file" in warning.message


def test_bounds_that_touch_do_not_cross() -> None:
    merging = lanelet(1, left=((0, 0), (10, 3)), right=((0, 0), (10, 0)))
    assert read_bytes(doc(merging, planning_problem()), strict=True).warnings == ()


def test_dangling_sign_reference_is_dropped() -> None:
    data, _, _ = BREACHES["undefined traffic sign reference"]
    assert read_bytes(data).lanelets[1].traffic_signs == ()


# --- points the bulk readers must not take -------------------------------------------------


def _bound_with(point_xml: str) -> bytes:
    """A document whose first left-bound point is ``point_xml``."""
    data = doc(lanelet(), planning_problem()).decode()
    replaced = data.replace("<point><x>0</x><y>3</y></point>", point_xml, 1)
    assert replaced != data
    return replaced.encode()


def _trajectory_point(point_xml: str) -> bytes:
    """A document whose first trajectory state's position is ``point_xml``."""
    trajectory = f"<trajectory>{state(1, 2.0)}{state(2, 3.0)}</trajectory>"
    changed = trajectory.replace("<point><x>2.0</x><y>1.5</y></point>", point_xml, 1)
    assert changed != trajectory
    return doc(lanelet(), dynamic_obstacle(trajectory=changed), planning_problem())


def test_swapped_coordinates_are_read_by_name() -> None:
    swapped = read_bytes(_bound_with("<point><y>3</y><x>0</x></point>"))
    assert swapped.lanelets[1].left_vertices.tolist() == [[0.0, 3.0], [10.0, 3.0]]
    states = read_bytes(_trajectory_point("<point><y>1.5</y><x>2.0</x></point>")).obstacles[10].trajectory
    assert [s.position.tolist() for s in states] == [[2.0, 1.5], [3.0, 1.5]]  # type: ignore[union-attr]


def test_a_coordinate_moved_into_the_point_before_is_an_error() -> None:
    bound = _bound_with("<point><x>0</x><y>3</y><y>3</y></point>").decode()
    moved = bound.replace("<point><x>10</x><y>3</y></point>", "<point><x>10</x></point>", 1)
    assert moved != bound
    trajectory = _trajectory_point("<point><x>2.0</x><y>1.5</y><y>1.5</y></point>").decode()
    moved_state = trajectory.replace("<point><x>3.0</x><y>1.5</y></point>", "<point><x>3.0</x></point>", 1)
    assert moved_state != trajectory
    for data in (moved, moved_state):
        error = _error(data.encode())
        assert "needs <x> and <y>" in str(error) and error.element == "point" and error.line


def _two_lanelets(first_left: str) -> bytes:
    """Two lanelets; the first one's left bound holds ``first_left`` before its points."""
    one = lanelet(1, left=((0, 3), (10, 3)), right=((0, 0), (10, 0)))
    two = lanelet(2, left=((10, 3), (20, 3)), right=((10, 0), (20, 0)))
    one = one.replace("<leftBound>", f"<leftBound>{first_left}", 1)
    return doc(one, two, planning_problem())


def test_an_irregular_bound_sends_the_document_back_to_bound_by_bound_reading() -> None:
    scenario = read_bytes(_two_lanelets("<unknown><x>5</x><y>5</y></unknown>"))
    assert scenario.lanelets[1].left_vertices.tolist() == [[0.0, 3.0], [10.0, 3.0]]
    assert scenario.lanelets[2].left_vertices.tolist() == [[10.0, 3.0], [20.0, 3.0]]
    assert any("unknown element <unknown> in a bound" in w.message for w in scenario.warnings)
    error = _error(_two_lanelets("<unknown/>"), strict=True)
    assert "unknown element <unknown>" in str(error) and error.line


def test_a_coordinate_moved_into_the_next_lanelets_bound_is_an_error() -> None:
    last, shortened, crowded = (
        "<point><x>10</x><y>3</y></point>",
        "<point><x>10</x></point>",
        "<point><x>10</x><y>3</y><y>3</y></point>",
    )
    one = lanelet(1, left=((0, 3), (10, 3))).replace(last, shortened, 1)
    two = lanelet(2, left=((10, 3), (20, 3))).replace(last, crowded, 1)
    data = doc(one, two, planning_problem())
    error = _error(data)
    assert "needs <x> and <y>" in str(error) and error.element == "point" and error.line


@pytest.mark.parametrize("point_xml", ["<point><x>0</x><x>3</x></point>", "<point><x>0</x><z>3</z></point>"])
def test_a_renamed_coordinate_is_an_error_at_its_point(point_xml: str) -> None:
    for data in (_bound_with(point_xml), _trajectory_point(point_xml.replace(">0<", ">2.0<"))):
        error = _error(data)
        assert "needs <x> and <y>" in str(error) and error.element == "point" and error.line


# --- malformed input ----------------------------------------------------------------------

MALFORMED = {
    "syntax error": (valid_2020a()[:-40] + b"<broken", "not well-formed", None),
    "undefined lanelet reference": (
        doc(lanelet(extra='<successor ref="42"/>'), planning_problem()),
        "reference to undefined lanelet 42",
        "successor",
    ),
    "non-finite number": (
        doc(lanelet(left=((0, 3), ("nan", 3))), planning_problem()),
        "non-finite number",
        "x",
    ),
    "infinite number": (
        doc(lanelet(right=((0, "-inf"), (10, 0))), planning_problem()),
        "non-finite number",
        "y",
    ),
    "bad number": (
        doc(lanelet(left=((0, 3), ("1,5", 3))), planning_problem()),
        "not a number: '1,5'",
        "x",
    ),
    "bounds with different point counts": (
        doc(lanelet(left=((0, 3), (5, 3), (10, 3))), planning_problem()),
        "left bound has 3 points, right bound 2",
        "lanelet",
    ),
    "negative time step": (
        doc(
            lanelet(),
            dynamic_obstacle(trajectory=f"<trajectory>{state(-3)}</trajectory>"),
            planning_problem(),
        ),
        "negative time step -3",
        "exact",
    ),
    "missing bound": (
        doc('<lanelet id="1"><leftBound>' + point(0, 0) + point(1, 0) + "</leftBound></lanelet>"),
        "missing <rightBound>",
        "lanelet",
    ),
    "missing point coordinate": (
        doc(
            '<lanelet id="1"><leftBound><point><x>0</x></point>'
            + point(1, 0)
            + "</leftBound><rightBound>"
            + point(0, 1)
            + point(1, 1)
            + "</rightBound></lanelet>"
        ),
        "a point needs <x> and <y>",
        "point",
    ),
    "missing time": (
        doc(
            lanelet(),
            dynamic_obstacle(
                trajectory="<trajectory><state><position>" + point(1, 1) + "</position></state></trajectory>"
            ),
        ),
        "missing <time>",
        "state",
    ),
    "bad id": (doc(lanelet(1).replace('id="1"', 'id="one"')), "not an integer: 'one'", "lanelet"),
    "duplicate lanelet id": (doc(lanelet(1), lanelet(1)), "duplicate lanelet id 1", "lanelet"),
    "negative time step size": (
        valid_2020a().replace(b'timeStepSize="0.1"', b'timeStepSize="-0.1"'),
        "timeStepSize must be a positive number",
        "commonRoad",
    ),
    "wrong root": (b"<scenario/>", "root element must be <commonRoad>", "scenario"),
    "empty document": (b"", "not well-formed", None),
    "interval reversed": (
        doc(
            lanelet(),
            planning_problem(
                goal="<goalState><time><intervalStart>9</intervalStart>"
                "<intervalEnd>3</intervalEnd></time></goalState>"
            ),
        ),
        "interval start 9 exceeds end 3",
        "time",
    ),
    "bad driving direction": (
        doc(lanelet(1, extra='<adjacentLeft ref="1" drivingDir="sideways"/>')),
        "drivingDir must be 'same' or 'opposite'",
        "adjacentLeft",
    ),
}


@pytest.mark.parametrize("name", MALFORMED)
def test_malformed_input_names_file_line_element_and_problem(name: str) -> None:
    data, message, element = MALFORMED[name]
    error = _error(data)
    assert message in error.reason, error.reason
    assert error.path == "test.xml"
    assert error.element == element
    if element is not None:
        assert isinstance(error.line, int) and error.line >= 1
        assert f"line {error.line}" in str(error) and f"<{element}>" in str(error)
    assert str(error).startswith("test.xml")


def test_error_line_points_at_the_bad_element() -> None:
    text = valid_2020a().decode().replace("<x>10</x><y>3</y>", "<x>10</x><y>oops</y>")
    error = _error(text.encode())
    assert error.line == text[: text.index("oops")].count("\n") + 1


def test_missing_file_is_a_format_error(tmp_path: Path) -> None:
    with pytest.raises(ScenarioFormatError) as info:
        read(tmp_path / "absent.xml")
    assert "cannot read file" in info.value.reason


def test_file_over_the_size_limit_is_refused_unread(tmp_path: Path) -> None:
    path = tmp_path / "big.xml"
    path.write_bytes(valid_2020a())
    with pytest.raises(ScenarioFormatError, match="more than the limit of 100"):
        read(path, max_size=100)
    with pytest.raises(ScenarioFormatError, match="limit"):
        read_bytes(valid_2020a(), max_size=100)
    assert reader_module.MAX_FILE_SIZE == 64 * 1024 * 1024


def test_unexpected_exception_is_wrapped(monkeypatch: pytest.MonkeyPatch) -> None:
    def explode(self: object, root: object) -> None:
        raise KeyError("boom")

    monkeypatch.setattr(reader_module._Reader, "scenario", explode)
    error = _error(valid_2020a())
    assert "unexpected KeyError" in error.reason
    assert isinstance(error.__cause__, KeyError)


def test_model_arrays_are_read_only() -> None:
    scenario = read_bytes(valid_2020a())
    with pytest.raises(ValueError):
        scenario.lanelets[1].left_vertices[0, 0] = 5.0
    position = scenario.obstacles[10].trajectory[0].position
    assert isinstance(position, np.ndarray) and not position.flags.writeable


def test_repeated_breach_is_reported_once_with_a_count() -> None:
    data = doc(
        lanelet(),
        dynamic_obstacle(10, trajectory=""),
        dynamic_obstacle(11, trajectory=""),
        dynamic_obstacle(12, trajectory=""),
        planning_problem(),
    )
    (warning,) = read_bytes(data).warnings
    assert "without trajectory" in warning.message and "3 times" in warning.message


@pytest.mark.parametrize("path", shared_file_params())
def test_strict_reading_of_shared_files_refuses_exactly_the_warned_breaches(path: Path) -> None:
    lenient = read(path)
    if not lenient.warnings:
        assert read(path, strict=True) == lenient
        return
    with pytest.raises(ScenarioFormatError) as info:
        read(path, strict=True)
    first = lenient.warnings[0]
    assert first.message.split(" (")[0] in info.value.reason
    assert (info.value.line, info.value.element) == (first.line, first.element)


# --- where the bytes come from: regular files, pipes, FIFOs, anything else -----------------


def _in_thread(function: Callable[[], object]) -> list[object]:
    """Run ``function`` in a daemon thread; its result or exception, or nothing if it hangs."""
    outcome: list[object] = []

    def run() -> None:
        try:
            outcome.append(function())
        except BaseException as error:  # the test inspects whatever came out
            outcome.append(error)

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    thread.join(timeout=30)
    return outcome


def test_a_fifo_nobody_writes_to_is_refused_instead_of_hanging(tmp_path: Path) -> None:
    fifo = tmp_path / "scenario.xml"
    os.mkfifo(fifo)
    (outcome,) = _in_thread(lambda: read(fifo))
    assert isinstance(outcome, ScenarioFormatError)
    assert "a pipe with no writer" in outcome.reason and outcome.path == str(fifo)


def test_a_fifo_with_a_writer_is_read(tmp_path: Path) -> None:
    fifo = tmp_path / "scenario.xml"
    os.mkfifo(fifo)

    def write() -> None:
        with open(fifo, "wb") as handle:  # blocks until the reader has opened the FIFO
            handle.write(valid_2020a())

    writer = threading.Thread(target=write, daemon=True)
    writer.start()
    time.sleep(0.2)  # let the writer reach its open, so the reader finds it there (no timing asserted)
    (outcome,) = _in_thread(lambda: read(fifo))
    writer.join(timeout=30)
    assert outcome == read_bytes(valid_2020a())


def _pipe_reading(data: bytes, max_size: int, monkeypatch: pytest.MonkeyPatch) -> tuple[object, int]:
    """Read ``data`` through an anonymous pipe (as ``/dev/fd/N``); the outcome and the bytes read."""
    reads = 0
    original = os.read

    def counting(fd: int, n: int) -> bytes:
        nonlocal reads
        chunk = original(fd, n)
        reads += len(chunk)
        return chunk

    monkeypatch.setattr(reader_module.os, "read", counting)
    out, into = os.pipe()

    def feed() -> None:
        with contextlib.suppress(BrokenPipeError), os.fdopen(into, "wb") as handle:
            handle.write(data)

    writer = threading.Thread(target=feed, daemon=True)
    writer.start()
    try:
        (outcome,) = _in_thread(lambda: read(f"/dev/fd/{out}", max_size=max_size))
    finally:
        os.close(out)
        writer.join(timeout=30)
    return outcome, reads


def test_a_large_pipe_is_read_whole(monkeypatch: pytest.MonkeyPatch) -> None:
    padding = b"<!-- padding of a large document -->\n" * (20 * 1024 * 1024 // 38)
    data = valid_2020a().replace(b"</commonRoad>", padding + b"</commonRoad>")
    outcome, reads = _pipe_reading(data, 64 * 1024 * 1024, monkeypatch)
    assert outcome == read_bytes(valid_2020a())
    assert reads == len(data)


def test_a_pipe_longer_than_the_limit_is_refused_after_the_limit(monkeypatch: pytest.MonkeyPatch) -> None:
    data = valid_2020a() + b" " * (8 * 1024 * 1024)
    outcome, reads = _pipe_reading(data, 1024 * 1024, monkeypatch)
    assert isinstance(outcome, ScenarioFormatError) and "limit of 1048576" in outcome.reason
    assert reads == 1024 * 1024 + 1


def test_a_pipe_given_as_stdin_is_read(tmp_path: Path) -> None:
    program = "from scenario_library.commonroad import read; print(read('/dev/stdin').benchmark_id)"
    result = subprocess.run(
        [sys.executable, "-c", program],
        input=valid_2020a(),
        capture_output=True,
        timeout=60,
        check=False,
        cwd=Path(__file__).resolve().parents[3],
    )
    assert result.returncode == 0, result.stderr.decode()
    assert result.stdout.decode().strip() == "ZAM_Test-1_1_T-1"


def test_a_directory_is_refused_by_kind(tmp_path: Path) -> None:
    with pytest.raises(ScenarioFormatError, match="not a regular file or a pipe but a directory"):
        read(tmp_path)
