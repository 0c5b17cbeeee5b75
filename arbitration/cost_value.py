"""What a cost estimate counts as: a real number, and finite to compete; anything else rejects its option.

One rule for the cost arbitrator, which ranks by it, and for the trace, which shows it. It imports
nothing else of the package, so both can import it.

Examples
--------
>>> valid_cost(2), valid_cost(True), valid_cost("cheap")
(2.0, None, None)
>>> cost_rejection(float("nan")), cost_rejection(1.5)
('cost nan is not finite', None)
"""

from __future__ import annotations

import math
import numbers
from fractions import Fraction

__all__ = ["cost_rejection", "is_finite_cost", "ordered_cost", "valid_cost"]


def valid_cost(cost: object) -> float | None:
    """A cost as float, or None when it is not a real number (booleans are not costs)."""
    if isinstance(cost, bool) or not isinstance(cost, numbers.Real):
        return None
    try:
        return float(cost)
    except OverflowError:  # an int or Fraction beyond the largest double
        return math.inf if cost > 0 else -math.inf  # type: ignore[operator]


def ordered_cost(cost: object) -> float | Fraction | None:
    """A cost as the exact number the selection compares (None when it is not a real number).

    Fractions (the value of a symbolic cost term that no double represents) and ints beyond 2**53 stay
    exact; every other real number is taken as a double.
    """
    if isinstance(cost, Fraction):
        return cost
    if type(cost) is int and abs(cost) > 2**53:
        return Fraction(cost)
    return valid_cost(cost)


def is_finite_cost(cost: object) -> bool:
    """Whether the cost may compete: a real number that is finite."""
    value = ordered_cost(cost)
    return value is not None and (isinstance(value, Fraction) or math.isfinite(value))


def cost_rejection(cost: object) -> str | None:
    """Why a cost rejects its option (None when it is a finite number)."""
    value = ordered_cost(cost)
    if value is None:
        return f"cost {cost!r} is not a number"
    if isinstance(value, float) and not math.isfinite(value):
        return f"cost {value!r} is not finite"
    return None
