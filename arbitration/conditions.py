"""Conditions as data: typed situation variables and the expressions built from them.

The same expression object is evaluated at run time on a tick's :class:`~arbitration.situation.Situation`
and compiled to Z3 by :mod:`verification`, so what is proven is exactly what runs. Expressions are small
immutable trees with structural equality and hashing; ``==`` compares structure, so comparisons of values
are written ``x.eq(y)`` and ``x.ne(y)``.

One arithmetic
--------------
A condition means the same at run time as in the Z3 model, on every input the runtime can receive:

- A real variable's value is a double (an ``int`` is accepted too), an integer's an ``int``, a boolean's a
  ``bool``, an enum's one of its names; numpy scalars are converted to these at the situation boundary.
- Every number stands for its *exact* rational value: a double's exact binary value, an ``int`` itself,
  a float literal such as ``0.1`` the exact value of the double ``0.1`` (0.1000000000000000055...), not
  the decimal 1/10. Arithmetic (``+ - *``) and comparisons are exact on these values, as in Z3's reals:
  ``x + y >= 0.30000000000000004`` is false for ``x = 0.1, y = 0.2`` although the doubles' rounded sum
  equals the right-hand side.
- Atoms without arithmetic are Python comparisons of doubles and ints, which are exact already. An
  arithmetic atom is first decided in doubles with a forward error bound (:mod:`arbitration._filter`),
  and only when its value lies within the bound of the boundary with exact ``Fraction`` arithmetic.
- A NaN or infinite input lies outside every domain (the domain bounds exclude it, so the monitor
  reports it); an atom reading one is evaluated in IEEE 754 doubles, where every ordering with NaN is
  false.

Examples
--------
>>> v = real("ego.velocity", unit="m/s", low=0.0, high=60.0)
>>> d = real("parking.distance", unit="m", low=0.0)
>>> near = (v < 1.0) & (d < 30.0)
>>> str(near)
'ego.velocity < 1.0 & parking.distance < 30.0'
>>> near.evaluate({"ego.velocity": 0.5, "parking.distance": 12.0})
True
"""

from __future__ import annotations

import math
import numbers
import sys
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache
from types import CodeType, MappingProxyType
from typing import Any, Literal, NoReturn, TypeAlias

from arbitration import _filter
from arbitration.errors import ExpressionError, MissingVariableError, VariableTypeError

__all__ = [
    "FALSE",
    "TRUE",
    "And",
    "Arithmetic",
    "ArithmeticOp",
    "Atom",
    "BoolConstant",
    "BooleanVariable",
    "Comparison",
    "ComparisonOp",
    "CompiledCheck",
    "CompiledCondition",
    "CompiledScan",
    "CompiledTerm",
    "Condition",
    "Constant",
    "EnumVariable",
    "Explanation",
    "Implies",
    "Kind",
    "Not",
    "Number",
    "NumericVariable",
    "Or",
    "Term",
    "Value",
    "Variable",
    "all_of",
    "any_of",
    "as_condition",
    "as_term",
    "boolean",
    "check_value",
    "check_values",
    "compile_check",
    "compile_condition",
    "compile_scan",
    "compile_term",
    "double_value",
    "enum",
    "evaluate_term",
    "evaluate_unchecked",
    "exact_comparison",
    "exact_term",
    "exact_value",
    "integer",
    "plain",
    "plain_values",
    "real",
    "variables_of",
]

Value: TypeAlias = bool | int | float | str
Number: TypeAlias = int | float
Kind: TypeAlias = Literal["real", "int", "bool", "enum"]
ComparisonOp: TypeAlias = Literal["<", "<=", ">", ">=", "==", "!="]
ArithmeticOp: TypeAlias = Literal["+", "-", "*"]

# Printing precedence: a child binding weaker than its parent is parenthesised.
_IMPLIES, _OR, _AND, _NOT, _COMPARE, _ADD, _MUL, _ATOM = range(1, 9)


class Term:
    """A numeric or enumerated value read from the situation: variables, constants and arithmetic."""

    __slots__ = ()

    def _compare(self, op: ComparisonOp, other: object) -> Comparison:
        right = as_term(other)
        _check_comparable(op, self, right)
        return Comparison(op, self, right)

    def __lt__(self, other: object) -> Comparison:
        return self._compare("<", other)

    def __le__(self, other: object) -> Comparison:
        return self._compare("<=", other)

    def __gt__(self, other: object) -> Comparison:
        return self._compare(">", other)

    def __ge__(self, other: object) -> Comparison:
        return self._compare(">=", other)

    def eq(self, other: object) -> Comparison:
        """The condition ``self == other`` (``==`` itself compares expressions structurally)."""
        return self._compare("==", other)

    def ne(self, other: object) -> Comparison:
        """The condition ``self != other``."""
        return self._compare("!=", other)

    def _arith(self, op: ArithmeticOp, left: object, right: object) -> Arithmetic:
        lhs, rhs = as_term(left), as_term(right)
        for side in (lhs, rhs):
            if not _is_numeric(side):
                raise ExpressionError(f"arithmetic {op!r} needs numeric operands, got {side}")
        return Arithmetic(op, lhs, rhs)

    def __add__(self, other: object) -> Arithmetic:
        return self._arith("+", self, other)

    def __radd__(self, other: object) -> Arithmetic:
        return self._arith("+", other, self)

    def __sub__(self, other: object) -> Arithmetic:
        return self._arith("-", self, other)

    def __rsub__(self, other: object) -> Arithmetic:
        return self._arith("-", other, self)

    def __mul__(self, other: object) -> Arithmetic:
        return self._arith("*", self, other)

    def __rmul__(self, other: object) -> Arithmetic:
        return self._arith("*", other, self)

    def __neg__(self) -> Arithmetic:
        return self._arith("-", Constant(0), self)

    def __str__(self) -> str:
        return _format(self)

    def __repr__(self) -> str:
        return _code(self)


