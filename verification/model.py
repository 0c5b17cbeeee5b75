"""One tick of an arbitration graph as Z3 formulas: the selection semantics of DESIGN section 3.

The active state (which option of each arbitrator was in control), failing commands, verifier verdicts,
estimated costs and random draws are free Z3 constants; every arbitrator's choice is a formula over
them and the situation, written to agree exactly with the ``select`` methods of the runtime.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import z3

from arbitration.arbitrator import Arbitrator, iter_options
from arbitration.behavior import Behavior
from arbitration.conditions import TRUE as TRUE_CONDITION
from arbitration.cost import CostArbitrator
from arbitration.option import Option, Placement
from arbitration.random_arbitrator import RandomArbitrator
from arbitration.sequence import SequenceArbitrator
from verification.claims import SelectionAtom
from verification.compile import Compiler, rational, z3_fraction
from verification.errors import ModelBuildTimeout, UnknownOptionError

__all__ = [
    "Slot",
    "TickModel",
    "tick_model",
]


@dataclass(frozen=True, slots=True)
class Slot:
    """Where an option sits: its arbitrator, its index there and its placement flags."""

    arbitrator: Arbitrator
    index: int
    placement: Placement


@dataclass(slots=True)
class TickModel:
    """The formulas of one tick; build with :func:`tick_model`.

    Where a behavior's command is assumed to succeed, a ``trust`` literal (a fact, lifted into an
    assumption when a proof wants its unsat core to name the commands it rests on) forbids its failure
    wherever its precondition holds; outside the precondition a ``fail`` constant lets the command fail,
    as at run time a command may raise or return ``None``. An assumed-total command (precondition
    ``TRUE``) succeeds exactly when trusted and needs no failure constant. ``robust`` trusts only the
    fallbacks: any non-fallback behavior's command may fail, any non-fallback placement under a verifier
    may be rejected, any estimated cost may be NaN. ``suppressible`` adds one
    ``enabled`` constant per option; assumed true it changes nothing, left out it lets the option fail:
    the handle unsat cores use to name the options that shadow a dead behavior.
    """

    root: Arbitrator
    compiler: Compiler
    tag: str
    robust: bool
    options: dict[str, Option] = field(default_factory=dict)
    slots: dict[str, Slot] = field(default_factory=dict)
    active: dict[str, Any] = field(default_factory=dict)
    invocation: dict[str, Any] = field(default_factory=dict)
    commitment: dict[str, Any] = field(default_factory=dict)
    applicable: dict[str, Any] = field(default_factory=dict)
    good: dict[str, Any] = field(default_factory=dict)
    chosen: dict[str, Any] = field(default_factory=dict)
    yields: dict[str, Any] = field(default_factory=dict)
    selected: dict[str, Any] = field(default_factory=dict)
    fail: dict[str, Any] = field(default_factory=dict)
    trust: dict[str, Any] = field(default_factory=dict)
    reject: dict[str, Any] = field(default_factory=dict)
    invalid: dict[str, Any] = field(default_factory=dict)
    cost: dict[str, Any] = field(default_factory=dict)
    free_cost: dict[str, Any] = field(default_factory=dict)
    choice: dict[str, list[Any]] = field(default_factory=dict)
    enabled: dict[str, Any] = field(default_factory=dict)
    constraints: list[Any] = field(default_factory=list)

    # ---------------------------------------------------------------------------------------------
    # Queries used by properties

    def option(self, name: str) -> Option:
        """The option ``name`` of the graph, or :class:`UnknownOptionError`."""
        try:
            return self.options[name]
        except KeyError:
            raise UnknownOptionError(name, self.root.name) from None

    def atom(self, atom: SelectionAtom) -> Any:
        """The Z3 boolean of a claim's selection atom."""
        self.option(atom.option)
        if atom.aspect == "selected":
            return self.selected[atom.option]
        if atom.aspect == "active":
            if atom.option == self.root.name:
                return self.root_active()
            return self.active[atom.option]
        if atom.option == self.root.name:
            return self.invocation[atom.option]
        return self.applicable[atom.option]

    def root_active(self) -> Any:
        """Some option of the root is active (the graph is not in its initial state)."""
        return self.compiler.logic.disj([self.active[p.option.name] for p in self.root.options])

    def initial(self) -> Any:
        """Nothing is active: the state of a freshly reset graph."""
        return self.compiler.logic.neg(self.root_active())

    def next_active(self) -> dict[str, Any]:
        """The active state after this tick: the chosen path, or unchanged when the root yields nothing."""
        root_yields = self.yields[self.root.name]
        return {name: z3.If(root_yields, self.selected[name], self.active[name]) for name in self.active}

    def leaves(self) -> list[Behavior]:
        """The behavior blocks, depth first."""
        return [o for o in self.options.values() if isinstance(o, Behavior)]

    def ancestors(self, name: str) -> list[str]:
        """Names of the arbitrators above ``name``, nearest first."""
        found: list[str] = []
        slot = self.slots.get(name)
        while slot is not None:
            found.append(slot.arbitrator.name)
            slot = self.slots.get(slot.arbitrator.name)
        return found

    # ---------------------------------------------------------------------------------------------
    # Reading a model

    def active_state(self, model: Any) -> dict[str, str]:
        """Arbitrator name to the name of its active option, as the model says."""
        state: dict[str, str] = {}
        for name, slot in self.slots.items():
            if z3.is_true(model.eval(self.active[name], model_completion=True)):
                state[slot.arbitrator.name] = name
        return state

    def path(self, model: Any, start: Arbitrator | None = None) -> tuple[str, ...] | None:
        """The chosen path from ``start`` (default the root) to a leaf; None when it yields nothing."""
        top = self.root if start is None else start
        if not z3.is_true(model.eval(self.yields[top.name], model_completion=True)):
            return None
        path = [top.name]
        node: Option = top
        while isinstance(node, Arbitrator):
            for placement in node.options:
                if z3.is_true(model.eval(self.chosen[placement.option.name], model_completion=True)):
                    node = placement.option
                    path.append(node.name)
                    break
            else:
                break
        return tuple(path)

    def true_names(self, model: Any, table: Mapping[str, Any]) -> tuple[str, ...]:
        """The names whose constant in ``table`` is true in the model."""
        return tuple(n for n, c in table.items() if z3.is_true(model.eval(c, model_completion=True)))

    def costs(self, model: Any) -> dict[str, Any]:
        """Free (estimated) costs as exact Fractions, by option name."""
        return {n: z3_fraction(model.eval(c, model_completion=True)) for n, c in self.free_cost.items()}

    def choices(self, model: Any) -> dict[str, str]:
        """Random arbitrator name to the option its draw picked (where it chose one)."""
        found: dict[str, str] = {}
        for name in self.choice:
            arbitrator = self.options[name]
            assert isinstance(arbitrator, Arbitrator)
            for placement in arbitrator.options:
                if z3.is_true(model.eval(self.chosen[placement.option.name], model_completion=True)):
                    found[name] = placement.option.name
        return found


