"""Fault campaign: mutated real CommonRoad files, read and driven for a few ticks.

Each example takes a real file of ``tests/data/commonroad`` and applies one to four mutations:
numbers scaled by up to 1e300 (or by 0, -1, 1e-300), elements dropped, duplicated or their children
reordered, ids swapped between two elements. The promise checked:

- reading raises nothing but `ScenarioFormatError`;
- `simulate` raises nothing: every failure is the run's ``error`` outcome, with a message;
- no undefined state in a world that set-up accepted (``automated_driving`` has SafeStop);
- each example stays within a time bound (Hypothesis deadline, plus an alarm that interrupts a
  hang) and a memory bound (tracemalloc peak).

15 examples by default (about 10 s); the ``thorough`` Hypothesis profile
(``HYPOTHESIS_PROFILE=thorough``) runs as many as that profile sets.
"""

from __future__ import annotations

import os
import signal
import tracemalloc
from collections.abc import Iterator
from contextlib import contextmanager
from datetime import timedelta
from functools import cache
from types import FrameType

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from lxml import etree

from behaviors.graphs import automated_driving, situation
from scenario_library import library
from scenario_library.commonroad import ScenarioFormatError, read_bytes
from simulation.closed_loop import simulate
from tests.data import commonroad_file, commonroad_files

#: Real maps with a planning problem, smallest first (Hypothesis draws small indices most often).
FILES = tuple(sorted(commonroad_files(planning_problem=True, lanelets=True), key=lambda p: p.stat().st_size))
EXAMPLES = settings().max_examples if os.environ.get("HYPOTHESIS_PROFILE") == "thorough" else 15
#: Seconds one example may take (read, set-up, a few ticks) before Hypothesis calls it too slow.
DEADLINE = 20.0
#: Seconds after which a hanging example is interrupted outright.
HANG = 60
#: Bytes of Python allocations one example may hold at its peak.
MEMORY = 400 * 2**20
SCALES = (1e300, -1e300, 1e15, 1e3, 40.0, 0.0, -1.0, 1e-300)

#: (file index, mutations) where a mutation is (kind, element choice, second choice, scale index).
Mutation = tuple[str, int, int, int]


@cache
def _source(index: int) -> bytes:
    return FILES[index].read_bytes()


def _numbers(root: etree._Element) -> list[etree._Element]:
    found = []
    for element in root.iter():
        text = (element.text or "").strip()
        if len(element) == 0 and text:
            try:
                float(text)
            except ValueError:
                continue
            found.append(element)
    return found


def mutate(data: bytes, mutations: list[Mutation]) -> bytes:
    """``data`` with each mutation applied in turn (choices taken modulo what the tree offers)."""
    root = etree.fromstring(data, etree.XMLParser(resolve_entities=False))
    for kind, first, second, scale in mutations:
        elements = [e for e in root.iter() if e is not root and isinstance(e.tag, str)]
        if kind == "scale":
            numbers = _numbers(root)
            if numbers:
                target = numbers[first % len(numbers)]
                target.text = repr(float(target.text or "0") * SCALES[scale % len(SCALES)])
        elif kind == "drop" and elements:
            target = elements[first % len(elements)]
            parent = target.getparent()
            if parent is not None:
                parent.remove(target)
        elif kind == "duplicate" and elements:
            target = elements[first % len(elements)]
            target.addnext(etree.fromstring(etree.tostring(target)))
        elif kind == "reorder" and elements:
            target = elements[first % len(elements)]
            target[:] = list(reversed(target))
        elif kind == "swap_ids":
            with_ids = [e for e in elements if e.get("id") is not None]
            if len(with_ids) >= 2:
                a, b = with_ids[first % len(with_ids)], with_ids[second % len(with_ids)]
                a_id, b_id = a.get("id"), b.get("id")
                assert a_id is not None and b_id is not None
                a.set("id", b_id)
                b.set("id", a_id)
    return etree.tostring(root)


class _Hang(Exception):
    """An example ran past `HANG` seconds."""


@contextmanager
def _hang_guard() -> Iterator[None]:
    def interrupt(signum: int, frame: FrameType | None) -> None:
        raise _Hang(f"an example ran longer than {HANG} s")

    previous = signal.signal(signal.SIGALRM, interrupt)
    signal.alarm(HANG)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def drive(data: bytes, source: str) -> str:
    """Read and drive ``data``; the outcome, or ``rejected`` for a documented reader error."""
    try:
        scenario = read_bytes(data, source=source)
    except ScenarioFormatError:
        return "rejected"
    result = simulate(scenario, automated_driving(), situation, duration=0.2, record_objects=False)
    assert result.message
    set_up = not (result.outcome == "error" and not result.ticks)
    assert not (set_up and result.outcome == "undefined_state"), result.message
    return result.outcome


mutation = st.tuples(
    st.sampled_from(["scale", "drop", "duplicate", "reorder", "swap_ids"]),
    st.integers(0, 10**6),
    st.integers(0, 10**6),
    st.integers(0, len(SCALES) - 1),
)


@pytest.mark.skipif(not FILES, reason="no CommonRoad file with a planning problem in tests/data")
@settings(
    max_examples=EXAMPLES,
    deadline=timedelta(seconds=DEADLINE),
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(st.integers(0, max(len(FILES) - 1, 0)), st.lists(mutation, min_size=1, max_size=4))
@example(0, [("scale", 0, 0, 0)])
def test_mutated_files_fail_only_in_documented_ways(index: int, mutations: list[Mutation]) -> None:
    data = mutate(_source(index), mutations)
    tracemalloc.start()
    try:
        with _hang_guard():
            drive(data, f"{FILES[index].name} mutated {mutations}")
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < MEMORY, f"peak of {peak / 2**20:.0f} MiB"


def test_the_mutations_change_the_file() -> None:
    data = commonroad_file("ZAM_Zip-2_1_T-1.xml").read_bytes()
    plain = etree.tostring(etree.fromstring(data))
    for kind in ("scale", "drop", "duplicate", "swap_ids"):
        assert mutate(data, [(kind, 7, 3, 0)]) != plain, kind


@pytest.mark.parametrize("typo", ["40000.0", "1e15", "1e300"])
def test_a_typo_in_one_lanelet_coordinate_is_driven_or_refused(typo: str) -> None:
    """The issue's reproducer: one bound coordinate of a built-in, 40.0, written as ``typo``."""
    data = library.path("cut_in").read_bytes()
    assert b"<x>40.0</x>" in data
    with _hang_guard():
        outcome = drive(data.replace(b"<x>40.0</x>", f"<x>{typo}</x>".encode(), 1), "typo")
    assert outcome in {"rejected", "error", "duration", "goal", "collision"}
