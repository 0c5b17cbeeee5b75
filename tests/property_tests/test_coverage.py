"""Coverage from conditions as data: atoms both ways and MC/DC pairs are exact on a known graph."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from arbitration import Behavior, PriorityArbitrator, Situation, boolean, enum, real
from property_tests.coverage import Coverage, _reference_vectors, _Scanner, condition_table, coverage_of_run

A, B = boolean("a"), boolean("b")
X = real("x", low=0.0, high=10.0)


def graph() -> PriorityArbitrator:
    root = PriorityArbitrator("ROOT")
    root.add(Behavior("Both", invocation=A & B, command=lambda _: "both"))
    root.add(Behavior("Far", invocation=X > 5.0, command=lambda _: "far"))
    root.add(Behavior("Stop", invocation=True, command=lambda _: "stop"), fallback=True)
    return root


def run(situations: list[dict[str, object]]) -> Coverage:
    root = graph()
    paths = [root.tick(s).path for s in situations]
    return coverage_of_run(graph(), paths, situations, cell=(0, 1))


def test_leaves_switches_and_cells() -> None:
    coverage = run([{"a": True, "b": True, "x": 1.0}, {"a": False, "b": True, "x": 7.0}])
    assert coverage.leaves == {"Both", "Far"}
    assert coverage.switches == {("Both", "Far")}
    assert coverage.cells == {(0, 1)}
    assert set(condition_table(graph())) >= {"Both.invocation", "Both.commitment", "Far.invocation"}


def test_mcdc_pairs_need_a_unique_cause() -> None:
    partial = run([{"a": True, "b": True, "x": 1.0}, {"a": False, "b": False, "x": 1.0}])
    pairs = partial.mcdc_pairs()["Both.invocation"]
    assert pairs == {"a": None, "b": None}, "both atoms changed at once: no unique cause shown"
    full = run(
        [
            {"a": True, "b": True, "x": 1.0},
            {"a": False, "b": True, "x": 1.0},
            {"a": True, "b": False, "x": 1.0},
        ]
    )
    pairs = full.mcdc_pairs()["Both.invocation"]
    assert pairs["a"] == ((False, True), (True, True))
    assert pairs["b"] == ((True, False), (True, True))


def test_atoms_seen_both_ways_and_the_summary() -> None:
    coverage = run([{"a": True, "b": True, "x": 1.0}, {"a": False, "b": True, "x": 9.0}])
    outcomes = coverage.atom_outcomes()
    assert outcomes["Both.invocation[a]"] == (True, True)
    assert outcomes["Both.invocation[b]"] == (True, False)
    summary = coverage.summary(graph())
    assert summary["leaves"]["missing"] == ["Stop"]
    assert summary["mcdc"]["shown"] >= 2


def test_coverage_merges_and_survives_json() -> None:
    one = run([{"a": True, "b": True, "x": 1.0}])
    two = run([{"a": False, "b": True, "x": 1.0}])
    merged = one.merge(two)
    assert merged.mcdc_pairs()["Both.invocation"]["a"] is not None
    assert Coverage.from_dict(merged.to_dict()).to_dict() == merged.to_dict()


# --- the generated scan agrees with the plain per-condition evaluation -------------------------------

Y = real("y", low=0.0, high=10.0)
MODE = enum("mode", ("slow", "fast"))


def wide_graph() -> PriorityArbitrator:
    """Conditions with booleans, comparisons, arithmetic, an enum and a commitment."""
    root = PriorityArbitrator("ROOT")
    root.add(Behavior("Both", invocation=A & B, commitment=~A | (X < 2.0), command=lambda _: "both"))
    root.add(Behavior("Sum", invocation=(X + 0.1 * Y > 3.0) & (MODE == "fast"), command=lambda _: "sum"))
    root.add(Behavior("Far", invocation=(X > 5.0) | B, command=lambda _: "far"))
    root.add(Behavior("Stop", invocation=True, command=lambda _: "stop"), fallback=True)
    return root


def agree(root: PriorityArbitrator, situation: Mapping[str, object]) -> None:
    """The scan gives the reference's vectors, or hands the situation to it exactly when the reference
    skips a condition."""
    table = condition_table(root)
    atoms = {key: condition.atoms() for key, condition in table.items()}
    reference = _reference_vectors(table, atoms, situation)
    fast = _Scanner(table, atoms).vectors(situation)
    if fast is None:
        assert len(reference) < len(table), situation
    else:
        assert fast == reference, situation


ODD_VALUES = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-3, 12),
    st.booleans(),
    st.sampled_from(["slow", "fast", "other"]),
    st.floats(-1.0, 11.0).map(np.float64),
    st.booleans().map(np.bool_),
)
"""Any value, fitting its variable or not."""


@st.composite
def situations(draw: st.DrawFn) -> dict[str, object]:
    """Well-typed values (numpy scalars and non-finite numbers among them), then perhaps one variable
    replaced by any value or left out."""
    special = st.sampled_from([math.nan, math.inf, 2.0, 5.0])
    number = st.one_of(st.floats(-1.0, 11.0), special, st.integers(0, 9))
    truth = st.one_of(st.booleans(), st.booleans().map(np.bool_))
    values: dict[str, object] = {
        "a": draw(truth),
        "b": draw(truth),
        "x": draw(st.one_of(number, number.map(np.float64))),
        "y": draw(number),
        "mode": draw(st.sampled_from(["slow", "fast"])),
    }
    change = draw(st.sampled_from([None, None, "a", "b", "x", "y", "mode"]))
    if change is not None:
        if draw(st.booleans()):
            values[change] = draw(ODD_VALUES)
        else:
            del values[change]
    return values


@given(situations())
def test_scan_agrees_with_the_reference_on_any_values(values: dict[str, object]) -> None:
    agree(wide_graph(), values)
    agree(wide_graph(), Situation.plain(values))


def test_scan_agrees_on_driving_situations() -> None:
    """The full graph on situations of a closed-loop run, and on those broken one variable at a time."""
    from behaviors.graphs import automated_driving, situation
    from scenario_library import library
    from simulation import simulate

    root = automated_driving()
    run = simulate(library.load("cut_in"), automated_driving(), situation, duration=3.0, record_objects=False)
    seen = [t.situation for t in run.ticks if t.situation is not None]
    assert seen
    for s in seen[::5]:
        agree(root, s)
    values = dict(seen[-1])
    names = sorted(values)
    for name in names[::7]:
        for broken in (math.nan, "text", np.float64(1.5)):
            agree(root, {**values, name: broken})
        agree(root, {k: v for k, v in values.items() if k != name})
    paths = [t.path for t in run.ticks]
    situations = [t.situation for t in run.ticks]
    fast = coverage_of_run(root, paths, situations, cell=(1,))
    table = condition_table(root)
    atoms = {key: condition.atoms() for key, condition in table.items()}
    expected: dict[str, set[tuple[tuple[bool, ...], bool]]] = {}
    for s in situations:
        if s is not None:
            for key, vector, outcome in _reference_vectors(table, atoms, s):
                expected.setdefault(key, set()).add((vector, outcome))
    assert fast.vectors == expected
