"""Closed-loop simulation speed on ``highway_dense``: the lane-keeping and the full graph against highway-env.

Run ``python benchmarks/simulate.py [--seconds S] [--repeat N] [--parts]``. The figure is simulated
seconds per wall second, so sides with different steps cannot be confused.

Ours: `simulate` on the built-in ``highway_dense`` (30 IDM/MOBIL vehicles) at its 0.1 s step, deciding
every step; each step includes the environment model, situation extraction, arbitration, the command,
controller, traffic and metrics. Measured for (i) the lane-keeping graph and (ii) the full
``behaviors.graphs.automated_driving()`` graph.

highway-env (test extra), like for like: ``highway-fast-v0`` configured at the same simulated step
(``simulation_frequency`` 10) and the same decision and observation rate (``policy_frequency`` 10, so
its observation and its policy's action come every 0.1 s as ours do), the same 30 vehicles, no
rendering; the ego keeps lane and speed (``IDLE``). Beside it, labelled, highway-env's own default
rates for ``highway-fast-v0`` (simulation 5 Hz, decisions 1 Hz), also with 30 vehicles: that is the
figure a user of highway-env would see, not a like-for-like one.

Trials of all four are interleaved and the medians over ``--repeat`` trials reported; resets are not
timed on either side. Figures go to ``benchmarks/results/simulate.json``. A benchmark: it asserts nothing.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import os
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from behaviors import lane_keeping  # noqa: E402
from benchmarks._results import write_results  # noqa: E402
from scenario_library import library  # noqa: E402
from scenario_library.commonroad.model import Scenario  # noqa: E402
from simulation.closed_loop import simulate  # noqa: E402

VEHICLES = 30
SIMULATION_FREQUENCY = 10
"""highway-env's simulation frames per second like for like: our 0.1 s step."""
POLICY_FREQUENCY = 10
"""highway-env's observations and decisions per second like for like: ours decide every step."""
WARM_UP_S = 2.0
"""Simulated seconds of the untimed warm-up run of each side."""
GOAL_SPEED_UP = 10.0
"""The full graph at least this many times highway-env's simulated seconds per wall second."""


def ours_once(scenario: Scenario, seconds: float, full: bool = False) -> tuple[float, str]:
    """Simulated seconds per wall second of one run (the lane-keeping graph, or the paper's full one)
    and how the run ended (``duration`` when it ran the whole time)."""
    if full:
        from behaviors.graphs import automated_driving, situation

        graph, extract = automated_driving(), situation
    else:
        graph, extract = lane_keeping.lane_keeping_graph(), lane_keeping.situation
    result = simulate(scenario, graph, extract, duration=seconds, stop_at_goal=False, record_objects=False)
    return len(result.ticks) * result.dt / result.wall_time, result.outcome


class HighwayEnv:
    """``highway-fast-v0`` with the same vehicle count at given rates; ``None`` from `make` without it."""

    def __init__(self, env: Any) -> None:
        self.env = env
        config = env.unwrapped.config
        self.simulation_frequency = int(config["simulation_frequency"])
        self.policy_frequency = int(config["policy_frequency"])

    @staticmethod
    def make(
        simulation_frequency: int | None = None, policy_frequency: int | None = None
    ) -> HighwayEnv | None:
        """The environment at the given rates (``None`` keeps highway-env's default for that rate)."""
        try:
            import gymnasium as gym
            import highway_env  # noqa: F401  (registers the environments)
        except ImportError:
            return None
        config: dict[str, Any] = {"vehicles_count": VEHICLES, "duration": 10_000}
        if simulation_frequency is not None:
            config["simulation_frequency"] = simulation_frequency
        if policy_frequency is not None:
            config["policy_frequency"] = policy_frequency
        return HighwayEnv(gym.make("highway-fast-v0", config=config, render_mode=None))

    @property
    def label(self) -> str:
        return f"simulation {self.simulation_frequency} Hz, decisions {self.policy_frequency} Hz"

    def once(self, seconds: float, seed: int) -> float:
        """Simulated seconds per wall second of ``seconds`` simulated time (resets untimed)."""
        self.env.reset(seed=seed)
        steps = max(1, round(seconds * self.policy_frequency))
        elapsed = 0.0
        for _ in range(steps):
            start = time.perf_counter()
            _, _, terminated, truncated, _ = self.env.step(1)  # IDLE: keep lane and speed
            elapsed += time.perf_counter() - start
            if terminated or truncated:
                self.env.reset(seed=seed + 1000)
        return steps / self.policy_frequency / elapsed

    def close(self) -> None:
        self.env.close()


