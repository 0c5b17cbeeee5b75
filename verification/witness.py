"""From a satisfying Z3 model to a replayed counterexample, and the words that explain it."""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction
from typing import Any

import z3

from arbitration.arbitrator import Arbitrator
from arbitration.behavior import Behavior
from verification.compile import Compiler
from verification.counterexample import Counterexample, Tick, as_runtime, runtime_typed
from verification.doubles import refine, runtime_reals, solver_check
from verification.model import TickModel
from verification.replay import Observed, replay

__all__ = [
    "concrete_model",
    "replayed",
    "tick_of",
    "truth",
    "undefined_summary",
    "why_not",
]


def truth(model: Any, expression: Any) -> bool:
    """Whether ``expression`` is true in ``model``."""
    return bool(z3.is_true(model.eval(expression, model_completion=True)))


def concrete_model(solver: Any, model: Any, compilers: Sequence[Compiler], ticks: Sequence[TickModel]) -> Any:
    """A model of the same query whose reals (situation and estimated costs) are all doubles.

    When no double-valued model exists (or none is found within the refinement's rounds), ``model``
    itself is returned; its situation then holds a Fraction, and the counterexample built from it is
    flagged as not a runtime situation and never counts as reproduced. (Asking
    :func:`verification.doubles.refine` right after every ``sat`` answer, as the session's check
    should, turns such an answer into ``unsat`` or ``unknown`` instead.)
    """
    if refine(solver, runtime_reals(compilers, ticks), solver_check(solver)) == "sat":
        return solver.model()
    return model


def tick_of(tick: TickModel, compiler: Compiler, model: Any, scope: Arbitrator | None = None) -> Tick:
    """The facts of one tick as the model has them (the path predicted from ``scope``, default the root).

    Only what a replay reads is taken from the model: the active path, the random draws along the
    predicted path, the estimated costs of applicable options and the failures.
    """
    situation = {name: as_runtime(value) for name, value in compiler.values(model).items()}
    priced = [name for name in (*tick.free_cost, *tick.invalid) if truth(model, tick.applicable[name])]
    costs: dict[str, float | Fraction] = {
        name: as_runtime(value)  # type: ignore[misc]
        for name, value in tick.costs(model).items()
        if name in priced
    }
    path = tick.path(model, scope)
    draws: dict[str, str] = {}
    for upper, lower in zip(path or (), (path or ())[1:], strict=False):
        if upper in tick.choice:
            draws[upper] = lower
    return Tick(
        situation=situation,
        active=_active_path(tick, model),
        expected=path,
        failing=tick.true_names(model, tick.fail),
        rejected=tick.true_names(model, tick.reject),
        invalid_costs=tuple(n for n in tick.true_names(model, tick.invalid) if n in priced),
        costs=costs,
        draws=draws,
    )


def _active_path(tick: TickModel, model: Any) -> dict[str, str]:
    """Arbitrator name to active option, walking the (single) active path down from the root."""
    state: dict[str, str] = {}
    node: Any = tick.root
    while isinstance(node, Arbitrator):
        following = next((p.option for p in node.options if truth(model, tick.active[p.option.name])), None)
        if following is None:
            break
        state[node.name] = following.name
        node = following
    return state


def replayed(
    root: Arbitrator,
    ticks: Sequence[Tick],
    summary: str,
    *,
    scope: Arbitrator | None = None,
) -> Counterexample:
    """Replay ``ticks`` and record what the runtime did; reproduced when every path matches."""
    observations: list[Observed] = replay(root, ticks, scope)
    filled = tuple(
        Tick(
            situation=t.situation,
            active=t.active,
            expected=t.expected,
            observed=o.path,
            failing=t.failing,
            rejected=t.rejected,
            invalid_costs=t.invalid_costs,
            costs=t.costs,
            draws=t.draws,
        )
        for t, o in zip(ticks, observations, strict=True)
    )
    # A situation the runtime cannot receive (a Fraction) confirms nothing about the runtime.
    reproduced = all(
        t.expected == t.observed and runtime_typed(t.situation) and runtime_typed(t.costs) for t in filled
    )
    trace = observations[-1].trace if observations else ""
    return Counterexample(filled, reproduced, summary, trace)


def why_not(tick: TickModel, model: Any, name: str) -> str:
    """Why option ``name`` did not yield in its arbitrator, in the graph's words."""
    option = tick.options[name]
    if not truth(model, tick.applicable[name]):
        if isinstance(option, Behavior):
            return f"{name}: not applicable (invocation {option.invocation} is false)"
        return f"{name}: not applicable (no option invocable)"
    if name in tick.fail and truth(model, tick.fail[name]):
        return f"{name}: applicable, but its command fails"
    if name in tick.reject and truth(model, tick.reject[name]):
        return f"{name}: applicable, but the verifier rejects its command"
    if name in tick.invalid and truth(model, tick.invalid[name]):
        return f"{name}: applicable, but its estimated cost is NaN"
    if isinstance(option, Arbitrator) and not truth(model, tick.yields[name]):
        inner = "; ".join(why_not(tick, model, p.option.name) for p in option.options)
        return f"{name}: applicable, but none of its options yields ({inner})"
    if truth(model, tick.chosen[name]):
        return f"{name}: chosen"
    return f"{name}: applicable, but not chosen by its arbitrator's policy"


def undefined_summary(tick: TickModel, model: Any, arbitrator: Arbitrator) -> str:
    """Why ``arbitrator`` yields no command in the model, option by option."""
    reasons = "; ".join(why_not(tick, model, p.option.name) for p in arbitrator.options)
    return f"no option of {arbitrator.name!r} yields a command: {reasons}"
