"""Properties over consecutive ticks: the active state carried from tick to tick, bounded change per tick.

``bounded`` unrolls k ticks from the initial state (nothing active) and searches a violation; where none
exists it tries k-induction (any k+1 ticks from any consistent state whose first windows are fine are
fine at the last) so the bounded result becomes a proof for all ticks. Situations change per tick within
``steps`` (variable name to the largest change per tick); variables not named change freely.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import z3

from arbitration.arbitrator import Arbitrator, iter_options
from arbitration.behavior import Behavior
from arbitration.conditions import NumericVariable
from arbitration.cost import CostArbitrator
from arbitration.domain import Domain
from arbitration.sequence import SequenceArbitrator
from verification.compile import Compiler, rational
from verification.doubles import refined_check, runtime_reals
from verification.errors import BadPropertyError
from verification.fast import Logic, fresh
from verification.model import TickModel, tick_model
from verification.result import Result
from verification.session import Budget, domain_name, graph_domain
from verification.witness import concrete_model, replayed, tick_of, truth

__all__ = [
    "BOUNDED_PROPERTIES",
    "DEFAULT_TIMEOUT_S",
    "bounded",
    "unroll",
]

BOUNDED_PROPERTIES: tuple[str, ...] = ("no_oscillation", "commitment_honoured", "sequence_in_order")
DEFAULT_TIMEOUT_S = 60.0


@dataclass(frozen=True, slots=True)
class _Check:
    """One temporal property: window width in ticks and the violations starting at a tick."""

    name: str
    width: int
    violations: Callable[[Sequence[TickModel], int], list[tuple[str, Any]]]
    holds: str
    subject: str


@dataclass
class _Unrolling:
    solver: Any
    compilers: list[Compiler]
    ticks: list[TickModel]
    logic: Logic


def unroll(
    root: Arbitrator, domain: Domain, count: int, steps: Mapping[str, float], robust: bool, initial: bool
) -> _Unrolling:
    """``count`` ticks of ``root`` chained by their active states (from the initial state if ``initial``),
    each situation in ``domain`` and changing at most ``steps`` per tick; commands trusted as facts."""
    logic = fresh()
    solver = z3.Solver(ctx=logic.ctx)
    compilers: list[Compiler] = []
    ticks: list[TickModel] = []
    for t in range(count):
        compiler = Compiler(suffix=f"@{t}", logic=logic)
        solver.add([expression for _, expression in compiler.domain(domain)])
        active = ticks[-1].next_active() if ticks else None
        tick = tick_model(root, compiler, tag=f"@{t}", robust=robust, active=active)
        solver.add(compiler.type_constraints())
        solver.add(tick.constraints)
        solver.add(list(tick.trust.values()))
        if t == 0 and initial:
            solver.add(tick.initial())
        if compilers:
            previous = compilers[-1]
            for name, step in steps.items():
                change = compiler.constants[name] - previous.constants[name]
                bound = rational(step, logic.ctx)
                solver.add(change <= bound, change >= -bound)
        compilers.append(compiler)
        ticks.append(tick)
    return _Unrolling(solver, compilers, ticks, logic)


def _oscillations(ticks: Sequence[TickModel], t: int) -> list[tuple[str, Any]]:
    first = ticks[0]
    found = []
    for option in first.options.values():
        if isinstance(option, CostArbitrator) and len(option.options) > 1:
            name = option.name
            flips = [
                z3.And(
                    ticks[t].selected[p.option.name],
                    ticks[t + 1].selected[name],
                    z3.Not(ticks[t + 1].selected[p.option.name]),
                    ticks[t + 2].selected[p.option.name],
                )
                for p in option.options
            ]
            found.append(
                (f"cost arbitrator {name!r} switches away and back in ticks {t}-{t + 2}", z3.Or(flips))
            )
    return found


def _uninterruptable(tick: TickModel, name: str) -> bool:
    while name in tick.slots:
        slot = tick.slots[name]
        if slot.placement.interruptable and not isinstance(slot.arbitrator, SequenceArbitrator):
            return False
        name = slot.arbitrator.name
    return True


def _preemptions(ticks: Sequence[TickModel], t: int) -> list[tuple[str, Any]]:
    tick = ticks[t]
    root = tick.root.name
    found = []
    for name, option in tick.options.items():
        if option is tick.root or not _uninterruptable(tick, name):
            continue
        logic = tick.compiler.logic
        broken = logic.conj(
            [tick.active[name], tick.commitment[name], tick.yields[root], logic.neg(tick.selected[name])]
        )
        what = (
            f"commitment {option.commitment}"
            if isinstance(option, Behavior)
            else "its active option committed"
        )
        found.append((f"committed {name!r} ({what}) loses control in tick {t}", broken))
    return found


def _sequence_jumps(ticks: Sequence[TickModel], t: int) -> list[tuple[str, Any]]:
    tick = ticks[t]
    found = []
    for option in tick.options.values():
        if isinstance(option, SequenceArbitrator) and option.options:
            children = [p.option.name for p in option.options]
            idle = z3.Not(z3.Or([tick.active[c] for c in children]))
            jumps = []
            for j, child in enumerate(children):
                allowed = [tick.active[child]]
                if j >= 1:
                    allowed.append(tick.active[children[j - 1]])
                else:
                    allowed.extend([idle, tick.active[children[-1]]])
                jumps.append(z3.And(tick.selected[child], z3.Not(z3.Or(allowed))))
            found.append((f"sequence {option.name!r} runs an option out of order in tick {t}", z3.Or(jumps)))
    return found


_CHECKS: dict[str, _Check] = {
    "no_oscillation": _Check(
        "no_oscillation",
        3,
        _oscillations,
        "no cost arbitrator switches to another option and straight back",
        "no cost arbitrator with two or more options",
    ),
    "commitment_honoured": _Check(
        "commitment_honoured",
        1,
        _preemptions,
        "no committed option on a path of non-interruptable placements loses control while the graph yields",
        "no option on a path of non-interruptable placements",
    ),
    "sequence_in_order": _Check(
        "sequence_in_order",
        1,
        _sequence_jumps,
        "every sequence stays, advances by one, or restarts after its last",
        "no sequence arbitrator",
    ),
}


def _any(items: list[tuple[str, Any]], logic: Logic) -> Any:
    return z3.Or([expression for _, expression in items]) if items else logic.false


def bounded(
    root: Arbitrator,
    domain: Domain | None = None,
    k: int = 3,
    *,
    steps: Mapping[str, float] | None = None,
    properties: Sequence[str] = BOUNDED_PROPERTIES,
    induction: bool = True,
    robust: bool = False,
    timeout_s: float = DEFAULT_TIMEOUT_S,
) -> tuple[Result, ...]:
    """Check the temporal ``properties`` over ``k`` ticks from the initial state, then try k-induction.

    ``proved`` only when k-induction closes (the property holds for all ticks); ``bounded`` when it held
    for the ``k`` ticks searched but induction failed, timed out or was not asked; ``vacuous`` when the
    graph has nothing the property speaks of, or the domain is unsatisfiable. A counterexample has one
    situation per tick, replayed tick by tick. Commands are trusted as facts, so a result rests on the
    commands of every behavior (``robust``: of the fallbacks).
    """
    if not isinstance(k, int) or k < 1:
        raise BadPropertyError(f"bounded needs k >= 1 ticks, got {k!r}")
    unknown_names = [p for p in properties if p not in _CHECKS]
    if unknown_names:
        raise BadPropertyError(f"unknown bounded properties {unknown_names}; known: {list(_CHECKS)}")
    checked = graph_domain(root, domain)
    named = domain_name(root, checked)
    changes = _steps(checked, steps or {})
    empty = _empty(checked, timeout_s)
    trusted = tuple(o.name for o in iter_options(root) if isinstance(o, Behavior) and not robust) or tuple(
        p.option.name
        for a in iter_options(root)
        if isinstance(a, Arbitrator)
        for p in a.options
        if p.fallback and isinstance(p.option, Behavior)
    )
    results: list[Result] = []
    base: _Unrolling | None = None
    step: _Unrolling | None = None
    for name in properties:
        check = _CHECKS[name]
        started = time.perf_counter()
        budget = Budget(timeout_s)
        label = f"bounded {name}"
        if k < check.width:
            results.append(
                Result(
                    label, "unknown", 0.0, f"needs k >= {check.width} ticks, got k = {k}", details={"k": k}
                )
            )
            continue
        if base is None:
            base = unroll(root, checked, k, changes, robust, initial=True)
        windows = [v for t in range(k - check.width + 1) for v in check.violations(base.ticks, t)]
        if not windows:
            results.append(
                Result(
                    label,
                    "vacuous",
                    time.perf_counter() - started,
                    f"nothing to check ({check.subject} in the graph)",
                    details={"k": k, "unbounded": False},
                    domain=named,
                )
            )
            continue
        if empty:
            results.append(
                Result(
                    label,
                    "vacuous",
                    time.perf_counter() - started,
                    "the domain is unsatisfiable: no situation satisfies its bounds and assumptions",
                    details={"k": k, "unbounded": False},
                    domain=named,
                )
            )
            continue
        reals = runtime_reals(base.compilers, base.ticks)
        answer = _solve(base.solver, budget, z3.Or([e for _, e in windows]), reals)
        if answer == z3.sat:
            model = concrete_model(base.solver, base.solver.model(), base.compilers, base.ticks)
            base.solver.pop()
            found = _counterexample(root, label, started, base, model, windows, check, k)
            results.append(dataclasses.replace(found, domain=named))
            continue
        base.solver.pop()
        if answer != z3.unsat:
            results.append(
                Result(
                    label,
                    "unknown",
                    time.perf_counter() - started,
                    f"undecided within {timeout_s:g} s at k = {k}",
                    details={"k": k},
                    domain=named,
                )
            )
            continue
        unbounded = False
        note = ""
        if induction:
            if step is None:
                step = unroll(root, checked, k + 1, changes, robust, initial=False)
            last = k + 1 - check.width
            earlier = [_any(check.violations(step.ticks, t), step.logic) for t in range(last)]
            latest = _any(check.violations(step.ticks, last), step.logic)
            goal = z3.And(*[z3.Not(e) for e in earlier], latest)
            induction_answer = _solve(step.solver, budget, goal, runtime_reals(step.compilers, step.ticks))
            step.solver.pop()
            unbounded = induction_answer == z3.unsat
            if not unbounded:
                note = f"; k-induction at k = {k} did not close" + (
                    " (timeout)" if induction_answer != z3.sat else " (an unreachable state breaks the step)"
                )
        scope = (
            f"for all ticks (k-induction at k = {k})"
            if unbounded
            else f"for the first {k} ticks from the initial state"
        )
        results.append(
            Result(
                label,
                "proved" if unbounded else "bounded",
                time.perf_counter() - started,
                f"{check.holds}, {scope}{note}",
                details={"k": k, "unbounded": unbounded},
                domain=named,
                commands=trusted,
            )
        )
    return tuple(results)


def _solve(solver: Any, budget: Budget, goal: Any, reals: list[Any]) -> Any:
    """Push, assert ``goal`` and check within the budget (the caller pops); a sat answer is refined
    into doubles, so it always means ticks the runtime can receive."""
    solver.push()
    solver.add(goal)
    remaining = budget.remaining_ms()
    if remaining <= 0:
        return z3.unknown
    solver.set("timeout", max(1, remaining))
    answer = refined_check(solver, reals)
    return z3.sat if answer == "sat" else z3.unsat if answer == "unsat" else z3.unknown


def _counterexample(
    root: Arbitrator,
    label: str,
    started: float,
    unrolling: _Unrolling,
    model: Any,
    windows: list[tuple[str, Any]],
    check: _Check,
    k: int,
) -> Result:
    broken = next((text for text, expression in windows if truth(model, expression)), windows[0][0])
    end = k
    for t in range(k - check.width + 1):
        if any(truth(model, e) for _, e in check.violations(unrolling.ticks, t)):
            end = t + check.width
            break
    facts = [tick_of(unrolling.ticks[t], unrolling.compilers[t], model) for t in range(end)]
    paths = " ; ".join(" > ".join(f.expected) if f.expected else "no command" for f in facts)
    summary = f"{broken}: {paths}"
    witness = replayed(root, facts, summary)
    return Result(
        label,
        "counterexample",
        time.perf_counter() - started,
        summary,
        (witness,),
        {"k": k, "unbounded": False},
    )


def _empty(domain: Domain, timeout_s: float) -> bool:
    """Whether no situation satisfies ``domain`` (then every bounded property is vacuous)."""
    compiler = Compiler()
    solver = z3.Solver(ctx=compiler.ctx)
    solver.add([expression for _, expression in compiler.domain(domain)])
    solver.add(compiler.type_constraints())
    solver.set("timeout", Budget(timeout_s).remaining_ms())
    return bool(solver.check() == z3.unsat)


def _steps(domain: Domain, steps: Mapping[str, float]) -> dict[str, float]:
    variables = domain.variables
    checked: dict[str, float] = {}
    for name, step in steps.items():
        variable = variables.get(name)
        if not isinstance(variable, NumericVariable):
            raise BadPropertyError(
                f"step bound for {name!r}: the domain has no numeric variable of that name"
            )
        if not (isinstance(step, int | float) and step >= 0):
            raise BadPropertyError(f"step bound for {name!r} must be a number >= 0, got {step!r}")
        checked[name] = float(step)
    return checked
