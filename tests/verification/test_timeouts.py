"""Budgets are honoured: a property that cannot be decided in time is unknown, never proved."""

from __future__ import annotations

import time

import pytest

from arbitration import TRUE, Behavior, Domain, PriorityArbitrator, integer, real
from verification import BadPropertyError, check, invariant, no_undefined_state


def _cubes() -> tuple[PriorityArbitrator, Domain]:
    x, y, z = (integer(name, low=1, high=10**6) for name in ("x", "y", "z"))
    root = PriorityArbitrator("ROOT")
    root.add(Behavior("Cube", (x * x * x + y * y * y).eq(z * z * z), command=lambda c: "cube"))
    root.add(Behavior("SafeStop", TRUE, command=lambda c: "stop"), fallback=True)
    return root, Domain([x, y, z])


def test_nonlinear_claim_with_tiny_budget_is_unknown() -> None:
    root, domain = _cubes()
    claim = invariant("no_cube", ~root.options[0].option.invocation)
    result = claim.check(root, domain, timeout_s=0.001)
    assert result.status == "unknown"
    assert "timeout" in result.explanation


def test_solver_timeout_is_reported_within_budget() -> None:
    root, domain = _cubes()
    claim = invariant("no_cube", ~root.options[0].option.invocation)
    started = time.perf_counter()
    result = claim.check(root, domain, timeout_s=0.5)
    assert time.perf_counter() - started < 5.0
    assert result.status == "unknown"


def test_tiny_budget_leaves_the_report_undecided() -> None:
    v = real("v", low=0.0, high=1.0)
    w = real("w", low=0.0, high=1.0)
    root = PriorityArbitrator("ROOT")
    root.add(Behavior("Square", (v * v - w * w * w).eq(0.5), command=lambda c: "s"))
    report = check(root, Domain([v, w]), timeout_s=0.001, k=None)
    assert {r.status for r in report.results} <= {"unknown", "counterexample"}
    assert "unknown" in {r.status for r in report.results}


def test_budget_must_be_positive() -> None:
    root, domain = _cubes()
    with pytest.raises(BadPropertyError):
        no_undefined_state(root, domain, timeout_s=0)


def test_building_the_formulas_counts_against_the_budget() -> None:
    """A budget spent while the graph's formulas are built leaves the property unknown, at once."""
    from verification.examples import synthetic

    root, domain = synthetic(300, seed=1)
    started = time.perf_counter()
    result = no_undefined_state(root, domain, timeout_s=0.001)
    assert time.perf_counter() - started < 1.0
    assert result.status == "unknown"
    assert "while building the graph's formulas" in result.explanation
