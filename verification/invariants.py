"""User claims over the situation and the selection, e.g. ``collision.imminent -> selected(EmergencyStop)``.

A claim is a condition that may read :func:`~verification.claims.selected`, ``applicable`` and ``active``
atoms besides situation variables. It is proved for every situation of the domain and every consistent
active state (an undefined state selects nothing).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import z3

from arbitration.arbitrator import Arbitrator
from arbitration.conditions import Condition, as_condition, evaluate_unchecked
from arbitration.domain import Domain
from verification.claims import SelectionAtom, selection_atoms
from verification.counterexample import Counterexample
from verification.explain import because
from verification.replay import applicable_now, runtime_values
from verification.result import Result
from verification.session import Budget, SessionPool, session_for
from verification.witness import concrete_model, replayed, tick_of

__all__ = [
    "DEFAULT_TIMEOUT_S",
    "Invariant",
    "claim_holds",
    "invariant",
]

DEFAULT_TIMEOUT_S = 60.0


@dataclass(frozen=True, slots=True)
class Invariant:
    """A named claim; :meth:`check` proves it for a graph (``robust`` also lets commands fail)."""

    name: str
    claim: Condition

    def check(
        self,
        root: Arbitrator,
        domain: Domain | None = None,
        *,
        robust: bool = False,
        timeout_s: float = DEFAULT_TIMEOUT_S,
        pool: SessionPool | None = None,
    ) -> Result:
        """Prove the claim or return a replayed counterexample."""
        started = time.perf_counter()
        label = f"invariant {self.name}"
        session = session_for(root, domain, Budget(timeout_s), robust, pool)
        if session is None:
            return Result(
                label,
                "unknown",
                time.perf_counter() - started,
                f"undecided: timeout after {timeout_s:g} s while building the graph's formulas",
            )
        named = session.domain_name
        tick = session.tick
        for atom in selection_atoms(self.claim):
            tick.option(atom.option)
        negated = z3.Not(session.compiler.condition(self.claim, tick.atom))
        goal = z3.And(negated, *session.compiler.type_constraints())
        if session.empty_domain:
            return Result(
                label,
                "vacuous",
                time.perf_counter() - started,
                "the domain is unsatisfiable: no situation satisfies its bounds and assumptions",
                domain=named,
            )
        answer, commands, domain_core = session.prove(goal)
        if answer == "unknown":
            return Result(
                label, "unknown", time.perf_counter() - started, f"undecided: {session.reason}", domain=named
            )
        if answer == "unsat":
            return Result(
                label,
                "proved",
                time.perf_counter() - started,
                f"{self.claim} holds in every situation of the domain and every consistent active state: "
                + because(session, commands, domain_core),
                domain=named,
                commands=commands,
                assumptions=tuple(domain_core),
            )
        session.solver.push()
        session.solver.add(goal)
        try:
            answer = session.check()
            if answer != "sat":
                return Result(
                    label,
                    "unknown",
                    time.perf_counter() - started,
                    f"undecided: {session.reason}",
                    domain=named,
                )
            model = concrete_model(session.solver, session.solver.model(), [session.compiler], [tick])
            facts = tick_of(tick, session.compiler, model)
            outcome = " > ".join(facts.expected) if facts.expected else "no command (undefined state)"
            summary = f"{self.claim} is false here: the root chooses {outcome}"
            witness = replayed(root, [facts], summary)
            witness = _confirm(root, witness, self.claim)
        finally:
            session.solver.pop()
        return Result(
            label, "counterexample", time.perf_counter() - started, summary, (witness,), domain=named
        )

    def __call__(self, root: Arbitrator, domain: Domain | None = None, **options: Any) -> Result:
        return self.check(root, domain, **options)


def invariant(name: str, claim: Condition | bool) -> Invariant:
    """A named claim over situation and selection, to prove with ``.check(root, domain)`` or in ``check``."""
    if not isinstance(name, str) or not name:
        raise ValueError(f"an invariant needs a name, got {name!r}")
    return Invariant(name, as_condition(claim))


def claim_holds(
    root: Arbitrator,
    claim: Condition,
    situation: dict[str, Any],
    active: dict[str, str],
    path: tuple[str, ...] | None,
) -> bool:
    """The claim's truth on what the runtime did: ``path`` chosen from state ``active`` on ``situation``."""
    values = runtime_values(situation)
    atoms = selection_atoms(claim)
    applicable = applicable_now(root, active, values) if any(a.aspect == "applicable" for a in atoms) else {}
    was_active = set(active.values()) | ({root.name} if active else set())
    chosen = set(path or ())
    for atom in atoms:
        values[atom.name] = _atom_value(atom, chosen, was_active, applicable)
    return evaluate_unchecked(claim, values, exact=True)


def _atom_value(
    atom: SelectionAtom, chosen: set[str], was_active: set[str], applicable: dict[str, bool]
) -> bool:
    if atom.aspect == "selected":
        return atom.option in chosen
    if atom.aspect == "active":
        return atom.option in was_active
    return applicable.get(atom.option, False)


def _confirm(root: Arbitrator, witness: Counterexample, claim: Condition) -> Counterexample:
    tick = witness.ticks[0]
    broken = not claim_holds(root, claim, dict(tick.situation), dict(tick.active), tick.observed)
    return Counterexample(witness.ticks, witness.reproduced and broken, witness.summary, witness.trace)