class Condition:
    """A boolean expression over situation variables: the invocation and commitment conditions."""

    __slots__ = ()

    def __and__(self, other: object) -> Condition:
        return all_of(self, as_condition(other))

    def __rand__(self, other: object) -> Condition:
        return all_of(as_condition(other), self)

    def __or__(self, other: object) -> Condition:
        return any_of(self, as_condition(other))

    def __ror__(self, other: object) -> Condition:
        return any_of(as_condition(other), self)

    def __invert__(self) -> Condition:
        return Not(self)

    def implies(self, other: object) -> Condition:
        """The condition ``self -> other``."""
        return Implies(self, as_condition(other))

    def __bool__(self) -> bool:
        raise ExpressionError(
            f"the truth of {self} depends on the situation: combine conditions with & | ~, "
            "not with and/or/not, and evaluate them with .evaluate(situation)"
        )

    def __str__(self) -> str:
        return _format(self)

    def __repr__(self) -> str:
        return _code(self)

    def variables(self) -> tuple[Variable, ...]:
        """Every variable the condition reads, once each, in order of appearance."""
        return _variables_of(self)

    def atoms(self) -> tuple[Atom, ...]:
        """The comparisons and boolean variables the condition is made of, once each, in order."""
        return _atoms_of(self)

    def evaluate(self, situation: Mapping[str, Value], *, exact: bool = True) -> bool:
        """The condition's truth on ``situation``, exactly as a tick and the Z3 model read it.

        Every variable read is checked first: a missing one raises :class:`MissingVariableError`, a value
        of the wrong type :class:`VariableTypeError`. ``exact=False`` gives the plain IEEE 754 double
        reading instead, which is not what the runtime does (kept to show where the two differ).
        """
        values = _raw_values(situation)
        check_values(self.variables(), values)
        if not exact:
            return _eval_condition(self, values, exact=False)
        return compile_condition(self)(values)

    def explain(self, situation: Mapping[str, Value]) -> Explanation:
        """Which atoms held on ``situation`` and the overall truth, for traces and reports."""
        values = _raw_values(situation)
        check_values(self.variables(), values)
        held = tuple((atom, _eval_condition(atom, values, exact=True)) for atom in self.atoms())
        return Explanation(self, _eval_condition(self, values, exact=True), held)


# --------------------------------------------------------------------------------------------------
# Variables


@dataclass(frozen=True, slots=True)
class NumericVariable(Term):
    """A real or integer situation variable with a unit and optional bounds."""

    name: str
    kind: Literal["real", "int"] = "real"
    unit: str = ""
    low: Number | None = None
    high: Number | None = None
    description: str = ""

    def __repr__(self) -> str:
        maker = "real" if self.kind == "real" else "integer"
        extra = _kwargs(unit=self.unit, low=self.low, high=self.high, description=self.description)
        return f"{maker}({self.name!r}{extra})"

    @property
    def values(self) -> tuple[str, ...]:
        return ()


class _Unbounded:
    """The unit and bounds of a variable that has neither (enumerated and boolean variables)."""

    __slots__ = ()

    @property
    def unit(self) -> str:
        return ""

    @property
    def low(self) -> None:
        return None

    @property
    def high(self) -> None:
        return None


@dataclass(frozen=True, slots=True)
class EnumVariable(_Unbounded, Term):
    """A situation variable taking one of a fixed set of named values."""

    name: str
    values: tuple[str, ...]
    description: str = ""

    kind: Literal["enum"] = "enum"

    def __repr__(self) -> str:
        return f"enum({self.name!r}, {self.values!r}{_kwargs(description=self.description)})"


@dataclass(frozen=True, slots=True)
class BooleanVariable(_Unbounded, Condition):
    """A boolean situation variable; it is itself a condition."""

    name: str
    description: str = ""

    kind: Literal["bool"] = "bool"

    def __repr__(self) -> str:
        return f"boolean({self.name!r}{_kwargs(description=self.description)})"

    @property
    def values(self) -> tuple[str, ...]:
        return ()


Variable: TypeAlias = NumericVariable | EnumVariable | BooleanVariable


def _check_name(name: str) -> None:
    if not isinstance(name, str) or not name.strip():
        raise ExpressionError(f"a variable needs a non-empty name, got {name!r}")


