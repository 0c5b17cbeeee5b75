"""The single-tick properties: no undefined state, fallback reachability, no dead behavior.

Each is a function of the graph and the domain returning a :class:`~verification.result.Result`; a
counterexample is concrete and replayed through the runtime before it is reported.
"""

from __future__ import annotations

import dataclasses
import random
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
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
from verification.compile import rational, substitution
from verification.counterexample import Counterexample, Tick
from verification.doubles import nearest_double, refine, runtime_reals, solver_check
from verification.explain import because
from verification.model import TickModel
from verification.replay import runtime_values, set_active, staged
from verification.result import Result, Status, combine
from verification.sampling import boundary_constants, samples
from verification.session import Answer, Budget, Session, SessionPool, session_for
from verification.witness import concrete_model, replayed, tick_of, undefined_summary

__all__ = [
    "DEFAULT_TIMEOUT_S",
    "DEFAULT_WITNESSES",
    "NEIGHBOURS",
    "SAMPLES",
    "fallback_reachable",
    "no_dead_behavior",
    "no_undefined_state",
    "run_paths",
]

DEFAULT_TIMEOUT_S = 60.0
#: Dead leaves that get a replayed witness situation (the explanation covers every one).
DEFAULT_WITNESSES = 5
#: Sampled situations ticked from the initial state before any solver question: every run the runtime
#: takes is a witness, so the solver is asked only about the leaves left.
SAMPLES = 64
#: Situations next to each fixpoint witness ticked after the same run (see ``_Liveness._neighbours``).
NEIGHBOURS = 16


def _unknown(name: str, started: float, session: Session | None, what: str) -> Result:
    reason = session.reason if session is not None and session.reason else "solver gave up"
    domain = session.domain_name if session is not None else ""
    return Result(name, "unknown", time.perf_counter() - started, f"{what}: {reason}", domain=domain)


def _unbuilt(name: str, started: float, timeout_s: float) -> Result:
    """The result of a property whose budget ran out while the graph's formulas were built."""
    return Result(
        name,
        "unknown",
        time.perf_counter() - started,
        f"undecided: timeout after {timeout_s:g} s while building the graph's formulas",
    )


