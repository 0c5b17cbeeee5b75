"""Cost-based arbitration (paper III-D): the applicable option with the lowest expected cost wins.

A hysteresis keeps the active option unless a rival is cheaper by more than it, so choices do not
oscillate. A NaN or infinite cost rejects that option (and is recorded) instead of corrupting the order.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from arbitration.arbitrator import Arbitrator, Selection, TickState, Verifier, describe_exception
from arbitration.conditions import Term, compile_term
from arbitration.errors import GraphError
from arbitration.option import Option


@dataclass(frozen=True, slots=True)
class Candidate:
    """An applicable option whose command succeeded, as shown to a cost estimator."""

    option: Option
    command: Any
    active: bool


Estimator = Callable[[Sequence[Candidate], Any], Sequence[float]]


class CostArbitrator(Arbitrator):
    """Chooses the applicable option of lowest cost, with hysteresis.

    ``estimator(candidates, context)`` sees every candidate at once (option, command, whether active) and
    returns their costs in order. Without an estimator each option is added with a symbolic ``cost=``
    term, evaluated on the situation, which :mod:`verification` then reasons about exactly.

    Examples
    --------
    >>> from arbitration import Behavior, real
    >>> a, b = Behavior("A", invocation=True, command=lambda c: "a"), Behavior("B", invocation=True,
    ...     command=lambda c: "b")
    >>> arb = CostArbitrator("URBAN_DRIVING", lambda cands, ctx: [len(c.option.name) for c in cands])
    >>> _ = arb.add(a).add(b)
    >>> arb.tick({}).path
    ('URBAN_DRIVING', 'A')
    """

    kind = "cost"

    def __init__(
        self,
        name: str,
        estimator: Estimator | None = None,
        hysteresis: float = 0.0,
        verifier: Verifier | None = None,
        **kwargs: Any,
    ) -> None:
        super().__init__(name, verifier=verifier, **kwargs)
        if not (isinstance(hysteresis, int | float) and math.isfinite(hysteresis) and hysteresis >= 0):
            raise GraphError(name, f"{name!r}: hysteresis must be a finite number >= 0, got {hysteresis!r}")
        self.estimator = estimator
        self.hysteresis = float(hysteresis)

    def _check_placement(self, option: Option, cost: Term | None) -> None:
        if self.estimator is None and cost is None:
            raise GraphError(
                option.name,
                f"cost arbitrator {self.name!r} has no estimator, so {option.name!r} needs a cost= term",
            )

    def _costs(self, tick: TickState, candidates: list[Candidate], indices: list[int]) -> list[object]:
        if self.estimator is not None:
            return list(self.estimator(candidates, tick.context))
        costs: list[object] = []
        for index in indices:
            term = self._placements[index].cost
            assert term is not None
            costs.append(compile_term(term)(tick.values))
        return costs

    def select(self, tick: TickState) -> Selection | None:
        values = tick.values
        active = self.active_index
        kept = -1
        if active is not None and self.keeps_control(tick):
            selection = self.try_option(tick, active)
            if selection is not None:
                return selection
            kept = active
        candidates: list[Candidate] = []
        indices: list[int] = []
        commands: list[tuple[Any, Selection | None]] = []
        for index, placement in enumerate(self._placements):
            if index == kept:
                continue
            option = placement.option
            if option.invocable(values) or (index == active and option.committed(values)):
                ok, command, below = self.command_of(tick, index)
                if ok:
                    candidates.append(Candidate(option, command, index == active))
                    indices.append(index)
                    commands.append((command, below))
        if not candidates:
            return None
        try:
            costs = self._costs(tick, candidates, indices)
        except Exception as error:
            tick.attempt(self).error = f"cost estimation raised {describe_exception(error)}"
            return None
        if len(costs) != len(candidates):
            tick.attempt(self).error = (
                f"cost estimator returned {len(costs)} costs for {len(candidates)} candidates"
            )
            return None
        ranked: list[tuple[float, int, int]] = []
        active_cost: float | None = None
        for position, (index, cost) in enumerate(zip(indices, costs, strict=True)):
            record = tick.attempt(self._placements[index].option)
            if isinstance(cost, bool) or not isinstance(cost, numbers.Real):
                record.cost_rejected = f"cost {cost!r} is not a number"
                continue
            value = float(cost)
            record.cost = value
            if not math.isfinite(value):
                record.cost_rejected = f"cost {value!r} is not finite"
                continue
            ranked.append((value, index, position))
            if index == active:
                active_cost = value
        ranked.sort()
        if active_cost is not None and ranked and not ranked[0][0] < active_cost - self.hysteresis:
            ranked.sort(key=lambda item: item[1] != active)
        for _, index, position in ranked:
            command, below = commands[position]
            if self.verified(tick, index, command):
                return Selection(self, index, command, below)
        return None


def per_option(function: Callable[[Candidate, Any], float]) -> Estimator:
    """An estimator from a function that costs one candidate at a time."""

    def estimate(candidates: Sequence[Candidate], context: Any) -> list[float]:
        return [function(candidate, context) for candidate in candidates]

    return estimate
