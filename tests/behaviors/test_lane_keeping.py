"""The lane-keeping graph: proven free of undefined states, and what it drives."""

from __future__ import annotations

import pytest

from behaviors.lane_keeping import DOMAIN, lane_keeping_graph, situation
from simulation.closed_loop import simulate
from tests.simulation.roads import scenario

verification = pytest.importorskip("verification")


@pytest.mark.parametrize("prove", ["no_undefined_state", "fallback_reachable", "no_dead_behavior"])
def test_graph_properties_are_proved(prove: str) -> None:
    result = getattr(verification, prove)(lane_keeping_graph())
    assert result.status == "proved"


def test_every_tick_lies_in_the_domain() -> None:
    result = simulate(scenario(), lane_keeping_graph(), situation, duration=5.0)
    assert all(t.domain_violations == () for t in result.ticks)
    assert all(t.situation is not None and not DOMAIN.check(t.situation) for t in result.ticks)
