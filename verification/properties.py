"""The single-tick properties: no undefined state, fallback reachability, no dead behavior.

Each is a function of the graph and the domain returning a :class:`~verification.result.Result`; a
counterexample is concrete and replayed through the runtime before it is reported.
"""

from __future__ import annotations

import time
from fractions import Fraction
from typing import Any

import z3

from arbitration.arbitrator import Arbitrator
from arbitration.behavior import Behavior
from arbitration.conditions import And, Condition
from arbitration.cost import CostArbitrator
from arbitration.domain import Domain
from arbitration.option import Placement
from arbitration.random_arbitrator import RandomArbitrator
from arbitration.sequence import SequenceArbitrator
from verification.counterexample import Counterexample, Tick, as_runtime
from verification.fast import TRUE, conj, disj, neg
from verification.replay import paths_from, runtime_values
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


def _unknown(name: str, started: float, session: Session | None, what: str) -> Result:
    reason = session.reason if session is not None and session.reason else "solver gave up"
    return Result(name, "unknown", time.perf_counter() - started, f"{what}: {reason}")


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

    ``robust`` also lets every non-fallback command fail and every non-fallback placement under a
    verifier be rejected (and estimated costs be NaN): the graph must still yield, through its fallbacks.
    """
    name = "no_undefined_state" + (" (robust)" if robust else "")
    started = time.perf_counter()
    session = session_for(root, domain, Budget(timeout_s), robust, pool)
    answer = _ask_witness(session, z3.Not(session.tick.yields[root.name]))
    try:
        if answer == "unknown":
            return _unknown(name, started, session, "undecided")
        if answer == "unsat":
            scope = " even when any non-fallback command fails or is rejected" if robust else ""
            return Result(
                name,
                "proved",
                time.perf_counter() - started,
                f"{root.name!r} yields a command in every situation of the domain and every consistent "
                f"active state{scope}",
            )
        summary = undefined_summary(session.tick, session.solver.model(), root)
        witness = _witness(session, summary)
    finally:
        session.solver.pop()
    return Result(name, "counterexample", time.perf_counter() - started, summary, (witness,))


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
) -> Result:
    """Each leaf can gain control: some situation selects it from a state in which it is not active.

    A dead leaf is explained by an unsat core in the graph's words: the domain assumptions and invocation
    parts that cannot hold together, or the higher-ranked options that win whenever it could.

    Most leaves are shown alive cheaply: a small domain-only query proposes a situation where the path to
    the leaf is clear, and the runtime itself confirms that it selects the leaf. Only the leaves left
    over are asked of the full model of the tick.
    """
    name = "no_dead_behavior"
    started = time.perf_counter()
    budget = Budget(timeout_s)
    session = session_for(root, domain, budget, False, pool)
    tick = session.tick
    leaves = tick.leaves()
    local = _Local(session)
    dead: list[Behavior] = []
    contradictory: dict[str, tuple[str, list[str]]] = {}
    undecided: list[str] = []
    alive: set[str] = set()
    probes: list[Tick] = []
    for leaf in leaves:
        probe = local.clear_path(tick, leaf)
        if probe is not None:
            probes.append(probe)
            continue
        answer, found = local.invocation(leaf)
        if answer == "unsat":
            dead.append(leaf)
            contradictory[leaf.name] = found  # type: ignore[assignment]
    _confirm_alive(root, probes, alive)
    explained: dict[str, tuple[str, list[str]]] = dict(contradictory)
    for leaf in leaves:
        if leaf.name in alive or leaf.name in explained:
            continue
        answer = session.ask(conj([tick.selected[leaf.name], neg(tick.active[leaf.name])]))
        if answer == "unsat":
            dead.append(leaf)
        elif answer == "unknown":
            undecided.append(leaf.name)
    dead.sort(key=leaves.index)
    if not dead:
        if undecided:
            return Result(
                name,
                "unknown",
                time.perf_counter() - started,
                f"undecided for {', '.join(undecided)}: {session.reason}",
                details={"undecided": undecided},
            )
        return Result(
            name,
            "proved",
            time.perf_counter() - started,
            f"every one of the {len(leaves)} behaviors of {root.name!r} can gain control",
        )
    explainer: Session | None = None
    reasons: list[str] = []
    witnesses: list[Counterexample] = []
    cores: dict[str, list[str]] = {}
    for leaf in dead:
        if leaf.name in explained:
            text, core = explained[leaf.name]
        else:
            if explainer is None:
                explainer = open_session(
                    root,
                    session.domain,
                    budget,
                    suppressible=True,
                    minimize_cores=True,
                    compiler=session.compiler,
                )
            text, core = _explain_shadowed(explainer, leaf)
        if leaf.name not in contradictory:
            witness = _shadowing_witness(session, leaf)
            if witness is not None:
                witnesses.append(witness)
        reasons.append(text)
        cores[leaf.name] = core
    names = ", ".join(leaf.name for leaf in dead)
    explanation = f"dead behaviors: {names}. " + " ".join(reasons)
    if undecided:
        explanation += f" Undecided: {', '.join(undecided)}."
    return Result(
        name,
        "counterexample",
        time.perf_counter() - started,
        explanation,
        tuple(witnesses),
        {"dead": [leaf.name for leaf in dead], "cores": cores, "undecided": undecided},
    )


def _confirm_alive(root: Arbitrator, probes: list[Tick], alive: set[str]) -> None:
    """Run the probes through the runtime; a leaf it selects from a state where it was not active lives."""
    for path, probe in zip(paths_from(root, probes), probes, strict=True):
        if path is not None and path[-1] not in probe.active.values():
            alive.add(path[-1])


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

    def clear_path(self, tick: Any, leaf: Behavior) -> Tick | None:
        """A situation and active state in which ``leaf`` should gain control: a cheap witness to try.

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
        while name in tick.slots:
            slot = tick.slots[name]
            arbitrator = slot.arbitrator
            siblings = [p.option.name for p in arbitrator.options]
            if isinstance(arbitrator, SequenceArbitrator):
                if slot.index != 0 and not pivot:
                    before = arbitrator.options[slot.index - 1].option
                    pivot = True
                    state[arbitrator.name] = before.name
                    bottom = _descend(before, state)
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
        return Tick(situation, state, expected=None, costs=costs, draws=draws)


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
