"""Concrete counterexamples: every variable a value, the active state, and what each tick should do.

Z3 answers in exact rationals. A value a float represents exactly is handed to the runtime as that
float; the solver is asked to move the others onto floats, and what cannot move stays an exact
Fraction (Python compares Fractions with floats exactly), so ``x <= 1/3`` cannot flip in the replay.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

import z3

from arbitration.conditions import Value
from verification.compile import Compiler, rational

__all__ = [
    "Counterexample",
    "Tick",
    "as_runtime",
    "floats_first",
    "json_value",
    "outcome_text",
    "value_text",
]


@dataclass(frozen=True, slots=True)
class Tick:
    """One tick of a counterexample: the situation, the state before it and the predicted outcome.

    ``expected`` is the path root to leaf the model predicts (None: no command, an undefined state) and
    ``observed`` what the runtime did on replay. ``failing`` commands raise, ``rejected`` ones are refused
    by their arbitrator's verifier, ``invalid_costs`` are NaN; ``costs`` and ``draws`` are the estimated
    costs and random draws the model chose.
    """

    situation: Mapping[str, Value | Fraction]
    active: Mapping[str, str]
    expected: tuple[str, ...] | None
    observed: tuple[str, ...] | None = None
    failing: tuple[str, ...] = ()
    rejected: tuple[str, ...] = ()
    invalid_costs: tuple[str, ...] = ()
    costs: Mapping[str, Fraction] = field(default_factory=dict)
    draws: Mapping[str, str] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable form (a value no float represents is written as ``"p/q"``)."""
        return {
            "situation": {name: json_value(value) for name, value in self.situation.items()},
            "active": dict(self.active),
            "expected": outcome_text(self.expected),
            "observed": outcome_text(self.observed),
            "failing": list(self.failing),
            "rejected": list(self.rejected),
            "invalid_costs": list(self.invalid_costs),
            "costs": {name: json_value(value) for name, value in self.costs.items()},
            "draws": dict(self.draws),
        }


@dataclass(frozen=True, slots=True)
class Counterexample:
    """A concrete refutation and whether the runtime reproduced it.

    ``situation`` and ``active`` are those of the first tick (``active`` maps arbitrator name to its
    active option's name and is empty in the initial state); bounded properties have one entry per tick
    in ``ticks``. ``reproduced`` is True only when the runtime did exactly what the model predicted.
    """

    ticks: tuple[Tick, ...]
    reproduced: bool
    summary: str
    trace: str = ""

    @property
    def situation(self) -> dict[str, Value | Fraction]:
        """Variable name to value in the first tick."""
        return dict(self.ticks[0].situation)

    @property
    def active(self) -> dict[str, str]:
        """Arbitrator name to active option name before the first tick."""
        return dict(self.ticks[0].active)

    def text(self) -> str:
        """A readable account: the summary, then each tick's situation, state and outcome."""
        lines = [self.summary]
        for number, tick in enumerate(self.ticks):
            prefix = f"tick {number}: " if len(self.ticks) > 1 else ""
            values = ", ".join(f"{name}={value_text(v)}" for name, v in sorted(tick.situation.items()))
            lines.append(f"  {prefix}situation: {values}")
            state = ", ".join(f"{a} -> {o}" for a, o in tick.active.items()) or "nothing active"
            lines.append(f"  {prefix}active before: {state}")
            extras = []
            if tick.failing:
                extras.append("failing commands: " + ", ".join(tick.failing))
            if tick.rejected:
                extras.append("rejected by verifier: " + ", ".join(tick.rejected))
            if tick.invalid_costs:
                extras.append("NaN cost: " + ", ".join(tick.invalid_costs))
            if tick.costs:
                extras.append("costs: " + ", ".join(f"{n}={value_text(c)}" for n, c in tick.costs.items()))
            if tick.draws:
                extras.append("random draws: " + ", ".join(f"{a} -> {o}" for a, o in tick.draws.items()))
            lines.extend(f"  {prefix}{extra}" for extra in extras)
            lines.append(
                f"  {prefix}model: {outcome_text(tick.expected)}; runtime: {outcome_text(tick.observed)}"
            )
        lines.append(
            f"  reproduced by the runtime: {'yes' if self.reproduced else 'NO (model and runtime disagree)'}"
        )
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable form."""
        return {
            "summary": self.summary,
            "situation": {name: json_value(v) for name, v in self.situation.items()},
            "active": self.active,
            "reproduced": self.reproduced,
            "ticks": [tick.to_dict() for tick in self.ticks],
            "trace": self.trace,
        }


def outcome_text(path: tuple[str, ...] | None) -> str:
    """``A > B > C`` for a path, ``no command (undefined state)`` for None."""
    return "no command (undefined state)" if path is None else " > ".join(path)


def value_text(value: object) -> str:
    """A value as a reader wants it: floats in shortest form, exact fractions as ``p/q``."""
    if isinstance(value, Fraction):
        return f"{value.numerator}/{value.denominator}" if value.denominator != 1 else str(value.numerator)
    if isinstance(value, float):
        return repr(value)
    return str(value)


def json_value(value: object) -> Any:
    """A value for JSON: Fractions become ``"p/q"`` strings."""
    if isinstance(value, Fraction):
        return value_text(value)
    return value


def as_runtime(value: Value | Fraction) -> Value | Fraction:
    """A float when the float is the same number, else the exact Fraction."""
    if isinstance(value, Fraction):
        if value.denominator == 1:
            return float(value)
        candidate = float(value)
        if Fraction(candidate) == value:
            return candidate
    return value


def floats_first(
    solver: Any,
    model: Any,
    compilers: Sequence[Compiler],
    extra: Sequence[Any] = (),
) -> Any:
    """A model of the same query whose reals are floats where the solver allows it.

    Pins every non-float real (situation variables of each compiler and the ``extra`` real constants) to
    its nearest float and re-checks; if that fails, pins one at a time, keeping those that fit.
    """
    candidates: list[tuple[Any, Fraction]] = []
    constants = [c for compiler in compilers for c in _reals(compiler)] + list(extra)
    for constant in constants:
        value = model.eval(constant, model_completion=True)
        if not (z3.is_rational_value(value) or z3.is_int_value(value)):
            continue
        exact = (
            Fraction(value.numerator_as_long(), value.denominator_as_long())
            if z3.is_rational_value(value)
            else Fraction(value.as_long())
        )
        if Fraction(float(exact)) != exact:
            candidates.append((constant, Fraction(float(exact))))
    if not candidates:
        return model
    solver.push()
    try:
        solver.add([constant == rational(target) for constant, target in candidates])
        if solver.check() == z3.sat:
            return solver.model()
    finally:
        solver.pop()
    best = model
    solver.push()
    try:
        for constant, target in candidates:
            solver.push()
            solver.add(constant == rational(target))
            if solver.check() == z3.sat:
                best = solver.model()
                solver.pop()
                solver.add(constant == rational(target))
            else:
                solver.pop()
    finally:
        solver.pop()
    return best


def _reals(compiler: Compiler) -> list[Any]:
    return [
        compiler.constants[name] for name, variable in compiler.declared.items() if variable.kind == "real"
    ]