def _check_bounds(name: str, low: Number | None, high: Number | None) -> None:
    for label, bound in (("low", low), ("high", high)):
        if bound is not None and (isinstance(bound, bool) or not math.isfinite(bound)):
            raise ExpressionError(f"variable {name!r}: {label} bound must be a finite number, got {bound!r}")
    if low is not None and high is not None and low > high:
        raise ExpressionError(f"variable {name!r}: low bound {low} exceeds high bound {high}")


def real(
    name: str,
    unit: str = "",
    low: Number | None = None,
    high: Number | None = None,
    description: str = "",
) -> NumericVariable:
    """A real-valued situation variable (SI unit, optional bounds that count as domain assumptions)."""
    _check_name(name)
    _check_bounds(name, low, high)
    return NumericVariable(name, "real", unit, low, high, description)


def integer(
    name: str,
    unit: str = "",
    low: int | None = None,
    high: int | None = None,
    description: str = "",
) -> NumericVariable:
    """An integer situation variable, e.g. ``route.lane_changes_needed``."""
    _check_name(name)
    _check_bounds(name, low, high)
    for bound in (low, high):
        if bound is not None and not isinstance(bound, int):
            raise ExpressionError(f"integer variable {name!r} needs integer bounds, got {bound!r}")
    return NumericVariable(name, "int", unit, low, high, description)


def boolean(name: str, description: str = "") -> BooleanVariable:
    """A boolean situation variable, e.g. ``collision.imminent``."""
    _check_name(name)
    return BooleanVariable(name, description)


def enum(name: str, values: Iterable[str], description: str = "") -> EnumVariable:
    """A variable taking one of ``values``, e.g. ``ego.area`` in ``("urban", "highway", "parking")``."""
    _check_name(name)
    items = tuple(values)
    if not items:
        raise ExpressionError(f"enum variable {name!r} needs at least one value")
    if any(not isinstance(item, str) or not item for item in items):
        raise ExpressionError(f"enum variable {name!r}: values must be non-empty strings, got {items!r}")
    if len(set(items)) != len(items):
        raise ExpressionError(f"enum variable {name!r}: values must be distinct, got {items!r}")
    return EnumVariable(name, items, description)


# --------------------------------------------------------------------------------------------------
# Terms and conditions


@dataclass(frozen=True, slots=True)
class Constant(Term):
    """A literal number, or an enumerated value's name when compared with an enum variable."""

    value: Value

    def __repr__(self) -> str:
        return f"Constant({self.value!r})"


@dataclass(frozen=True, slots=True, repr=False)
class Arithmetic(Term):
    """``left op right`` for ``op`` in ``+ - *``."""

    op: ArithmeticOp
    left: Term
    right: Term

    def combine(self, left: Any, right: Any) -> Any:
        """``left op right`` on already evaluated operands: doubles, Fractions or Z3 terms alike, so
        the runtime and the prover share one reading of ``op``."""
        if self.op == "+":
            return left + right
        if self.op == "-":
            return left - right
        return left * right


@dataclass(frozen=True, slots=True, repr=False)
class Comparison(Condition):
    """``left op right``: an atom of a condition."""

    op: ComparisonOp
    left: Term
    right: Term

    def decide(self, lhs: Any, rhs: Any) -> Any:
        """``lhs op rhs`` on already evaluated sides: doubles, Fractions, enumerated values or Z3 terms
        alike, so the runtime and the prover share one reading of ``op``."""
        op = self.op
        if op == "<":
            return lhs < rhs
        if op == "<=":
            return lhs <= rhs
        if op == ">":
            return lhs > rhs
        if op == ">=":
            return lhs >= rhs
        if op == "==":
            return lhs == rhs
        return lhs != rhs


@dataclass(frozen=True, slots=True)
class BoolConstant(Condition):
    """The constant condition ``true`` or ``false`` (e.g. SafeStop's invocation)."""

    value: bool

    def __repr__(self) -> str:
        return "TRUE" if self.value else "FALSE"


@dataclass(frozen=True, slots=True, repr=False)
class And(Condition):
    """All of ``items`` hold."""

    items: tuple[Condition, ...]


@dataclass(frozen=True, slots=True, repr=False)
class Or(Condition):
    """At least one of ``items`` holds."""

    items: tuple[Condition, ...]


@dataclass(frozen=True, slots=True, repr=False)
class Not(Condition):
    """``item`` does not hold."""

    item: Condition


@dataclass(frozen=True, slots=True, repr=False)
class Implies(Condition):
    """If ``antecedent`` holds, so does ``consequent``."""

    antecedent: Condition
    consequent: Condition


Atom: TypeAlias = Comparison | BooleanVariable

TRUE = BoolConstant(True)
FALSE = BoolConstant(False)


@dataclass(frozen=True, slots=True)
class Explanation:
    """A condition's truth on one situation and the truth of each of its atoms."""

    condition: Condition
    value: bool
    atoms: tuple[tuple[Atom, bool], ...]

    def held(self) -> tuple[Atom, ...]:
        """The atoms that were true."""
        return tuple(atom for atom, value in self.atoms if value)

    def failed(self) -> tuple[Atom, ...]:
        """The atoms that were false."""
        return tuple(atom for atom, value in self.atoms if not value)

    def __str__(self) -> str:
        parts = ", ".join(f"{atom} [{'held' if value else 'failed'}]" for atom, value in self.atoms)
        return f"{self.condition} is {str(self.value).lower()}: {parts}"


