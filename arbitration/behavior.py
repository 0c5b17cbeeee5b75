"""Behavior blocks (paper II-A): invocation condition, commitment condition and command."""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from typing import Any

from arbitration.conditions import TRUE, Condition, Value, as_condition, compile_condition
from arbitration.errors import ArbitrationError, GraphError
from arbitration.option import Option

__all__ = [
    "Behavior",
    "CommandBudgetExceeded",
    "CommandFunction",
    "CommandReturnedNothing",
    "Hook",
]

CommandFunction = Callable[[Any], Any]
Hook = Callable[[Any], None]


class CommandBudgetExceeded(ArbitrationError):
    """A command took longer than its behavior's time budget; the option loses this tick.

    The budget is measured, not enforced: raised after the command returned, its result discarded.
    """


class CommandReturnedNothing(ArbitrationError):
    """A command returned ``None``: it yielded nothing, so the option loses this tick (DESIGN section 3)."""


def _yielding(name: str, command: CommandFunction) -> CommandFunction:
    """``command`` with ``None`` turned into :class:`CommandReturnedNothing`, as every caller needs."""

    def run(context: Any) -> Any:
        result = command(context)
        if result is None:
            raise CommandReturnedNothing(f"command of {name!r} returned None")
        return result

    return run


class Behavior(Option):
    """A behavior block: *how* to do one thing and *when* it can be done.

    ``invocation`` and ``commitment`` are conditions (data), so the same objects run here and are proven by
    :mod:`verification`. ``commitment`` defaults to the invocation. The command is ``command(context)``,
    given as a function or by overriding :meth:`command`. ``gain_control``/``lose_control`` are called
    once per change of control. A command that raises, returns ``None`` or takes longer than
    ``time_budget`` seconds loses its tick (recorded in the trace).

    ``time_budget`` is a *measured* limit, not a timeout: the command always runs to completion (the
    tick is never cut short, so a command that blocks for 2 s blocks the tick for 2 s whatever its
    budget); when it returns later than the budget, its result is discarded and the option loses the
    tick with :class:`CommandBudgetExceeded`. Cutting a command short would need a thread per command
    that cannot be stopped, only abandoned; a command that must answer in time has to bound its own
    work.

    ``precondition`` (a condition, data) states where the command must succeed. Proofs assume the
    command succeeds wherever the precondition holds and let it fail elsewhere, and every verdict names
    the behaviors whose command success it rests on. The default ``TRUE`` is an assumption, not a fact:
    the command is *assumed total*; state a narrower precondition where the command can fail (a planner
    that finds no path, an evasion with no room), so the proofs see that failure.

    Examples
    --------
    >>> from arbitration import real
    >>> v = real("ego.velocity", unit="m/s", low=0.0)
    >>> stop = Behavior("SafeStop", invocation=True, command=lambda context: "brake")
    >>> park = Behavior("ParkNearGoal", invocation=v < 1.0, command=lambda context: "park")
    >>> str(park.commitment)
    'ego.velocity < 1.0'
    """

    kind = "behavior"

    def __init__(
        self,
        name: str,
        invocation: Condition | bool,
        commitment: Condition | bool | None = None,
        command: CommandFunction | None = None,
        *,
        gain_control: Hook | None = None,
        lose_control: Hook | None = None,
        time_budget: float | None = None,
        description: str = "",
        precondition: Condition | bool = TRUE,
    ) -> None:
        super().__init__(name)
        self._invocation = as_condition(invocation)
        self._precondition = as_condition(precondition)
        self._commitment = self._invocation if commitment is None else as_condition(commitment)
        self._invoke = compile_condition(self._invocation)
        self._commit = compile_condition(self._commitment)
        overrides_command = type(self).command is not Behavior.command
        if command is None and not overrides_command:
            raise GraphError(name, f"behavior {name!r} needs a command function or a command() override")
        if command is not None and overrides_command:
            raise GraphError(name, f"behavior {name!r} has both a command function and a command() override")
        self._command_function = command
        self._gain_hook = gain_control
        self._lose_hook = lose_control
        if time_budget is not None and not time_budget > 0:
            raise ValueError(f"behavior {name!r}: time_budget must be positive, got {time_budget!r}")
        self.time_budget = time_budget
        self.description = description
        # Fast path of a tick: the compiled conditions and the user's command are called directly.
        self.invocable = self._invoke  # type: ignore[method-assign, assignment]
        self.committed = self._commit  # type: ignore[method-assign, assignment]
        # The wrapper run_command starts as and the command it wraps: a tick that finds run_command
        # still this wrapper may call the command itself and test for None inline (one call less).
        self._own_run: tuple[CommandFunction, CommandFunction] | None = None
        if time_budget is None:
            direct = command if command is not None else self.command
            run = _yielding(name, direct)
            self.run_command = run  # type: ignore[method-assign, assignment]
            self._own_run = (run, direct)

    @property
    def invocation(self) -> Condition:
        return self._invocation

    @property
    def commitment(self) -> Condition:
        """The commitment condition as data."""
        return self._commitment

    @property
    def precondition(self) -> Condition:
        """Where the command must succeed (data); ``TRUE``: assumed to succeed in every situation."""
        return self._precondition

    def state_precondition(self, precondition: Condition | bool) -> None:
        """State where the command must succeed, for graphs that keep their behaviors' preconditions
        in one table (a narrower one makes every proof that relies on this command weaker, never
        wrong)."""
        self._precondition = as_condition(precondition)

    def invocable(self, values: Mapping[str, Value]) -> bool:
        return self._invoke(values)

    def committed(self, values: Mapping[str, Value]) -> bool:
        return self._commit(values)

    def command(self, context: Any) -> Any:
        """The behavior's output for this tick (a driving command); override or pass ``command=``."""
        assert self._command_function is not None
        return self._command_function(context)

    def run_command(self, context: Any) -> Any:
        """The command as a tick runs it: a late command (measured once it returned) or one that
        returns ``None`` is a failed one."""
        start = time.perf_counter()
        result = self.command(context)
        elapsed = time.perf_counter() - start
        if self.time_budget is not None and elapsed > self.time_budget:
            raise CommandBudgetExceeded(
                f"command of {self.name!r} took {elapsed:.4f} s, over its budget of {self.time_budget} s "
                "(measured once it returned: its result is discarded, the tick was not cut short)"
            )
        if result is None:
            raise CommandReturnedNothing(f"command of {self.name!r} returned None")
        return result

    def gain_control(self, context: Any) -> None:
        """Called once when this behavior takes control (after its first command was accepted)."""
        if self._gain_hook is not None:
            self._gain_hook(context)

    def lose_control(self, context: Any) -> None:
        """Called once when another option takes over, or the arbitrator above loses control."""
        if self._lose_hook is not None:
            self._lose_hook(context)

    def release(self, context: Any) -> None:
        self.lose_control(context)
