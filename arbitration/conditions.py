"""Conditions as data: typed situation variables and the expressions built from them.

The same expression object is evaluated at run time on a tick's :class:`~arbitration.situation.Situation`
and compiled to Z3 by :mod:`verification`, so what is proven is exactly what runs. Expressions are small
immutable trees with structural equality and hashing; ``==`` compares structure, so comparisons of values
are written ``x.eq(y)`` and ``x.ne(y)``.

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
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache
from typing import Literal, NoReturn, TypeAlias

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
    "enum",
    "evaluate_term",
    "evaluate_unchecked",
    "integer",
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
        return f"<Term {self}>"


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
        return f"<Condition {self}>"

    def variables(self) -> tuple[Variable, ...]:
        """Every variable the condition reads, once each, in order of appearance."""
        return _variables_of(self)

    def atoms(self) -> tuple[Atom, ...]:
        """The comparisons and boolean variables the condition is made of, once each, in order."""
        return _atoms_of(self)

    def evaluate(self, situation: Mapping[str, Value], *, exact: bool = False) -> bool:
        """The condition's truth on ``situation``.

        Every variable read is checked first: a missing one raises :class:`MissingVariableError`, a value
        of the wrong type :class:`VariableTypeError`. With ``exact=True`` arithmetic uses exact rationals,
        as Z3 does, so a replayed counterexample cannot flip at a boundary through rounding.
        """
        values = _raw_values(situation)
        check_values(self.variables(), values)
        if exact:
            return _eval_condition(self, values, exact=True)
        return compile_condition(self)(values)

    def explain(self, situation: Mapping[str, Value]) -> Explanation:
        """Which atoms held on ``situation`` and the overall truth, for traces and reports."""
        values = _raw_values(situation)
        check_values(self.variables(), values)
        held = tuple((atom, _eval_condition(atom, values, exact=False)) for atom in self.atoms())
        return Explanation(self, _eval_condition(self, values, exact=False), held)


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
        return f"{maker}({self.name!r}{_kwargs(unit=self.unit, low=self.low, high=self.high)})"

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
        return f"enum({self.name!r}, {self.values!r})"


@dataclass(frozen=True, slots=True)
class BooleanVariable(_Unbounded, Condition):
    """A boolean situation variable; it is itself a condition."""

    name: str
    description: str = ""

    kind: Literal["bool"] = "bool"

    def __repr__(self) -> str:
        return f"boolean({self.name!r})"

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


@dataclass(frozen=True, slots=True, repr=False)
class Comparison(Condition):
    """``left op right``: an atom of a condition."""

    op: ComparisonOp
    left: Term
    right: Term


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


def _kwargs(**items: object) -> str:
    shown = [f", {key}={value!r}" for key, value in items.items() if value not in (None, "")]
    return "".join(shown)


# --------------------------------------------------------------------------------------------------
# Evaluation


def _raw_values(situation: Mapping[str, Value]) -> Mapping[str, Value]:
    raw = getattr(situation, "_values", None)
    return raw if isinstance(raw, dict) else situation


def check_value(variable: Variable, value: object) -> None:
    """Raise :class:`VariableTypeError` unless ``value`` fits ``variable``'s declared type."""
    kind = variable.kind
    if kind == "real":
        if not isinstance(value, bool) and isinstance(value, numbers.Real):
            return
        expected = "a real number"
    elif kind == "int":
        if not isinstance(value, bool) and isinstance(value, numbers.Integral):
            return
        expected = "an integer"
    elif kind == "bool":
        if isinstance(value, bool) or type(value).__name__ == "bool_":
            return
        expected = "a boolean"
    else:
        if isinstance(value, str) and value in variable.values:
            return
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
    test instead of a loop iteration with attribute lookups.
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
            f"    if type(x) not in _t{index}: _slow(_v{index}, x)",
        ]
    lines.append("    return None")
    exec("\n".join(lines), namespace)
    function: CompiledCheck = namespace["check"]  # type: ignore[assignment]
    return function