def as_term(value: object) -> Term:
    """``value`` as a term: terms pass through, numbers and strings become constants."""
    if isinstance(value, Term):
        return value
    if isinstance(value, bool):
        raise ExpressionError(f"a boolean {value!r} is not a term; use TRUE/FALSE in conditions")
    if isinstance(value, numbers.Real):
        number = float(value) if not isinstance(value, numbers.Integral) else int(value)
        if isinstance(number, float) and not math.isfinite(number):
            raise ExpressionError(f"constant {value!r} is not finite")
        return Constant(number)
    if isinstance(value, str):
        return Constant(value)
    raise ExpressionError(f"cannot use {value!r} of type {type(value).__name__} in a condition")


def as_condition(value: object) -> Condition:
    """``value`` as a condition: conditions pass through, Python booleans become TRUE/FALSE."""
    if isinstance(value, Condition):
        return value
    if isinstance(value, bool):
        return TRUE if value else FALSE
    raise ExpressionError(f"cannot use {value!r} of type {type(value).__name__} as a condition")


def all_of(*conditions: Condition) -> Condition:
    """The conjunction, flattened (``all_of()`` is TRUE)."""
    items: list[Condition] = []
    for condition in conditions:
        items.extend(condition.items if isinstance(condition, And) else (as_condition(condition),))
    if not items:
        return TRUE
    return items[0] if len(items) == 1 else And(tuple(items))


def any_of(*conditions: Condition) -> Condition:
    """The disjunction, flattened (``any_of()`` is FALSE)."""
    items: list[Condition] = []
    for condition in conditions:
        items.extend(condition.items if isinstance(condition, Or) else (as_condition(condition),))
    if not items:
        return FALSE
    return items[0] if len(items) == 1 else Or(tuple(items))


def _is_numeric(term: Term) -> bool:
    if isinstance(term, NumericVariable | Arithmetic):
        return True
    return isinstance(term, Constant) and not isinstance(term.value, str)


def _check_comparable(op: ComparisonOp, left: Term, right: Term) -> None:
    enums = [side for side in (left, right) if isinstance(side, EnumVariable)]
    if not enums:
        if not (_is_numeric(left) and _is_numeric(right)):
            raise ExpressionError(f"cannot compare {left} {op} {right}: both sides must be numeric")
        return
    if op not in ("==", "!="):
        raise ExpressionError(f"enum variable {enums[0].name!r} only supports .eq() and .ne(), not {op}")
    other = right if left is enums[0] else left
    if isinstance(other, EnumVariable):
        if other.values != enums[0].values:
            raise ExpressionError(
                f"enum variables {enums[0].name!r} and {other.name!r} have different values"
            )
        return
    if not isinstance(other, Constant) or other.value not in enums[0].values:
        raise ExpressionError(
            f"enum variable {enums[0].name!r} can only be compared with one of {enums[0].values!r}, "
            f"got {other}"
        )


# --------------------------------------------------------------------------------------------------
# Structure


def _children(node: Term | Condition) -> tuple[Term | Condition, ...]:
    if isinstance(node, And | Or):
        return node.items
    if isinstance(node, Not):
        return (node.item,)
    if isinstance(node, Implies):
        return (node.antecedent, node.consequent)
    if isinstance(node, Comparison | Arithmetic):
        return (node.left, node.right)
    return ()


@lru_cache(maxsize=8192)
def _variables_of(node: Condition | Term) -> tuple[Variable, ...]:
    found: dict[str, Variable] = {}
    stack: list[Term | Condition] = [node]
    while stack:
        current = stack.pop()
        if isinstance(current, NumericVariable | EnumVariable | BooleanVariable):
            found.setdefault(current.name, current)
        stack.extend(reversed(_children(current)))
    return tuple(found.values())


@lru_cache(maxsize=8192)
def _atoms_of(node: Condition) -> tuple[Atom, ...]:
    found: dict[Atom, None] = {}
    stack: list[Term | Condition] = [node]
    while stack:
        current = stack.pop()
        if isinstance(current, Comparison | BooleanVariable):
            found.setdefault(current, None)
        elif isinstance(current, Condition):
            stack.extend(reversed(_children(current)))
    return tuple(found)


def variables_of(condition: Condition | Term) -> tuple[Variable, ...]:
    """Every variable ``condition`` (or a term) reads, once each, in order of appearance."""
    return _variables_of(condition)


# --------------------------------------------------------------------------------------------------
# Printing


def _precedence(node: Term | Condition) -> int:
    if isinstance(node, Implies):
        return _IMPLIES
    if isinstance(node, Or):
        return _OR
    if isinstance(node, And):
        return _AND
    if isinstance(node, Not):
        return _NOT
    if isinstance(node, Comparison):
        return _COMPARE
    if isinstance(node, Arithmetic):
        return _ADD if node.op in "+-" else _MUL
    return _ATOM


