"""Closed-loop simulation speed on ``highway_dense``: the lane-keeping and the full graph against highway-env.

Run ``python benchmarks/simulate.py [--seconds S] [--repeat N]``. Ours: simulated steps per wall
second of `simulate` on the built-in ``highway_dense`` (30 IDM/MOBIL vehicles), each step including
situation extraction, arbitration, command, controller, traffic and metrics. highway-env (test
extra): simulation frames per second of ``highway-fast-v0`` with the same vehicle count, no
rendering, measured in the same run with the trials interleaved. A benchmark, not a test: it
asserts nothing.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from behaviors.lane_keeping import lane_keeping_graph  # noqa: E402
from scenario_library import library  # noqa: E402
from scenario_library.commonroad.model import Scenario  # noqa: E402
from simulation.closed_loop import simulate  # noqa: E402

VEHICLES = 30


def ours_once(scenario: Scenario, seconds: float, full: bool = False) -> float:
    """Closed-loop steps per wall second of one run (the lane-keeping graph, or the paper's full one)."""
    if full:
        from behaviors.graphs import automated_driving, situation

        graph, extract = automated_driving(), situation
    else:
            graph, extract = lane_keeping_graph(), situation
    result = simulate(scenario, graph, extract, duration=seconds, stop_at_goal=False, record_objects=False)
    return len(result.ticks) / result.wall_time


class HighwayEnv:
    """highway-fast-v0 with the same vehicle count; ``None`` from `make` without highway-env."""

    def __init__(self, env: Any) -> None:
        self.env = env
        config = env.unwrapped.config
        self.frames_per_step = config["simulation_frequency"] // config["policy_frequency"]
        self.policy_frequency = config["policy_frequency"]

    @staticmethod
    def make() -> HighwayEnv | None:
        try:
            import gymnasium as gym
            import highway_env  # noqa: F401  (registers the environments)
        except ImportError:
            return None
        return HighwayEnv(
            gym.make("highway-fast-v0", config={"vehicles_count": VEHICLES, "duration": 10_000})
        )

    def once(self, seconds: float, seed: int) -> float:
        """Simulation frames per second of one episode of ``seconds`` simulated time."""
        self.env.reset(seed=seed)
        steps = max(1, int(seconds * self.policy_frequency))
        elapsed = 0.0
        for _ in range(steps):
            start = time.perf_counter()
            _, _, terminated, truncated, _ = self.env.step(1)  # IDLE: keep lane and speed
            elapsed += time.perf_counter() - start
            if terminated or truncated:
                self.env.reset(seed=seed + 1000)
        return float(steps * self.frames_per_step / elapsed)


def parts(scenario: Scenario, seconds: float) -> dict[str, float]:
    """Milliseconds per step of the main parts of a full-graph step, by timing wrappers around them.

    The wrappers cost a little themselves; the figures say where the time goes, not the speed.
    """
    from collections.abc import Callable

    import behaviors.prediction.collision as collision
    import behaviors.situation as extraction
    import simulation.closed_loop as run
    from behaviors.graphs import automated_driving
    from simulation.simulator import Simulator

    spent: dict[str, float] = {}
    originals: list[tuple[object, str, object]] = []

    def timed(owner: object, name: str, label: str) -> None:
        function: Callable[..., Any] = getattr(owner, name)

        def wrapper(*args: Any, **kwargs: Any) -> Any:
            start = time.perf_counter()
            try:
                return function(*args, **kwargs)
            finally:
                spent[label] += time.perf_counter() - start

        spent[label] = 0.0
        originals.append((owner, name, function))
        setattr(owner, name, wrapper)

    graph = automated_driving()
    timed(extraction, "situation", "situation extraction")
    timed(collision, "assess_collision", "  of which collision assessment")
    timed(graph, "tick", "arbitration tick (with commands)")
    timed(Simulator, "execute", "control, traffic, ego motion")
    timed(run, "_world", "environment model")
    timed(run, "measure", "metrics")
    try:
        result = simulate(
            scenario, graph, extraction.situation, duration=seconds, stop_at_goal=False, record_objects=False
        )
    finally:
        for owner, name, function in reversed(originals):
            setattr(owner, name, function)
    steps = len(result.ticks)
    return {"whole step": 1e3 * result.wall_time / steps, **{k: 1e3 * v / steps for k, v in spent.items()}}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=60.0, help="simulated seconds per trial")
    parser.add_argument("--repeat", type=int, default=3, help="trials of each, interleaved; medians reported")
    parser.add_argument("--parts", action="store_true", help="also print where a full-graph step goes")
    args = parser.parse_args()
    scenario = library.load("highway_dense")
    agents = sum(1 for o in scenario.obstacles.values() if o.kind == "dynamic")
    theirs_env = HighwayEnv.make()
    rates: list[float] = []
    full_rates: list[float] = []
    theirs: list[float] = []
    for trial in range(args.repeat):
        rates.append(ours_once(scenario, args.seconds))
        full_rates.append(ours_once(scenario, args.seconds, full=True))
        if theirs_env is not None:
            theirs.append(theirs_env.once(min(args.seconds, 20.0), seed=trial))
    rate = statistics.median(rates)
    full_rate = statistics.median(full_rates)
    print(f"arbitration-harness highway_dense ({agents} IDM/MOBIL vehicles, lane-keeping graph):")
    print(
        f"  {rate:10.0f} simulated steps per wall second (situation, arbitration, control, traffic, metrics)"
    )
    print(f"arbitration-harness highway_dense ({agents} vehicles, full graph automated_driving):")
    print(f"  {full_rate:10.0f} simulated steps per wall second")
    if args.parts:
        print("  ms per step (timing wrappers around the parts):")
        for label, ms in parts(scenario, args.seconds).items():
            print(f"    {label:34} {ms:6.3f}")
    if theirs_env is None:
        print("highway-env is not installed (test extra): no comparison")
        return
    theirs_env.env.close()
    frames = statistics.median(theirs)
    print(f"highway-env highway-fast-v0 ({VEHICLES} vehicles, no rendering):")
    print(f"  {frames:10.0f} simulation frames per second")
    print(f"full graph speed-up over highway-env: {full_rate / frames:.1f}x")
    print(f"speed-up over highway-env: {rate / frames:.1f}x")


if __name__ == "__main__":
    main()
