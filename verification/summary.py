"""The standard check of a graph and its summary: one result per property, serialisable to JSON.

Exit codes (what ``arbiter verify`` returns): 0 every property proved, 1 a counterexample, 2 bad input
(set by the command line, never here), 3 unknown (a budget ran out), 4 bounded (held only for the ticks
searched), 5 vacuous (nothing was checked at all: every property had nothing to check, or the domain is
unsatisfiable). The worst status decides, in the order counterexample, unknown, bounded, proved; a
property with nothing to check is listed as vacuous and does not lower the others.
"""

from __future__ import annotations

import json
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from arbitration.arbitrator import Arbitrator
from arbitration.domain import Domain
from verification.bounded import bounded
from verification.counterexample import Counterexample
from verification.invariants import Invariant
from verification.properties import fallback_reachable, no_dead_behavior, no_undefined_state
from verification.result import Result, Status, combine
from verification.session import SessionPool, domain_name

__all__ = [
    "BAD_INPUT",
    "DEFAULT_TIMEOUT_S",
    "EXIT_CODES",
    "CheckSummary",
    "check",
]

DEFAULT_TIMEOUT_S = 60.0


EXIT_CODES: dict[Status, int] = {"proved": 0, "counterexample": 1, "unknown": 3, "bounded": 4, "vacuous": 5}
#: Exit code of bad input (unimportable module, wrong object, a domain other than the root's own).
BAD_INPUT = 2


@dataclass(frozen=True, slots=True)
class CheckSummary:
    """Every property checked for one graph under one domain."""

    graph: str
    domain: str
    results: tuple[Result, ...]
    seconds: float

    @property
    def status(self) -> Status:
        """The worst status of the results (see :data:`~verification.result.SEVERITY`)."""
        return combine([r.status for r in self.results])

    @property
    def exit_code(self) -> int:
        """The exit code of :data:`EXIT_CODES` for :attr:`status`."""
        return EXIT_CODES[self.status]

    def result(self, name: str) -> Result:
        """The result of the property called ``name``."""
        for item in self.results:
            if item.name == name:
                return item
        raise KeyError(f"no property {name!r} in this summary; have {[r.name for r in self.results]}")

    def counterexamples(self) -> tuple[Counterexample, ...]:
        """All counterexamples of all properties."""
        return tuple(c for r in self.results for c in r.counterexamples)

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable form."""
        return {
            "graph": self.graph,
            "domain": self.domain,
            "status": self.status,
            "seconds": round(self.seconds, 6),
            "results": [r.to_dict() for r in self.results],
        }

    def to_json(self, indent: int | None = 2) -> str:
        """The summary as a JSON document."""
        return json.dumps(self.to_dict(), indent=indent)

    def table(self) -> str:
        """A plain-text table: property, status, seconds, then explanations and counterexamples."""
        width = max([len("property"), *(len(r.name) for r in self.results)])
        lines = [f"{'property':<{width}}  {'status':<14}  {'time':>8}", "-" * (width + 28)]
        for item in self.results:
            lines.append(f"{item.name:<{width}}  {item.status:<14}  {item.seconds:>7.3f}s")
        lines.append("")
        lines.append(f"domain: {self.domain}")
        for item in self.results:
            lines.append(f"{item.name}: {item.status}: {item.explanation}")
            rests = item.rests_on()
            if rests:
                lines.append(f"  rests on: {rests}")
            for witness in item.counterexamples:
                lines.append(witness.text())
        lines.append(f"overall: {self.status} ({self.seconds:.3f} s)")
        return "\n".join(lines)


def check(
    root: Arbitrator,
    domain: Domain | None = None,
    timeout_s: float = DEFAULT_TIMEOUT_S,
    *,
    invariants: Sequence[Invariant] = (),
    k: int | None = 3,
    steps: Mapping[str, float] | None = None,
) -> CheckSummary:
    """Run the standard set: no undefined state (plain and robust), fallback reachability, no dead
    behavior, the given invariants and (unless ``k`` is None) the bounded properties at ``k`` ticks.

    ``timeout_s`` is the budget of each property.
    """
    started = time.perf_counter()
    pool = SessionPool(root, domain)
    checked = pool.domain
    results: list[Result] = [
        no_undefined_state(root, checked, timeout_s=timeout_s, pool=pool),
        no_undefined_state(root, checked, robust=True, timeout_s=timeout_s, pool=pool),
        fallback_reachable(root, checked, timeout_s=timeout_s, pool=pool),
        no_dead_behavior(root, checked, timeout_s=timeout_s, pool=pool),
    ]
    results.extend(item.check(root, checked, timeout_s=timeout_s, pool=pool) for item in invariants)
    if k is not None:
        results.extend(bounded(root, checked, k, steps=steps, timeout_s=timeout_s))
    return CheckSummary(root.name, domain_name(root, checked), tuple(results), time.perf_counter() - started)
