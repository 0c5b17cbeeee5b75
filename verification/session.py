"""A solver loaded with the domain and one tick of the graph, under a wall-clock budget.

Domain assumptions are tracked (``assert_and_track``) so an unsat core can name them; the per-leaf and
per-option questions are asked incrementally with push/pop on the one loaded solver.
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any, Literal, TypeAlias

import z3

from arbitration.arbitrator import Arbitrator, check_declared
from arbitration.domain import Domain
from arbitration.errors import UndeclaredVariableError
from verification.compile import Compiler
from verification.doubles import refined_check, runtime_reals
from verification.errors import (
    BadPropertyError,
    DomainMismatchError,
    ModelBuildTimeout,
    UndeclaredGraphVariableError,
)
from verification.fast import Logic
from verification.model import TickModel, tick_model

__all__ = [
    "Answer",
    "Budget",
    "Session",
    "SessionPool",
    "domain_name",
    "graph_domain",
    "open_session",
    "session_for",
    "summary",
]

Answer: TypeAlias = Literal["sat", "unsat", "unknown"]


def graph_domain(root: Arbitrator, domain: Domain | None) -> Domain:
    """The domain proofs of ``root`` hold under: the root's own, the one its ticks monitor.

    Another domain is refused with :class:`DomainMismatchError` (a proof under assumptions the runtime
    does not check would not be true of the running graph). A root without a domain monitors nothing, so
    ``domain`` (or, without one, the graph's variables and their bounds) is used and every result says it
    is not monitored.
    """
    if not isinstance(root, Arbitrator):
        raise BadPropertyError(f"verification needs a root arbitrator, got {root!r}")
    own = root.domain
    if own is not None:
        if domain is not None and domain is not own and repr(domain) != repr(own):
            raise DomainMismatchError(root.name, summary(domain), summary(own))
        domain = own
    if domain is None:
        return Domain(root.variables())
    try:
        check_declared(root, domain)
    except UndeclaredVariableError as error:
        raise UndeclaredGraphVariableError(error.node, error.variable) from None
    return domain


def summary(domain: Domain) -> str:
    """A short description of ``domain``: its variable and assumption counts, and the first assumptions."""
    assumptions = domain.assumptions
    shown = "; ".join(str(a) for a in assumptions[:3]) + ("; ..." if len(assumptions) > 3 else "")
    text = f"{len(domain.variables)} variables with their bounds"
    if assumptions:
        text += f" and {len(assumptions)} assumptions ({shown})"
    return text


def domain_name(root: Arbitrator, domain: Domain) -> str:
    """How a result names the domain it holds under, and whether the runtime monitors it."""
    if root.domain is not None:
        return f"the domain of {root.name!r}, monitored every tick: {summary(domain)}"
    return f"a domain {root.name!r} does not monitor (the root has none): {summary(domain)}"


#: Z3 takes its timeout in milliseconds as an unsigned 32-bit number: a budget above it is "no limit".
_MAX_MS = 2**32 - 2


class Budget:
    """A deadline in seconds from creation (``timeout_s``, may be ``inf``); each solver call gets what
    is left, and loops between solver calls stop when it is spent."""

    def __init__(self, timeout_s: float) -> None:
        if not (isinstance(timeout_s, int | float) and timeout_s > 0):
            raise BadPropertyError(f"timeout_s must be a positive number of seconds, got {timeout_s!r}")
        self.timeout_s = float(timeout_s)
        self.start = time.perf_counter()

    def elapsed(self) -> float:
        return time.perf_counter() - self.start

    def remaining_ms(self) -> int:
        left = (self.timeout_s - self.elapsed()) * 1000
        return _MAX_MS if left >= _MAX_MS else int(left)

    def expired(self) -> bool:
        return self.remaining_ms() <= 0

    def timeout_text(self) -> str:
        return f"timeout after {self.timeout_s:g} s"


@dataclass
class Session:
    """Solver, compiler and tick model of one property check."""

    root: Arbitrator
    domain: Domain
    compiler: Compiler
    tick: TickModel
    solver: Any
    budget: Budget
    tracked: dict[str, str]
    reason: str = ""
    #: "unsat" when no situation satisfies the domain: every property is then vacuous.
    domain_answer: Answer = "sat"

    @property
    def logic(self) -> Logic:
        """The Z3 context of this session's formulas, with its connectives."""
        return self.compiler.logic

    @property
    def domain_name(self) -> str:
        """How results name the domain they hold under."""
        return domain_name(self.root, self.domain)

    @property
    def empty_domain(self) -> bool:
        return self.domain_answer == "unsat"

    def check(self, *assumptions: Any) -> Answer:
        """Check the loaded assertions (plus ``assumptions``) within the budget."""
        remaining = self.budget.remaining_ms()
        if remaining <= 0:
            self.reason = self.budget.timeout_text()
            return "unknown"
        self.solver.set("timeout", max(1, remaining))
        # A sat answer is refined into doubles, so that it always means a situation the runtime can
        # receive; a real-only witness is "unsat" where no double reaches it, else "unknown".
        answer = refined_check(self.solver, runtime_reals([self.compiler], [self.tick]), assumptions)
        if answer != "unknown":
            return answer
        why = self.solver.reason_unknown() or "no double-valued witness found"
        self.reason = self.budget.timeout_text() if "timeout" in why or "canceled" in why else why
        return "unknown"

    def ask(self, goal: Any) -> Answer:
        """Is ``goal`` satisfiable together with what is loaded? (push/pop, solver left unchanged)"""
        self.solver.push()
        try:
            self.solver.add(goal)
            return self.check()
        finally:
            self.solver.pop()

    def core_labels(self) -> list[str]:
        """The tracked domain assumptions in the last unsat core, in their printed form."""
        return [self.tracked[str(item)] for item in self.solver.unsat_core() if str(item) in self.tracked]

    def prove(self, goal: Any) -> tuple[Answer, tuple[str, ...], list[str]]:
        """Is ``goal`` unsatisfiable? With the answer, the core in the graph's terms: the behaviors whose
        command success it needs (graph order) and the domain assumptions it needs.

        The command-success assumptions, loaded as facts in their own scope, are lifted for this one
        question and passed as assumption literals instead, so the core can name them; the solver is left
        as it was found.
        """
        self.solver.pop()
        try:
            self.solver.push()
            try:
                self.solver.add(goal)
                answer = self.check(*self.tick.trust.values())
                if answer != "unsat":
                    return answer, (), []
                core = self.solver.unsat_core()
            finally:
                self.solver.pop()
        finally:
            self.solver.push()
            self.solver.add(list(self.tick.trust.values()))
        ids = {item.get_id() for item in core}
        commands = tuple(name for name, literal in self.tick.trust.items() if literal.get_id() in ids)
        domain = [self.tracked[str(item)] for item in core if str(item) in self.tracked]
        return "unsat", commands, domain

    def trusted(self) -> tuple[str, ...]:
        """Every behavior whose command this session assumes to succeed (where its precondition holds)."""
        return tuple(self.tick.trust)


def open_session(
    root: Arbitrator,
    domain: Domain | None,
    budget: Budget,
    *,
    robust: bool = False,
    suppressible: bool = False,
    extra: Iterable[Any] = (),
    minimize_cores: bool = False,
    compiler: Compiler | None = None,
) -> Session:
    """Load the domain (tracked) and one tick of ``root`` into a fresh solver, in ``compiler``'s Z3
    context (without one, a new compiler's fresh context); building the formulas counts against
    ``budget`` (:class:`ModelBuildTimeout` when it runs out)."""
    checked = graph_domain(root, domain)
    compiler = Compiler() if compiler is None else compiler
    assumptions = compiler.domain(checked)
    model = tick_model(root, compiler, robust=robust, suppressible=suppressible, expired=budget.expired)
    solver = z3.Solver(ctx=compiler.ctx)
    if minimize_cores:
        solver.set("core.minimize", True)
    tracked: dict[str, str] = {}
    for number, (label, expression) in enumerate(assumptions):
        marker = z3.Bool(f"domain#{number}", compiler.ctx)
        tracked[str(marker)] = label
        solver.assert_and_track(expression, marker)
    solver.add(compiler.type_constraints())
    solver.add(model.constraints)
    solver.add(list(extra))
    solver.push()  # the command-success assumptions, in a scope of their own (see Session.prove)
    solver.add(list(model.trust.values()))
    session = Session(root, checked, compiler, model, solver, budget, tracked)
    session.domain_answer = _domain_answer(compiler, assumptions, budget)
    return session


def _domain_answer(compiler: Compiler, assumptions: list[tuple[str, Any]], budget: Budget) -> Answer:
    """Whether some situation satisfies the domain at all (an empty domain makes every claim vacuous)."""
    solver = z3.Solver(ctx=compiler.ctx)
    solver.add([expression for _, expression in assumptions])
    solver.add(compiler.type_constraints())
    remaining = budget.remaining_ms()
    if remaining <= 0:
        return "unknown"
    solver.set("timeout", max(1, remaining))
    answer = solver.check()
    return "sat" if answer == z3.sat else "unsat" if answer == z3.unsat else "unknown"


class SessionPool:
    """Loaded solvers shared by the properties of one check, one nominal and one robust.

    Properties leave a session as they found it (push/pop), so loading the graph once is enough. Both
    share one compiler, so the check's formulas live in one Z3 context of its own, dropped with the pool.
    """

    def __init__(self, root: Arbitrator, domain: Domain | None) -> None:
        self.root = root
        self.domain = graph_domain(root, domain)
        self._sessions: dict[bool, Session] = {}
        self._compiler = Compiler()

    def session(self, budget: Budget, robust: bool = False) -> Session:
        """The session for ``robust``, now running under ``budget``."""
        found = self._sessions.get(robust)
        if found is None:
            found = open_session(self.root, self.domain, budget, robust=robust, compiler=self._compiler)
            self._sessions[robust] = found
        found.budget = budget
        found.reason = ""
        return found


def session_for(
    root: Arbitrator, domain: Domain | None, budget: Budget, robust: bool, pool: SessionPool | None
) -> Session | None:
    """A session from ``pool`` when it serves ``root``, else a fresh one; None when ``budget`` ran out
    while the formulas were built (the property is then undecided, and says so)."""
    try:
        if pool is not None and pool.root is root:
            return pool.session(budget, robust)
        return open_session(root, domain, budget, robust=robust)
    except ModelBuildTimeout:
        return None