def _format_child(child: Term | Condition, parent: int, *, strict: bool = False) -> str:
    text = _format(child)
    level = _precedence(child)
    # And inside Or (and vice versa) is parenthesised for the reader although precedence would allow it.
    mixed = parent == _OR and level == _AND
    if level < parent or (strict and level == parent) or mixed:
        return f"({text})"
    return text


def _format(node: Term | Condition) -> str:
    if isinstance(node, NumericVariable | EnumVariable | BooleanVariable):
        return node.name
    if isinstance(node, Constant):
        return repr(node.value)
    if isinstance(node, BoolConstant):
        return "true" if node.value else "false"
    if isinstance(node, Arithmetic):
        level = _precedence(node)
        left = _format_child(node.left, level)
        right = _format_child(node.right, level, strict=node.op == "-")
        return f"{left} {node.op} {right}"
    if isinstance(node, Comparison):
        return f"{_format_child(node.left, _ADD)} {node.op} {_format_child(node.right, _ADD)}"
    if isinstance(node, And):
        return " & ".join(_format_child(item, _AND) for item in node.items)
    if isinstance(node, Or):
        return " | ".join(_format_child(item, _OR) for item in node.items)
    if isinstance(node, Not):
        return f"~{_format_child(node.item, _ATOM)}"
    if isinstance(node, Implies):
        antecedent = _format_child(node.antecedent, _IMPLIES, strict=True)
        return f"{antecedent} -> {_format_child(node.consequent, _IMPLIES)}"
    raise ExpressionError(f"unknown expression node {node!r}")


def _code(node: Term | Condition) -> str:
    """Python source that rebuilds ``node`` from the public constructors of :mod:`arbitration`.

    Every composite is parenthesised (Python's ``&`` binds tighter than ``<``), and a literal that
    Python could not place on the left of an operator is written ``Constant(...)``, so that
    ``eval(repr(c), vars(arbitration)) == c``.
    """
    if isinstance(node, NumericVariable | EnumVariable | BooleanVariable | BoolConstant):
        return repr(node)
    if isinstance(node, Constant):
        return f"Constant({node.value!r})"
    if isinstance(node, Arithmetic):
        left = _operand(node.left, literal=not isinstance(node.right, Constant))
        return f"{left} {node.op} {_operand(node.right, literal=True)}"
    if isinstance(node, Comparison):
        left = _operand(node.left, literal=False)
        right = _operand(node.right, literal=True)
        if node.op == "==":
            return f"{left}.eq({right})"
        if node.op == "!=":
            return f"{left}.ne({right})"
        return f"({left} {node.op} {right})"
    if isinstance(node, And):
        return "(" + " & ".join(_code(item) for item in node.items) + ")"
    if isinstance(node, Or):
        return "(" + " | ".join(_code(item) for item in node.items) + ")"
    if isinstance(node, Not):
        return f"~({_code(node.item)})"
    if isinstance(node, Implies):
        return f"({_code(node.antecedent)}).implies({_code(node.consequent)})"
    raise ExpressionError(f"unknown expression node {node!r}")


def _operand(node: Term, *, literal: bool) -> str:
    """An operand of an operator: a bare literal where Python accepts one, a composite in parentheses."""
    if isinstance(node, Constant):
        return repr(node.value) if literal else f"Constant({node.value!r})"
    if isinstance(node, Arithmetic):
        return f"({_code(node)})"
    return _code(node)


def _kwargs(**items: object) -> str:
    shown = [f", {key}={value!r}" for key, value in items.items() if value not in (None, "")]
    return "".join(shown)


# --------------------------------------------------------------------------------------------------
# Values at the boundary


def plain(value: object) -> object:
    """``value`` as the Python value the runtime evaluates: numpy scalars become bool, int or float.

    numpy's booleans, integers and floats (any width) convert exactly (``item()``), so evaluation
    reads the same number; everything else passes through unchanged.
    """
    kind = type(value)
    if kind is float or kind is int or kind is bool or kind is str:
        return value
    if kind.__module__ == "numpy" and hasattr(value, "item"):
        return value.item()
    return value


def plain_values(values: Mapping[str, object]) -> dict[str, Value]:
    """A copy of ``values`` with every numpy scalar converted by :func:`plain`."""
    converted = dict(values)
    for name, value in converted.items():
        kind = type(value)
        if not (kind is float or kind is bool or kind is int or kind is str):
            converted[name] = plain(value)
    return converted  # type: ignore[return-value]


def _raw_values(situation: Mapping[str, Value]) -> Mapping[str, Value]:
    raw = getattr(situation, "_values", None)
    return plain_values(raw if isinstance(raw, dict) else situation)


def _is_numpy_bool(value: object) -> bool:
    # numpy 2 names its boolean scalar type ``bool``, numpy 1 ``bool_``; neither subclasses Python's bool.
    kind = type(value)
    return kind.__module__ == "numpy" and kind.__name__ in ("bool", "bool_")