def _opened(
    name: str,
    started: float,
    root: Arbitrator,
    domain: Domain | None,
    budget: Budget,
    robust: bool,
    pool: SessionPool | None,
) -> Session | Result:
    """The session a property asks its questions in, or the property's result when there is none to
    ask: the budget ran out while the formulas were built, or no situation satisfies the domain."""
    session = session_for(root, domain, budget, robust, pool)
    if session is None:
        return _unbuilt(name, started, budget.timeout_s)
    if session.empty_domain:
        return _vacuous(name, started, session)
    return session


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
    opened = _opened(name, started, root, domain, Budget(timeout_s), robust, pool)
    if isinstance(opened, Result):
        return opened
    session = opened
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
    opened = _opened(name, started, root, domain, Budget(timeout_s), False, pool)
    if isinstance(opened, Result):
        return opened
    session = opened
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
    nothing_else = z3.Not(z3.Or(others)) if others else session.logic.true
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
    witnesses: int = DEFAULT_WITNESSES,
) -> Result:
    """Each leaf gains control in some run of ticks from the initial state (nothing active).

    Liveness is asked from the initial state, never from an arbitrary active state; the situation may
    change freely between ticks, and the commands along a run are assumed to succeed. The states a graph
    reaches are the initial one and, for each leaf that gains control, the active path down to it (a
    tick changes control only along its chosen path). So reachability is a fixpoint over leaves:

    1. *cheap runs*: a domain-only solver proposes a situation that clears the path to a leaf (after a
       run reaching the option a sequence must finish first); the runtime itself, ticked from the
       initial state, confirms which leaf it selects.
    2. *fixpoint*: one query of the full model asks for a situation in which some leaf not yet reached
       is selected from a reached state; its model extends that state's run by one tick, confirmed by
       the runtime. When no such situation exists, the reached states are closed under ticks: the leaves
       left are dead, for every run (an inductive argument, not a bounded search).

    A run through a cost arbitrator with an estimator, where a rival was applicable too, holds only if
    the estimator ranks the leaf lowest there: such leaves are listed apart (``details["if_ranked_lowest"]``
    and the result's assumptions). A dead leaf is explained in the graph's words (the higher-ranked
    options that are invocable whenever it is, from an unsat core, or the option it can only follow);
    up to ``witnesses`` of them get a replayed situation in which they are invocable yet not chosen.
    """
    name = "no_dead_behavior"
    started = time.perf_counter()
    budget = Budget(timeout_s)
    opened = _opened(name, started, root, domain, budget, False, pool)
    if isinstance(opened, Result):
        return opened
    session = opened
    tick = session.tick
    leaves = tick.leaves()
    search = _Liveness(session)
    contradictory: dict[str, tuple[str, list[str]]] = {}
    dead_names: list[str] = []
    disagreed: list[str] = []
    with search.staging():
        search.sample(SAMPLES)
        for leaf in leaves:
            if budget.expired():
                break
            search.run_to(leaf)
        for leaf in leaves:
            if budget.expired():
                break
            if leaf.name not in search.alive and leaf.name not in search.invocable:
                answer, found = search.local.invocation(leaf)
                if answer == "unsat" and found is not None:
                    contradictory[leaf.name] = found
        rest = [leaf for leaf in leaves if leaf.name not in search.alive and leaf.name not in contradictory]
        if not budget.expired():
            dead_names, disagreed = search.fixpoint(rest)
    if budget.expired():
        session.reason = session.reason or budget.timeout_text()
    dead = {*contradictory, *dead_names}
    decided = set(search.alive) | dead
    undecided = [leaf.name for leaf in leaves if leaf.name not in decided]
    order = [leaf.name for leaf in leaves]
    ranked = sorted((n for n in search.alive if n not in search.unconditional), key=order.index)
    assumptions = tuple(
        f"the estimator of {search.alive[n]!r} ranks {n!r} lowest in some situation" for n in ranked
    )
    details: dict[str, Any] = {
        "dead": [n for n in order if n in dead],
        "undecided": undecided,
        "disagreements": disagreed,
        "if_ranked_lowest": ranked,
        "runs": {n: len(run) for n, run in search.runs.items()},
    }
    common: dict[str, Any] = {
        "domain": session.domain_name,
        "commands": tuple(n for n in order if n in search.alive),
        "assumptions": assumptions,
    }
    if dead:
        return _dead_result(session, search, leaves, dead, contradictory, details, started, common, witnesses)
    seconds = time.perf_counter() - started
    if undecided:
        why = session.reason or (
            f"the runtime did not do what the model predicts for {', '.join(disagreed)}"
            if disagreed
            else "solver gave up"
        )
        return Result(
            name,
            "unknown",
            seconds,
            f"undecided for {', '.join(undecided)}: {why}",
            details=details,
            **common,
        )
    text = f"every one of the {len(leaves)} behaviors of {root.name!r} gains control in some run from the "
    text += "initial state, assuming the commands along the run succeed"
    if ranked:
        text += (
            f"; {', '.join(ranked)} only if {'its' if len(ranked) == 1 else 'their'} cost estimator ranks "
            f"{'it' if len(ranked) == 1 else 'them'} lowest"
        )
    return Result(name, "proved", seconds, text, details=details, **common)


