"""Behavior blocks: conditions, commands (function or override), hooks and time budget."""

from __future__ import annotations

import doctest
import time
from typing import Any

import pytest

import arbitration.behavior
from arbitration import Behavior, GraphError, PriorityArbitrator, real

V = real("ego.velocity", unit="m/s", low=0.0)


def test_doctests() -> None:
    assert doctest.testmod(arbitration.behavior).failed == 0


def test_commitment_defaults_to_the_invocation() -> None:
    behavior = Behavior("ParkNearGoal", invocation=V < 1.0, command=lambda context: "park")
    assert behavior.commitment is behavior.invocation


def test_command_function_gets_the_context() -> None:
    behavior = Behavior("Echo", invocation=True, command=lambda context: ("echo", context))
    root = PriorityArbitrator("ROOT")
    root.add(behavior)
    assert root.tick({}, context=42).command == ("echo", 42)


def test_command_by_override_and_hooks() -> None:
    class Counting(Behavior):
        def __init__(self) -> None:
            super().__init__("Counting", invocation=V > 1.0)
            self.events: list[str] = []

        def command(self, context: Any) -> str:
            self.events.append("command")
            return "drive"

        def gain_control(self, context: Any) -> None:
            self.events.append("gain")

        def lose_control(self, context: Any) -> None:
            self.events.append("lose")

    behavior = Counting()
    root = PriorityArbitrator("ROOT")
    root.add(behavior).add(Behavior("SafeStop", invocation=True, command=lambda c: "stop"))
    root.tick({"ego.velocity": 5.0})
    root.tick({"ego.velocity": 5.0})
    root.tick({"ego.velocity": 0.0})
    assert behavior.events == ["command", "gain", "command", "lose"]


def test_hook_functions() -> None:
    log: list[str] = []
    behavior = Behavior(
        "Hooked",
        invocation=True,
        command=lambda c: 1,
        gain_control=lambda c: log.append("gain"),
        lose_control=lambda c: log.append("lose"),
    )
    root = PriorityArbitrator("ROOT")
    root.add(behavior)
    root.tick({})
    root.tick({})
    root.reset()
    assert log == ["gain", "lose"]


def test_a_behavior_needs_exactly_one_command() -> None:
    with pytest.raises(GraphError, match="needs a command"):
        Behavior("Nothing", invocation=True)

    class Both(Behavior):
        def command(self, context: Any) -> int:
            return 1

    with pytest.raises(GraphError, match="both"):
        Both("Both", invocation=True, command=lambda c: 2)


def test_command_over_its_time_budget_loses_the_tick() -> None:
    def slow(context: Any) -> str:
        time.sleep(0.02)
        return "late"

    root = PriorityArbitrator("ROOT")
    root.add(Behavior("Slow", invocation=True, command=slow, time_budget=0.001))
    root.add(Behavior("SafeStop", invocation=True, command=lambda c: "stop"))
    decision = root.tick({})
    assert decision.path[-1] == "SafeStop"
    error = decision.trace.node("Slow").error
    assert error is not None and error.startswith("CommandBudgetExceeded") and "budget of 0.001 s" in error


def test_a_time_budget_is_measured_not_enforced() -> None:
    """The command runs to completion (the tick is not cut short); only then is it found late."""
    finished: list[str] = []

    def blocking(context: Any) -> str:
        time.sleep(0.05)
        finished.append("done")
        return "late"

    root = PriorityArbitrator("ROOT")
    root.add(Behavior("Blocking", invocation=True, command=blocking, time_budget=0.01))
    root.add(Behavior("SafeStop", invocation=True, command=lambda c: "stop"))
    start = time.perf_counter()
    decision = root.tick({})
    assert time.perf_counter() - start >= 0.05 and finished == ["done"]
    assert decision.command == "stop"
    error = decision.trace.node("Blocking").error
    assert error is not None and "over its budget of 0.01 s" in error
    assert "measured once it returned: its result is discarded, the tick was not cut short" in error


def test_a_command_that_returns_none_loses_its_tick() -> None:
    """DESIGN section 3: returning nothing is a failure; the next option is tried and the trace says why."""
    root = PriorityArbitrator("ROOT")
    root.add(Behavior("Nothing", invocation=True, command=lambda context: None))
    root.add(Behavior("SafeStop", invocation=True, command=lambda context: "stop"))
    decision = root.tick({})
    assert decision.path == ("ROOT", "SafeStop")
    assert "CommandReturnedNothing: command of 'Nothing' returned None" in decision.trace.text()


def test_an_overridden_command_or_a_budgeted_one_that_returns_none_fails_too() -> None:
    class Quiet(Behavior):
        def command(self, context: Any) -> Any:
            return None

    for behavior in (
        Quiet("Quiet", invocation=True),
        Behavior("Slow", invocation=True, command=lambda context: None, time_budget=10.0),
    ):
        with pytest.raises(arbitration.behavior.CommandReturnedNothing, match=repr(behavior.name)):
            behavior.run_command(None)


def test_a_precondition_is_data_and_defaults_to_assumed_total() -> None:
    from arbitration import TRUE

    total = Behavior("SafeStop", invocation=True, command=lambda context: "stop")
    assert total.precondition is TRUE
    guarded = Behavior("Evade", invocation=V > 1.0, command=lambda context: "evade", precondition=V < 30.0)
    assert str(guarded.precondition) == "ego.velocity < 30.0"


def test_a_precondition_over_an_undeclared_variable_is_refused() -> None:
    from arbitration import Domain, UndeclaredVariableError

    root = PriorityArbitrator("ROOT", domain=Domain([V]))
    gap = real("lead.gap", unit="m", low=0.0)
    with pytest.raises(UndeclaredVariableError, match=r"lead\.gap"):
        root.add(Behavior("Follow", invocation=V > 1.0, command=lambda context: "f", precondition=gap > 5.0))
