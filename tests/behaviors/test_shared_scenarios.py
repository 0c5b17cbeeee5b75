"""``automated_driving()`` on every shared CommonRoad file with a planning problem, traffic replayed.

Replayed traffic does not react to the ego, so collisions from behind can happen; what must never
happen is an exception escaping the harness or an undefined state.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from behaviors.graphs import automated_driving, situation
from scenario_library.commonroad import read
from simulation.closed_loop import simulate
from tests.data import commonroad_files

FILES = commonroad_files(planning_problem=True)


@pytest.mark.parametrize("path", FILES, ids=[path.name for path in FILES])
def test_runs_without_exception_or_undefined_state(path: Path) -> None:
    scenario = read(path)
    assert scenario.planning_problems
    result = simulate(scenario, automated_driving(), situation, duration=20.0)
    if not scenario.lanelets:
        assert result.outcome == "error" and "no lanelets" in result.message
        return
    assert result.outcome not in ("undefined_state", "error"), result.message
    assert result.failure is None, result.failure
    assert all(tick.path for tick in result.ticks)