def _dead_result(
    session: Session,
    search: _Liveness,
    leaves: list[Behavior],
    dead: set[str],
    contradictory: dict[str, tuple[str, list[str]]],
    details: dict[str, Any],
    started: float,
    common: dict[str, Any],
    witnesses: int,
) -> Result:
    """A counterexample naming the dead leaves, each explained in the graph's words."""
    reasons: list[str] = []
    found: list[Counterexample] = []
    cores: dict[str, list[str]] = {}
    for leaf in leaves:
        if leaf.name not in dead:
            continue
        if leaf.name in contradictory:
            text, core = contradictory[leaf.name]
        else:
            text, core = search.why_dead(leaf, dead)
            if len(found) < witnesses and not session.budget.expired():
                witness = _shadowing_witness(session, leaf)
                if witness is not None:
                    found.append(witness)
        reasons.append(text)
        cores[leaf.name] = core
    explanation = f"dead behaviors: {', '.join(details['dead'])}. " + " ".join(reasons)
    if details["undecided"]:
        explanation += f" Undecided: {', '.join(details['undecided'])}."
    return Result(
        "no_dead_behavior",
        "counterexample",
        time.perf_counter() - started,
        explanation,
        tuple(found),
        {**details, "cores": cores},
        **common,
    )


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
        #: Per leaf no cheap run reached: the core of its last clear-path question and the leaf to follow.
        self.failed: dict[str, tuple[list[tuple[str, str]], Behavior | None]] = {}
        self.stage: Any = None
        #: Leaves whose invocation the runtime found true in a sampled situation of the domain.
        self.invocable: set[str] = set()
        self._seed = 0
        self._near = boundary_constants(
            c for leaf in session.tick.leaves() for c in (leaf.invocation, leaf.commitment)
        )
        self._estimators = [
            option
            for option in session.tick.options.values()
            if isinstance(option, CostArbitrator) and option.estimator is not None
        ]

    @contextmanager
    def staging(self) -> Iterator[None]:
        """Stand-ins for commands, draws and estimators installed once for every run confirmed inside."""
        with staged(self.root) as stage:
            set_active(self.root, {})
            self.stage = stage
            try:
                yield
            finally:
                self.stage = None

    def sample(self, count: int) -> None:
        """Tick ``count`` sampled situations through the runtime from the initial state; record every
        leaf selected and every leaf whose invocation the runtime finds true."""
        budget = self.session.budget
        pending = self.session.tick.leaves()
        for situation in samples(self.session.domain, count, self._seed, self._near):
            if budget.expired():
                return
            pending = [leaf for leaf in pending if not self._invocable_in(leaf, situation)]
            self.confirm([Tick(situation, {}, None)])
        self._seed += 1

    def _invocable_in(self, leaf: Behavior, situation: dict[str, Any]) -> bool:
        if leaf.invocable(situation):
            self.invocable.add(leaf.name)
            return True
        return False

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
            self.failed[leaf.name] = (list(self.local.core), None if found is None else found[1])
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
        assert self.stage is not None, "confirm runs inside Liveness.staging()"
        domain = self.session.domain
        if any(domain.violated(runtime_values(step.situation)) for step in run):
            return  # a proposal rounded out of the domain witnesses nothing about it
        for index, (path, here) in enumerate(run_paths(self.root, self.stage, run, self._estimators)):
            if path is None:
                return
            ranked = ranked or here
            leaf = path[-1]
            if leaf not in self.runs or (ranked == "" and leaf not in self.unconditional):
                self.runs[leaf] = run[: index + 1]
                self.alive[leaf] = ranked
                if ranked == "":
                    self.unconditional.add(leaf)

    def fixpoint(self, candidates: list[Behavior], *, cheap: bool = True) -> tuple[list[str], list[str]]:
        """Extend the runs until no state reached selects a leaf of ``candidates``; (dead, disagreed).

        Every sat answer names a leaf and the reached state it is selected from; that state's run plus
        the model's situation (first rounded to doubles, else as the model refined onto doubles) is
        confirmed by the runtime. An unsat answer closes the fixpoint.

        ``cheap=False`` is the plain reference: full-model queries only, without the neighbouring
        situations and the cheap runs retried after each answer. The reached leaves are a least
        fixpoint (the states reached are fixed by the leaves reached), so both find the same dead
        leaves; the agreement test checks it.
        """
        session = self.session
        tick = session.tick
        remaining = [leaf.name for leaf in candidates if leaf.name not in self.alive]
        disagreed: list[str] = []
        while remaining:
            reached = [tick.initial(), *(tick.active[n] for n in self.runs)]
            session.solver.push()
            try:
                session.solver.add(session.logic.disj(reached))
                session.solver.add(session.logic.disj([tick.selected[n] for n in remaining]))
                answer = session.check()
                if answer == "sat":
                    target = self._extend(session.solver.model(), cheap)
                    if target not in self.alive:
                        model = concrete_model(
                            session.solver, session.solver.model(), [session.compiler], [tick]
                        )
                        target = self._extend(model, cheap)
            finally:
                session.solver.pop()
            if answer == "unsat":
                return remaining, disagreed
            if answer != "sat":
                return [], disagreed
            if target not in self.alive:
                disagreed.append(target)
            if cheap:
                self._retry(remaining)
            remaining = [n for n in remaining if n not in self.alive and n not in disagreed]
        return [], disagreed

    def _retry(self, names: list[str]) -> None:
        """Cheap runs again for leaves whose run failed only for want of the leaf they follow, now reached."""
        for name in names:
            before = self.failed.get(name, ([], None))[1]
            if name not in self.alive and before is not None and before.name in self.runs:
                self._tried.discard(name)
                leaf = self.session.tick.options[name]
                assert isinstance(leaf, Behavior)
                self.run_to(leaf)

    def _extend(self, model: Any, neighbours: bool = True) -> str:
        """Confirm the run the model describes (a reached state's run plus one tick); the leaf it selects."""
        tick = self.session.tick
        step = tick_of(tick, self.session.compiler, model)
        situation = {n: float(v) if isinstance(v, Fraction) else v for n, v in step.situation.items()}
        step = dataclasses.replace(step, situation=situation)
        start = _active_leaf(tick, step.active)
        prefix = [] if start is None else self.runs[start]
        self.confirm([*prefix, step])
        if neighbours:
            self._neighbours(prefix, step, NEIGHBOURS)
        return step.expected[-1] if step.expected else ""

    def _neighbours(self, prefix: list[Tick], step: Tick, count: int) -> None:
        """Tick situations next to ``step``'s (one to three variables drawn afresh) after the same run:
        a state that lets one leaf be selected often lets its siblings be, and the runtime says which."""
        budget = self.session.budget
        names = list(step.situation)
        rng = random.Random(self._seed)
        self._seed += 1
        for number, other in enumerate(samples(self.session.domain, count, self._seed, self._near)):
            if budget.expired() or not names:
                return
            situation: dict[str, Any] = dict(step.situation)
            for name in rng.sample(names, min(len(names), 1 + number % 3)):
                situation[name] = other[name]
            if self.session.domain.violated(situation):
                continue
            self.confirm([*prefix, dataclasses.replace(step, situation=situation, expected=None)])

    def why_dead(self, leaf: Behavior, dead: set[str]) -> tuple[str, list[str]]:
        """Why ``leaf`` never gains control, in the graph's words, with the core it rests on."""
        if leaf.name not in self.failed:
            found = self.local.clear_path(self.session.tick, leaf)
            self.failed[leaf.name] = (list(self.local.core), None if found is None else found[1])
        core, before = self.failed[leaf.name]
        options = self.session.tick.options
        rivals = [_described(options[n]) for kind, n in core if kind == "rival"]
        rivals += [f"{_described(options[n])} at no higher cost" for kind, n in core if kind == "cheaper"]
        ended = [
            f"it is never invocable when the commitment of {n!r} ends" for kind, n in core if kind == "ended"
        ]
        facts = [text for kind, text in core if kind == "domain"]
        words = []
        if rivals:
            are = "is" if len(rivals) == 1 else "are"
            words.append(
                f"whenever it is invocable, {' or '.join(rivals)} {are} invocable and ranked before it"
            )
        words.extend(ended)
        if facts:
            words.append("under " + "; ".join(facts))
        if words:
            return f"{leaf.name!r} never gains control: {', '.join(words)}.", [n for _, n in core]
        if before is not None and before.name in dead:
            return (
                f"{leaf.name!r} never gains control from the initial state: it can only follow "
                f"{before.name!r}, which never runs.",
                [before.name],
            )
        return (
            f"{leaf.name!r} never gains control from the initial state: no state the graph reaches (the "
            "initial one, or the active path of a behavior that gains control) lets a situation select it.",
            [],
        )


