"""Run plots: the behavior timeline and the written figure."""

from __future__ import annotations

from pathlib import Path

from arbitration import Behavior, PriorityArbitrator, Situation, boolean
from behaviors.lane_keeping import FollowLane, SafeStop, situation
from simulation.closed_loop import simulate
from simulation.plot import behavior_timeline, save_run_plot

from .roads import scenario

EARLY = boolean("test.early")


def test_timeline_and_figure(tmp_path: Path) -> None:
    root = PriorityArbitrator("ROOT")
    follow = FollowLane()
    root.add(Behavior("Early", invocation=EARLY, command=follow.command))
    root.add(SafeStop(), fallback=True)
    world_situation = lambda w: Situation({**situation(w), "test.early": w.time < 1.0})  # noqa: E731
    rows = [(7, "dynamic", "car", 80.0, 1.75, 0.0, 15.0)]
    sc = scenario(rows)
    result = simulate(sc, root, world_situation, duration=2.0)
    spans = behavior_timeline(result)
    assert [name for name, _, _ in spans] == ["Early", "SafeStop"]
    assert spans[0][1] == 0.0 and spans[0][2] == spans[1][1]
    target = save_run_plot(result, sc, tmp_path / "run.png")
    assert target.read_bytes()[:4] == b"\x89PNG"