def check_value(variable: Variable, value: object) -> Value:
    """``value`` as the runtime reads it (see :func:`plain`), or :class:`VariableTypeError` unless it
    fits ``variable``'s declared type."""
    kind = variable.kind
    if kind == "real":
        if not isinstance(value, bool) and isinstance(value, numbers.Real) and not _is_numpy_bool(value):
            return plain(value)  # type: ignore[return-value]
        expected = "a real number"
    elif kind == "int":
        if not isinstance(value, bool) and isinstance(value, numbers.Integral) and not _is_numpy_bool(value):
            return plain(value)  # type: ignore[return-value]
        expected = "an integer"
    elif kind == "bool":
        if isinstance(value, bool) or _is_numpy_bool(value):
            return plain(value)  # type: ignore[return-value]
        expected = "a boolean"
    else:
        if isinstance(value, str) and value in variable.values:
            return value
        expected = f"one of {variable.values!r}"
    raise VariableTypeError(
        variable.name,
        f"variable {variable.name!r} is {kind}: expected {expected}, got {value!r} ({type(value).__name__})",
    )


# The exact Python types that need no further look: checked first, since a tick checks every variable.
_FAST_TYPES: dict[str, tuple[type, ...]] = {"real": (float, int), "int": (int,), "bool": (bool,), "enum": ()}


def check_values(variables: Iterable[Variable], values: Mapping[str, Value]) -> None:
    """Check that ``values`` holds a well-typed value for each of ``variables``."""
    fast = _FAST_TYPES
    for variable in variables:
        try:
            value = values[variable.name]
        except KeyError:
            raise MissingVariableError(variable.name) from None
        if type(value) not in fast[variable.kind]:
            check_value(variable, value)


CompiledCheck: TypeAlias = Callable[[Mapping[str, Value]], None]


def _missing(name: str) -> NoReturn:
    raise MissingVariableError(name) from None


def compile_check(variables: Iterable[Variable]) -> CompiledCheck:
    """One generated function with the semantics of :func:`check_values` for these ``variables``.

    A tick checks every variable of the graph; inlined, each costs a dictionary lookup and a type
    test instead of a loop iteration with attribute lookups. It is also where values enter the runtime:
    a value of another type that fits (a numpy scalar) is replaced in ``v`` by its :func:`plain` value,
    so the tick reads exact Python numbers at no cost to plain ones.
    """
    lines = ["def check(v):"]
    namespace: dict[str, object] = {"_missing": _missing, "_slow": check_value}
    for index, variable in enumerate(dict.fromkeys(variables)):
        namespace[f"_v{index}"] = variable
        namespace[f"_t{index}"] = _FAST_TYPES[variable.kind]
        lines += [
            "    try:",
            f"        x = v[{variable.name!r}]",
            "    except KeyError:",
            f"        _missing({variable.name!r})",
            f"    if type(x) not in _t{index}: v[{variable.name!r}] = _slow(_v{index}, x)",
        ]
    lines.append("    return None")
    exec(_generated_code("\n".join(lines)), namespace)
    function: CompiledCheck = namespace["check"]  # type: ignore[assignment]
    return function


# --------------------------------------------------------------------------------------------------
# The reference semantics: exact rationals, IEEE doubles only for out-of-domain NaN and infinity


def exact_value(value: object) -> Value | Fraction:
    """The exact rational a number stands for (a non-finite float stays a float, other values as is)."""
    if isinstance(value, bool | str):
        return value
    if isinstance(value, float) and not math.isfinite(value):
        return value
    if isinstance(value, int | Fraction):
        return Fraction(value)
    if isinstance(value, numbers.Rational):
        return Fraction(int(value.numerator), int(value.denominator))
    if isinstance(value, numbers.Real):
        return Fraction(float(value))
    return value  # type: ignore[return-value]


def double_value(value: object) -> Value:
    """A number as the nearest double (beyond the largest double, infinity): the IEEE 754 reading."""
    if isinstance(value, bool | str | float):
        return value
    try:
        return float(value)  # type: ignore[arg-type]
    except OverflowError:
        return math.inf if value > 0 else -math.inf  # type: ignore[operator]


def _eval_term(term: Term, values: Mapping[str, Value], exact: bool) -> Value | Fraction:
    if isinstance(term, NumericVariable):
        value = values[term.name]
        return exact_value(value) if exact else double_value(value)
    if isinstance(term, EnumVariable):
        return values[term.name]
    if isinstance(term, Constant):
        return exact_value(term.value) if exact else double_value(term.value)
    if isinstance(term, Arithmetic):
        left = _eval_term(term.left, values, exact)
        right = _eval_term(term.right, values, exact)
        if isinstance(left, str | bool) or isinstance(right, str | bool):
            raise ExpressionError(f"arithmetic on non-numbers in {term}")
        combined: int | float | Fraction = term.combine(left, right)
        return combined
    raise ExpressionError(f"unknown term {term!r}")


def _compare(node: Comparison, left: object, right: object) -> bool:
    if node.op not in ("==", "!=") and (isinstance(left, str) or isinstance(right, str)):
        raise ExpressionError(f"ordering comparison {node.op} of enumerated values")
    # A NaN makes every ordering comparison false (IEEE 754).
    return bool(node.decide(left, right))


