"""The Z3 compiler agrees with the runtime's exact evaluation of every condition."""

from __future__ import annotations

import random
from fractions import Fraction

import z3
from hypothesis import given
from hypothesis import strategies as st

from arbitration.conditions import Condition, evaluate_unchecked
from tests.verification.graphs import DOMAIN_VARIABLES, conditions, random_situation
from verification.compile import Compiler, substitution


@given(conditions(), st.integers(0, 2**32 - 1))
def test_compiled_condition_agrees_with_exact_evaluation(condition: Condition, seed: int) -> None:
    compiler = Compiler(DOMAIN_VARIABLES)
    compiled = compiler.condition(condition)
    situation = random_situation(random.Random(seed))
    solver = z3.Solver(ctx=compiler.ctx)
    solver.add(substitution(compiler, situation))
    solver.add(compiler.type_constraints())
    expected = evaluate_unchecked(condition, situation, exact=True)
    solver.add(compiled if expected else z3.Not(compiled))
    assert solver.check() == z3.sat


def test_float_constants_enter_exactly() -> None:
    from arbitration import real

    x = real("x")
    compiler = Compiler([x])
    solver = z3.Solver(ctx=compiler.ctx)
    solver.add(compiler.condition(x.eq(0.1)))
    assert solver.check() == z3.sat
    assert compiler.values(solver.model())["x"] == Fraction(0.1)


def test_enum_values_round_trip() -> None:
    from arbitration import enum

    mode = enum("mode", ("urban", "highway"))
    compiler = Compiler([mode])
    solver = z3.Solver(ctx=compiler.ctx)
    solver.add(compiler.type_constraints())
    solver.add(compiler.condition(mode.ne("urban")))
    assert solver.check() == z3.sat
    assert compiler.values(solver.model())["mode"] == "highway"
