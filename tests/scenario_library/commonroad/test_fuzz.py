"""Fuzzing the reader with mutated real files: nothing but ``ScenarioFormatError`` ever escapes,
no input hangs, and whatever is accepted survives a write and a second read unchanged."""

from __future__ import annotations

import copy
import functools
import time

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from lxml import etree

from scenario_library.commonroad import ScenarioFormatError, read_bytes, to_bytes

from .support import SCENARIO_DIR

FUZZ_FILES = (
    "test_reading_all.xml",
    "2018b__test_reading_all.xml",
    "test_reading_intersection_traffic_sign.xml",
    "test_reading_obstacles.xml",
    "test_reading_planning_problem.xml",
    "test_3d_points.xml",
    "ZAM_Zip-2_1_T-1.xml",
    "ZAM_Tutorial-1_1_T-1.xml",
)
AVAILABLE = FUZZ_FILES

TIME_LIMIT = 5.0
BAD_TEXTS = (
    "nan",
    "inf",
    "-inf",
    "1e400",
    "-1",
    "0",
    "-0",
    "abc",
    "",
    " ",
    "1,5",
    "9" * 5000,
    "1e-400",
    "0x10",
    "true",
    "\u00a0",
    "same",
)


@functools.cache
def _original(name: str) -> bytes:
    return (SCENARIO_DIR / name).read_bytes()


def _parse(data: bytes) -> etree._Element:
    parser = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False)
    return etree.fromstring(data, parser)


@st.composite
def mutated_documents(draw: st.DrawFn) -> bytes:
    data = _original(draw(st.sampled_from(AVAILABLE)))
    if draw(st.integers(0, 4)) == 0:
        return data[: draw(st.integers(0, len(data)))]
    root = _parse(data)
    elements = list(root.iter())
    for _ in range(draw(st.integers(1, 4))):
        target = elements[draw(st.integers(0, len(elements) - 1))]
        parent = target.getparent()
        operation = draw(
            st.sampled_from(("delete", "duplicate", "text", "number", "reference", "id", "move", "rename"))
        )
        if operation == "delete" and parent is not None:
            parent.remove(target)
        elif operation == "duplicate" and parent is not None:
            parent.insert(parent.index(target), copy.deepcopy(target))
        elif operation == "text":
            target.text = draw(st.sampled_from(BAD_TEXTS))
        elif operation == "number":
            target.text = repr(draw(st.floats(allow_nan=True, allow_infinity=True)))
        elif operation == "reference":
            holders = [e for e in elements if e.get("ref") is not None] or [target]
            holder = holders[draw(st.integers(0, len(holders) - 1))]
            holder.set("ref", draw(st.sampled_from(("0", "-1", "x", "", "99999999"))))
        elif operation == "id":
            target.set("id", draw(st.sampled_from(("1", "0", "-7", "z", "", "100"))))
        elif operation == "move" and parent is not None:
            new_parent = elements[draw(st.integers(0, len(elements) - 1))]
            if target not in new_parent.iterancestors() and new_parent is not target:
                new_parent.append(target)
        elif operation == "rename":
            target.tag = draw(st.sampled_from(("point", "exact", "lanelet", "x", "time", "junk")))
    mutated: bytes = etree.tostring(root)
    if draw(st.integers(0, 3)) == 0:
        position = draw(st.integers(0, max(0, len(mutated) - 1)))
        mutated = mutated[:position] + bytes([draw(st.integers(0, 255))]) + mutated[position + 1 :]
    return mutated


@settings(suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(mutated_documents())
def test_reader_raises_nothing_but_format_errors_and_never_hangs(data: bytes) -> None:
    start = time.perf_counter()
    try:
        read_bytes(data, source="fuzz.xml")
    except ScenarioFormatError as error:
        assert error.path == "fuzz.xml"
        assert str(error).startswith("fuzz.xml")
    assert time.perf_counter() - start < TIME_LIMIT


@settings(suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(mutated_documents())
def test_whatever_is_accepted_round_trips(data: bytes) -> None:
    try:
        scenario = read_bytes(data, source="fuzz.xml")
    except ScenarioFormatError:
        return
    assert read_bytes(to_bytes(scenario), source="again.xml") == scenario
