"""A comparison from its operator's text, for tests that draw the operator."""

from __future__ import annotations

from collections.abc import Callable

from arbitration.conditions import Comparison, Term

OPS = ("<", "<=", ">", ">=", "==", "!=")
"""Every comparison operator, as the conditions print them."""

_BUILDERS: dict[str, Callable[[Term, object], Comparison]] = {
    "<": Term.__lt__,
    "<=": Term.__le__,
    ">": Term.__gt__,
    ">=": Term.__ge__,
    "==": Term.eq,
    "!=": Term.ne,
}


def compare(left: Term, op: str, right: object) -> Comparison:
    """``left op right`` built through the public operators (``==`` and ``!=`` are ``eq``, ``ne``)."""
    return _BUILDERS[op](left, right)
