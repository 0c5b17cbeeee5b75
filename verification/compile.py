"""Conditions, terms and the domain compiled to Z3: the same expression objects that run at tick time.

Reals become Z3 reals (exact rationals, never floating point), integers Z3 integers, booleans Z3
booleans and an enum the Z3 integer index of its value. Float constants enter as the exact rational the
double denotes (``0.1`` is 3602879701896397/36028797018963968, not 1/10), and the runtime evaluates
every atom exactly on those same values (:mod:`arbitration.conditions`), so both sides agree on every
double-valued situation. The reals are a superset of the doubles: ``unsat`` is a proof about doubles,
and a ``sat`` model is refined into doubles by :mod:`verification.doubles` before it is a witness.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from fractions import Fraction
from typing import Any

import z3

from arbitration.conditions import (
    And,
    Arithmetic,
    BoolConstant,
    BooleanVariable,
    Comparison,
    Condition,
    Constant,
    EnumVariable,
    Implies,
    Not,
    NumericVariable,
    Or,
    Term,
    Value,
    Variable,
)
from arbitration.domain import Domain
from verification.claims import SelectionAtom
from verification.doubles import is_double
from verification.errors import UnsupportedExpressionError
from verification.fast import Logic, fresh

__all__ = [
    "AtomHook",
    "Compiler",
    "exact",
    "python_value",
    "rational",
    "substitution",
    "z3_fraction",
]

AtomHook = Callable[[SelectionAtom], Any]


def exact(value: float | int | Fraction) -> Fraction:
    """The exact rational a Python number denotes."""
    return value if isinstance(value, Fraction) else Fraction(value)


def rational(value: float | int | Fraction, ctx: Any = None) -> Any:
    """A Z3 real literal equal to ``value`` exactly, in ``ctx`` (Z3's main context when None)."""
    q = exact(value)
    text = f"{q.numerator}/{q.denominator}" if q.denominator != 1 else str(q.numerator)
    return z3.RealVal(text, ctx)


class Compiler:
    """Compiles expressions over one copy of the situation variables (``suffix`` tells copies apart).

    One compiler per tick of a bounded unrolling; the variable objects are shared, the Z3 constants not.
    Everything is built in ``logic``'s Z3 context (by default a fresh one): the compilers of one check
    share one.
    """

    def __init__(
        self, variables: Iterable[Variable] = (), suffix: str = "", logic: Logic | None = None
    ) -> None:
        self.logic = fresh() if logic is None else logic
        self.ctx = self.logic.ctx
        self.suffix = suffix
        self.declared: dict[str, Variable] = {}
        self.constants: dict[str, Any] = {}
        self._cache: dict[Condition, Any] = {}
        for variable in variables:
            self.variable(variable)

    # ---------------------------------------------------------------------------------------------
    # Variables

    def variable(self, variable: Variable) -> Any:
        """The Z3 constant of ``variable`` (created on first use)."""
        known = self.constants.get(variable.name)
        if known is not None:
            return known
        name = variable.name + self.suffix
        if isinstance(variable, BooleanVariable):
            constant = z3.Bool(name, self.ctx)
        elif isinstance(variable, EnumVariable) or variable.kind == "int":
            constant = z3.Int(name, self.ctx)
        else:
            constant = z3.Real(name, self.ctx)
        self.declared[variable.name] = variable
        self.constants[variable.name] = constant
        return constant

    def type_constraints(self) -> list[Any]:
        """What the encoding itself needs: every enum index names one of its values."""
        found = []
        for name, variable in self.declared.items():
            if isinstance(variable, EnumVariable):
                index = self.constants[name]
                found.append(z3.And(index >= 0, index < len(variable.values)))
        return found

    # ---------------------------------------------------------------------------------------------
    # Terms and conditions

    def term(self, term: Term) -> Any:
        """A Z3 arithmetic expression for a numeric term."""
        if isinstance(term, NumericVariable):
            return self.variable(term)
        if isinstance(term, Constant):
            value = term.value
            if isinstance(value, bool | str):
                raise UnsupportedExpressionError(f"constant {value!r} is not a number in {term}")
            if isinstance(value, int):
                return z3.IntVal(value, self.ctx)
            return rational(value, self.ctx)
        if isinstance(term, Arithmetic):
            return term.combine(self.term(term.left), self.term(term.right))
        raise UnsupportedExpressionError(f"cannot compile term {term!r} to Z3")

    def condition(self, condition: Condition, atoms: AtomHook | None = None) -> Any:
        """A Z3 boolean for ``condition``; selection atoms are resolved through ``atoms``."""
        if atoms is None:
            cached = self._cache.get(condition)
            if cached is None:
                cached = self._cache[condition] = self._condition(condition, None)
            return cached
        return self._condition(condition, atoms)

    def _condition(self, node: Condition, atoms: AtomHook | None) -> Any:
        logic = self.logic
        if isinstance(node, SelectionAtom):
            if atoms is None:
                raise UnsupportedExpressionError(
                    f"{node.name} describes the selection and can only be used in claims"
                )
            return atoms(node)
        if isinstance(node, BooleanVariable):
            return self.variable(node)
        if isinstance(node, BoolConstant):
            return logic.true if node.value else logic.false
        if isinstance(node, Comparison):
            return self._comparison(node)
        if isinstance(node, And):
            return logic.conj([self.condition(item, atoms) for item in node.items])
        if isinstance(node, Or):
            return logic.disj([self.condition(item, atoms) for item in node.items])
        if isinstance(node, Not):
            return logic.neg(self.condition(node.item, atoms))
        if isinstance(node, Implies):
            antecedent = logic.neg(self.condition(node.antecedent, atoms))
            return logic.disj([antecedent, self.condition(node.consequent, atoms)])
        raise UnsupportedExpressionError(f"cannot compile condition {node!r} to Z3")

    def _comparison(self, node: Comparison) -> Any:
        left, right = node.left, node.right
        if isinstance(left, EnumVariable) or isinstance(right, EnumVariable):
            return self._enum_comparison(node)
        return node.decide(self.term(left), self.term(right))

    def _enum_comparison(self, node: Comparison) -> Any:
        enum_side = node.left if isinstance(node.left, EnumVariable) else node.right
        other = node.right if enum_side is node.left else node.left
        assert isinstance(enum_side, EnumVariable)
        index = self.variable(enum_side)
        if isinstance(other, EnumVariable):
            equal = index == self.variable(other)
        elif isinstance(other, Constant) and isinstance(other.value, str):
            known = other.value in enum_side.values
            equal = index == enum_side.values.index(other.value) if known else self.logic.false
        else:
            raise UnsupportedExpressionError(f"cannot compare enum {enum_side.name!r} with {other}")
        if node.op == "==":
            return equal
        if node.op == "!=":
            return self.logic.neg(equal)
        raise UnsupportedExpressionError(f"enum {enum_side.name!r} only supports == and != in {node}")

    # ---------------------------------------------------------------------------------------------
    # The domain

    def domain(self, domain: Domain) -> list[tuple[str, Any]]:
        """Every bound and assumption of ``domain`` with its printed form, for tracked assertions."""
        for variable in domain.variables.values():
            self.variable(variable)
        return [(str(condition), self.condition(condition)) for condition in domain.all_assumptions()]

    # ---------------------------------------------------------------------------------------------
    # Models back to values

    def values(self, model: Any, names: Iterable[str] | None = None) -> dict[str, Value | Fraction]:
        """The situation a Z3 model describes: every (or every named) variable a Python value."""
        chosen = self.declared if names is None else {name: self.declared[name] for name in names}
        return {
            name: python_value(variable, model.eval(self.constants[name], model_completion=True))
            for name, variable in chosen.items()
        }


def python_value(variable: Variable, value: Any) -> Value | Fraction:
    """A Z3 model value as the Python value the runtime sees.

    A real is the float it equals; a real no double equals (a model not refined into doubles) stays
    an exact Fraction, which :func:`verification.counterexample.runtime_typed` flags.
    """
    if isinstance(variable, BooleanVariable):
        return bool(z3.is_true(value))
    if isinstance(variable, EnumVariable):
        index = value.as_long()
        return variable.values[index] if 0 <= index < len(variable.values) else variable.values[0]
    if variable.kind == "int":
        return int(value.as_long())
    exact = z3_fraction(value)
    return float(exact) if is_double(exact) else exact


def z3_fraction(value: Any) -> Fraction:
    """A Z3 numeral as an exact Fraction (algebraic numbers are approximated to 1e-20)."""
    if z3.is_int_value(value):
        return Fraction(value.as_long())
    if z3.is_rational_value(value):
        return Fraction(value.numerator_as_long(), value.denominator_as_long())
    if z3.is_algebraic_value(value):
        approx = value.approx(20)
        return Fraction(approx.numerator_as_long(), approx.denominator_as_long())
    raise UnsupportedExpressionError(f"Z3 returned a non-numeral value {value}")


def substitution(compiler: Compiler, values: Mapping[str, Value | Fraction]) -> list[Any]:
    """Equalities fixing the compiler's variables to ``values`` (used to pin a model to float values)."""
    pinned = []
    for name, value in values.items():
        variable = compiler.declared.get(name)
        if variable is None:
            continue
        constant = compiler.constants[name]
        if isinstance(variable, BooleanVariable):
            pinned.append(constant == z3.BoolVal(bool(value), compiler.ctx))
        elif isinstance(variable, EnumVariable):
            pinned.append(constant == variable.values.index(str(value)))
        elif variable.kind == "int":
            pinned.append(constant == int(value))
        else:
            pinned.append(constant == rational(value, compiler.ctx))  # type: ignore[arg-type]
    return pinned
