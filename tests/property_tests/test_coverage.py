"""Coverage from conditions as data: atoms both ways and MC/DC pairs are exact on a known graph."""

from __future__ import annotations

from arbitration import Behavior, PriorityArbitrator, boolean, real
from property_tests.coverage import Coverage, condition_table, coverage_of_run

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