def _eval_term(term: Term, values: Mapping[str, Value], exact: bool) -> Value | Fraction:
    if isinstance(term, NumericVariable):
        value = values[term.name]
        return _exact(value) if exact else value
    if isinstance(term, EnumVariable):
        return values[term.name]
    if isinstance(term, Constant):
        return _exact(term.value) if exact else term.value
    if isinstance(term, Arithmetic):
        left = _eval_term(term.left, values, exact)
        right = _eval_term(term.right, values, exact)
        if isinstance(left, str | bool) or isinstance(right, str | bool):
            raise ExpressionError(f"arithmetic on non-numbers in {term}")
        if term.op == "+":
            return left + right
        if term.op == "-":
            return left - right
        return left * right
    raise ExpressionError(f"unknown term {term!r}")


def _exact(value: object) -> Value | Fraction:
    # Non-finite floats stay floats: they compare with fractions as IEEE 754 says.
    if isinstance(value, bool | str):
        return value
    if isinstance(value, float) and not math.isfinite(value):
        return value
    if isinstance(value, int):
        return Fraction(value)
    return Fraction(float(value))  # type: ignore[arg-type]


def _compare(op: ComparisonOp, left: object, right: object) -> bool:
    if op == "==":
        return left == right
    if op == "!=":
        return left != right
    if isinstance(left, str) or isinstance(right, str):
        raise ExpressionError(f"ordering comparison {op} of enumerated values")
    lhs: float | Fraction = left  # type: ignore[assignment]
    rhs: float | Fraction = right  # type: ignore[assignment]
    # A NaN makes every ordering comparison false, with floats and fractions alike (IEEE 754).
    if op == "<":
        return lhs < rhs
    if op == "<=":
        return lhs <= rhs
    if op == ">":
        return lhs > rhs
    return lhs >= rhs


def _eval_condition(node: Condition, values: Mapping[str, Value], exact: bool) -> bool:
    if isinstance(node, BooleanVariable):
        return bool(values[node.name])
    if isinstance(node, BoolConstant):
        return node.value
    if isinstance(node, Comparison):
        left = _eval_term(node.left, values, exact)
        right = _eval_term(node.right, values, exact)
        return _compare(node.op, left, right)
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


def evaluate_unchecked(condition: Condition, values: Mapping[str, Value], *, exact: bool = False) -> bool:
    """Interpret ``condition`` on ``values`` without type checks (the reference semantics)."""
    return _eval_condition(condition, values, exact)


CompiledCondition: TypeAlias = Callable[[Mapping[str, Value]], bool]


class _Codegen:
    """Turns an expression tree into the source of one Python lambda: the fast path of a tick."""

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
        if isinstance(term, Arithmetic):
            return f"({self.term(term.left)} {term.op} {self.term(term.right)})"
        raise ExpressionError(f"unknown term {term!r}")

    def condition(self, node: Condition) -> str:
        if isinstance(node, BooleanVariable):
            return f"bool(v[{node.name!r}])"
        if isinstance(node, BoolConstant):
            return repr(node.value)
        if isinstance(node, Comparison):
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


def compile_scan(conditions: tuple[Condition, ...]) -> CompiledScan:
    """One function ``values -> [indices of the conditions that hold]``, in order.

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


CompiledTerm: TypeAlias = Callable[[Mapping[str, Value]], Value]


@lru_cache(maxsize=4096)
def compile_term(term: Term) -> CompiledTerm:
    """A Python function ``values -> value`` for a term, e.g. a symbolic cost."""
    generator = _Codegen()
    body = generator.term(term)
    namespace: dict[str, object] = dict(generator.constants)
    function: CompiledTerm = eval(f"lambda v: {body}", namespace)
    return function


def evaluate_term(term: Term, values: Mapping[str, Value], *, exact: bool = False) -> Value | Fraction:
    """Interpret ``term`` on ``values`` (exact rationals on request), without type checks."""
    return _eval_term(term, values, exact)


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
