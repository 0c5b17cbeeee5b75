"""``automated_driving()`` on every shared CommonRoad file with a planning problem, traffic replayed.

Replayed traffic does not react to the ego, so collisions from behind can happen; what must never
happen is an exception escaping the harness or an undefined state.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from behaviors.graphs import automated_driving, situation
from scenario_library.commonroad import read
from scenario_library.simulation.run import simulate

SHARED = Path(__file__).resolve().parents[2].parent / "shared" / "scenarios" / "commonroad"
FILES = sorted(SHARED.glob("*.xml")) if SHARED.is_dir() else []


@pytest.mark.skipif(not FILES, reason=f"shared CommonRoad files not found at {SHARED}")
@pytest.mark.parametrize("path", FILES, ids=[path.name for path in FILES])
def test_runs_without_exception_or_undefined_state(path: Path) -> None:
    scenario = read(path)
    if not scenario.planning_problems:
        pytest.skip(f"{path.name} has no planning problem")
    result = simulate(scenario, automated_driving(), situation, duration=20.0)
    if not scenario.lanelets:
        assert result.outcome == "error" and "no lanelets" in result.message
        return
    assert result.outcome not in ("undefined_state", "error"), result.message
    assert result.failure is None, result.failure
    assert all(tick.path for tick in result.ticks)
