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
from verification.errors import BadPropertyError, UndeclaredGraphVariableError
from verification.model import TickModel, tick_model

__all__ = [
    "Answer",
    "Budget",
    "Session",
    "SessionPool",
    "graph_domain",
    "open_session",
    "session_for",
]

Answer: TypeAlias = Literal["sat", "unsat", "unknown"]


def graph_domain(root: Arbitrator, domain: Domain | None) -> Domain:
    """``domain``, checked to declare what the graph reads; without one, the graph's variables and bounds."""
    if not isinstance(root, Arbitrator):
        raise BadPropertyError(f"verification needs a root arbitrator, got {root!r}")
    if domain is None:
        return root.domain if root.domain is not None else Domain(root.variables())
    try:
        check_declared(root, domain)
    except UndeclaredVariableError as error:
        raise UndeclaredGraphVariableError(error.node, error.variable) from None
    return domain


class Budget:
    """A deadline in seconds from creation (``timeout_s``); each solver call gets what is left."""

    def __init__(self, timeout_s: float) -> None:
        if not timeout_s > 0:
            raise BadPropertyError(f"timeout_s must be positive, got {timeout_s!r}")
        self.timeout_s = float(timeout_s)
        self.start = time.perf_counter()

    def elapsed(self) -> float:
        return time.perf_counter() - self.start

    def remaining_ms(self) -> int:
        return int((self.timeout_s - self.elapsed()) * 1000)

    def expired(self) -> bool:
        return self.remaining_ms() <= 0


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

    def check(self, *assumptions: Any) -> Answer:
        """Check the loaded assertions (plus ``assumptions``) within the budget."""
        remaining = self.budget.remaining_ms()
        if remaining <= 0:
            self.reason = f"timeout after {self.budget.timeout_s:g} s"
            return "unknown"
        self.solver.set("timeout", max(1, remaining))
        answer = self.solver.check(*assumptions)
        if answer == z3.sat:
            return "sat"
        if answer == z3.unsat:
            return "unsat"
        why = self.solver.reason_unknown()
        self.reason = (
            f"timeout after {self.budget.timeout_s:g} s" if "timeout" in why or "canceled" in why else why
        )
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
    """Load the domain (tracked) and one tick of ``root`` into a fresh solver."""
    checked = graph_domain(root, domain)
    compiler = Compiler() if compiler is None else compiler
    assumptions = compiler.domain(checked)
    model = tick_model(root, compiler, robust=robust, suppressible=suppressible)
    solver = z3.Solver()
    if minimize_cores:
        solver.set("core.minimize", True)
    tracked: dict[str, str] = {}
    for number, (label, expression) in enumerate(assumptions):
        marker = z3.Bool(f"domain#{number}")
        tracked[str(marker)] = label
        solver.assert_and_track(expression, marker)
    solver.add(compiler.type_constraints())
    solver.add(model.constraints)
    solver.add(list(extra))
    return Session(root, checked, compiler, model, solver, budget, tracked)


class SessionPool:
    """Loaded solvers shared by the properties of one check, one nominal and one robust.

    Properties leave a session as they found it (push/pop), so loading the graph once is enough.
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
) -> Session:
    """A session from ``pool`` when it serves ``root``, else a fresh one."""
    if pool is not None and pool.root is root:
        return pool.session(budget, robust)
    return open_session(root, domain, budget, robust=robust)
