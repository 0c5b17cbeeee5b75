"""Arbitrators (paper II-B): *which* thing to do. The shared machinery of every selection policy.

A tick is two-phase: the policies select tentatively without touching any state (so an arbitrator whose
command is later rejected by its parent keeps its state), then the chosen path is committed, calling
``lose_control``/``gain_control`` only where control really changes.
"""

from __future__ import annotations

import math
from abc import abstractmethod
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from arbitration.behavior import Behavior
from arbitration.conditions import (
    Condition,
    Term,
    Value,
    Variable,
    any_of,
    check_values,
    compile_condition,
    variables_of,
)
from arbitration.domain import Domain
from arbitration.errors import (
    CycleError,
    DuplicateNameError,
    GraphError,
    PlacedTwiceError,
    UndeclaredVariableError,
    UndefinedStateError,
)
from arbitration.option import STRUCTURE, Option, Placement, structure_changed
from arbitration.situation import Situation
from arbitration.trace import Attempt, Decision, Trace

Verifier = Callable[[Any, Any], bool]
ActiveIndex = Callable[["Arbitrator"], "int | None"]


@dataclass(frozen=True, slots=True)
class Selection:
    """A tentative choice: option ``index`` of ``arbitrator`` with its command (and the choice below)."""

    arbitrator: Arbitrator
    index: int
    command: Any
    child: Selection | None


class TickState:
    """Everything one tick needs: the raw situation values, the user's context and the attempt log."""

    __slots__ = ("attempts", "context", "values")

    def __init__(self, values: Mapping[str, Value], context: Any) -> None:
        self.values = values
        self.context = context
        self.attempts: dict[int, Attempt] = {}

    def attempt(self, option: Option) -> Attempt:
        record = self.attempts.get(id(option))
        if record is None:
            record = self.attempts[id(option)] = Attempt()
        return record


def _live_index(arbitrator: Arbitrator) -> int | None:
    return arbitrator.active_index


def describe_exception(error: BaseException) -> str:
    """``Type: message``, as traces show a failed command."""
    text = str(error)
    return f"{type(error).__name__}: {text}" if text else type(error).__name__