def _active_leaf(tick: TickModel, state: dict[str, str] | Any) -> str | None:
    """The leaf at the end of an active path (None for the initial state)."""
    name = state.get(tick.root.name)
    while name is not None and name in state:
        name = state[name]
    return name


def run_paths(
    root: Arbitrator, stage: Any, run: Sequence[Tick], estimators: Sequence[CostArbitrator] = ()
) -> list[tuple[tuple[str, ...] | None, str]]:
    """The path the runtime chooses in each tick of ``run`` from the initial state, inside ``staged(root)``
    (commands, draws and estimated costs as the ticks give them); beside each path, the estimator
    arbitrator on it whose ranking decided among several applicable options ("" when none did)."""
    found: list[tuple[tuple[str, ...] | None, str]] = []
    root.release(None)  # the initial state: only the active path holds indices, the stand-ins hook nothing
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
        self.logic = session.logic
        self.solver = z3.Solver(ctx=self.compiler.ctx)
        self.tracked: dict[str, str] = {}
        for number, (label, expression) in enumerate(self.compiler.domain(session.domain)):
            marker = z3.Bool(f"local#{number}", self.compiler.ctx)
            self.tracked[str(marker)] = label
            self.solver.assert_and_track(expression, marker)
        self.solver.add(self.compiler.type_constraints())
        self._reals = runtime_reals([self.compiler])
        #: The literal of each key, and by literal id its implication (literal -> formula). A question
        #: loads only the implications of its own literals, in scopes above the domain (see _load), so
        #: the solver's arithmetic never grows with the graph (every option's invocation loaded at once
        #: made each of the thousands of small questions pay for all of them).
        self.literals: dict[tuple[str, ...], Any] = {}
        self.implication: dict[int, Any] = {}
        #: Margined formulas by (id, polarity), see _margined.
        self._margins: dict[tuple[int, bool], Any] = {}
        self._margin = rational(_MARGIN, self.compiler.ctx)
        #: The literal ids of each scope loaded above the domain (see _load).
        self._loaded: list[tuple[int, ...]] = []
        self._count = 0
        self.words: dict[int, tuple[str, str]] = {}
        #: The core of the last clear_path that found no situation, as (kind, text).
        self.core: list[tuple[str, str]] = []
        #: Per (arbitrator, unranked): None when a situation clears the path to it, else the core of
        #: the question no situation answers (which then holds for every leaf below it).
        self.blocked: dict[tuple[str, bool], list[tuple[str, str]] | None] = {}

    def literal(self, key: tuple[str, ...], expression: Any, words: tuple[str, str] = ("", "")) -> Any:
        """A boolean that implies ``expression`` in the questions that assume it (built once per key,
        loaded only into those questions). ``words`` (kind, text) say what it stands for when it appears
        in an unsat core."""
        found = self.literals.get(key)
        if found is None:
            self._count += 1
            found = self.literals[key] = z3.Bool(f"local-literal#{self._count}", self.compiler.ctx)
            self.implication[found.get_id()] = self.logic.disj([self.logic.neg(found), expression])
            self.words[found.get_id()] = words
        return found

    def _core(self) -> list[tuple[str, str]]:
        """The last unsat core as (kind, text): rivals, ended commitments and domain facts."""
        found: list[tuple[str, str]] = []
        for item in self.solver.unsat_core():
            if str(item) in self.tracked:
                found.append(("domain", self.tracked[str(item)]))
            elif item.get_id() in self.words and self.words[item.get_id()][0]:
                found.append(self.words[item.get_id()])
        return found

    def _check(self, *assumptions: Any) -> Answer:
        remaining = self.session.budget.remaining_ms()
        if remaining <= 0:
            self.session.reason = f"timeout after {self.session.budget.timeout_s:g} s"
            return "unknown"
        self.solver.set("timeout", max(1, remaining))
        # No refinement into doubles: an unsat answer over the reals holds for the doubles, and a sat
        # answer is only a proposal, rounded to doubles and confirmed (or not) by the runtime's tick.
        return solver_check(self.solver)(*assumptions)

    def _on_doubles(self, used: list[Any], rounded: dict[str, Any]) -> dict[str, Any]:
        """The situation of the last model moved onto doubles (``rounded``, the model's values each
        rounded to the nearest double, when none is found). A model often lies on its question's
        boundaries, where rounding leaves them; a run the runtime does not confirm costs a full-model
        query later, this one or a few small checks here.

        First ``rounded`` itself is tried: the question with every variable pinned to it, a check
        that is mostly propagation (most rounded models, about two in three, still answer it). Else
        the question is asked again with every real comparison given a margin of :data:`_MARGIN` on
        the side the question needs (:meth:`_margined`): the nearest doubles of its model keep every
        comparison on its side unless the values are so large that rounding moves a term by the
        margin; when no such model exists, the model is refined onto doubles. Each is a proposal
        only, which the runtime then confirms or not.
        """
        if self._check(*used, *substitution(self.compiler, rounded)) == "sat":
            return rounded
        self.solver.push()
        try:
            margined = [self._margined(self.implication[marker.get_id()]) for marker in used]
            self.solver.add(self.logic.conj(margined))
            answer = self._check(*used)
            if answer == "sat":
                values = self.compiler.values(self.solver.model())
                return {
                    key: nearest_double(value) if isinstance(value, Fraction) else value
                    for key, value in values.items()
                }
        finally:
            self.solver.pop()
        try:
            answer = refine(self.solver, self._reals, lambda *more: self._check(*used, *more))
        except z3.Z3Exception:
            return rounded
        if answer != "sat":
            return rounded
        return dict(self.compiler.values(self.solver.model()))

    def _margined(self, expression: Any, positive: bool = True) -> Any:
        """``expression`` with each comparison of reals moved :data:`_MARGIN` into the side it must
        hold on: strengthened where it occurs positively, weakened under a negation (so that its
        negation is strengthened); equalities keep no margin. It implies ``expression``."""
        key = (expression.get_id(), positive)
        found = self._margins.get(key)
        if found is not None:
            return found
        if z3.is_and(expression) or z3.is_or(expression):
            parts = [self._margined(child, positive) for child in expression.children()]
            found = self.logic.conj(parts) if z3.is_and(expression) else self.logic.disj(parts)
        elif z3.is_not(expression):
            found = self.logic.neg(self._margined(expression.arg(0), not positive))
        elif expression.num_args() == 2 and z3.is_real(expression.arg(0)):
            found = _with_margin(expression, positive, self._margin)
        else:
            found = expression
        self._margins[key] = found
        return found

    def invocation(self, leaf: Behavior) -> tuple[str, tuple[str, list[str]] | None]:
        """Can the invocation hold under the domain? If not, the core in the graph's words."""
        parts = _conjuncts(leaf.invocation)
        markers: dict[str, str] = {}
        self._unload()
        self.solver.push()
        try:
            for number, part in enumerate(parts):
                marker = z3.Bool(f"invocation#{leaf.name}#{number}", self.compiler.ctx)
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
        for upper in self._unpivoted_ancestors(tick, leaf.name):
            key = (upper, unranked)
            if key not in self.blocked:
                # The question for the whole subtree: asked once, and shared by every leaf below it.
                found = self._question(tick, upper, unranked)
                self.blocked[key] = None if found is not None else list(self.core)
            core = self.blocked[key]
            if core is not None:
                self.core = list(core)
                return None
        return self._question(tick, leaf.name, unranked)

    def _question(self, tick: Any, target: str, unranked: bool) -> tuple[Tick, Behavior | None] | None:
        return self._clear_path(tick, target, unranked)

    @staticmethod
    def _unpivoted_ancestors(tick: Any, name: str) -> list[str]:
        """The arbitrators above ``name`` (nearest the root first, the root itself left out) whose
        clear-path question is part of ``name``'s: none of the sequences between them must advance.

        Below such an arbitrator, each option's invocation implies its parent's, and the constraints
        from the arbitrator up are those of its own question; so when no situation clears the path to
        the arbitrator, none clears it to ``name``, for the same reasons (the same unsat core)."""
        found: list[str] = []
        while name in tick.slots:
            slot = tick.slots[name]
            if isinstance(slot.arbitrator, SequenceArbitrator) and slot.index != 0:
                break
            name = slot.arbitrator.name
            if name in tick.slots:
                found.append(name)
        return found[::-1]

    def _clear_path(self, tick: Any, target: str, unranked: bool) -> tuple[Tick, Behavior | None] | None:
        """The clear-path question for the option ``target`` (a leaf or an arbitrator)."""
        # The question's literals level by level, from the target up: each level's (rivals ruled out
        # in one arbitrator) are the same for every option below it, so they are loaded in scopes the
        # next question, usually about a sibling or a cousin, can keep (see _load).
        disj, neg = self.logic.disj, self.logic.neg
        levels: list[list[Any]] = [[self.literal(("invoked", target), tick.invocation[target])]]
        state: dict[str, str] = {}
        draws: dict[str, str] = {}
        costs: dict[str, Fraction] = {}
        name = target
        pivot = False
        first: Behavior | None = None
        while name in tick.slots:
            slot = tick.slots[name]
            arbitrator = slot.arbitrator
            siblings = [p.option.name for p in arbitrator.options]
            constraints: list[Any] = []
            levels.append(constraints)
            if isinstance(arbitrator, SequenceArbitrator):
                if slot.index != 0 and not pivot:
                    before = arbitrator.options[slot.index - 1].option
                    pivot = True
                    state[arbitrator.name] = before.name
                    bottom = first = _descend(before, state)
                    constraints.append(
                        self.literal(
                            ("ended", bottom.name),
                            neg(tick.commitment[bottom.name]),
                            ("ended", bottom.name),
                        )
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
                                self.literal(("idle", s), neg(tick.invocation[s]), ("rival", s))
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
                                    self.literal(
                                        ("cheaper", name, rival),
                                        disj([neg(tick.invocation[rival]), cheaper]),
                                        ("cheaper", rival),
                                    )
                                )
                elif contested:
                    constraints.extend(
                        self.literal(("idle", s), neg(tick.invocation[s]), ("rival", s))
                        for s in siblings[: slot.index]
                    )
            name = arbitrator.name
        used = [marker for level in levels for marker in level]
        self._load([tuple(level) for level in reversed(levels) if level])
        answer = self._check(*used)
        self.core = self._core() if answer == "unsat" else []
        if answer != "sat":
            return None
        values = self.compiler.values(self.solver.model())
        situation = {
            key: nearest_double(value) if isinstance(value, Fraction) else value
            for key, value in values.items()
        }
        if situation != values:
            situation = self._on_doubles(used, situation)
        return Tick(situation, state, expected=None, costs=costs, draws=draws), first

    def _load(self, frames: list[tuple[Any, ...]]) -> None:
        """Make the solver's scopes hold exactly the implications of ``frames`` (one scope each, root
        level first), keeping the scopes the last question loaded as far as they agree: consecutive
        questions walk the graph depth first and share their upper levels, which then stay loaded
        (with what the solver learnt about them) instead of being asserted again."""
        keys = [tuple(marker.get_id() for marker in frame) for frame in frames]
        common = 0
        while common < min(len(keys), len(self._loaded)) and keys[common] == self._loaded[common]:
            common += 1
        self._unload(common)
        for key, frame in zip(keys[common:], frames[common:], strict=True):
            self.solver.push()
            self.solver.add(self.logic.conj([self.implication[marker.get_id()] for marker in frame]))
            self._loaded.append(key)

    def _unload(self, keep: int = 0) -> None:
        """Pop the loaded scopes down to the first ``keep``."""
        while len(self._loaded) > keep:
            self.solver.pop()
            self._loaded.pop()


