"""Arbitrators (paper II-B): *which* thing to do. The shared machinery of every selection policy.

A tick is two-phase: the policies select tentatively without touching any state (so an arbitrator whose
command is later rejected by its parent keeps its state), then the chosen path is committed, calling
``lose_control``/``gain_control`` only where control really changes.

Building is near-linear in the graph's size: ``add`` walks neither the graph nor the path to its root.
The root keeps the names of its whole graph (merged smaller into larger, so each name moves at most
log2(n) times) and every arbitrator a shortcut towards its root (compressed as it is followed).

Depth limit: a tick recurses once per level of nested arbitrators (selection, conditions, trace), so
:meth:`Arbitrator.tick` refuses a graph nesting more than :data:`MAX_DEPTH` arbitrators along one path
(the root is level 1) with a :class:`GraphError` naming the limit, raised before any state changes
(checked once per change of structure), instead of a ``RecursionError`` somewhere inside.
Building such a graph is allowed (it may be cut down before it is ticked).

Threads: each root holds a lock around :meth:`Arbitrator.tick` and :meth:`Arbitrator.reset`, so threads
ticking one graph take turns, each tick seeing the state the previous one left, and ``gain_control`` /
``lose_control`` stay once per change of control; different graphs tick in parallel. A tick or reset
started from inside a tick of the same graph (by a command, hook, verifier or estimator) raises
:class:`ReentrantTickError` instead of waiting for itself. Building (``add``) is not synchronised:
finish building a graph before ticking it from several threads.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable, Iterator, Mapping
from threading import get_ident
from typing import Any, NamedTuple

from arbitration.behavior import Behavior
from arbitration.conditions import (
    TRUE,
    CompiledCheck,
    CompiledScan,
    Condition,
    Term,
    Value,
    Variable,
    any_of,
    compile_check,
    compile_condition,
    compile_scan,
    variables_of,
)
from arbitration.domain import Domain
from arbitration.errors import (
    CycleError,
    DuplicateNameError,
    GraphError,
    PlacedTwiceError,
    ReentrantTickError,
    UndeclaredVariableError,
    UndefinedStateError,
)
from arbitration.option import STRUCTURE, Option, Placement, structure_changed
from arbitration.situation import Situation
from arbitration.trace import Attempt, Decision, Trace

__all__ = [
    "MAX_DEPTH",
    "ActiveIndex",
    "Arbitrator",
    "HotOption",
    "Selection",
    "TickState",
    "Verifier",
    "check_declared",
    "check_depth",
    "describe_exception",
    "iter_options",
    "live_index",
    "new_decision",
    "new_selection",
    "option_conditions",
]

Verifier = Callable[[Any, Any], bool]
MAX_DEPTH = 100
"""The most arbitrators a tick accepts nested along one path from the root (the root is level 1)."""
ActiveIndex = Callable[["Arbitrator"], "int | None"]


class Selection(NamedTuple):
    """A tentative choice: option ``index`` of ``arbitrator`` with its command (and the choice below)."""

    arbitrator: Arbitrator
    choice: int
    command: Any
    child: Selection | None


new_selection = tuple.__new__  # builds a Selection without NamedTuple's Python-level __new__
new_decision = tuple.__new__


class HotOption(NamedTuple):
    """What the selection loop needs of one placement, precomputed per structure version."""

    position: int
    option: Option
    invocable: Callable[[Mapping[str, Value]], bool]


class TickState:
    """Everything one tick needs: the raw situation values, the user's context and the attempt log."""

    __slots__ = ("attempts", "context", "costs", "tried", "values")

    def __init__(self, values: Mapping[str, Value], context: Any) -> None:
        self.values = values
        self.context = context
        # Kept lean for the hot path: only failures, verdicts and raw costs are stored; the trace
        # derives everything else.
        self.attempts: dict[int, Attempt] = {}
        self.tried: list[int] = []
        self.costs: dict[int, tuple[list[int], list[object]]] = {}

    def attempt(self, option: Option) -> Attempt:
        record = self.attempts.get(id(option))
        if record is None:
            record = self.attempts[id(option)] = Attempt()
        return record