def _non_finite(term: Term, values: Mapping[str, Value]) -> bool:
    """Whether ``term`` reads a NaN or an infinity (outside every domain)."""
    for variable in _variables_of(term):
        value = values[variable.name]
        if isinstance(value, float) and not math.isfinite(value):
            return True
    return False


def exact_term(term: Term, values: Mapping[str, Value]) -> Value | Fraction:
    """The exact value of ``term`` on ``values`` (IEEE doubles when it reads a NaN or infinity)."""
    return _eval_term(term, values, exact=not _non_finite(term, values))


def exact_comparison(node: Comparison, values: Mapping[str, Value]) -> bool:
    """The reference truth of one atom: exact on finite inputs, IEEE 754 when one is NaN or infinite."""
    exact = not (_non_finite(node.left, values) or _non_finite(node.right, values))
    return _compare(node, _eval_term(node.left, values, exact), _eval_term(node.right, values, exact))


def _eval_condition(node: Condition, values: Mapping[str, Value], exact: bool) -> bool:
    if isinstance(node, BooleanVariable):
        return bool(values[node.name])
    if isinstance(node, BoolConstant):
        return node.value
    if isinstance(node, Comparison):
        if exact:
            return exact_comparison(node, values)
        return _compare(node, _eval_term(node.left, values, False), _eval_term(node.right, values, False))
    if isinstance(node, And):
        return all(_eval_condition(item, values, exact) for item in node.items)
    if isinstance(node, Or):
        return any(_eval_condition(item, values, exact) for item in node.items)
    if isinstance(node, Not):
        return not _eval_condition(node.item, values, exact)
    if isinstance(node, Implies):
        return (not _eval_condition(node.antecedent, values, exact)) or _eval_condition(
            node.consequent, values, exact
        )
    raise ExpressionError(f"unknown condition {node!r}")


def evaluate_unchecked(condition: Condition, values: Mapping[str, Value], *, exact: bool = True) -> bool:
    """Interpret ``condition`` on ``values`` without type checks: the reference semantics.

    ``exact=False`` gives the plain IEEE 754 double reading instead (every number rounded to a double,
    every operation rounded): not what the runtime does, kept to show where the two differ.
    """
    return _eval_condition(condition, values, exact)


def evaluate_term(term: Term, values: Mapping[str, Value], *, exact: bool = True) -> Value | Fraction:
    """Interpret ``term`` on ``values`` without type checks (``exact=False``: the IEEE double reading)."""
    return exact_term(term, values) if exact else _eval_term(term, values, False)


# --------------------------------------------------------------------------------------------------
# The fast path: generated code, float-filtered arithmetic atoms (agreement test: test_conditions.py)

CompiledCondition: TypeAlias = Callable[[Mapping[str, Value]], bool]


def _has_arithmetic(node: Comparison) -> bool:
    return isinstance(node.left, Arithmetic) or isinstance(node.right, Arithmetic)


def _filtered_atom(node: Comparison) -> CompiledCondition:
    """The atom ``node`` as a function deciding in doubles when the error bound allows, else exactly."""
    variables = [v for v in _variables_of(node) if isinstance(v, NumericVariable)]
    reads = {variable.name: f"x{index}" for index, variable in enumerate(variables)}
    namespace: dict[str, object] = {**_filter.NAMESPACE, "_exact": _exact_reader(node)}
    builder = _filter.FilterBuilder()
    filterable = True
    emitted: dict[Term, _filter.Node] = {}  # a repeated subterm is computed once

    def emit(term: Term) -> _filter.Node:
        found = emitted.get(term)
        if found is None:
            found = emitted[term] = emit_new(term)
        return found

    def emit_new(term: Term) -> _filter.Node:
        nonlocal filterable
        if isinstance(term, NumericVariable):
            return builder.exact(reads[term.name])
        if isinstance(term, Constant):
            value = term.value
            if isinstance(value, int):
                if abs(value) > _filter.MAX_EXACT_INT:
                    filterable = False  # not a double: only the exact path can read it
                    value = 0.0
                value = float(value)
            name = f"_k{len(namespace)}"
            namespace[name] = value
            return builder.exact(name)
        if isinstance(term, Arithmetic):
            left, right = emit(term.left), emit(term.right)
            return builder.arithmetic(term.op, left, right)
        raise ExpressionError(f"unknown term {term!r}")

    builder.decide(node.op, emit(node.left), emit(node.right))
    lines = ["def atom(v):"]
    lines += [f"    {local} = v[{name!r}]" for name, local in reads.items()]
    if filterable:
        guard = " and ".join(f"type({local}) is float" for local in reads.values()) or "True"
        lines.append(f"    if {guard}:")
        lines += builder.lines
    lines.append("    return _exact(v)")
    exec(_atom_code("\n".join(lines)), namespace)
    function: CompiledCondition = namespace["atom"]  # type: ignore[assignment]
    return function


@lru_cache(maxsize=1024)
def _generated_code(source: str) -> CodeType:
    """The compiled source of a generated function, shared by every function of the same text: the
    text names only slots of the namespace it is run in, which holds what each one binds. A
    campaign builds a fresh graph per run with the same variables and structure, and compiling
    their generated checks anew took about 1% of a run."""
    return compile(source, "<string>", "exec")


