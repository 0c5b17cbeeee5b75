"""Cost-based arbitration (paper III-D): the applicable option with the lowest expected cost wins.

A hysteresis keeps the active option unless a rival is cheaper by more than it, so choices do not
oscillate. A NaN or infinite cost rejects that option (and is recorded) instead of corrupting the order.

Costs are compared on their exact values, as the Z3 model compares them: a double or an int as itself,
any other real number (numpy, Decimal) as the double ``float(cost)``, a symbolic ``cost=`` term
evaluated exactly (see :mod:`arbitration.conditions`); and the hysteresis test
``best < active - hysteresis`` is decided on the exact difference, not the rounded one
(``0.7 < 1.0 - 0.3`` holds: the double 0.3 is a little below 3/10).
"""

from __future__ import annotations

import math
from bisect import insort
from collections.abc import Callable, Iterable, Sequence
from fractions import Fraction
from typing import Any, NamedTuple, cast

from arbitration.arbitrator import (
    Arbitrator,
    Selection,
    TickState,
    Verifier,
    describe_exception,
    new_selection,
)
from arbitration.behavior import Behavior, CommandReturnedNothing
from arbitration.conditions import Term, _generated_code, _inline_conditions, compile_term
from arbitration.cost_value import is_finite_cost as _finite
from arbitration.cost_value import ordered_cost
from arbitration.errors import GraphError
from arbitration.option import STRUCTURE, Option

__all__ = [
    "Candidate",
    "CostArbitrator",
    "Estimator",
    "beats",
    "estimated_costs",
    "per_option",
]


class Candidate(NamedTuple):
    """An applicable option whose command succeeded, as shown to a cost estimator."""

    option: Option
    command: Any
    active: bool


_new_candidate = tuple.__new__  # skips NamedTuple's Python-level __new__ on the hot path

Estimator = Callable[[Sequence[Candidate], Any], Sequence[float]]
_Gathered = tuple[list[Candidate], list[int], dict[int, Selection] | None, int]
_CostHot = tuple[int, Callable[..., _Gathered]]