def live_index(arbitrator: Arbitrator) -> int | None:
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
    is_arbitrator = True

    def __init__(self, name: str, verifier: Verifier | None = None, domain: Domain | None = None) -> None:
        super().__init__(name)
        self.verifier = verifier
        self.domain = domain
        self._placements: list[Placement] = []
        self.active_index: int | None = None
        self._invocation_cache: tuple[int, Condition, Callable[[Mapping[str, Value]], bool]] | None = None
        self._variables_cache: tuple[int, tuple[Variable, ...]] | None = None
        self._check_cache: tuple[int, Domain | None, CompiledCheck] | None = None
        self._hot_cache: tuple[int, tuple[HotOption, ...]] | None = None
        self._scan_cache: tuple[int, CompiledScan] | None = None
        # The names of the whole graph, kept by its root only (see the module docstring).
        self._names: dict[str, Option] = {name: self}
        # An arbitrator above this one (None: this is a root), shortened towards the root when followed.
        self._up: Arbitrator | None = None
        # Used on a root: one tick at a time, and the thread running it (module docstring).
        self._tick_lock = threading.Lock()
        self._tick_thread: int | None = None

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
        root = self._graph_root()
        if root is option:  # ``option`` has no parent: it is above ``self`` only as its graph's root
            raise CycleError(option.name, f"adding {option.name!r} to {self.name!r} would form a cycle")
        if not (isinstance(weight, int | float) and math.isfinite(weight) and weight > 0):
            raise GraphError(option.name, f"option {option.name!r}: weight must be positive, got {weight!r}")
        names = root._names
        added = option._names if isinstance(option, Arbitrator) else {option.name: option}
        smaller, larger = (added, names) if len(added) <= len(names) else (names, added)
        for name in smaller:
            if name in larger:
                raise DuplicateNameError(
                    name,
                    f"the graph of {root.name!r} already has an option named {name!r}; "
                    "names must be unique within one graph",
                )
        self._check_placement(option, cost)
        if root.domain is not None:
            check_declared(option, root.domain)
            if cost is not None:
                for variable in variables_of(cost):
                    if not root.domain.declares(variable):
                        raise UndeclaredVariableError(option.name, variable.name)
        option.parent = self
        larger.update(smaller)
        root._names = larger
        if isinstance(option, Arbitrator):
            option._up = self
            option._names = {}
        self._placements.append(Placement(option, interruptable, fallback, float(weight), cost))
        structure_changed()
        return self

    def _graph_root(self) -> Arbitrator:
        """The root of this arbitrator's graph, shortening the way there for the next call."""
        root = self
        while root._up is not None:
            root = root._up
        node = self
        while node._up is not None and node._up is not root:
            node._up, node = root, node._up
        return root

    def _check_placement(self, option: Option, cost: Term | None) -> None:
        """Policy-specific checks of a new placement (e.g. cost arbitrators need a cost source)."""

    def hot_options(self) -> tuple[HotOption, ...]:
        """``(position, option, invocable)`` per placement, cached until the structure changes."""
        version = STRUCTURE["version"]
        cache = self._hot_cache
        if cache is None or cache[0] != version:
            hot = tuple(
                HotOption(index, placement.option, placement.option.invocable)
                for index, placement in enumerate(self._placements)
            )
            cache = self._hot_cache = (version, hot)
        return cache[1]

    def invocable_indices(self, values: Mapping[str, Value]) -> list[int]:
        """Indices of the options whose invocation holds, by one compiled scan."""
        version = STRUCTURE["version"]
        cache = self._scan_cache
        if cache is None or cache[0] != version:
            conditions = tuple(placement.option.invocation for placement in self._placements)
            cache = self._scan_cache = (version, compile_scan(conditions))
        return cache[1](values)

    def applicable_indices(self, values: Mapping[str, Value], skip: int = -1) -> list[int]:
        """Indices of the applicable options in order (``skip`` excluded)."""
        indices = self.invocable_indices(values)
        active = self.active_index
        if (
            active is not None
            and active != skip
            and active not in indices
            and self._placements[active].option.committed(values)
        ):
            indices.append(active)
            indices.sort()
        if skip >= 0 and skip in indices:
            indices.remove(skip)
        return indices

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
        cache = self._invocation_cache
        if cache is not None and cache[0] == STRUCTURE["version"]:
            return cache[2](values)
        return self._compiled_invocation()[1](values)

    def committed(self, values: Mapping[str, Value]) -> bool:
        index = self.active_index
        if index is None:
            return False
        return self._placements[index].option.committed(values)

    def committed_in(self, values: Mapping[str, Value], active_of: ActiveIndex) -> bool:
        """Commitment under a given active state: the active option is committed."""
        index = active_of(self)
        if index is None:
            return False
        option = self._placements[index].option
        if option.is_arbitrator:
            return option.committed_in(values, active_of)  # type: ignore[attr-defined, no-any-return]
        return option.committed(values)

    def applicable(self, values: Mapping[str, Value], index: int) -> bool:
        """``invocation(o) or (o is active and commitment(o))`` for option ``index``."""
        option = self._placements[index].option
        return option.invocable(values) or (index == self.active_index and option.committed(values))

    # ---------------------------------------------------------------------------------------------
    # Selection

    def select(self, tick: TickState) -> Selection | None:
        """The policy: choose tentatively, without changing state; None when no option yields."""
        raise NotImplementedError

    def try_kept(self, tick: TickState) -> tuple[Selection | None, int]:
        """Try the active option first when it is committed and not interruptable, so it keeps control.

        Returns its selection (None if it was not kept or lost the tick) and the index tried (-1: none),
        which the policy then skips.
        """
        active = self.active_index
        if active is None:
            return None, -1
        placement = self._placements[active]
        if placement.interruptable or not placement.option.committed(tick.values):
            return None, -1
        return self.try_option(tick, active), active

    def command_of(self, tick: TickState, index: int) -> tuple[bool, Any, Selection | None]:
        """Ask option ``index`` for its command: ``(ok, command, selection below)``.

        Failures are recorded in the tick's attempt log, which is what the trace shows.
        """
        option = self._placements[index].option
        tick.tried.append(id(option))
        if option.is_arbitrator:
            below = option.select(tick)  # type: ignore[attr-defined]
            if below is None:
                record = tick.attempt(option)
                if record.error is None:
                    record.error = "no option yielded a command"
                return False, None, None
            return True, below.command, below
        try:
            command = option.run_command(tick.context)  # type: ignore[attr-defined]
        except Exception as error:
            tick.attempt(option).error = describe_exception(error)
            return False, None, None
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
        if not ok or (self.verifier is not None and not self.verified(tick, index, command)):
            return None
        return new_selection(Selection, (self, index, command, below))

    # ---------------------------------------------------------------------------------------------
    # Control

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

    def _checker(self) -> CompiledCheck:
        """The type check of a tick's values: the graph's variables and, on a root, its domain's."""
        version, domain = STRUCTURE["version"], self.domain
        cache = self._check_cache
        if cache is None or cache[0] != version or cache[1] is not domain:
            check_depth(self)
            variables = [*self.variables(), *(domain.variables.values() if domain is not None else ())]
            cache = self._check_cache = (version, domain, compile_check(variables))
        return cache[2]

    def tick(self, situation: Situation | Mapping[str, Value], context: Any = None) -> Decision:
        """Run one arbitration cycle on ``situation``; ``context`` is handed to commands and verifiers.

        Raises :class:`UndefinedStateError` (carrying the trace) when no option yields a command, and
        a situation error naming the variable when a value is missing or ill-typed; a
        :class:`GraphError` when arbitrators nest deeper than :data:`MAX_DEPTH`. Threads ticking one
        graph take turns; a tick from inside this graph's own tick raises :class:`ReentrantTickError`.
        """
        if self.parent is not None:
            raise GraphError(
                self.name, f"{self.name!r} is placed in {self.parent.name!r}: tick the root of the graph"
            )
        lock, thread = self._tick_lock, get_ident()  # _take_turn, inlined for the hot path
        if not lock.acquire(False):
            if self._tick_thread == thread:
                raise ReentrantTickError(self.name)
            lock.acquire()
        self._tick_thread = thread
        try:
            return self._tick(situation, context)
        finally:
            self._tick_thread = None
            lock.release()

    def _tick(self, situation: Situation | Mapping[str, Value], context: Any) -> Decision:
        """The tick itself, run under the root's lock."""
        if not isinstance(situation, Situation):
            situation = Situation(situation)
        values = situation._values
        cache = self._check_cache  # _checker, inlined for the hot path
        if cache is not None and cache[0] == STRUCTURE["version"] and cache[1] is self.domain:
            checker = cache[2]
        else:
            checker = self._checker()
        if situation._checked is not checker:
            checker(values)
            situation._checked = checker
        violations: tuple[str, ...] = ()
        domain = self.domain
        if domain is not None:
            found = domain.violated(values)
            if found:
                violations = tuple(str(condition) for condition in found)
        prestate: dict[int, int] = {}  # the active path before the tick (all else is inactive)
        node: Option = self
        index = self.active_index
        while index is not None:
            prestate[id(node)] = index
            node = node._placements[index].option  # type: ignore[attr-defined]
            if not node.is_arbitrator:
                break
            index = node.active_index  # type: ignore[attr-defined]
        state = TickState(values, context)
        selection = self.select(state)
        trace = Trace(self, situation, prestate, state, selection)
        if selection is None:
            raise UndefinedStateError(self.name, trace)
        path = [self.name]
        step: Selection | None = selection
        while step is not None:
            # Commit along the chosen path: control changes hands only where the choice changed.
            arbitrator, new = step[0], step[1]
            old = arbitrator.active_index
            option = arbitrator._placements[new].option
            path.append(option.name)
            if old != new:
                if old is not None:
                    arbitrator._placements[old].option.release(context)
                arbitrator.active_index = new
                if not option.is_arbitrator:
                    option.gain_control(context)  # type: ignore[attr-defined]
            step = step[3]
        return new_decision(Decision, (selection[2], tuple(path), trace, violations))

    def reset(self, context: Any = None) -> None:
        """Return the whole graph to its initial state, releasing whatever is in control (waits for a
        tick of another thread; raises :class:`ReentrantTickError` inside a tick of this graph)."""
        root = self._graph_root()
        root._take_turn()
        try:
            self.release(context)
        finally:
            root._tick_thread = None
            root._tick_lock.release()

    def _take_turn(self) -> None:
        """Take this root's lock: wait while another thread ticks, refuse a tick of this thread's own."""
        thread = get_ident()
        if not self._tick_lock.acquire(False):
            if self._tick_thread == thread:
                raise ReentrantTickError(self.name)
            self._tick_lock.acquire()
        self._tick_thread = thread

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


def check_depth(root: Arbitrator) -> None:
    """Raise a :class:`GraphError` when arbitrators nest more than :data:`MAX_DEPTH` deep below ``root``."""
    stack: list[tuple[Arbitrator, int]] = [(root, 1)]
    while stack:
        arbitrator, depth = stack.pop()
        if depth > MAX_DEPTH:
            raise GraphError(
                arbitrator.name,
                f"the graph of {root.name!r} nests arbitrators deeper than the limit of {MAX_DEPTH} "
                f"levels ({arbitrator.name!r} is at level {depth}); see arbitration.arbitrator.MAX_DEPTH",
            )
        for placement in arbitrator._placements:
            if placement.option.is_arbitrator:
                stack.append((placement.option, depth + 1))  # type: ignore[arg-type]


def option_conditions(option: Option) -> tuple[Condition, ...]:
    """The conditions written by the user on ``option`` (a behavior's invocation, commitment and
    precondition, each once)."""
    if isinstance(option, Behavior):
        found = [option.invocation]
        if option.commitment is not option.invocation:
            found.append(option.commitment)
        if option.precondition is not TRUE:
            found.append(option.precondition)
        return tuple(found)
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
