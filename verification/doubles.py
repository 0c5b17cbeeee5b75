"""Witnesses the runtime can receive: a real-valued Z3 model refined into one made of doubles.

The model reasons over exact reals, a superset of the doubles the runtime receives, so ``unsat`` over
the reals is a proof over the doubles; but a satisfying real model may lie where no double does (``x``
strictly between the double below 1/3 and 1/3). :func:`refine` turns a ``sat`` answer into one about
doubles:

1. a model whose reals are all doubles is taken as it is;
2. else every non-double real is pinned to its nearest double, all at once;
3. else each real is confined to the *binade* of its model value, where the doubles are exactly the
   multiples of one power of two: ``x = m * 2**(e - 52)`` with an integer ``m`` (linear integer
   arithmetic, which Z3 decides), and asked again;
4. if no double lies in those binades, that combination of binades is excluded and the reals are asked
   again: ``unsat`` now means no double-valued situation exists at all.

After a few rounds without a decision the answer is ``unknown``, never a real-only witness. When the
answer is ``sat``, the solver's current model (``solver.model()``) is the double-valued one: the last
check pins every real by assumptions, so the solver's assertions are left as they were.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Literal, TypeAlias

import z3

__all__ = [
    "BEYOND",
    "LARGEST",
    "ROUNDS",
    "SMALLEST_NORMAL",
    "SUBNORMAL_STEP",
    "Answer",
    "Binade",
    "binade",
    "fraction",
    "is_double",
    "nearest_double",
    "refine",
    "refined_check",
    "runtime_reals",
    "solver_check",
]

Answer: TypeAlias = Literal["sat", "unsat", "unknown"]

ROUNDS = 6
"""Binade combinations tried before the answer is ``unknown``."""

LARGEST = Fraction(sys.float_info.max)
SMALLEST_NORMAL = Fraction(2) ** -1022
SUBNORMAL_STEP = Fraction(2) ** -1074
BEYOND = Fraction(2) ** 1024
"""The start of the region beyond the top binade, which holds no double."""


def is_double(value: Fraction) -> bool:
    """Whether the rational ``value`` is exactly a finite double."""
    if abs(value) > LARGEST:
        return False
    return Fraction(float(value)) == value


def nearest_double(value: Fraction) -> float:
    """The double nearest ``value`` (the largest finite double beyond the range)."""
    if abs(value) > LARGEST:
        return float(LARGEST) if value > 0 else -float(LARGEST)
    return float(value)


@dataclass(frozen=True, slots=True)
class Binade:
    """The interval ``low <= x < high`` (``low < x < high`` around zero) and the spacing of its doubles.

    ``step`` is None for the region beyond the largest double, which holds no double.
    """

    low: Fraction | None
    high: Fraction | None
    step: Fraction | None
    open_low: bool = False

    def contains(self, constant: Any) -> Any:
        """The Z3 condition that ``constant`` lies in the interval (None: unbounded on that side)."""
        ctx = constant.ctx
        parts = []
        if self.low is not None:
            low = _real(self.low, ctx)
            parts.append(constant > low if self.open_low else constant >= low)
        if self.high is not None:
            parts.append(constant < _real(self.high, ctx))
        return z3.And(parts, ctx)


def binade(value: Fraction) -> Binade:
    """The binade of ``value``: where the doubles near it are the multiples of one power of two."""
    magnitude = abs(value)
    if magnitude < SMALLEST_NORMAL:
        return Binade(-SMALLEST_NORMAL, SMALLEST_NORMAL, SUBNORMAL_STEP, open_low=True)
    if magnitude >= BEYOND:
        return Binade(BEYOND, None, None) if value > 0 else Binade(None, -BEYOND + 1, None)
    exponent = magnitude.numerator.bit_length() - magnitude.denominator.bit_length()
    if Fraction(2) ** exponent > magnitude:
        exponent -= 1
    low, high = Fraction(2) ** exponent, Fraction(2) ** (exponent + 1)
    step = Fraction(2) ** (exponent - 52)
    if value > 0:
        return Binade(low, high, step)
    # Negative side: -high < x <= -low, written as an open lower end.
    return Binade(-high, -low + step, step, open_low=True)


def _real(value: Fraction, ctx: Any) -> Any:
    return z3.RealVal(f"{value.numerator}/{value.denominator}", ctx)


def fraction(value: Any) -> Fraction | None:
    """A Z3 numeral as a Fraction (None for an algebraic number, which no double is)."""
    if z3.is_int_value(value):
        return Fraction(value.as_long())
    if z3.is_rational_value(value):
        return Fraction(value.numerator_as_long(), value.denominator_as_long())
    return None


def _values(model: Any, reals: Sequence[Any]) -> list[Fraction | None]:
    return [fraction(model.eval(real, model_completion=True)) for real in reals]


def _places(model: Any, reals: Sequence[Any]) -> list[Fraction]:
    """Where each real lies, for choosing its binade (an algebraic number by a close approximation)."""
    found = []
    for real in reals:
        value = model.eval(real, model_completion=True)
        exact = fraction(value)
        if exact is None:
            approx = value.approx(40)
            exact = Fraction(approx.numerator_as_long(), approx.denominator_as_long())
        found.append(exact)
    return found


def solver_check(solver: Any) -> Callable[..., Answer]:
    """``check(*assumptions)`` on ``solver`` as an :data:`Answer` (under the solver's own timeout)."""

    def check(*assumptions: Any) -> Answer:
        answer = solver.check(*assumptions)
        if answer == z3.sat:
            return "sat"
        return "unsat" if answer == z3.unsat else "unknown"

    return check


def runtime_reals(compilers: Iterable[Any], ticks: Iterable[Any] = ()) -> list[Any]:
    """The Z3 reals the runtime receives as doubles: real situation variables and estimated costs.

    ``compilers`` are :class:`~verification.compile.Compiler` objects, ``ticks``
    :class:`~verification.model.TickModel` objects (read by attribute, to keep this module below both).
    """
    found = [
        compiler.constants[name]
        for compiler in compilers
        for name, variable in compiler.declared.items()
        if variable.kind == "real"
    ]
    found += [cost for tick in ticks for cost in tick.free_cost.values()]
    return found


def refined_check(solver: Any, reals: Iterable[Any], assumptions: Sequence[Any] = ()) -> Answer:
    """``solver.check(*assumptions)``, with a ``sat`` answer refined by :func:`refine`: the check a
    session should make, so that ``sat`` always means a double-valued witness exists."""
    raw = solver_check(solver)
    answer = raw(*assumptions)
    if answer != "sat":
        return answer
    try:
        return refine(solver, reals, lambda *more: raw(*assumptions, *more))
    except z3.Z3Exception:  # the solver gave up on the refinement (nonlinear integer multiples)
        return "unknown"


def _all_doubles(values: Sequence[Fraction | None]) -> bool:
    return all(v is not None and is_double(v) for v in values)


def refine(
    solver: Any,
    reals: Iterable[Any],
    check: Callable[..., Answer],
    rounds: int = ROUNDS,
) -> Answer:
    """Refine the ``sat`` answer just given by ``solver`` into an answer about doubles.

    ``reals`` are the Z3 real constants the runtime receives as doubles (situation variables and
    estimated costs); ``check(*assumptions)`` runs the solver within the caller's budget.
    """
    constants = list(dict.fromkeys(reals))
    values = _values(solver.model(), constants)
    if _all_doubles(values):
        return "sat"
    places = _places(solver.model(), constants)  # read now: a failed pinning below leaves no model
    if all(v is not None for v in values):
        pins = [
            c == _real(Fraction(nearest_double(v)), c.ctx)
            for c, v in zip(constants, values, strict=True)
            if v is not None and not is_double(v)
        ]
        if check(*pins) == "sat" and _all_doubles(_values(solver.model(), constants)):
            return "sat"
    found: list[Fraction | None] | None = None
    answer: Answer = "unknown"
    solver.push()
    try:
        for _ in range(rounds):
            # Sound: a region is excluded only after no double-valued model was found inside it.
            regions = [binade(place) for place in places]
            answer, found = _in_binades(solver, constants, regions, check)
            if answer != "unsat":
                break
            inside = [r.contains(c) for c, r in zip(constants, regions, strict=True)]
            solver.add(z3.Not(z3.And(inside, solver.ctx)))
            answer = check()
            if answer != "sat":
                break
            values = _values(solver.model(), constants)
            if _all_doubles(values):
                found = values
                break
            places = _places(solver.model(), constants)
            answer = "unknown"
    finally:
        solver.pop()
    if found is None:
        return answer
    return check(*[c == _real(v, c.ctx) for c, v in zip(constants, found, strict=True) if v is not None])


def _in_binades(
    solver: Any, constants: Sequence[Any], regions: Sequence[Binade], check: Callable[..., Answer]
) -> tuple[Answer, list[Fraction | None] | None]:
    """Is there a model with every real a double of the binade its value lies in now? (and its values)"""
    if any(region.step is None for region in regions):
        return "unsat", None  # beyond the largest double: no double there
    solver.push()
    try:
        for index, (constant, region) in enumerate(zip(constants, regions, strict=True)):
            assert region.step is not None
            multiple = z3.Int(f"double#{index}", constant.ctx)
            step = _real(region.step, constant.ctx)
            solver.add(region.contains(constant), constant == z3.ToReal(multiple) * step)
        answer = check()
        return answer, (_values(solver.model(), constants) if answer == "sat" else None)
    finally:
        solver.pop()
