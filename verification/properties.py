"""The single-tick properties: no undefined state, fallback reachability, no dead behavior.

Each is a function of the graph and the domain returning a :class:`~verification.result.Result`; a
counterexample is concrete and replayed through the runtime before it is reported.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from fractions import Fraction
from typing import Any

import z3

from arbitration.arbitrator import Arbitrator
from arbitration.behavior import Behavior
from arbitration.conditions import And, Condition
from arbitration.cost import CostArbitrator
from arbitration.domain import Domain
from arbitration.errors import UndefinedStateError
from arbitration.option import Placement
from arbitration.random_arbitrator import RandomArbitrator
from arbitration.sequence import SequenceArbitrator
from arbitration.situation import Situation
from verification.counterexample import Counterexample, Tick, as_runtime
from verification.errors import BadPropertyError
from verification.explain import because
from verification.fast import TRUE, conj, disj, neg
from verification.replay import runtime_values, set_active, staged
from verification.result import Result, Status, combine
from verification.session import Budget, Session, SessionPool, open_session, session_for
from verification.witness import concrete_model, replayed, tick_of, undefined_summary

__all__ = [
    "DEFAULT_TIMEOUT_S",
    "fallback_reachable",
    "no_dead_behavior",
    "no_undefined_state",
]

DEFAULT_TIMEOUT_S = 60.0
#: Ticks from the initial state a bounded search for a run reaching a leaf explores (no_dead_behavior).
DEFAULT_DEPTH = 4


def _unknown(name: str, started: float, session: Session | None, what: str) -> Result:
    reason = session.reason if session is not None and session.reason else "solver gave up"
    domain = session.domain_name if session is not None else ""
    return Result(name, "unknown", time.perf_counter() - started, f"{what}: {reason}", domain=domain)


def _vacuous(name: str, started: float, session: Session) -> Result:
    """The result of every property under a domain no situation satisfies."""
    return Result(
        name,
        "vacuous",
        time.perf_counter() - started,
        "the domain is unsatisfiable: no situation satisfies its bounds and assumptions, so nothing was "
        "checked",
        domain=session.domain_name,
    )


def _witness(session: Session, summary: str, scope: Arbitrator | None = None) -> Counterexample:
    model = concrete_model(session.solver, session.solver.model(), [session.compiler], [session.tick])
    tick = tick_of(session.tick, session.compiler, model, scope)
    return replayed(session.root, [tick], summary, scope=scope)


def _ask_witness(session: Session, goal: Any) -> Any:
    """Push, assert ``goal`` and check, leaving the model readable; the caller pops."""
    session.solver.push()
    session.solver.add(goal)
    return session.check()


# -------------------------------------------------------------------------------------------------
# No undefined state


def no_undefined_state(
    root: Arbitrator,
    domain: Domain | None = None,
    robust: bool = False,
    timeout_s: float = DEFAULT_TIMEOUT_S,
    *,
    pool: SessionPool | None = None,
) -> Result:
    """Under the domain, for every consistent active state, the root yields a command.

    Commands are assumed to succeed where their preconditions hold (``robust``: only the fallbacks'), and
    may fail elsewhere. ``robust`` also lets every non-fallback placement under a verifier be rejected
    (and estimated costs be NaN): the graph must still yield, through its fallbacks. A proof names, from
    its unsat core, the behaviors whose command success it rests on.
    """
    name = "no_undefined_state" + (" (robust)" if robust else "")
    started = time.perf_counter()
    session = session_for(root, domain, Budget(timeout_s), robust, pool)
    if session.empty_domain:
        return _vacuous(name, started, session)
    goal = z3.Not(session.tick.yields[root.name])
    answer, commands, domain_core = session.prove(goal)
    if answer == "unknown":
        return _unknown(name, started, session, "undecided")
    if answer == "unsat":
        scope = " even when any non-fallback command fails or is rejected" if robust else ""
        return Result(
            name,
            "proved",
            time.perf_counter() - started,
            f"{root.name!r} yields a command in every situation of the domain and every consistent "
            f"active state{scope}: {because(session, commands, domain_core)}",
            domain=session.domain_name,
            commands=commands,
            assumptions=tuple(domain_core),
        )
    answer = _ask_witness(session, goal)
    try:
        if answer != "sat":
            return _unknown(name, started, session, "undecided")
        summary = undefined_summary(session.tick, session.solver.model(), root)
        witness = _witness(session, summary)
    finally:
        session.solver.pop()
    return Result(
        name, "counterexample", time.perf_counter() - started, summary, (witness,), domain=session.domain_name
    )


# -------------------------------------------------------------------------------------------------
# Fallback reachability


def fallback_reachable(
    root: Arbitrator,
    domain: Domain | None = None,
    timeout_s: float = DEFAULT_TIMEOUT_S,
    *,
    pool: SessionPool | None = None,
) -> Result:
    """Each fallback's invocation is valid, it wins whenever nothing else applies, and it can be selected.

    The root must have an option placed as fallback; each fallback placement anywhere in the graph is
    checked in its own arbitrator.
    """
    name = "fallback_reachable"
    started = time.perf_counter()
    session = session_for(root, domain, Budget(timeout_s), False, pool)
    if session.empty_domain:
        return _vacuous(name, started, session)
    tick = session.tick
    fallbacks: list[tuple[Arbitrator, Placement]] = [
        (arbitrator, placement)
        for arbitrator in (o for o in tick.options.values() if isinstance(o, Arbitrator))
        for placement in arbitrator.options
        if placement.fallback
    ]
    statuses: list[Status] = []
    findings: list[str] = []
    witnesses: list[Counterexample] = []
    if not any(arbitrator is root for arbitrator, _ in fallbacks):
        statuses.append("counterexample")
        text = f"{root.name!r} has no option placed as fallback"
        answer = _ask_witness(session, z3.Not(tick.yields[root.name]))
        try:
            if answer == "sat":
                summary = undefined_summary(tick, session.solver.model(), root)
                witnesses.append(_witness(session, f"{text}; where one is needed: {summary}"))
                text += "; there are situations where no option yields"
            elif answer == "unknown":
                statuses.append("unknown")
        finally:
            session.solver.pop()
        findings.append(text)
    for arbitrator, placement in fallbacks:
        status, text, found = _one_fallback(session, arbitrator, placement)
        statuses.append(status)
        findings.append(text)
        witnesses.extend(found)
    status = combine(statuses)
    return Result(
        name,
        status,
        time.perf_counter() - started,
        "; ".join(findings) if findings else "no fallback to check",
        tuple(witnesses),
        {"fallbacks": [p.option.name for _, p in fallbacks]},
        domain=session.domain_name,
        commands=tuple(p.option.name for _, p in fallbacks if isinstance(p.option, Behavior)),
    )


def _one_fallback(
    session: Session, arbitrator: Arbitrator, placement: Placement
) -> tuple[Status, str, list[Counterexample]]:
    tick = session.tick
    option = placement.option
    name = option.name
    invocation = tick.invocation[name]
    witnesses: list[Counterexample] = []
    problems: list[str] = []
    undecided = False

    answer = _ask_witness(session, z3.Not(invocation))
    try:
        if answer == "sat":
            summary = f"invocation of fallback {name!r} ({option.invocation}) is false in this situation"
            witness = _witness(session, summary)
            runtime_false = not option.invocable(_runtime(witness))
            witnesses.append(_with_reproduced(witness, witness.reproduced and runtime_false))
            problems.append(f"its invocation {option.invocation} is not valid under the domain")
        undecided |= answer == "unknown"
    finally:
        session.solver.pop()

    others = [tick.applicable[p.option.name] for p in arbitrator.options if p.option is not option]
    nothing_else = z3.Not(z3.Or(others)) if others else z3.BoolVal(True)
    answer = _ask_witness(session, z3.And(nothing_else, z3.Not(tick.chosen[name])))
    try:
        if answer == "sat":
            summary = (
                f"no option of {arbitrator.name!r} but fallback {name!r} applies, yet {name!r} is not chosen"
            )
            witnesses.append(_witness(session, summary, scope=arbitrator))
            problems.append(
                f"it is not chosen by {arbitrator.name!r} in a situation where nothing else applies"
            )
        undecided |= answer == "unknown"
    finally:
        session.solver.pop()

    answer = session.ask(tick.selected[name])
    if answer == "unsat":
        problems.append("it is never selected")
    undecided |= answer == "unknown"

    if problems:
        return (
            "counterexample",
            f"fallback {name!r} in {arbitrator.name!r}: " + "; ".join(problems),
            witnesses,
        )
    if undecided:
        return "unknown", f"fallback {name!r} in {arbitrator.name!r}: undecided ({session.reason})", witnesses
    return (
        "proved",
        f"fallback {name!r} in {arbitrator.name!r}: invocation {option.invocation} valid under the domain, "
        "chosen whenever nothing else applies, and selected in some situation",
        witnesses,
    )


def _runtime(witness: Counterexample) -> dict[str, Any]:
    return runtime_values(witness.situation)


def _with_reproduced(witness: Counterexample, reproduced: bool) -> Counterexample:
    return Counterexample(witness.ticks, reproduced, witness.summary, witness.trace)


# -------------------------------------------------------------------------------------------------
# No dead behavior


def no_dead_behavior(
    root: Arbitrator,
    domain: Domain | None = None,
    timeout_s: float = DEFAULT_TIMEOUT_S,
    *,
    pool: SessionPool | None = None,
    depth: int = DEFAULT_DEPTH,
) -> Result:
    """Each leaf can gain control in some run of ticks from the initial state (nothing active).

    Liveness is asked from the initial state, never from an arbitrary active state, with the situation
    free to change between ticks. Three arguments, cheapest first:

    1. *runs*: a domain-only solver proposes a situation clearing the path to a leaf (after a run that
       reaches the option a sequence must finish first); the runtime itself, from the initial state,
       confirms that it selects the leaf. Every leaf a confirmed run selects is alive.
    2. *induction*: a leaf that no consistent state selects while it is inactive, given that the leaves
       already shown dead stay inactive, is dead for all ticks (the set of dead leaves is an inductive
       invariant), e.g. the second option of a sequence whose first never runs.
    3. *bounded search*: the rest are searched for a run of up to ``depth`` ticks with the full model; a
       leaf not found is reported ``bounded`` (unreachable within ``depth`` ticks, not proven dead).

    A run through a cost arbitrator with an estimator, where a rival was applicable too, holds only if the
    estimator ranks the leaf lowest there: such leaves are listed apart (``details["if_ranked_lowest"]``)
    and in the result's assumptions. A dead leaf is explained by an unsat core in the graph's words.
    """
    name = "no_dead_behavior"
    started = time.perf_counter()
    if not isinstance(depth, int) or depth < 1:
        raise BadPropertyError(f"no_dead_behavior needs depth >= 1 ticks, got {depth!r}")
    budget = Budget(timeout_s)
    session = session_for(root, domain, budget, False, pool)
    if session.empty_domain:
        return _vacuous(name, started, session)
    tick = session.tick
    leaves = tick.leaves()
    search = _Liveness(session)
    for leaf in leaves:
        if budget.expired():
            break
        search.run_to(leaf)
    contradictory: dict[str, tuple[str, list[str]]] = {}
    for leaf in leaves:
        if budget.expired():
            break
        if leaf.name not in search.alive:
            answer, found = search.local.invocation(leaf)
            if answer == "unsat" and found is not None:
                contradictory[leaf.name] = found
    dead: dict[str, list[str]] = {leaf: [] for leaf in contradictory}
    open_leaves = [leaf for leaf in leaves if leaf.name not in search.alive and leaf.name not in dead]
    undecided = _induction(session, open_leaves, dead)
    bounded_out: list[str] = []
    if undecided and not budget.expired():
        undecided, bounded_out = search.bounded_search(
            [leaf for leaf in leaves if leaf.name in undecided], depth
        )
    if budget.expired():
        session.reason = session.reason or budget.timeout_text()
    decided = set(search.alive) | set(dead) | set(bounded_out)
    undecided = [leaf.name for leaf in leaves if leaf.name not in decided]
    ranked = sorted(
        (n for n in search.alive if n not in search.unconditional), key=[x.name for x in leaves].index
    )
    assumptions = tuple(
        f"the estimator of {search.alive[n]!r} ranks {n!r} lowest in some situation" for n in ranked
    )
    alive_commands = tuple(leaf.name for leaf in leaves if leaf.name in search.alive)
    details: dict[str, Any] = {
        "dead": [leaf.name for leaf in leaves if leaf.name in dead],
        "unreached": bounded_out,
        "depth": depth,
        "undecided": undecided,
        "if_ranked_lowest": ranked,
        "runs": {n: len(run) for n, run in search.runs.items()},
    }
    common = {"domain": session.domain_name, "commands": alive_commands, "assumptions": assumptions}
    if dead:
        return _dead_result(session, leaves, dead, contradictory, details, started, common)
    seconds = time.perf_counter() - started
    if undecided:
        return Result(
            name,
            "unknown",
            seconds,
            f"undecided for {', '.join(undecided)}: {session.reason or 'solver gave up'}",
            details=details,
            **common,  # type: ignore[arg-type]
        )
    if bounded_out:
        return Result(
            name,
            "bounded",
            seconds,
            f"{', '.join(bounded_out)} gain control in no run of up to {depth} ticks from the initial state "
            "(bounded search; neither a longer run nor an inductive argument that they are dead was found)",
            details=details,
            **common,  # type: ignore[arg-type]
        )
    text = f"every one of the {len(leaves)} behaviors of {root.name!r} gains control in some run from the "
    text += "initial state, assuming the commands along the run succeed"
    if ranked:
        text += (
            f"; {', '.join(ranked)} only if {'its' if len(ranked) == 1 else 'their'} cost estimator ranks "
            f"{'it' if len(ranked) == 1 else 'them'} lowest"
        )
    return Result(name, "proved", seconds, text, details=details, **common)  # type: ignore[arg-type]


def _dead_result(
    session: Session,
    leaves: list[Behavior],
    dead: dict[str, list[str]],
    contradictory: dict[str, tuple[str, list[str]]],
    details: dict[str, Any],
    started: float,
    common: dict[str, Any],
) -> Result:
    """A counterexample naming the dead leaves, each explained in the graph's words."""
    explainer: Session | None = None
    reasons: list[str] = []
    witnesses: list[Counterexample] = []
    cores: dict[str, list[str]] = {}
    for leaf in leaves:
        if leaf.name not in dead:
            continue
        if leaf.name in contradictory:
            text, core = contradictory[leaf.name]
        elif dead[leaf.name]:
            after = ", ".join(repr(n) for n in dead[leaf.name])
            text = f"{leaf.name!r} never gains control from the initial state: it can only follow {after}, "
            text += "which never run."
            core = list(dead[leaf.name])
        else:
            if explainer is None:
                explainer = open_session(
                    session.root,
                    session.domain,
                    session.budget,
                    suppressible=True,
                    minimize_cores=True,
                    compiler=session.compiler,
                )
            text, core = _explain_shadowed(explainer, leaf)
        if leaf.name not in contradictory and not session.budget.expired():
            witness = _shadowing_witness(session, leaf)
            if witness is not None:
                witnesses.append(witness)
        reasons.append(text)
        cores[leaf.name] = core
    explanation = f"dead behaviors: {', '.join(details['dead'])}. " + " ".join(reasons)
    if details["unreached"]:
        explanation += f" Not reached within {details['depth']} ticks: {', '.join(details['unreached'])}."
    if details["undecided"]:
        explanation += f" Undecided: {', '.join(details['undecided'])}."
    return Result(
        "no_dead_behavior",
        "counterexample",
        time.perf_counter() - started,
        explanation,
        tuple(witnesses),
        {**details, "cores": cores},
        **common,
    )


def _induction(session: Session, candidates: list[Behavior], dead: dict[str, list[str]]) -> list[str]:
    """Grow ``dead`` (leaf to the dead leaves its argument needs) to a fixpoint; the leaves left open.

    A leaf no consistent state selects while it is inactive, given every leaf in ``dead`` inactive, is
    dead: "all of them inactive" holds initially and is kept by every tick, so it holds in every reachable
    state. Assumption literals name which dead leaves an argument needed.
    """
    tick = session.tick
    remaining = list(candidates)
    changed = True
    while changed and remaining:
        changed = False
        still: list[Behavior] = []
        for leaf in remaining:
            if session.budget.expired():
                still.append(leaf)
                continue
            quiet = {neg(tick.active[n]).get_id(): n for n in dead}
            literals = [neg(tick.active[n]) for n in dead]
            session.solver.push()
            try:
                session.solver.add(conj([tick.selected[leaf.name], neg(tick.active[leaf.name])]))
                answer = session.check(*literals)
                core = (
                    [quiet[i] for i in _ids(session.solver.unsat_core()) if i in quiet]
                    if answer == "unsat"
                    else []
                )
            finally:
                session.solver.pop()
            if answer == "unsat":
                dead[leaf.name] = [n for n in dead if n in core]
                changed = True
            else:
                still.append(leaf)
        remaining = still
    return [leaf.name for leaf in remaining]


def _ids(items: Any) -> list[int]:
    return [item.get_id() for item in items]


class _Liveness:
    """Runs from the initial state that the runtime confirms, found leaf by leaf with a cheap solver."""

    def __init__(self, session: Session) -> None:
        self.session = session
        self.root = session.root
        self.local = _Local(session)
        self.runs: dict[str, list[Tick]] = {}
        #: Alive leaves, each with the estimator arbitrator its run needs to rank it lowest ("" if none).
        self.alive: dict[str, str] = {}
        self.unconditional: set[str] = set()
        self._tried: set[str] = set()
        self._estimators = [
            option
            for option in session.tick.options.values()
            if isinstance(option, CostArbitrator) and option.estimator is not None
        ]

    def run_to(self, leaf: Behavior) -> list[Tick] | None:
        """A confirmed run from the initial state that selects ``leaf``, found or built (None: none)."""
        if leaf.name in self.runs:
            return self.runs[leaf.name]
        if leaf.name in self._tried or self.session.budget.expired():
            return None
        self._tried.add(leaf.name)
        # First a run no estimator ranking decides (rivals under estimators not invocable), then any.
        for unranked in (True, False) if self._estimators else (False,):
            found = self.local.clear_path(self.session.tick, leaf, unranked=unranked)
            if found is None:
                continue
            probe, before = found
            run = [probe]
            if before is not None:
                prefix = self.run_to(before)
                if prefix is None:
                    continue
                run = [*prefix, probe]
            self.confirm(run)
            if leaf.name in self.unconditional:
                break
        return self.runs.get(leaf.name)

    def confirm(self, run: list[Tick]) -> None:
        """Tick ``run`` from the initial state through the runtime; record every leaf it selects."""
        ranked = ""
        for index, (path, here) in enumerate(run_paths(self.root, run, self._estimators)):
            if path is None:
                return
            ranked = ranked or here
            leaf = path[-1]
            if leaf not in self.runs or (ranked == "" and leaf not in self.unconditional):
                self.runs[leaf] = run[: index + 1]
                self.alive[leaf] = ranked
                if ranked == "":
                    self.unconditional.add(leaf)

    def bounded_search(self, leaves: list[Behavior], depth: int) -> tuple[list[str], list[str]]:
        """Search runs of up to ``depth`` ticks for ``leaves`` with the full model; (undecided, unreached)."""
        from verification.bounded import unroll

        session = self.session
        unrolling = unroll(session.root, session.domain, depth, {}, False, initial=True)
        undecided: list[str] = []
        unreached: list[str] = []
        for leaf in leaves:
            if leaf.name in self.alive:
                continue
            remaining = session.budget.remaining_ms()
            if remaining <= 0:
                undecided.append(leaf.name)
                continue
            unrolling.solver.push()
            try:
                unrolling.solver.add(disj([t.selected[leaf.name] for t in unrolling.ticks]))
                unrolling.solver.set("timeout", max(1, remaining))
                answer = unrolling.solver.check()
                if answer == z3.sat:
                    model = concrete_model(
                        unrolling.solver, unrolling.solver.model(), unrolling.compilers, unrolling.ticks
                    )
                    pairs = zip(unrolling.ticks, unrolling.compilers, strict=True)
                    run = [tick_of(t, c, model) for t, c in pairs]
            finally:
                unrolling.solver.pop()
            if answer == z3.sat:
                self.confirm(run)
                if leaf.name not in self.alive:
                    undecided.append(leaf.name)
                    session.reason = f"the run the model found for {leaf.name!r} is not what the runtime does"
            elif answer == z3.unsat:
                unreached.append(leaf.name)
            else:
                undecided.append(leaf.name)
                session.reason = session.reason or unrolling.solver.reason_unknown()
        return undecided, unreached


def run_paths(
    root: Arbitrator, run: Sequence[Tick], estimators: Sequence[CostArbitrator] = ()
) -> list[tuple[tuple[str, ...] | None, str]]:
    """The path the runtime chooses in each tick of ``run`` from the initial state, with commands, draws
    and estimated costs as the ticks give them; beside each path, the estimator arbitrator on it whose
    ranking decided among several applicable options ("" when none did)."""
    found: list[tuple[tuple[str, ...] | None, str]] = []
    with staged(root) as stage:
        set_active(root, {})
        for step in run:
            values = runtime_values(step.situation)
            stage.tick, stage.values = step, values
            contested = {e.name for e in estimators if len(e.applicable_indices(values)) > 1}
            try:
                path = root.tick(Situation(values)).path
            except UndefinedStateError:
                found.append((None, ""))
                break
            ranked = next((n for n in path if n in contested), "")
            found.append((path, ranked))
    return found


def _conjuncts(condition: Condition) -> tuple[Condition, ...]:
    return condition.items if isinstance(condition, And) else (condition,)


class _Local:
    """A small solver with the domain only: invocations and clear paths, without the graph's selection."""

    def __init__(self, session: Session) -> None:
        self.session = session
        self.compiler = session.compiler
        self.solver = z3.Solver()
        self.tracked: dict[str, str] = {}
        for number, (label, expression) in enumerate(self.compiler.domain(session.domain)):
            marker = z3.Bool(f"local#{number}")
            self.tracked[str(marker)] = label
            self.solver.assert_and_track(expression, marker)
        self.solver.add(self.compiler.type_constraints())
        self.literals: dict[object, Any] = {}

    def literal(self, key: object, expression: Any) -> Any:
        """A boolean that implies ``expression``, asserted once: later checks only name it."""
        found = self.literals.get(key)
        if found is None:
            found = self.literals[key] = z3.Bool(f"local-literal#{len(self.literals)}")
            self.solver.add(disj([neg(found), expression]))
        return found

    def _check(self, *assumptions: Any) -> str:
        remaining = self.session.budget.remaining_ms()
        if remaining <= 0:
            self.session.reason = f"timeout after {self.session.budget.timeout_s:g} s"
            return "unknown"
        self.solver.set("timeout", max(1, remaining))
        return str(self.solver.check(*assumptions))

    def invocation(self, leaf: Behavior) -> tuple[str, tuple[str, list[str]] | None]:
        """Can the invocation hold under the domain? If not, the core in the graph's words."""
        parts = _conjuncts(leaf.invocation)
        markers: dict[str, str] = {}
        self.solver.push()
        try:
            for number, part in enumerate(parts):
                marker = z3.Bool(f"invocation#{leaf.name}#{number}")
                markers[str(marker)] = f"invocation of {leaf.name}: {part}"
                self.solver.assert_and_track(self.compiler.condition(part), marker)
            answer = self._check()
            if answer != "unsat":
                return answer, None
            core_items = [str(item) for item in self.solver.unsat_core()]
        finally:
            self.solver.pop()
        core = [self.tracked[i] for i in core_items if i in self.tracked]
        core += [markers[i] for i in core_items if i in markers]
        listed = "; ".join(core) if core else str(leaf.invocation)
        return "unsat", (f"{leaf.name!r} can never be invoked: {listed} cannot hold together.", core)

    def clear_path(
        self, tick: Any, leaf: Behavior, *, unranked: bool = False
    ) -> tuple[Tick, Behavior | None] | None:
        """A situation and active state in which ``leaf`` should gain control, and the leaf a run must
        select first to reach that state (None: the initial state will do).

        Below the lowest sequence that must advance to reach ``leaf`` nothing is active; from that
        sequence up, the path is active (the sequence on the option before, whose commitment has
        ended). Where the path can lose, rivals are ruled out: options ranked before it in a priority
        arbitrator are not invocable, rivals in a cost arbitrator are not invocable or dearer; random
        draws and estimated costs are chosen to favour the path. None when there is no such simple shape.
        """
        constraints = [self.literal(("invoked", leaf.name), tick.invocation[leaf.name])]
        state: dict[str, str] = {}
        draws: dict[str, str] = {}
        costs: dict[str, Fraction] = {}
        name = leaf.name
        pivot = False
        first: Behavior | None = None
        while name in tick.slots:
            slot = tick.slots[name]
            arbitrator = slot.arbitrator
            siblings = [p.option.name for p in arbitrator.options]
            if isinstance(arbitrator, SequenceArbitrator):
                if slot.index != 0 and not pivot:
                    before = arbitrator.options[slot.index - 1].option
                    pivot = True
                    state[arbitrator.name] = before.name
                    bottom = first = _descend(before, state)
                    constraints.append(
                        self.literal(("ended", bottom.name), neg(tick.commitment[bottom.name]))
                    )
                elif pivot:
                    state[arbitrator.name] = name
            else:
                if pivot:
                    state[arbitrator.name] = name
                contested = not pivot or slot.placement.interruptable
                if isinstance(arbitrator, RandomArbitrator):
                    draws[arbitrator.name] = name
                elif isinstance(arbitrator, CostArbitrator):
                    if arbitrator.estimator is not None:
                        costs.update({s: Fraction(0 if s == name else 1) for s in siblings})
                        if unranked and contested:
                            constraints.extend(
                                self.literal(("idle", s), neg(tick.invocation[s]))
                                for s in siblings
                                if s != name
                            )
                    elif contested:
                        mine = tick.cost[name]
                        for index, rival in enumerate(siblings):
                            if rival != name:
                                cheaper = (
                                    mine < tick.cost[rival]
                                    if index < slot.index
                                    else mine <= tick.cost[rival]
                                )
                                constraints.append(
                                    self.literal((name, rival), disj([neg(tick.invocation[rival]), cheaper]))
                                )
                elif contested:
                    constraints.extend(
                        self.literal(("idle", s), neg(tick.invocation[s])) for s in siblings[: slot.index]
                    )
            name = arbitrator.name
        if self._check(*constraints) != "sat":
            return None
        values = self.compiler.values(self.solver.model())
        situation = {key: as_runtime(value) for key, value in values.items()}
        return Tick(situation, state, expected=None, costs=costs, draws=draws), first


def _descend(option: Any, state: dict[str, str]) -> Behavior:
    """Make ``option`` active down to a leaf whose commitment alone decides whether ``option`` is
    committed (a sequence on its last option), recording the path in ``state``; the leaf."""
    node = option
    while isinstance(node, Arbitrator):
        following = node.options[-1 if isinstance(node, SequenceArbitrator) else 0].option
        state[node.name] = following.name
        node = following
    assert isinstance(node, Behavior)
    return node


def _explain_shadowed(explainer: Session, leaf: Behavior) -> tuple[str, list[str]]:
    """Why an invocable ``leaf`` never gains control: the options that take precedence (unsat core)."""
    tick = explainer.tick
    keep = {leaf.name, *tick.ancestors(leaf.name)}
    assumptions = [enabled for n, enabled in tick.enabled.items() if n not in keep]
    explainer.solver.push()
    try:
        explainer.solver.add(conj([tick.selected[leaf.name], neg(tick.active[leaf.name])]))
        answer = explainer.check(*assumptions)
        if answer != "unsat":
            return f"{leaf.name!r} never gains control (no core: {explainer.reason or answer}).", []
        return _core_words(explainer, leaf, list(explainer.solver.unsat_core()))
    finally:
        explainer.solver.pop()


def _core_words(session: Session, leaf: Behavior, core_items: list[Any]) -> tuple[str, list[str]]:
    """An unsat core of a reachability question in the graph's words: rival options and domain facts."""
    tick = session.tick
    keep = {leaf.name, *tick.ancestors(leaf.name)}
    literals = {enabled.get_id(): n for n, enabled in tick.enabled.items() if n not in keep}
    ids = [item.get_id() for item in core_items]
    shadows = [literals[i] for i in ids if i in literals]
    domain_part = [session.tracked[str(item)] for item in core_items if str(item) in session.tracked]
    words = []
    if shadows:
        described = ", ".join(_described(tick.options[n]) for n in shadows)
        words.append(f"whenever it could, {described} take{'s' if len(shadows) == 1 else ''} precedence")
    if domain_part:
        words.append("under " + "; ".join(domain_part))
    if not words:
        words.append("its place in the graph never lets it be chosen")
    return f"{leaf.name!r} never gains control: {', '.join(words)}.", shadows + domain_part


def _described(option: Any) -> str:
    if isinstance(option, Behavior):
        return f"{option.name!r} (invocation {option.invocation})"
    return f"{option.name!r}"


def _shadowing_witness(session: Session, leaf: Behavior) -> Counterexample | None:
    """A situation where ``leaf`` is invocable yet something else is chosen, replayed.

    The initial state (nothing active) is preferred, as the easiest to read.
    """
    tick = session.tick
    goal = conj([tick.invocation[leaf.name], neg(tick.active[leaf.name])])
    for extra in (tick.initial(), TRUE):
        answer = _ask_witness(session, conj([goal, extra]))
        try:
            if answer == "sat":
                path = tick.path(session.solver.model())
                summary = (
                    f"{leaf.name!r} is invocable here ({leaf.invocation}), but the root chooses "
                    f"{' > '.join(path) if path else 'nothing'}"
                )
                return _witness(session, summary)
        finally:
            session.solver.pop()
    return None
