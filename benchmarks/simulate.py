"""Closed-loop simulation speed: ``highway_dense`` with the lane-keeping graph against highway-env.

Run ``python benchmarks/simulate.py [--seconds S] [--repeat N]``. Ours: simulated steps per wall
second of `simulate` on the built-in ``highway_dense`` (30 IDM/MOBIL vehicles), each step including
situation extraction, arbitration, command, controller, traffic and metrics. highway-env (test
extra): simulation frames per second of ``highway-fast-v0`` with the same vehicle count, no
rendering, measured in the same run. A benchmark, not a test: it asserts nothing.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from scenario_library import library  # noqa: E402
from scenario_library.simulation.lane_keeping import experiment  # noqa: E402
from scenario_library.simulation.run import simulate  # noqa: E402

VEHICLES = 30


def ours(seconds: float, repeat: int) -> tuple[float, int]:
    """Median closed-loop steps per wall second and the number of agents driven."""
    scenario = library.load("highway_dense")
    agents = sum(1 for o in scenario.obstacles.values() if o.kind == "dynamic")
    rates = []
    for _ in range(repeat):
        run = experiment()
        result = simulate(
            scenario, run.graph, run.situation, duration=seconds, stop_at_goal=False, record_objects=False
        )
        rates.append(len(result.ticks) / result.wall_time)
    return statistics.median(rates), agents


def highway_env(seconds: float, repeat: int) -> float | None:
    """Median simulation frames per second of highway-fast-v0, or ``None`` without highway-env."""
    try:
        import gymnasium as gym
        import highway_env  # noqa: F401  (registers the environments)
    except ImportError:
        return None
    env = gym.make(
        "highway-fast-v0",
        config={"vehicles_count": VEHICLES, "duration": 10_000},
    )
    config = env.unwrapped.config  # type: ignore[attr-defined]
    frames_per_step = config["simulation_frequency"] // config["policy_frequency"]
    steps = max(1, int(seconds * config["policy_frequency"]))
    rates = []
    for trial in range(repeat):
        env.reset(seed=trial)
        elapsed = 0.0
        for _ in range(steps):
            start = time.perf_counter()
            _, _, terminated, truncated, _ = env.step(1)  # IDLE: keep lane and speed
            elapsed += time.perf_counter() - start
            if terminated or truncated:
                env.reset(seed=trial + 1000)
        rates.append(steps * frames_per_step / elapsed)
    env.close()
    return float(statistics.median(rates))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=60.0, help="simulated seconds per trial")
    parser.add_argument("--repeat", type=int, default=3, help="trials; the median is reported")
    args = parser.parse_args()
    rate, agents = ours(args.seconds, args.repeat)
    print(f"arbitration-harness highway_dense ({agents} IDM/MOBIL vehicles, lane-keeping graph):")
    print(
        f"  {rate:10.0f} simulated steps per wall second (situation, arbitration, control, traffic, metrics)"
    )
    theirs = highway_env(min(args.seconds, 20.0), args.repeat)
    if theirs is None:
        print("highway-env is not installed (test extra): no comparison")
        return
    print(f"highway-env highway-fast-v0 ({VEHICLES} vehicles, no rendering):")
    print(f"  {theirs:10.0f} simulation frames per second")
    print(f"speed-up over highway-env: {rate / theirs:.1f}x")


if __name__ == "__main__":
    main()
