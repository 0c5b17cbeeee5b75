"""Replaying a counterexample through the runtime: the graph's own ``tick`` decides, not the model.

Commands and hooks are opaque code that may need a context the verifier does not have, and the model
lets them fail, be rejected, cost or draw freely; so for the replay every behavior's command is stood
in for by one that returns a token or raises as the counterexample says, verifiers, estimators and
random generators answer as the model chose, and everything is put back afterwards. The selection
logic under test (``select``, ``commit``, conditions) is the runtime's, untouched.

So a replay confirms the selection only ("selection reproduced, commands stubbed", recorded as
:attr:`~verification.counterexample.Counterexample.commands_stubbed`), never that the real commands
succeed or fail as the model let them. The situation is fed to ``tick`` as it is: doubles, ints,
booleans and enum names, the values the runtime receives (a refined model has no other).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from arbitration.arbitrator import Arbitrator, Selection, TickState, iter_options
from arbitration.behavior import Behavior
from arbitration.cost import Candidate, CostArbitrator
from arbitration.errors import UndefinedStateError
from arbitration.random_arbitrator import RandomArbitrator
from arbitration.situation import Situation
from verification.counterexample import Tick, as_runtime
from verification.errors import VerificationError

__all__ = [
    "Observed",
    "ReplayedFailure",
    "applicable_now",
    "paths_from",
    "replay",
    "runtime_values",
    "set_active",
    "staged",
]


class ReplayedFailure(VerificationError):
    """Raised by a stood-in command the counterexample says fails."""


@dataclass(frozen=True, slots=True)
class Observed:
    """What the runtime did in one replayed tick: the path (None: undefined state) and its trace."""

    path: tuple[str, ...] | None
    trace: str


class _Stage:
    """The facts of the tick being replayed, read by the stand-ins."""

    def __init__(self) -> None:
        self.tick: Tick | None = None
        self.values: Mapping[str, Any] = {}

    def current(self) -> Tick:
        assert self.tick is not None
        return self.tick


def runtime_values(situation: Mapping[str, Any]) -> dict[str, Any]:
    """The situation as the runtime receives it: a Fraction a double equals becomes that float.

    A Fraction no double equals is left as it is (the runtime evaluates it exactly too), and the
    counterexample that holds it is flagged as not a runtime situation.
    """
    return {name: as_runtime(value) for name, value in situation.items()}


@contextmanager
def staged(root: Arbitrator) -> Iterator[_Stage]:
    """Install the stand-ins on every node of ``root`` and restore the graph afterwards."""
    stage = _Stage()
    undo: list[Callable[[], None]] = []
    saved_state = {id(a): a.active_index for a in iter_options(root) if isinstance(a, Arbitrator)}

    def override(target: object, attribute: str, value: object) -> None:
        own = target.__dict__
        if attribute in own:
            previous = own[attribute]
            undo.append(lambda: setattr(target, attribute, previous))
        else:
            undo.append(lambda: target.__dict__.pop(attribute, None))
        setattr(target, attribute, value)

    try:
        for option in iter_options(root):
            if isinstance(option, Behavior):
                override(option, "run_command", _command(option.name, stage))
                override(option, "gain_control", _ignore)
                override(option, "lose_control", _ignore)
            elif isinstance(option, Arbitrator):
                if option.verifier is not None:
                    override(option, "verified", _verified(option, stage))
                if isinstance(option, CostArbitrator) and option.estimator is not None:
                    override(option, "estimator", _estimator(stage))
                if isinstance(option, RandomArbitrator):
                    override(option, "_random", _ForcedDraw(option, stage))
        yield stage
    finally:
        for action in reversed(undo):
            action()
        for option in iter_options(root):
            if isinstance(option, Arbitrator):
                option.active_index = saved_state.get(id(option))


def _ignore(context: Any) -> None:
    return None


def _command(name: str, stage: _Stage) -> Callable[[Any], Any]:
    def command(context: Any) -> Any:
        if name in stage.current().failing:
            raise ReplayedFailure(f"command of {name!r} fails in this counterexample")
        return f"command of {name}"

    return command


def _verified(arbitrator: Arbitrator, stage: _Stage) -> Callable[[TickState, int, Any], bool]:
    def verified(tick: TickState, index: int, command: Any) -> bool:
        placement = arbitrator.options[index]
        accepted = placement.option.name not in stage.current().rejected
        tick.attempt(placement.option).verification = accepted
        return accepted or placement.fallback

    return verified


def _estimator(stage: _Stage) -> Callable[[Sequence[Candidate], Any], list[float]]:
    def estimate(candidates: Sequence[Candidate], context: Any) -> list[float]:
        tick = stage.current()
        costs: list[float] = []
        for candidate in candidates:
            name = candidate.option.name
            if name in tick.invalid_costs:
                costs.append(math.nan)
            else:
                costs.append(float(tick.costs.get(name, Fraction(0))))
        return costs

    return estimate


class _ForcedDraw:
    """A stand-in generator whose draw lands on the option the model picked."""

    def __init__(self, arbitrator: RandomArbitrator, stage: _Stage) -> None:
        self.arbitrator = arbitrator
        self.stage = stage

    def random(self) -> float:
        arbitrator, values = self.arbitrator, self.stage.values
        wanted = self.stage.current().draws.get(arbitrator.name)
        active = arbitrator.active_index
        kept = -1
        if active is not None:
            placement = arbitrator.options[active]
            if not placement.interruptable and placement.option.committed(values):
                kept = active
        pool = [
            index
            for index, placement in enumerate(arbitrator.options)
            if index != kept
            and (
                placement.option.invocable(values) or (index == active and placement.option.committed(values))
            )
        ]
        names = [arbitrator.options[index].option.name for index in pool]
        if wanted not in names:
            return 0.0
        position = names.index(wanted)
        weights = [arbitrator.options[index].weight for index in pool]
        return (sum(weights[:position]) + weights[position] / 2) / sum(weights)


def set_active(root: Arbitrator, active: Mapping[str, str]) -> None:
    """Put the graph in the active state ``active`` (arbitrator name to option name), without hooks."""
    for option in iter_options(root):
        if isinstance(option, Arbitrator):
            option.active_index = None
            chosen = active.get(option.name)
            if chosen is not None:
                names = [p.option.name for p in option.options]
                option.active_index = names.index(chosen)


def replay(root: Arbitrator, ticks: Sequence[Tick], scope: Arbitrator | None = None) -> list[Observed]:
    """Run the ticks through the runtime from the first tick's active state; one observation per tick.

    With ``scope`` (a nested arbitrator) its ``select`` is asked instead of the root's ``tick``, for
    properties about one arbitrator's choice; that replay has a single tick.
    """
    observed: list[Observed] = []
    with staged(root) as stage:
        set_active(root, ticks[0].active)
        for tick in ticks:
            values = runtime_values(tick.situation)
            stage.tick, stage.values = tick, values
            if scope is not None and scope is not root:
                selection = scope.select(TickState(values, None))
                observed.append(Observed(_selection_path(scope, selection), ""))
                continue
            try:
                decision = root.tick(Situation(values))
            except UndefinedStateError as error:
                observed.append(Observed(None, error.trace.text()))
            else:
                observed.append(Observed(decision.path, decision.trace.text()))
    return observed


def _selection_path(scope: Arbitrator, selection: Selection | None) -> tuple[str, ...] | None:
    if selection is None:
        return None
    path = [scope.name]
    node: Selection | None = selection
    while node is not None:
        path.append(node.arbitrator.options[node.choice].option.name)
        node = node.child
    return tuple(path)


def applicable_now(root: Arbitrator, active: Mapping[str, str], values: Mapping[str, Any]) -> dict[str, bool]:
    """Every option's applicability in its arbitrator under ``active``, as the runtime computes it."""
    found: dict[str, bool] = {root.name: root.invocable(values)}
    with staged(root):
        set_active(root, active)
        for option in iter_options(root):
            if isinstance(option, Arbitrator):
                for index, placement in enumerate(option.options):
                    found[placement.option.name] = option.applicable(values, index)
    return found


def paths_from(root: Arbitrator, probes: Sequence[Tick]) -> list[tuple[str, ...] | None]:
    """The path the runtime chooses for each probe (situation, active state, draws, estimated costs)."""
    paths: list[tuple[str, ...] | None] = []
    with staged(root) as stage:
        for probe in probes:
            set_active(root, probe.active)
            values = runtime_values(probe.situation)
            stage.tick, stage.values = probe, values
            try:
                paths.append(root.tick(Situation(values)).path)
            except UndefinedStateError:
                paths.append(None)
    return paths