def tick_model(
    root: Arbitrator,
    compiler: Compiler,
    *,
    tag: str = "",
    robust: bool = False,
    suppressible: bool = False,
    active: Mapping[str, Any] | None = None,
    expired: Callable[[], bool] | None = None,
) -> TickModel:
    """The formulas of one tick of ``root`` over ``compiler``'s situation variables.

    ``active`` gives the active state as formulas (a bounded unrolling passes the previous tick's
    outcome); without it the state is free and constrained to the consistent configurations: at most one
    active option per arbitrator, and an arbitrator's options are active exactly when it is. ``expired``
    (a budget's clock) is asked once per arbitrator: when it says so, :class:`ModelBuildTimeout`.
    """
    model = TickModel(root, compiler, tag, robust)
    ctx, disj, conj = compiler.ctx, compiler.logic.disj, compiler.logic.conj
    for option in iter_options(root):
        model.options[option.name] = option
        if isinstance(option, Arbitrator):
            for index, placement in enumerate(option.options):
                model.slots[placement.option.name] = Slot(option, index, placement)
    if active is None:
        for name in model.slots:
            model.active[name] = z3.Bool(f"active[{name}]{tag}", ctx)
        for option in model.options.values():
            if isinstance(option, Arbitrator) and option.options:
                children = [model.active[p.option.name] for p in option.options]
                if len(children) > 1:
                    model.constraints.append(z3.AtMost(*children, 1))
                if option is not root:
                    model.constraints.append(model.active[option.name] == disj(children))
    else:
        model.active.update(active)
    if suppressible:
        for name in model.slots:
            model.enabled[name] = z3.Bool(f"enabled[{name}]{tag}", ctx)
    _conditions(model, root)
    _select(model, root, expired)
    model.selected[root.name] = model.yields[root.name]
    for option in iter_options(root):
        if option is root:
            continue
        slot = model.slots[option.name]
        model.selected[option.name] = conj([model.selected[slot.arbitrator.name], model.chosen[option.name]])
    return model


