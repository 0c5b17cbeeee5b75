"""The lane-keeping graph: proven free of undefined states, and what it drives."""

from __future__ import annotations

import pytest

from scenario_library.simulation.lane_keeping import DOMAIN, experiment, lane_keeping_graph
from scenario_library.simulation.run import simulate

from .roads import scenario

verification = pytest.importorskip("verification")


@pytest.mark.parametrize("prove", ["no_undefined_state", "fallback_reachable", "no_dead_behavior"])
def test_graph_properties_are_proved(prove: str) -> None:
    result = getattr(verification, prove)(lane_keeping_graph())
    assert result.status == "proved"


def test_every_tick_lies_in_the_domain() -> None:
    run = experiment()
    result = simulate(scenario(), run.graph, run.situation, duration=5.0)
    assert all(t.domain_violations == () for t in result.ticks)
    assert all(t.situation is not None and not DOMAIN.check(t.situation) for t in result.ticks)
