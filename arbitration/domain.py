"""The operational design domain: declared variables and the assumptions every situation satisfies.

Proofs hold under the domain; at run time each tick can be checked against it, and a violation is
evidence against a proof's premise.
"""

from __future__ import annotations

import sys
from collections.abc import Iterable, Mapping

from arbitration.conditions import (
    CompiledScan,
    Condition,
    Not,
    NumericVariable,
    Value,
    Variable,
    as_condition,
    check_values,
    compile_scan,
    variables_of,
)
from arbitration.errors import ExpressionError, UndeclaredVariableError

__all__ = [
    "Domain",
]


class Domain:
    """Declared situation variables plus assumption conditions (a variable's bounds count as assumptions).

    Examples
    --------
    >>> from arbitration import real
    >>> v = real("ego.velocity", unit="m/s", low=0.0, high=60.0)
    >>> d = Domain([v])
    >>> [str(c) for c in d.check({"ego.velocity": -1.0})]
    ['ego.velocity >= 0.0']
    """

    __slots__ = ("_assumptions", "_bounds", "_scan", "_variables")

    def __init__(self, variables: Iterable[Variable], assumptions: Iterable[Condition] = ()) -> None:
        declared: dict[str, Variable] = {}
        for variable in variables:
            known = declared.get(variable.name)
            if known is not None and known != variable:
                raise ExpressionError(
                    f"variable {variable.name!r} declared twice with different types or bounds: "
                    f"{known!r} and {variable!r}"
                )
            declared[variable.name] = variable
        self._variables = declared
        self._assumptions = tuple(as_condition(item) for item in assumptions)
        for assumption in self._assumptions:
            for variable in variables_of(assumption):
                if self._variables.get(variable.name) != variable:
                    raise UndeclaredVariableError(f"assumption {assumption}", variable.name)
        self._bounds = tuple(_bounds(self._variables.values()))
        self._scan: tuple[tuple[Condition, ...], CompiledScan] | None = None

    @property
    def variables(self) -> Mapping[str, Variable]:
        """Declared variables by name."""
        return dict(self._variables)

    @property
    def assumptions(self) -> tuple[Condition, ...]:
        """The user's assumptions, without the variable bounds."""
        return self._assumptions

    @property
    def bounds(self) -> tuple[Condition, ...]:
        """One condition per declared bound, e.g. ``ego.velocity >= 0.0``."""
        return self._bounds

    def all_assumptions(self) -> tuple[Condition, ...]:
        """Bounds and user assumptions together: the premise of every proof."""
        return self._bounds + self._assumptions

    def variable(self, name: str) -> Variable:
        """The declared variable ``name``."""
        try:
            return self._variables[name]
        except KeyError:
            raise UndeclaredVariableError("domain", name) from None

    def declares(self, variable: Variable) -> bool:
        """Whether ``variable`` is declared here with the same type and bounds."""
        return self._variables.get(variable.name) == variable

    def check(self, situation: Mapping[str, Value]) -> tuple[Condition, ...]:
        """The assumptions ``situation`` violates (empty when it lies in the domain).

        A missing or ill-typed value raises the specific situation error naming the variable.
        """
        raw = getattr(situation, "_values", situation)
        check_values(self._variables.values(), raw)
        return self.violated(raw)

    def violated(self, values: Mapping[str, Value]) -> tuple[Condition, ...]:
        """The assumptions ``values`` violate, without checking types first (they must be checked).

        All assumptions are evaluated by one compiled function, as a tick checks them every time.
        """
        if self._scan is None:
            everything = self.all_assumptions()
            self._scan = (everything, compile_scan(tuple(Not(c) for c in everything)))
        everything, scan = self._scan
        return tuple(everything[index] for index in scan(values))

    def __repr__(self) -> str:
        variables = ", ".join(repr(v) for v in self._variables.values())
        assumptions = ", ".join(str(a) for a in self._assumptions)
        return f"Domain([{variables}], assumptions=[{assumptions}])"


def _bounds(variables: Iterable[Variable]) -> Iterable[Condition]:
    """The declared bounds; a real variable's missing side is the largest float, so that a NaN or
    infinite value, which proofs over real numbers do not cover, is always reported as a violation."""
    for variable in variables:
        if isinstance(variable, NumericVariable):
            floats = variable.kind == "real"
            if variable.low is not None:
                yield variable >= variable.low
            elif floats:
                yield variable >= -sys.float_info.max
            if variable.high is not None:
                yield variable <= variable.high
            elif floats:
                yield variable <= sys.float_info.max