class CostArbitrator(Arbitrator):
    """Chooses the applicable option of lowest cost, with hysteresis.

    ``estimator(candidates, context)`` sees every candidate at once (option, command, whether active) and
    returns their costs in order: a sequence (list, tuple, one-dimensional array) of one cost per
    candidate. Any other result (a mapping, a set, a string, an iterator, a single number) or one of
    the wrong length is an estimator failure, contained as DESIGN section 3 says: the arbitrator yields
    no command this tick (its parent tries its next option) and its trace node records why. Within a
    sequence, a cost that is not a finite real number rejects only its own option. Without an
    estimator each option is added with a symbolic ``cost=`` term, evaluated on the situation, which
    :mod:`verification` then reasons about exactly.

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
        self._cost_hot: _CostHot | None = None

    def _check_placement(self, option: Option, cost: Term | None) -> None:
        if self.estimator is None and cost is None:
            raise GraphError(
                option.name,
                f"cost arbitrator {self.name!r} has no estimator, so {option.name!r} needs a cost= term",
            )

    def _costed(
        self, tick: TickState, candidates: list[Candidate], indices: list[int]
    ) -> list[object] | None:
        """The candidates' costs (the estimator's, else each placement's cost term), recorded in the
        tick; ``None`` when costing raised or gave no sequence of one cost per candidate, which is
        recorded as a failed costing. Both select paths cost through here."""
        estimated: object = None
        try:
            costs: list[object] | None
            if self.estimator is not None:
                estimated = self.estimator(candidates, tick.context)
                costs = estimated if type(estimated) is list else estimated_costs(estimated)
            else:
                costs = [compile_term(self._term(index))(tick.values) for index in indices]
        except Exception as error:
            self._costing_failed(tick, candidates, f"cost estimation raised {describe_exception(error)}")
            return None
        if costs is None or len(costs) != len(candidates):
            self._costing_failed(tick, candidates, self._bad_costs(candidates, estimated, costs))
            return None
        tick.costs[id(self)] = (indices, costs)
        return costs

    def _term(self, index: int) -> Any:
        term = self._placements[index].cost
        assert term is not None
        return term

    def select(self, tick: TickState) -> Selection | None:
        """The fast path of a tick (estimator, no verifier); :meth:`_select_reference` otherwise.

        Same choice, trace facts and exceptions as the reference (agreement test: test_fast_paths.py):
        the applicable options' commands are asked in order by one generated loop (see
        :meth:`_refresh_cost_hot`), the estimator once, and when every cost is a finite double the lowest
        is found by ``min`` instead of the per-cost loop.
        """
        if self.estimator is None or self.verifier is not None:
            return self._select_reference(tick)
        values = tick.values
        active = self.active_index
        selection, kept = self.try_kept(tick)
        if selection is not None:
            return selection
        hot = self._cost_hot
        if hot is None or hot[0] != STRUCTURE["version"]:
            hot = self._refresh_cost_hot()
        context = tick.context
        candidates, indices, belows, active_position = hot[1](
            values, context, active, kept, tick, self.command_of
        )
        if not candidates:
            return None
        costs = self._costed(tick, candidates, indices)
        if costs is None:
            return None
        best = _lowest_double(costs)
        if best >= 0:
            if active_position >= 0 and best != active_position:
                best_cost, active_cost = costs[best], costs[active_position]
                rounded = active_cost - self.hysteresis  # type: ignore[operator]
                if best_cost != rounded and type(rounded) is float:  # beats(), inlined for doubles
                    if not best_cost < rounded:  # type: ignore[operator]
                        best = active_position
                elif not beats(best_cost, active_cost, self.hysteresis):  # type: ignore[arg-type]
                    best = active_position
        else:
            best, best_cost, active_position, active_cost = _lowest(costs, indices, active)
            if best < 0:
                return None
            if active_position >= 0 and not beats(best_cost, active_cost, self.hysteresis):
                best = active_position
        below = None if belows is None else belows.get(best)
        return new_selection(Selection, (self, indices[best], candidates[best][1], below))

    def _refresh_cost_hot(self) -> _CostHot:
        """The candidate loop of this structure version, generated as one function.

        ``gather(v, context, active, kept, tick, command_of)`` returns ``(candidates, their indices,
        selections below by candidate position or None, the active option's position or -1)``. Per
        option in order, skipping ``kept``: when it is applicable (its invocation inline, or it is the
        active option and committed) its command is asked; a behavior's failure is recorded as the
        reference records it, a nested arbitrator is asked through ``command_of``. A behavior whose
        ``run_command`` is still its own None-checking wrapper has its command called directly and the
        check inlined (same error); a replaced ``run_command`` is called as is.
        """
        options = tuple(placement.option for placement in self._placements)
        expressions, constants = _inline_conditions(tuple(option.invocation for option in options))
        namespace = dict(constants)
        namespace.update(
            {"_new": _new_candidate, "_Candidate": Candidate, "_Nothing": CommandReturnedNothing}
        )
        namespace["_describe"] = describe_exception
        lines = [
            "def gather(v, context, active, kept, tick, command_of):",
            "    candidates = []",
            "    indices = []",
            "    belows = None",
            "    position = -1",
        ]
        for index, (option, invocation) in enumerate(zip(options, expressions, strict=True)):
            namespace[f"_o{index}"] = option
            applicable = f"{invocation} or (active == {index} and _o{index}.committed(v))"
            lines.append(f"    if kept != {index} and ({applicable}):")
            if option.is_arbitrator:
                lines += [
                    f"        ok, command, below = command_of(tick, {index})",
                    "        if ok:",
                    "            if belows is None:",
                    "                belows = {}",
                    "            belows[len(candidates)] = below",
                ]
            else:
                own = option._own_run if isinstance(option, Behavior) else None
                wrapper, direct = own or (None, None)
                namespace[f"_w{index}"] = wrapper
                namespace[f"_d{index}"] = direct
                namespace[f"_m{index}"] = f"command of {option.name!r} returned None"
                namespace[f"_i{index}"] = id(option)
                lines += [
                    "        try:",
                    f"            run = _o{index}.run_command",
                    f"            if run is _w{index}:",
                    f"                command = _d{index}(context)",
                    "                if command is None:",
                    f"                    raise _Nothing(_m{index})",
                    "            else:",
                    "                command = run(context)",
                    "        except Exception as error:",
                    f"            tick.tried.append(_i{index})",
                    f"            tick.attempt(_o{index}).error = _describe(error)",
                    "            ok = False",
                    "        else:",
                    "            ok = True",
                ]
            lines += [
                "        if ok:",
                f"            if active == {index}:",
                "                position = len(candidates)",
                f"            candidates.append(_new(_Candidate, (_o{index}, command, active == {index})))",
                f"            indices.append({index})",
            ]
        lines.append("    return candidates, indices, belows, position")
        exec(_generated_code("\n".join(lines)), namespace)  # the same text for every graph of this shape
        gather = cast("Callable[..., _Gathered]", namespace["gather"])
        hot = self._cost_hot = (STRUCTURE["version"], gather)
        return hot

    def _costing_failed(self, tick: TickState, candidates: list[Candidate], error: str) -> None:
        """Costing failed: every candidate counts as tried, and this arbitrator's attempt says why."""
        tick.tried.extend(id(candidate.option) for candidate in candidates)
        tick.attempt(self).error = error

    def _bad_costs(self, candidates: list[Candidate], estimated: object, costs: list[object] | None) -> str:
        """Why the estimator's result is not a sequence of one cost per candidate."""
        if costs is None:
            return (
                f"cost estimator of {self.name!r} returned a {type(estimated).__name__}, not a sequence "
                f"of {len(candidates)} costs (one per candidate)"
            )
        return f"cost estimator of {self.name!r} returned {len(costs)} costs for {len(candidates)} candidates"

    def _select_reference(self, tick: TickState) -> Selection | None:
        """The plain policy, for every configuration (the fast path :meth:`select` agrees with it)."""
        values = tick.values
        active = self.active_index
        selection, kept = self.try_kept(tick)
        if selection is not None:
            return selection
        candidates: list[Candidate] = []
        indices: list[int] = []
        belows: dict[int, Selection] = {}
        context = tick.context
        placements = self._placements
        scan = self._scan_cache
        if scan is not None and scan[0] == STRUCTURE["version"]:
            applicable = scan[1](values)  # applicable_indices, inlined for the hot path
            if active is not None:
                if active == kept:
                    if active in applicable:
                        applicable.remove(active)
                elif active not in applicable and placements[active].option.committed(values):
                    insort(applicable, active)
        else:
            applicable = self.applicable_indices(values, kept)
        for index in applicable:
            option = placements[index].option
            if option.is_arbitrator:
                ok, command, below = self.command_of(tick, index)
                if not ok:
                    continue
                belows[len(candidates)] = below  # type: ignore[assignment]
            else:
                # Inlined command_of for behaviors; that the command was asked for is told by its
                # recorded cost (or by ``tried`` below when costing fails).
                try:
                    command = option.run_command(context)  # type: ignore[attr-defined]
                except Exception as error:
                    tick.tried.append(id(option))
                    tick.attempt(option).error = describe_exception(error)
                    continue
            candidates.append(_new_candidate(Candidate, (option, command, index == active)))
            indices.append(index)
        if not candidates:
            return None
        costs = self._costed(tick, candidates, indices)
        if costs is None:
            return None
        best, best_cost, active_position, active_cost = _lowest(costs, indices, active)
        if best < 0:
            return None
        if active_position >= 0 and not beats(best_cost, active_cost, self.hysteresis):
            best = active_position
        if self.verifier is None:
            return new_selection(Selection, (self, indices[best], candidates[best][1], belows.get(best)))
        ranked = sorted(
            (position for position in range(len(costs)) if _finite(costs[position])),
            key=lambda position: (position != best, ordered_cost(costs[position]), position),
        )
        for position in ranked:
            command = candidates[position].command
            if self.verified(tick, indices[position], command):
                return new_selection(Selection, (self, indices[position], command, belows.get(position)))
        return None


def estimated_costs(result: object) -> list[object] | None:
    """An estimator's result as a list of costs, or None when it is not a sequence of them: a mapping,
    set, string, iterator or single value is not (a one-dimensional array is)."""
    if isinstance(result, str | bytes | bytearray):
        return None
    if isinstance(result, Sequence) or getattr(result, "ndim", None) == 1:
        return list(cast("Iterable[object]", result))
    return None


def _lowest(
    costs: list[object], indices: list[int], active: int | None
) -> tuple[int, float | Fraction, int, float | Fraction]:
    """``(best, best cost, active's position, active's cost)``: the first lowest of the costs that may
    compete, and the active option's (-1 and infinity when it has none that may)."""
    best, active_position = -1, -1
    best_cost: float | Fraction = math.inf
    active_cost: float | Fraction = math.inf
    for position, cost in enumerate(costs):
        value = cost if type(cost) is float else ordered_cost(cost)
        if value is None or value - value != 0.0:  # not a number, NaN or infinite: rejected
            continue
        if value < best_cost:
            best, best_cost = position, value
        if indices[position] == active:
            active_position, active_cost = position, value
    return best, best_cost, active_position, active_cost


def _lowest_double(costs: list[object]) -> int:
    """The position of the first lowest cost when every cost is a finite double, else -1.

    A shortcut of :func:`_lowest`: a sum of doubles is finite only when each of them is (a NaN or an
    infinity stays in the sum; an overflowing sum merely sends the costs to :func:`_lowest`).
    """
    for cost in costs:
        if type(cost) is not float:
            return -1
    total = sum(costs)  # type: ignore[arg-type]
    if total - total != 0.0:
        return -1
    return costs.index(min(costs))  # type: ignore[type-var]


def beats(best: float | Fraction, active: float | Fraction, hysteresis: float) -> bool:
    """``best < active - hysteresis`` on the exact values.

    For doubles, ``active - hysteresis`` is rounded once to the nearest double ``s``, and a double
    other than ``s`` lies on the same side of ``s`` as of the exact difference (else it would be nearer
    to the difference than ``s``); only ``best == s`` needs the exact difference.
    """
    if type(best) is float and type(active) is float:
        rounded = active - hysteresis
        if best != rounded:
            return best < rounded
    return Fraction(best) < Fraction(active) - Fraction(hysteresis)


def per_option(function: Callable[[Candidate, Any], float]) -> Estimator:
    """An estimator from a function that costs one candidate at a time."""

    def estimate(candidates: Sequence[Candidate], context: Any) -> list[float]:
        return [function(candidate, context) for candidate in candidates]

    return estimate
