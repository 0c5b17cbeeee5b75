"""Priority arbitration: DESIGN section 3, one rule per test."""

from __future__ import annotations

import pytest

from arbitration import PriorityArbitrator, UndefinedStateError
from tests.arbitration.dummies import Dummy, situation


def graph(*, interruptable: bool = False) -> tuple[PriorityArbitrator, Dummy, Dummy, Dummy]:
    high, low, stop = Dummy("High"), Dummy("Low"), Dummy("SafeStop")
    root = PriorityArbitrator("ROOT")
    root.add(high).add(low, interruptable=interruptable).add(stop, fallback=True)
    return root, high, low, stop


def test_first_applicable_option_wins() -> None:
    root, high, low, stop = graph()
    decision = root.tick(situation(high, low, stop, invocable=("Low", "SafeStop")))
    assert decision.path == ("ROOT", "Low")
    assert decision.command == "Low"
    assert high.commands == 0  # a non-applicable option's command is never asked for


def test_committed_non_interruptable_option_keeps_control() -> None:
    root, high, low, stop = graph(interruptable=False)
    root.tick(situation(high, low, stop, invocable=("Low",)))
    decision = root.tick(situation(high, low, stop, invocable=("High",), committed=("Low",)))
    assert decision.path == ("ROOT", "Low")
    assert high.commands == 0


def test_committed_interruptable_option_loses_control() -> None:
    root, high, low, stop = graph(interruptable=True)
    root.tick(situation(high, low, stop, invocable=("Low",)))
    decision = root.tick(situation(high, low, stop, invocable=("High",), committed=("Low",)))
    assert decision.path == ("ROOT", "High")


def test_commitment_keeps_an_option_applicable_without_invocation() -> None:
    root, high, low, stop = graph(interruptable=True)
    root.tick(situation(high, low, stop, invocable=("Low",)))
    decision = root.tick(situation(high, low, stop, invocable=("SafeStop",), committed=("Low",)))
    assert decision.path == ("ROOT", "Low")


def test_commitment_of_an_inactive_option_does_not_count() -> None:
    root, high, low, stop = graph()
    decision = root.tick(situation(high, low, stop, invocable=("SafeStop",), committed=("High", "Low")))
    assert decision.path == ("ROOT", "SafeStop")


def test_raising_command_falls_through_and_shows_in_the_trace() -> None:
    root, high, low, stop = graph()
    high.fail = True
    decision = root.tick(situation(high, low, stop, invocable=("High", "Low")))
    assert decision.path == ("ROOT", "Low")
    node = decision.trace.node("High")
    assert node.attempted and not node.chosen
    assert node.error == "RuntimeError: High failed on purpose"
    assert decision.trace.failed
    assert not root.tick(situation(high, low, stop, invocable=("Low",))).trace.failed


def test_failing_committed_option_loses_the_tick_to_the_next() -> None:
    root, high, low, stop = graph()
    root.tick(situation(high, low, stop, invocable=("Low",)))
    low.fail = True
    decision = root.tick(situation(high, low, stop, invocable=("SafeStop",), committed=("Low",)))
    assert decision.path == ("ROOT", "SafeStop")
    assert low.losses == 1


def test_fallback_command_is_used_when_the_verifier_rejects_it() -> None:
    high, stop = Dummy("High"), Dummy("SafeStop")
    root = PriorityArbitrator("ROOT", verifier=lambda command, context: False)
    root.add(high).add(stop, fallback=True)
    decision = root.tick(situation(high, stop, invocable=("High", "SafeStop")))
    assert decision.path == ("ROOT", "SafeStop")
    assert decision.trace.node("High").verification is False
    assert decision.trace.node("SafeStop").verification is False
    assert decision.trace.node("SafeStop").chosen


