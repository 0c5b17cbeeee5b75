"""Z3 proofs of arbitration-graph properties, with counterexamples replayed through the runtime.

Works for any graph built with :mod:`arbitration`: the conditions are data, compiled to Z3 exactly as
they run, and every arbitrator's policy is modelled to agree with its ``select``.

Examples
--------
>>> from arbitration import Behavior, Domain, PriorityArbitrator, TRUE, real
>>> v = real("ego.velocity", unit="m/s", low=0.0, high=60.0)
>>> root = PriorityArbitrator("AUTOMATED_DRIVING")
>>> _ = root.add(Behavior("FollowEgoLane", v > 1.0, command=lambda c: "follow"))
>>> _ = root.add(Behavior("SafeStop", TRUE, command=lambda c: "stop"), fallback=True)
>>> no_undefined_state(root, Domain([v])).status
'proved'
"""

from verification.bounded import BOUNDED_PROPERTIES, bounded
from verification.claims import SelectionAtom, active, applicable, selected
from verification.counterexample import Counterexample, Tick
from verification.errors import (
    BadPropertyError,
    DomainMismatchError,
    UndeclaredGraphVariableError,
    UnknownOptionError,
    UnsupportedExpressionError,
    VerificationError,
)
from verification.invariants import Invariant, invariant
from verification.properties import fallback_reachable, no_dead_behavior, no_undefined_state
from verification.result import Result, Status
from verification.summary import CheckSummary, check

__all__ = [
    "BOUNDED_PROPERTIES",
    "BadPropertyError",
    "CheckSummary",
    "Counterexample",
    "DomainMismatchError",
    "Invariant",
    "Result",
    "SelectionAtom",
    "Status",
    "Tick",
    "UndeclaredGraphVariableError",
    "UnknownOptionError",
    "UnsupportedExpressionError",
    "VerificationError",
    "active",
    "applicable",
    "bounded",
    "check",
    "fallback_reachable",
    "invariant",
    "no_dead_behavior",
    "no_undefined_state",
    "selected",
]
