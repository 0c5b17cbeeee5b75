"""Refining real-valued Z3 models into double-valued ones, or proving none exists."""

from __future__ import annotations

import math
from fractions import Fraction

import pytest
import z3
from hypothesis import given
from hypothesis import strategies as st

from verification.compile import rational
from verification.doubles import binade, is_double, refine, refined_check

X, Y = z3.Real("x"), z3.Real("y")


def _solver(*constraints: object) -> z3.Solver:
    solver = z3.Solver()
    solver.set("timeout", 20000)
    solver.add(*constraints)
    return solver


def _value(solver: z3.Solver, constant: object) -> Fraction:
    return Fraction(solver.model().eval(constant, model_completion=True).as_fraction())


def test_no_double_strictly_between_a_double_and_its_successor() -> None:
    below = 0.3333333333333333
    solver = _solver(rational(below) < X, rational(math.nextafter(below, 1.0)) > X)
    assert solver.check() == z3.sat  # reals lie there
    above = math.nextafter(below, 1.0)
    assert refined_check(_solver(rational(below) < X, rational(above) > X), [X]) == "unsat"


def test_a_model_is_moved_onto_doubles_when_some_lie_in_the_region() -> None:
    solver = _solver(X * 3 > 1, rational(1.0000001) > X * 3)
    assert refined_check(solver, [X]) == "sat"
    value = _value(solver, X)
    assert is_double(value) and 1 < value * 3 < Fraction(1.0000001)


def test_nonlinear_without_double_solutions_is_unsat_and_with_is_sat() -> None:
    assert refined_check(_solver(X * X == 2), [X]) == "unsat"
    solver = _solver(X * Y == 2, X > 1, Y > 0)
    assert refined_check(solver, [X, Y]) == "sat"
    assert is_double(_value(solver, X)) and is_double(_value(solver, Y))


def test_a_sum_no_two_doubles_make_is_never_a_witness() -> None:
    # Doubles are dyadic rationals, so no two sum to 1/3; the refinement proves it or gives up.
    solver = _solver(z3.RealVal("1/3") == X + Y, X >= 0, Y >= 0)
    assert refined_check(solver, [X, Y]) in ("unsat", "unknown")


def test_values_beyond_the_largest_double_are_no_witness() -> None:
    solver = _solver(rational(1.7976931348623157e308) < X)
    assert refined_check(solver, [X]) == "unsat"


def test_subnormal_and_negative_regions() -> None:
    tiny = 5e-324
    solver = _solver(X > 0, rational(tiny) * 2 > X)
    assert refined_check(solver, [X]) == "sat" and _value(solver, X) == Fraction(tiny)
    solver = _solver(rational(-1 / 3) > X, rational(math.nextafter(-1 / 3, -1.0)) < X)
    assert refined_check(solver, [X]) == "unsat"


def test_assumptions_are_kept_and_the_solver_is_left_as_found() -> None:
    flag = z3.Bool("flag")
    solver = _solver(z3.Implies(flag, X * 3 == 1), X >= 0)
    assert refined_check(solver, [X], [flag]) == "unsat"  # with flag, x = 1/3: no double
    assert len(solver.assertions()) == 2
    assert refined_check(solver, [X]) == "sat"


@given(st.fractions(min_value=-1e300, max_value=1e300).filter(lambda q: q != 0))
def test_a_binade_holds_its_value_and_its_doubles_are_multiples_of_its_step(value: Fraction) -> None:
    region = binade(value)
    assert region.step is not None and region.low is not None and region.high is not None
    assert (region.low < value if region.open_low else region.low <= value) and value < region.high
    nearest = Fraction(float(value))
    if region.low < nearest < region.high:
        assert (nearest / region.step).denominator == 1


@pytest.mark.parametrize("value", [0.0, -0.0, 5e-324, 2.2250738585072014e-308, 1.0, -1.0, 0.1, 1e308])
def test_doubles_are_doubles(value: float) -> None:
    assert is_double(Fraction(value))
    assert not is_double(Fraction(value) + Fraction(1, 2**1080))


class _Forgetful:
    """A solver whose model is gone after an unsat answer, as Z3's can be."""

    def __init__(self, solver: z3.Solver) -> None:
        self.solver = solver
        self.forgotten = False

    def model(self) -> z3.ModelRef:
        if self.forgotten:
            raise z3.Z3Exception("model is not available")
        return self.solver.model()

    def push(self) -> None:
        self.solver.push()

    def pop(self) -> None:
        self.solver.pop()

    def add(self, *items: object) -> None:
        self.solver.add(*items)


def test_a_failed_pinning_to_the_nearest_doubles_still_searches_the_binades() -> None:
    """Pinning each real to its nearest double can be unsat (and leave no model); the search goes on
    from the binades read before, instead of failing for want of a model."""
    x = z3.Real("x")
    solver = _Forgetful(z3.Solver())
    solver.add(x > z3.Q(1, 3), x < z3.Q(1, 3) + z3.Q(1, 2**45))
    assert solver.solver.check() == z3.sat
    calls: list[int] = []

    def check(*assumptions: object) -> str:
        calls.append(len(assumptions))
        if len(calls) == 1 and assumptions:  # the pinning: refused, as an unlucky rounding can be
            solver.forgotten = True
            return "unsat"
        solver.forgotten = False
        answer = solver.solver.check(*assumptions)
        return "sat" if answer == z3.sat else "unsat" if answer == z3.unsat else "unknown"

    assert refine(solver, [x], check) == "sat"
    assert calls[0] == 1  # the model was not a double, and its pinning was refused
    value = solver.model()[x]
    assert is_double(Fraction(value.numerator_as_long(), value.denominator_as_long()))