def parts(scenario: Scenario, seconds: float) -> dict[str, float]:
    """Milliseconds per step of the main parts of a full-graph step, by timing wrappers around them.

    The wrappers cost a little themselves; the figures say where the time goes, not the speed.
    """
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
    like = HighwayEnv.make(SIMULATION_FREQUENCY, POLICY_FREQUENCY)
    default = HighwayEnv.make()
    for full in (False, True):  # warm-up, untimed: imports and first-use compilation on both sides
        ours_once(scenario, WARM_UP_S, full=full)
    for env in (like, default):
        if env is not None:
            env.once(WARM_UP_S, seed=10_000)
    load_before = os.getloadavg()[0]
    outcomes: set[str] = set()
    samples: dict[str, list[float]] = {
        "lane_keeping": [],
        "full": [],
        "highway_env": [],
        "highway_env_default": [],
    }
    for trial in range(args.repeat):
        for name, full in (("lane_keeping", False), ("full", True)):
            rate, outcome = ours_once(scenario, args.seconds, full=full)
            samples[name].append(rate)
            outcomes.add(outcome)
        if like is not None and default is not None:
            samples["highway_env"].append(like.once(args.seconds, seed=trial))
            samples["highway_env_default"].append(default.once(args.seconds, seed=trial))
    rates = {name: statistics.median(values) if values else None for name, values in samples.items()}
    print(f"simulated seconds per wall second, {args.seconds:g} s per trial, median of {args.repeat}:")
    print(f"  arbitration-harness highway_dense ({agents} IDM/MOBIL vehicles, 0.1 s step, 10 Hz decisions)")
    print(f"    lane-keeping graph            {rates['lane_keeping']:8.1f}")
    print(f"    full graph automated_driving  {rates['full']:8.1f}")
    print(f"    runs ended by: {', '.join(sorted(outcomes))}")
    figures: dict[str, Any] = {
        "scenario": "highway_dense",
        "vehicles": agents,
        "seconds": args.seconds,
        "repeat": args.repeat,
        "step": 0.1,
        "ours_lane_keeping": rates["lane_keeping"],
        "ours_full": rates["full"],
        "goal_speed_up": GOAL_SPEED_UP,
        "ours_outcomes": sorted(outcomes),
        "load_average": [load_before, os.getloadavg()[0]],
    }
    if like is not None and default is not None:
        like.close()
        default.close()
        theirs, theirs_default = rates["highway_env"], rates["highway_env_default"]
        assert theirs is not None and theirs_default is not None
        full, lane = rates["full"], rates["lane_keeping"]
        assert full is not None and lane is not None
        print(f"  highway-env highway-fast-v0 ({VEHICLES} vehicles, no rendering, ego IDLE)")
        print(f"    like for like ({like.label})  {theirs:8.1f}")
        print(f"    its default ({default.label}, not like for like)  {theirs_default:8.1f}")
        print("  speed-up, like for like:")
        print(f"    full graph                    {full / theirs:8.1f}x")
        print(f"    lane-keeping graph            {lane / theirs:8.1f}x")
        print("  speed-up against highway-env's default rates (labelled, not like for like):")
        print(f"    full graph                    {full / theirs_default:8.1f}x")
        print(f"    lane-keeping graph            {lane / theirs_default:8.1f}x")
        verdict = "holds" if full / theirs >= GOAL_SPEED_UP else "does not hold"
        print(f"  goal (full graph at least {GOAL_SPEED_UP:g}x highway-env like for like): {verdict}")
        figures.update(
            {
                "highway_env_version": importlib.metadata.version("highway-env"),
                "highway_env": theirs,
                "highway_env_rates": like.label,
                "highway_env_default": theirs_default,
                "highway_env_default_rates": default.label,
                "speed_up_full": full / theirs,
                "speed_up_lane_keeping": lane / theirs,
                "speed_up_full_default": full / theirs_default,
                "speed_up_lane_keeping_default": lane / theirs_default,
            }
        )
    else:
        print("highway-env is not installed (test extra): no comparison")
    if args.parts:
        breakdown = parts(scenario, args.seconds)
        print("  ms per full-graph step (timing wrappers around the parts):")
        for label, ms in breakdown.items():
            print(f"    {label:34} {ms:6.3f}")
        figures["parts"] = [{"part": label, "ms": ms} for label, ms in breakdown.items()]
    path = write_results("simulate", figures)
    print(f"figures written to {path.relative_to(REPO)}")


if __name__ == "__main__":
    main()
