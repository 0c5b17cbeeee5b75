"""Concrete counterexamples: every variable a value, the active state, and what each tick should do.

Z3 answers in exact rationals; :mod:`verification.doubles` refines a model until every real is a
double, so a counterexample's situation holds values of the variables' runtime types (float, int,
bool, enum name) and the replay feeds exactly those to the real ``tick``. A situation with a value no
double equals (a Fraction: the model could not be refined) is not one the runtime can receive: it is
flagged (:attr:`Counterexample.runtime_situation` is False) and never counts as reproduced.

A replay confirms the *selection*: commands, verifiers, cost estimators and random generators are
stood in for by what the model chose (``commands_stubbed``), so "reproduced" says the arbitration
logic does what the model predicts in that situation, not that the real commands behave so.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

from arbitration.conditions import Value
from verification.doubles import is_double

__all__ = [
    "Counterexample",
    "Tick",
    "as_runtime",
    "json_value",
    "outcome_text",
    "runtime_typed",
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
    costs: Mapping[str, float | Fraction] = field(default_factory=dict)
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
    commands_stubbed: bool = True

    @property
    def runtime_situation(self) -> bool:
        """Whether every tick's situation holds only values the runtime can receive (no Fraction)."""
        return all(runtime_typed(tick.situation) for tick in self.ticks)

    @property
    def confirms(self) -> str:
        """What the replay confirmed, in words (for reports, so nobody mistakes it for more)."""
        if not self.runtime_situation:
            return "nothing: the situation holds a value no double equals, which the runtime cannot receive"
        if not self.reproduced:
            return "nothing: the runtime did not do what the model predicts"
        if self.commands_stubbed:
            return "selection reproduced, commands stubbed (commands, verifiers, estimators, draws modelled)"
        return "selection and commands reproduced"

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
        if not self.runtime_situation:
            verdict = "NO (not a situation the runtime can receive)"
        else:
            verdict = "yes" if self.reproduced else "NO (model and runtime disagree)"
        lines.append(f"  reproduced by the runtime: {verdict}; confirms: {self.confirms}")
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable form."""
        return {
            "summary": self.summary,
            "situation": {name: json_value(v) for name, v in self.situation.items()},
            "active": self.active,
            "reproduced": self.reproduced,
            "runtime_situation": self.runtime_situation,
            "commands_stubbed": self.commands_stubbed,
            "confirms": self.confirms,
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
    """A float when a double is the same number, else the exact Fraction (which no runtime receives)."""
    if isinstance(value, Fraction) and is_double(value):
        return float(value)
    return value


def runtime_typed(situation: Mapping[str, object]) -> bool:
    """Whether every value is of a runtime type: float, int, bool or str (an enum member's name)."""
    return all(type(value) in (float, int, bool, str) for value in situation.values())