def _conditions(model: TickModel, option: Option) -> None:
    """Invocation and commitment of ``option`` and everything below it (children first)."""
    compiler = model.compiler
    logic = compiler.logic
    conj, disj = logic.conj, logic.disj
    if isinstance(option, Behavior):
        model.invocation[option.name] = compiler.condition(option.invocation)
        model.commitment[option.name] = compiler.condition(option.commitment)
        return
    assert isinstance(option, Arbitrator)
    children = [p.option for p in option.options]
    for child in children:
        _conditions(model, child)
    if not children:
        model.invocation[option.name] = logic.false
        model.commitment[option.name] = logic.false
        return
    active = [model.active[c.name] for c in children]
    committed = [model.commitment[c.name] for c in children]
    if isinstance(option, SequenceArbitrator):
        model.invocation[option.name] = model.invocation[children[0].name]
        model.commitment[option.name] = disj([*active[:-1], conj([active[-1], committed[-1]])])
    else:
        model.invocation[option.name] = disj([model.invocation[c.name] for c in children])
        model.commitment[option.name] = disj([conj([a, c]) for a, c in zip(active, committed, strict=True)])


def _select(model: TickModel, arbitrator: Arbitrator, expired: Callable[[], bool] | None = None) -> None:
    """``chosen`` for each option of ``arbitrator`` and its ``yields``, after those of nested arbitrators."""
    if expired is not None and expired():
        raise ModelBuildTimeout(f"the budget ran out while the formulas of {model.root.name!r} were built")
    for placement in arbitrator.options:
        if isinstance(placement.option, Arbitrator):
            _select(model, placement.option, expired)
    rows = [
        _Row.of(model, arbitrator, index, placement) for index, placement in enumerate(arbitrator.options)
    ]
    if not rows:
        model.yields[arbitrator.name] = model.compiler.logic.false
        return
    # Each policy also returns when it yields, in a form that does not repeat its ranking: some option
    # that could win succeeds (equal to "some option is chosen", and far smaller for the parent to read).
    if isinstance(arbitrator, SequenceArbitrator):
        yields = _sequence(model, arbitrator, rows)
    elif isinstance(arbitrator, CostArbitrator):
        yields = _cost(model, arbitrator, rows)
    elif isinstance(arbitrator, RandomArbitrator):
        yields = _random(model, arbitrator, rows)
    else:
        yields = _priority(model, rows)
    model.yields[arbitrator.name] = yields


