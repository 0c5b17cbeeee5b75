"""Every check builds its formulas in a Z3 context of its own, never in Z3's main context.

Z3 never shrinks what a context has accumulated: a long process checking graph after graph in the one
main context got slower per graph. These tests make Z3's main context unusable and run every kind of
check, so a constant, literal or solver made without its check's context fails here.
"""

from __future__ import annotations

from collections.abc import Iterator

import pytest
import z3
import z3.z3 as z3_module

from arbitration import TRUE, Behavior, Domain, PriorityArbitrator, enum, integer, real
from verification import bounded, check, invariant, no_dead_behavior, no_undefined_state, selected
from verification.compile import Compiler
from verification.examples import EXAMPLES, synthetic
from verification.fast import fresh
from verification.session import Budget, SessionPool, open_session


@pytest.fixture
def no_main_context(monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    def refuse() -> z3.Context:
        raise AssertionError("a verification call fell back to Z3's main context")

    monkeypatch.setattr(z3_module, "main_ctx", refuse)
    yield


@pytest.mark.usefixtures("no_main_context")
def test_the_examples_never_touch_the_main_context() -> None:
    for build in EXAMPLES.values():
        example = build()
        report = check(example.root, example.domain, invariants=example.invariants, steps=example.steps)
        assert report.results


@pytest.mark.usefixtures("no_main_context")
def test_synthetic_checks_and_bounded_properties_never_touch_the_main_context() -> None:
    root, domain = synthetic(60, seed=3)
    assert {r.status for r in check(root, domain).results} <= {"proved", "counterexample", "vacuous"}
    root, domain = synthetic(30, seed=3, interruptable_top=False)
    results = bounded(root, domain, 3, steps={name: 0.5 for name in domain.variables})
    assert len(results) == 3


@pytest.mark.usefixtures("no_main_context")
def test_every_variable_kind_and_a_counterexample_stay_in_their_context() -> None:
    x = real("x", low=0.0, high=1.0)
    n = integer("n", low=0, high=3)
    mode = enum("mode", ("a", "b"))
    root = PriorityArbitrator("ROOT", domain=Domain([x, n, mode]))
    root.add(Behavior("A", (x * 3 >= 1) & (n >= 1) & mode.eq("a"), command=lambda c: "a"))
    root.add(Behavior("B", x <= 0.25, command=lambda c: "b"))
    assert no_undefined_state(root).status == "counterexample"
    assert no_dead_behavior(root).status == "proved"
    claim = invariant("B below a quarter", (x <= 0.25).implies(selected("B")))
    assert claim.check(root).status == "proved"
    root.add(Behavior("SafeStop", TRUE, command=lambda c: "stop"), fallback=True)
    assert no_undefined_state(root, robust=True).status == "proved"


def test_each_check_has_its_own_context() -> None:
    root, domain = synthetic(20, seed=1)
    first, second = SessionPool(root, domain), SessionPool(root, domain)
    one, other = first.session(Budget(30)), second.session(Budget(30))
    assert one.compiler.ctx is not other.compiler.ctx
    assert one.compiler.ctx is not z3.main_ctx()
    # The robust session of a check shares the check's context (its formulas are compiled once).
    assert first.session(Budget(30), robust=True).compiler.ctx is one.compiler.ctx
    assert open_session(root, domain, Budget(30)).compiler.ctx not in (one.compiler.ctx, z3.main_ctx())


def test_connectives_refuse_an_expression_of_another_context() -> None:
    logic = fresh()
    here, elsewhere = z3.Bool("p", logic.ctx), z3.Bool("p", fresh().ctx)
    assert logic.conj([logic.true, here]) is here
    assert logic.disj([here, logic.true]) is logic.true
    assert logic.neg(logic.false) is logic.true
    for connective in (logic.conj, logic.disj):
        with pytest.raises(z3.Z3Exception, match="context"):
            connective([here, elsewhere])
    with pytest.raises(z3.Z3Exception, match="context"):
        logic.neg(elsewhere)


def test_compilers_of_one_unrolling_share_a_context() -> None:
    logic = fresh()
    x = real("x")
    early, late = Compiler([x], suffix="@0", logic=logic), Compiler([x], suffix="@1", logic=logic)
    assert early.ctx is late.ctx is logic.ctx
    solver = z3.Solver(ctx=logic.ctx)
    solver.add(early.condition(x > 1.0), late.condition(x < 0.0))
    assert solver.check() == z3.sat
    assert Compiler([x]).ctx is not logic.ctx