class Arbitrator(Option):
    """Base of the selection policies; an arbitrator is itself an option of its parent.

    Its invocation is *some option is invocable*; its commitment is *its active option is committed*.
    ``verifier(command, context) -> bool`` may reject commands; rejected options lose the tick unless
    placed as ``fallback``. ``domain`` (on a root) is checked every tick and variables are checked
    against it when options are added.
    """

    kind = "arbitrator"

    def __init__(self, name: str, verifier: Verifier | None = None, domain: Domain | None = None) -> None:
        super().__init__(name)
        self.verifier = verifier
        self.domain = domain
        self._placements: list[Placement] = []
        self.active_index: int | None = None
        self._invocation_cache: tuple[int, Condition, Callable[[Mapping[str, Value]], bool]] | None = None
        self._variables_cache: tuple[int, tuple[Variable, ...]] | None = None

    # ---------------------------------------------------------------------------------------------
    # Building

    def add(
        self,
        option: Option,
        interruptable: bool = False,
        fallback: bool = False,
        weight: float = 1.0,
        cost: Term | None = None,
    ) -> Arbitrator:
        """Place ``option`` last among this arbitrator's options (lowest priority); returns ``self``.

        Raises a :class:`GraphError` naming the node for an instance placed twice, a cycle, a duplicate
        name within the graph, or (when the root has a domain) a condition over an undeclared variable.
        """
        if not isinstance(option, Option):
            raise GraphError(
                self.name, f"{self.name!r}: can only add behaviors and arbitrators, got {option!r}"
            )
        if option.parent is not None:
            raise PlacedTwiceError(
                option.name,
                f"option {option.name!r} is already placed in {option.parent.name!r}; "
                "create a second instance to use the behavior twice",
            )
        node: Option | None = self
        while node is not None:
            if node is option:
                raise CycleError(option.name, f"adding {option.name!r} to {self.name!r} would form a cycle")
            node = node.parent
        if not (isinstance(weight, int | float) and math.isfinite(weight) and weight > 0):
            raise GraphError(option.name, f"option {option.name!r}: weight must be positive, got {weight!r}")
        root = self.root()
        existing = {item.name: item for item in iter_options(root)}
        for item in iter_options(option):
            if item.name in existing:
                raise DuplicateNameError(
                    item.name,
                    f"the graph of {root.name!r} already has an option named {item.name!r}; "
                    "names must be unique within one graph",
                )
        self._check_placement(option, cost)
        if isinstance(root, Arbitrator) and root.domain is not None:
            check_declared(option, root.domain)
            if cost is not None:
                for variable in variables_of(cost):
                    if not root.domain.declares(variable):
                        raise UndeclaredVariableError(option.name, variable.name)
        option.parent = self
        self._placements.append(Placement(option, interruptable, fallback, float(weight), cost))
        structure_changed()
        return self

    def _check_placement(self, option: Option, cost: Term | None) -> None:
        """Policy-specific checks of a new placement (e.g. cost arbitrators need a cost source)."""

    @property
    def options(self) -> tuple[Placement, ...]:
        """The placements in order (priority or sequence order)."""
        return tuple(self._placements)

    @property
    def active(self) -> Placement | None:
        """The placement in control since the last tick, if any."""
        return None if self.active_index is None else self._placements[self.active_index]

    # ---------------------------------------------------------------------------------------------
    # Conditions

    @property
    def invocation(self) -> Condition:
        return self._compiled_invocation()[0]

    def _invocation_condition(self) -> Condition:
        return any_of(*(placement.option.invocation for placement in self._placements))

    def _compiled_invocation(self) -> tuple[Condition, Callable[[Mapping[str, Value]], bool]]:
        version = STRUCTURE["version"]
        cache = self._invocation_cache
        if cache is None or cache[0] != version:
            condition = self._invocation_condition()
            cache = self._invocation_cache = (version, condition, compile_condition(condition))
        return cache[1], cache[2]

    def invocable(self, values: Mapping[str, Value]) -> bool:
        return self._compiled_invocation()[1](values)

    def committed(self, values: Mapping[str, Value]) -> bool:
        return self.committed_in(values, _live_index)

    def committed_in(self, values: Mapping[str, Value], active_of: ActiveIndex) -> bool:
        """Commitment under a given active state: the active option is committed."""
        index = active_of(self)
        if index is None:
            return False
        option = self._placements[index].option
        if isinstance(option, Arbitrator):
            return option.committed_in(values, active_of)
        return option.committed(values)

    def applicable(self, values: Mapping[str, Value], index: int) -> bool:
        """``invocation(o) or (o is active and commitment(o))`` for option ``index``."""
        option = self._placements[index].option
        return option.invocable(values) or (index == self.active_index and option.committed(values))

    # ---------------------------------------------------------------------------------------------
    # Selection

    @abstractmethod
    def select(self, tick: TickState) -> Selection | None:
        """The policy: choose tentatively, without changing state; None when no option yields."""

    def keeps_control(self, tick: TickState) -> bool:
        """Whether the active option is committed and not interruptable, so it keeps control."""
        index = self.active_index
        if index is None:
            return False
        placement = self._placements[index]
        return not placement.interruptable and placement.option.committed(tick.values)

    def command_of(self, tick: TickState, index: int) -> tuple[bool, Any, Selection | None]:
        """Ask option ``index`` for its command: ``(ok, command, selection below)``; failures recorded."""
        option = self._placements[index].option
        if isinstance(option, Arbitrator):
            below = option.select(tick)
            if below is None:
                record = tick.attempt(option)
                if record.error is None:
                    record.error = "no option yielded a command"
                return False, None, None
            tick.attempt(option)
            return True, below.command, below
        assert isinstance(option, Behavior)
        try:
            command = option.run_command(tick.context)
        except Exception as error:
            tick.attempt(option).error = describe_exception(error)
            return False, None, None
        tick.attempt(option)
        return True, command, None

    def verified(self, tick: TickState, index: int, command: Any) -> bool:
        """Run the verifier on a command; a fallback's command is used even when rejected."""
        if self.verifier is None:
            return True
        placement = self._placements[index]
        record = tick.attempt(placement.option)
        try:
            accepted = bool(self.verifier(command, tick.context))
        except Exception as error:
            accepted = False
            record.error = f"verifier raised {describe_exception(error)}"
        record.verification = accepted
        return accepted or placement.fallback

    def try_option(self, tick: TickState, index: int) -> Selection | None:
        """Command plus verification of option ``index``: the selection, or None if it loses."""
        ok, command, below = self.command_of(tick, index)
        if not ok or not self.verified(tick, index, command):
            return None
        return Selection(self, index, command, below)

    # ---------------------------------------------------------------------------------------------
    # Control

    def commit(self, selection: Selection, context: Any) -> None:
        """Make a selection real: hand control over where it changes, then recurse down the path."""
        new, old = selection.index, self.active_index
        option = self._placements[new].option
        if old is not None and old != new:
            self._placements[old].option.release(context)
        self.active_index = new
        if isinstance(option, Arbitrator):
            assert selection.child is not None
            option.commit(selection.child, context)
        elif old != new:
            option.gain_control(context)  # type: ignore[attr-defined]

    def release(self, context: Any) -> None:
        index = self.active_index
        if index is not None:
            self.active_index = None
            self._placements[index].option.release(context)

    # ---------------------------------------------------------------------------------------------
    # Ticking

    def variables(self) -> tuple[Variable, ...]:
        """Every variable the graph below reads (conditions and symbolic costs), once each."""
        version = STRUCTURE["version"]
        cache = self._variables_cache
        if cache is None or cache[0] != version:
            found: dict[str, Variable] = {}
            for option in iter_options(self):
                for condition in option_conditions(option):
                    for variable in variables_of(condition):
                        found.setdefault(variable.name, variable)
                if isinstance(option, Arbitrator):
                    for placement in option.options:
                        if placement.cost is not None:
                            for variable in variables_of(placement.cost):
                                found.setdefault(variable.name, variable)
            cache = self._variables_cache = (version, tuple(found.values()))
        return cache[1]

    def tick(self, situation: Situation | Mapping[str, Value], context: Any = None) -> Decision:
        """Run one arbitration cycle on ``situation``; ``context`` is handed to commands and verifiers.

        Raises :class:`UndefinedStateError` (carrying the trace) when no option yields a command, and
        a situation error naming the variable when a value is missing or ill-typed.
        """
        if self.parent is not None:
            raise GraphError(
                self.name, f"{self.name!r} is placed in {self.parent.name!r}: tick the root of the graph"
            )
        if not isinstance(situation, Situation):
            situation = Situation(situation)
        values = situation._values
        variables = self.variables()
        if situation._checked is not variables:
            check_values(variables, values)
            situation._checked = variables
        violations: tuple[str, ...] = ()
        if self.domain is not None:
            violations = tuple(str(condition) for condition in self.domain.check(situation))
        prestate = self._snapshot()
        state = TickState(values, context)
        selection = self.select(state)
        chosen: set[int] = set()
        path: list[str] = [self.name]
        node = selection
        while node is not None:
            option = node.arbitrator.options[node.index].option
            chosen.add(id(option))
            path.append(option.name)
            node = node.child
        trace = Trace(self, situation, prestate, state.attempts, frozenset(chosen))
        if selection is None:
            raise UndefinedStateError(self.name, trace)
        self.commit(selection, context)
        return Decision(selection.command, tuple(path), trace, violations)

    def _snapshot(self) -> dict[int, int]:
        """Active indices along the active path (all other arbitrators are inactive by construction)."""
        state: dict[int, int] = {}
        node: Option = self
        while isinstance(node, Arbitrator) and node.active_index is not None:
            state[id(node)] = node.active_index
            node = node._placements[node.active_index].option
        return state

    def reset(self, context: Any = None) -> None:
        """Return the whole graph to its initial state, releasing whatever is in control."""
        self.release(context)

    def __iter__(self) -> Iterator[Placement]:
        return iter(self._placements)

    def __len__(self) -> int:
        return len(self._placements)


def iter_options(root: Option) -> Iterator[Option]:
    """``root`` and every option below it, depth first in placement order."""
    stack: list[Option] = [root]
    while stack:
        option = stack.pop()
        yield option
        if isinstance(option, Arbitrator):
            stack.extend(reversed([placement.option for placement in option.options]))


def option_conditions(option: Option) -> tuple[Condition, ...]:
    """The conditions written by the user on ``option`` (a behavior's invocation and commitment)."""
    if isinstance(option, Behavior):
        if option.commitment is option.invocation:
            return (option.invocation,)
        return (option.invocation, option.commitment)
    return ()


def check_declared(root: Option, domain: Domain) -> None:
    """Raise :class:`UndeclaredVariableError` naming the node whose condition reads an undeclared variable."""
    for option in iter_options(root):
        for condition in option_conditions(option):
            for variable in variables_of(condition):
                if not domain.declares(variable):
                    raise UndeclaredVariableError(option.name, variable.name)
        if isinstance(option, Arbitrator):
            for placement in option.options:
                if placement.cost is not None:
                    for variable in variables_of(placement.cost):
                        if not domain.declares(variable):
                            raise UndeclaredVariableError(placement.option.name, variable.name)