@dataclass(frozen=True, slots=True)
class _Row:
    """The per-option facts every policy reads."""

    name: str
    index: int
    active: Any
    invocation: Any
    commitment: Any
    applicable: Any
    succeeds: Any
    rejected: Any
    good: Any
    keeps: Any

    @staticmethod
    def of(model: TickModel, arbitrator: Arbitrator, index: int, placement: Placement) -> _Row:
        option = placement.option
        name = option.name
        logic, ctx = model.compiler.logic, model.compiler.ctx
        conj, disj, neg = logic.conj, logic.disj, logic.neg
        active = model.active[name]
        invocation = model.invocation[name]
        commitment = model.commitment[name]
        applicable = disj([invocation, conj([active, commitment])])
        model.applicable[name] = applicable
        parts = []
        if isinstance(option, Arbitrator):
            parts.append(model.yields[name])
        else:
            assert isinstance(option, Behavior)
            trusted = placement.fallback or not model.robust
            if trusted:
                trust = model.trust[name] = z3.Bool(f"trusts[{name}]{model.tag}", ctx)
            if trusted and option.precondition is TRUE_CONDITION:
                parts.append(trust)  # assumed total: it succeeds exactly when trusted
            else:
                fail = model.fail[name] = z3.Bool(f"fails[{name}]{model.tag}", ctx)
                parts.append(neg(fail))
                if trusted:
                    precondition = model.compiler.condition(option.precondition)
                    model.constraints.append(disj([neg(trust), neg(precondition), neg(fail)]))
        if name in model.enabled:
            parts.append(model.enabled[name])
        succeeds = conj(parts) if parts else logic.true
        rejected: Any = logic.false
        if model.robust and arbitrator.verifier is not None and not placement.fallback:
            rejected = model.reject[name] = z3.Bool(f"rejected[{name}]{model.tag}", ctx)
        good = conj([succeeds, neg(rejected)])
        model.good[name] = good
        keeps = logic.false if placement.interruptable else conj([active, commitment])
        return _Row(name, index, active, invocation, commitment, applicable, succeeds, rejected, good, keeps)


def _kept(model: TickModel, rows: list[_Row]) -> tuple[list[Any], Any]:
    """The keep-control rule: a committed, non-interruptable active option is tried first."""
    logic = model.compiler.logic
    kept = [logic.conj([row.keeps, row.good]) for row in rows]
    return kept, logic.disj(kept)


def _priority(model: TickModel, rows: list[_Row]) -> Any:
    logic = model.compiler.logic
    conj, disj, neg = logic.conj, logic.disj, logic.neg
    kept, any_kept = _kept(model, rows)
    none_before: Any = logic.true
    for row, keep in zip(rows, kept, strict=True):
        wins = conj([row.applicable, row.good])
        model.chosen[row.name] = disj([keep, conj([neg(any_kept), wins, none_before])])
        none_before = conj([none_before, neg(wins)])
    return disj([conj([row.applicable, row.good]) for row in rows])


def _cost(model: TickModel, arbitrator: CostArbitrator, rows: list[_Row]) -> Any:
    logic, ctx = model.compiler.logic, model.compiler.ctx
    conj, disj, neg = logic.conj, logic.disj, logic.neg
    kept, any_kept = _kept(model, rows)
    costs: list[Any] = []
    ranked: list[Any] = []
    for row, placement in zip(rows, arbitrator.options, strict=True):
        if arbitrator.estimator is None:
            assert placement.cost is not None
            cost = model.compiler.term(placement.cost)
            valid: Any = logic.true
        else:
            cost = model.free_cost[row.name] = z3.Real(f"cost[{row.name}]{model.tag}", ctx)
            valid = logic.true
            if model.robust:
                model.invalid[row.name] = z3.Bool(f"cost_invalid[{row.name}]{model.tag}", ctx)
                valid = neg(model.invalid[row.name])
        model.cost[row.name] = cost
        costs.append(cost)
        ranked.append(conj([row.applicable, row.succeeds, neg(row.keeps), valid]))
    accepted = [conj([rank, neg(row.rejected)]) for rank, row in zip(ranked, rows, strict=True)]
    hysteresis = rational(arbitrator.hysteresis, ctx)
    # Linear in the options, not quadratic: the lowest cost among the ranked (and among the accepted)
    # options is a fresh real pinned by constraints, so "no rival is cheaper" is one comparison.
    lowest_ranked = _lowest(model, f"{arbitrator.name}:ranked", ranked, costs)
    lowest_accepted = (
        lowest_ranked
        if all(a is r for a, r in zip(accepted, ranked, strict=True))
        else _lowest(model, f"{arbitrator.name}:accepted", accepted, costs)
    )
    # The active option holds against every rival unless one is cheaper by more than the hysteresis;
    # the option itself never is (hysteresis >= 0), so the lowest ranked cost decides.
    holds = [
        conj([row.active, ranked[a], neg(lowest_ranked < costs[a] - hysteresis)])
        for a, row in enumerate(rows)
    ]
    holds_accepted = disj([conj([h, neg(row.rejected)]) for h, row in zip(holds, rows, strict=True)])
    # The runtime scans in order and keeps the first of equal lowest costs.
    tied_before: Any = logic.false
    for i, row in enumerate(rows):
        tied = conj([accepted[i], costs[i] == lowest_accepted])
        lowest = conj([neg(holds_accepted), tied, neg(tied_before)])
        held = conj([holds[i], neg(row.rejected)])
        model.chosen[row.name] = disj([kept[i], conj([neg(any_kept), disj([held, lowest])])])
        tied_before = disj([tied_before, tied])
    return disj([any_kept, *accepted])


