"""Sequence arbitration: runs A, B, C in order, as MERGE_INTO_LANE does."""

from __future__ import annotations

import pytest

from arbitration import PriorityArbitrator, SequenceArbitrator, UndefinedStateError
from tests.arbitration.dummies import Dummy, situation


def build() -> tuple[PriorityArbitrator, SequenceArbitrator, Dummy, Dummy, Dummy, Dummy]:
    a, b, c, stop = Dummy("ApproachGap"), Dummy("IndicateIntention"), Dummy("MergeIntoGap"), Dummy("SafeStop")
    merge = SequenceArbitrator("MERGE_INTO_LANE")
    merge.add(a).add(b).add(c)
    root = PriorityArbitrator("ROOT")
    root.add(merge).add(stop)
    return root, merge, a, b, c, stop


def test_runs_in_order_and_advances_when_commitment_ends() -> None:
    root, _merge, a, b, c, stop = build()
    every = ("ApproachGap", "IndicateIntention", "MergeIntoGap", "SafeStop")
    steps = [
        (situation(a, b, c, stop, invocable=every, committed=("ApproachGap",)), "ApproachGap"),
        (situation(a, b, c, stop, invocable=every, committed=("ApproachGap",)), "ApproachGap"),
        (situation(a, b, c, stop, invocable=every), "IndicateIntention"),
        (situation(a, b, c, stop, invocable=("SafeStop", "MergeIntoGap")), "MergeIntoGap"),
        (situation(a, b, c, stop, invocable=("SafeStop",), committed=("MergeIntoGap",)), "MergeIntoGap"),
    ]
    for tick, expected in steps:
        assert root.tick(tick).path == ("ROOT", "MERGE_INTO_LANE", expected)
    assert (a.gains, a.losses, b.gains, b.losses, c.gains) == (1, 1, 1, 1, 1)


def test_is_committed_while_an_option_is_left() -> None:
    root, merge, a, b, c, stop = build()
    root.tick(situation(a, b, c, stop, invocable=("ApproachGap",)))
    values = situation(a, b, c, stop)._values
    assert merge.committed(values)  # IndicateIntention and MergeIntoGap are left
    assert not merge.invocable(values)


def test_finishes_and_can_run_again() -> None:
    root, merge, a, b, c, stop = build()
    root.tick(situation(a, b, c, stop, invocable=("ApproachGap",)))
    root.tick(situation(a, b, c, stop, invocable=("IndicateIntention",)))
    root.tick(situation(a, b, c, stop, invocable=("MergeIntoGap",)))
    # MergeIntoGap's commitment ended: the sequence has finished; SafeStop takes over.
    decision = root.tick(situation(a, b, c, stop, invocable=("SafeStop",)))
    assert decision.path == ("ROOT", "SafeStop")
    assert merge.active_index is None
    decision = root.tick(situation(a, b, c, stop, invocable=("ApproachGap", "SafeStop")))
    assert decision.path == ("ROOT", "MERGE_INTO_LANE", "ApproachGap")
    assert a.gains == 2


def test_restarts_at_once_when_the_first_option_is_invocable_after_the_last() -> None:
    root, _merge, a, b, c, stop = build()
    for name in ("ApproachGap", "IndicateIntention", "MergeIntoGap"):
        root.tick(situation(a, b, c, stop, invocable=(name,)))
    decision = root.tick(situation(a, b, c, stop, invocable=("ApproachGap",)))
    assert decision.path[-1] == "ApproachGap"


def test_waits_when_the_next_option_is_not_invocable() -> None:
    root, _merge, a, b, c, stop = build()
    root.tick(situation(a, b, c, stop, invocable=("ApproachGap",)))
    decision = root.tick(situation(a, b, c, stop, invocable=("SafeStop",)))
    assert decision.path == ("ROOT", "SafeStop")
    assert decision.trace.node("MERGE_INTO_LANE").error == "waiting: 'IndicateIntention' is not invocable"


def test_sequence_alone_raises_undefined_state_when_it_cannot_start() -> None:
    a, b = Dummy("A"), Dummy("B")
    merge = SequenceArbitrator("SEQ")
    merge.add(a).add(b)
    with pytest.raises(UndefinedStateError):
        merge.tick(situation(a, b, invocable=("B",)))
