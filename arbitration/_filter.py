"""The float filter of arithmetic atoms: decide in doubles when a forward error bound allows it.

An arithmetic atom ``L op R`` means the comparison of the *exact* values of ``L`` and ``R`` computed on
the exact rational values of its double inputs (see :mod:`arbitration.conditions`). The generated code
computes ``d = L - R`` in doubles together with a bound ``E`` on ``|d - (L - R)|``; when ``|d| > E`` the
sign of ``d`` is the sign of ``L - R`` and the double answer is the exact one. Otherwise (near the
boundary, on overflow, NaN or a non-double input) the caller decides with the exact reference.

The bound follows the standard model of round-to-nearest doubles: an operation whose rounded result is
``t`` errs by at most ``u * |t|`` (``u = 2**-53``), plus ``2**-1075`` for a product in the subnormal range;
for ``a' = a + da`` and ``b' = b + db`` the product errs by ``|a| |db| + |b| |da| + |da| |db|``. The bound
is itself computed in doubles, so it is inflated by ``1 + 2**-20`` (far more than the relative rounding of
any expression a condition can hold) and by one subnormal step per product.

This module knows nothing of expression trees: :mod:`arbitration.conditions` walks the tree and calls
:class:`FilterBuilder` for each node.
"""

from __future__ import annotations

from dataclasses import dataclass

U = 2.0**-53
"""Unit roundoff of IEEE 754 binary64 with round-to-nearest."""

ETA = 2.0**-1074
"""The smallest subnormal double: more than the rounding error of any product in the subnormal range."""

INFLATE = 1.0 + 2.0**-20
"""Safety factor on the computed bound, covering the rounding of the bound's own computation."""

MAX_EXACT_INT = 2**53
"""Integers up to this magnitude are doubles exactly, so an integer literal this small joins the filter."""

# The answer of each comparison when L - R is surely positive, and when it is surely negative.
_WHEN_POSITIVE = {"<": False, "<=": False, ">": True, ">=": True, "==": False, "!=": True}
_WHEN_NEGATIVE = {"<": True, "<=": True, ">": False, ">=": False, "==": False, "!=": True}


@dataclass(frozen=True, slots=True)
class Node:
    """A computed double (the name of a local) and the name of its error bound (None: exact)."""

    value: str
    error: str | None


class FilterBuilder:
    """Accumulates the straight-line source of one atom's filtered evaluation.

    Every value and error bound becomes one local, so each subterm is computed once.
    """

    def __init__(self, indent: str = "        ") -> None:
        self.indent = indent
        self.lines: list[str] = []
        self._count = 0

    def _local(self, prefix: str, expression: str) -> str:
        name = f"{prefix}{self._count}"
        self._count += 1
        self.lines.append(f"{self.indent}{name} = {expression}")
        return name

    @staticmethod
    def exact(name: str) -> Node:
        """An input or literal that is a double exactly (no error)."""
        return Node(name, None)

    def arithmetic(self, op: str, left: Node, right: Node) -> Node:
        """``left op right`` for ``op`` in ``+ - *``, rounded once, with its propagated error bound."""
        value = self._local("t", f"{left.value} {op} {right.value}")
        terms: list[str] = []
        if op in "+-":
            terms += [error for error in (left.error, right.error) if error is not None]
            terms.append(f"_U * abs({value})")
        else:
            if right.error is not None:
                terms.append(f"abs({left.value}) * {right.error}")
            if left.error is not None:
                terms.append(f"abs({right.value}) * {left.error}")
            if left.error is not None and right.error is not None:
                terms.append(f"{left.error} * {right.error}")
            terms.append(f"_U * abs({value}) + _ETA")
        return Node(value, self._local("e", " + ".join(terms)))

    def decide(self, op: str, left: Node, right: Node) -> None:
        """Return the answer of ``left op right`` when the bound settles it; fall through otherwise."""
        difference = self._local("d", f"{left.value} - {right.value}")
        terms = [error for error in (left.error, right.error) if error is not None]
        terms.append(f"_U * abs({difference})")
        bound = self._local("b", f"({' + '.join(terms)}) * _INFLATE + _ETA")
        self.lines.append(f"{self.indent}if {difference} > {bound}: return {_WHEN_POSITIVE[op]}")
        self.lines.append(f"{self.indent}if {difference} < -{bound}: return {_WHEN_NEGATIVE[op]}")


NAMESPACE: dict[str, object] = {"_U": U, "_ETA": ETA, "_INFLATE": INFLATE}
"""The constants the generated source reads."""