def _lowest(model: TickModel, label: str, members: list[Any], costs: list[Any]) -> Any:
    """A real equal to the lowest of ``costs`` whose ``members`` flag holds (free when none does)."""
    logic = model.compiler.logic
    conj, disj, neg = logic.conj, logic.disj, logic.neg
    lowest = z3.Real(f"lowest[{label}]{model.tag}", model.compiler.ctx)
    model.constraints.extend(disj([neg(m), lowest <= c]) for m, c in zip(members, costs, strict=True))
    model.constraints.append(
        disj([neg(disj(members)), *(conj([m, lowest == c]) for m, c in zip(members, costs, strict=True))])
    )
    return lowest


def _random(model: TickModel, arbitrator: RandomArbitrator, rows: list[_Row]) -> Any:
    """Any candidate may be drawn: free ``pick`` flags choose the first picked candidate, or the first
    candidate when none is picked, so every candidate is reachable and the choice is always defined."""
    logic, ctx = model.compiler.logic, model.compiler.ctx
    conj, disj, neg = logic.conj, logic.disj, logic.neg
    kept, any_kept = _kept(model, rows)
    candidates = [conj([row.applicable, neg(row.keeps), row.good]) for row in rows]
    picks = [z3.Bool(f"draw[{arbitrator.name}={row.name}]{model.tag}", ctx) for row in rows]
    model.choice[arbitrator.name] = picks
    picked = [conj([c, p]) for c, p in zip(candidates, picks, strict=True)]
    none_picked = neg(disj(picked))
    no_pick_before: Any = logic.true
    no_candidate_before: Any = logic.true
    for row, keep, candidate, pick in zip(rows, kept, candidates, picked, strict=True):
        drawn = disj([conj([pick, no_pick_before]), conj([candidate, none_picked, no_candidate_before])])
        model.chosen[row.name] = disj([keep, conj([neg(any_kept), drawn])])
        no_pick_before = conj([no_pick_before, neg(pick)])
        no_candidate_before = conj([no_candidate_before, neg(candidate)])
    return disj([any_kept, *candidates])


def _sequence(model: TickModel, arbitrator: SequenceArbitrator, rows: list[_Row]) -> Any:
    logic = model.compiler.logic
    conj, disj, neg = logic.conj, logic.disj, logic.neg
    last = rows[-1]
    idle = neg(disj([row.active for row in rows]))
    finished = conj([last.active, neg(last.commitment)])
    for j, row in enumerate(rows):
        ways = [conj([row.active, row.commitment])]
        if j >= 1:
            before = rows[j - 1]
            ways.append(conj([before.active, neg(before.commitment), row.invocation]))
        else:
            ways.append(conj([disj([idle, finished]), row.invocation]))
        model.chosen[row.name] = conj([row.good, disj(ways)])
    return disj([model.chosen[row.name] for row in rows])