def test_verifier_rejection_of_a_normal_option_falls_through() -> None:
    high, low = Dummy("High"), Dummy("Low")
    root = PriorityArbitrator("ROOT", verifier=lambda command, context: command != "High")
    root.add(high).add(low)
    decision = root.tick(situation(high, low, invocable=("High", "Low")))
    assert decision.path == ("ROOT", "Low")
    assert decision.trace.node("Low").verification is True


def test_raising_verifier_rejects_and_is_recorded() -> None:
    def verifier(command: object, context: object) -> bool:
        raise ValueError("bad command")

    high, low = Dummy("High"), Dummy("Low")
    root = PriorityArbitrator("ROOT", verifier=verifier)
    root.add(high).add(low, fallback=True)
    decision = root.tick(situation(high, low, invocable=("High", "Low")))
    assert decision.path == ("ROOT", "Low")
    assert decision.trace.node("High").error == "verifier raised ValueError: bad command"
    assert decision.trace.failed


def test_undefined_state_raises_with_the_trace() -> None:
    root, high, low, stop = graph()
    with pytest.raises(UndefinedStateError) as caught:
        root.tick(situation(high, low, stop))
    error = caught.value
    assert error.root == "ROOT"
    assert [node.name for node in error.trace.tree.walk()] == ["ROOT", "High", "Low", "SafeStop"]
    assert not any(node.applicable for node in error.trace.tree.children)
    assert "undefined state" in str(error) and "SafeStop" in str(error)


def test_undefined_state_when_every_command_fails() -> None:
    root, high, low, stop = graph()
    for dummy in (high, low, stop):
        dummy.fail = True
    with pytest.raises(UndefinedStateError) as caught:
        root.tick(situation(high, low, stop, invocable=("High", "Low", "SafeStop")))
    assert all(node.error for node in caught.value.trace.tree.children)
    assert caught.value.trace.failed


def test_gain_and_lose_control_counts_are_exact() -> None:
    root, high, low, stop = graph(interruptable=True)
    for _ in range(3):
        root.tick(situation(high, low, stop, invocable=("Low",)))
    assert (low.gains, low.losses) == (1, 0)
    for _ in range(2):
        root.tick(situation(high, low, stop, invocable=("High", "Low")))
    assert (low.gains, low.losses) == (1, 1)
    assert (high.gains, high.losses) == (1, 0)
    root.tick(situation(high, low, stop, invocable=("Low",)))
    assert (low.gains, low.losses, high.gains, high.losses) == (2, 1, 1, 1)
    root.reset()
    assert (low.gains, low.losses) == (2, 2)


def test_nested_arbitrators_switch_control_once() -> None:
    a, b, stop = Dummy("A"), Dummy("B"), Dummy("SafeStop")
    inner = PriorityArbitrator("INNER")
    inner.add(a).add(b)
    root = PriorityArbitrator("ROOT")
    root.add(inner).add(stop)
    root.tick(situation(a, b, stop, invocable=("A",)))
    root.tick(situation(a, b, stop, invocable=("B",)))
    assert (a.gains, a.losses, b.gains) == (1, 1, 1)
    decision = root.tick(situation(a, b, stop, invocable=("SafeStop",)))
    assert decision.path == ("ROOT", "SafeStop")
    assert (b.losses, stop.gains) == (1, 1)
    assert inner.active_index is None


def test_rejected_subtree_keeps_its_state() -> None:
    a, b, stop = Dummy("A"), Dummy("B"), Dummy("SafeStop")
    inner = PriorityArbitrator("INNER")
    inner.add(a).add(b)
    root = PriorityArbitrator("ROOT", verifier=lambda command, context: command != "B")
    root.add(inner).add(stop, fallback=True)
    root.tick(situation(a, b, stop, invocable=("A",)))
    decision = root.tick(situation(a, b, stop, invocable=("B", "SafeStop")))
    assert decision.path == ("ROOT", "SafeStop")
    assert b.gains == 0  # INNER chose B tentatively, but B never had control
    assert a.losses == 1