@lru_cache(maxsize=4096)
def _atom_code(source: str) -> CodeType:
    """The compiled source of an atom's function, shared by every atom of the same shape (the source
    names only variables and constant slots; each atom binds its own constants when it is run)."""
    return compile(source, "<atom>", "exec")


def _exact_reader(node: Comparison) -> CompiledCondition:
    def exact(values: Mapping[str, Value]) -> bool:
        return exact_comparison(node, values)

    return exact


class _Codegen:
    """Turns an expression tree into the source of one Python lambda: the fast path of a tick.

    Atoms without arithmetic are inlined (a comparison of doubles and ints is exact in Python);
    each arithmetic atom calls its float-filtered function.
    """

    def __init__(self) -> None:
        self.constants: dict[str, object] = {}

    def constant(self, value: object) -> str:
        name = f"_k{len(self.constants)}"
        self.constants[name] = value
        return name

    def term(self, term: Term) -> str:
        if isinstance(term, NumericVariable | EnumVariable):
            return f"v[{term.name!r}]"
        if isinstance(term, Constant):
            return self.constant(term.value)
        raise ExpressionError(f"unknown term {term!r}")

    def condition(self, node: Condition) -> str:
        if isinstance(node, BooleanVariable):
            return f"bool(v[{node.name!r}])"
        if isinstance(node, BoolConstant):
            return repr(node.value)
        if isinstance(node, Comparison):
            if _has_arithmetic(node):
                return f"{self.constant(_filtered_atom(node))}(v)"
            return f"({self.term(node.left)} {node.op} {self.term(node.right)})"
        if isinstance(node, And):
            return "(" + " and ".join(self.condition(item) for item in node.items) + ")"
        if isinstance(node, Or):
            return "(" + " or ".join(self.condition(item) for item in node.items) + ")"
        if isinstance(node, Not):
            return f"(not {self.condition(node.item)})"
        if isinstance(node, Implies):
            return f"((not {self.condition(node.antecedent)}) or {self.condition(node.consequent)})"
        raise ExpressionError(f"unknown condition {node!r}")


CompiledScan: TypeAlias = Callable[[Mapping[str, Value]], list[int]]


@lru_cache(maxsize=256)
def _inline_conditions(conditions: tuple[Condition, ...]) -> tuple[tuple[str, ...], Mapping[str, object]]:
    """Each condition as one Python expression over ``v``, and the constants they read (read-only: copy
    them into the namespace): for generated code that evaluates conditions inline, as
    :func:`compile_scan` does. Cached by the conditions (values), as `compile_scan` is: a campaign
    builds a fresh graph per run with the same ones."""
    generator = _Codegen()
    expressions = tuple(generator.condition(condition) for condition in conditions)
    return expressions, MappingProxyType(generator.constants)


@lru_cache(maxsize=1024)
def compile_scan(conditions: tuple[Condition, ...]) -> CompiledScan:
    """One function ``values -> [indices of the conditions that hold]``, in order.

    Cached by the conditions (values): every graph built with the same ones shares the function.

    Cost and random arbitrators need every option's invocation each tick; evaluating them inline in one
    generated function saves a call per option.
    """
    generator = _Codegen()
    lines = ["def scan(v):", "    held = []"]
    for index, condition in enumerate(conditions):
        lines.append(f"    if {generator.condition(condition)}: held.append({index})")
    lines.append("    return held")
    namespace: dict[str, object] = dict(generator.constants)
    exec("\n".join(lines), namespace)
    function: CompiledScan = namespace["scan"]  # type: ignore[assignment]
    return function


CompiledTerm: TypeAlias = Callable[[Mapping[str, Value]], Value | Fraction]


@lru_cache(maxsize=4096)
def compile_term(term: Term) -> CompiledTerm:
    """A function ``values -> exact value`` for a term, e.g. a symbolic cost.

    A variable or a literal is read as is (a double is its own exact value); arithmetic is evaluated
    exactly, and the result is a float when that float is the exact value, else a Fraction.
    """
    if isinstance(term, NumericVariable):
        name = term.name
        return lambda values: values[name]
    if isinstance(term, Constant):
        value = term.value
        return lambda values: value

    def evaluate(values: Mapping[str, Value]) -> Value | Fraction:
        result = exact_term(term, values)
        if isinstance(result, Fraction):
            nearest = float(result) if abs(result) <= _LARGEST_DOUBLE else None
            if nearest is not None and Fraction(nearest) == result:
                return nearest
        return result

    return evaluate


_LARGEST_DOUBLE = Fraction(sys.float_info.max)


@lru_cache(maxsize=16384)
def compile_condition(condition: Condition) -> CompiledCondition:
    """A Python function ``values -> bool`` with the semantics of :func:`evaluate_unchecked`.

    Generated once per distinct condition and cached; it reads the raw value mapping, so a tick pays one
    call per condition and nothing for walking the tree.
    """
    generator = _Codegen()
    body = generator.condition(condition)
    namespace: dict[str, object] = dict(generator.constants)
    function: CompiledCondition = eval(f"lambda v: {body}", namespace)
    return function