#: How far inside its boundary a proposed situation keeps each real comparison (see _Local._margined).
_MARGIN = Fraction(1, 1048576)


def _with_margin(atom: Any, positive: bool, margin: Any) -> Any:
    """The comparison ``atom`` of two reals with the ``margin`` (a Z3 real of the atom's context):
    strengthened (``positive``) or weakened."""
    left, right = atom.arg(0), atom.arg(1)
    if z3.is_le(atom) or z3.is_lt(atom):
        return left + margin <= right if positive else left < right + margin
    if z3.is_ge(atom) or z3.is_gt(atom):
        return left >= right + margin if positive else left > right - margin
    if z3.is_eq(atom):
        return atom if positive else z3.And(left < right + margin, left > right - margin)
    if z3.is_distinct(atom):
        return z3.Or(left + margin <= right, left >= right + margin) if positive else atom
    return atom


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


def _described(option: Any) -> str:
    if isinstance(option, Behavior):
        return f"{option.name!r} (invocation {option.invocation})"
    return f"{option.name!r}"


def _shadowing_witness(session: Session, leaf: Behavior) -> Counterexample | None:
    """A situation where ``leaf`` is invocable yet something else is chosen, replayed.

    The initial state (nothing active) is preferred, as the easiest to read.
    """
    tick = session.tick
    logic = session.logic
    goal = logic.conj([tick.invocation[leaf.name], logic.neg(tick.active[leaf.name])])
    for extra in (tick.initial(), logic.true):
        answer = _ask_witness(session, logic.conj([goal, extra]))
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
