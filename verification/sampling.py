"""Situations drawn from a domain, of the runtime's own types: cheap candidates for witnesses.

A sampled situation proves nothing by itself; it is a guess that the runtime then confirms (a run the
real ``tick`` takes from the initial state is a witness of liveness whatever produced it). Samples
mix uniform draws within each variable's bounds with values next to the constants the graph's atoms
compare against, where invocations begin, and every sample satisfies the domain's assumptions (checked
by the domain's own runtime monitor).
"""

from __future__ import annotations

import math
import random
import sys
from collections.abc import Iterable, Iterator

from arbitration.conditions import (
    BooleanVariable,
    Comparison,
    Condition,
    Constant,
    EnumVariable,
    NumericVariable,
    Value,
    Variable,
)
from arbitration.domain import Domain

__all__ = [
    "SPAN",
    "boundary_constants",
    "samples",
]

SPAN = 1000.0
"""How far beyond its one bound (or either side of zero) an unbounded real or int is drawn."""


def boundary_constants(conditions: Iterable[Condition]) -> list[float]:
    """The numeric constants the conditions' atoms compare against (where their truth changes)."""
    found: set[float] = set()
    for condition in conditions:
        for atom in condition.atoms():
            if isinstance(atom, Comparison):
                for side in (atom.left, atom.right):
                    value = side.value if isinstance(side, Constant) else None
                    if (
                        isinstance(value, int | float)
                        and not isinstance(value, bool)
                        and math.isfinite(value)
                    ):
                        found.add(float(value))
    return sorted(found)


def _range(variable: NumericVariable) -> tuple[float, float]:
    low = -sys.float_info.max if variable.low is None else float(variable.low)
    high = sys.float_info.max if variable.high is None else float(variable.high)
    if variable.low is None and variable.high is None:
        return -SPAN, SPAN
    if variable.low is None:
        return high - SPAN, high
    if variable.high is None:
        return low, low + SPAN
    return low, high


def _value(variable: Variable, rng: random.Random, near: list[float]) -> Value:
    if isinstance(variable, BooleanVariable):
        return rng.random() < 0.5
    if isinstance(variable, EnumVariable):
        return rng.choice(variable.values)
    assert isinstance(variable, NumericVariable)
    low, high = _range(variable)
    inside = [c for c in near if low <= c <= high]
    if inside and rng.random() < 0.5:
        value = rng.choice(inside) + rng.choice((-1.0, 1.0)) * rng.random() * (high - low) * 0.05
    else:
        value = rng.uniform(low, high)
    value = min(high, max(low, value))
    if variable.kind == "int":
        return min(math.floor(high), max(math.ceil(low), round(value)))
    return value


def samples(
    domain: Domain, count: int, seed: int = 0, near: Iterable[float] = ()
) -> Iterator[dict[str, Value]]:
    """Up to ``count`` situations of ``domain`` (fewer when its assumptions reject most draws)."""
    rng = random.Random(seed)
    constants = sorted(set(near))
    variables = list(domain.variables.values())
    for _ in range(count * 4):
        if count <= 0:
            return
        values = {variable.name: _value(variable, rng, constants) for variable in variables}
        if domain.violated(values):
            continue
        count -= 1
        yield values
