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

Trials of all four are interleaved and the medians over ``--repeat`` trials reported; resets and an
untimed warm-up run are excluded on both sides. Beside the wall-clock figure, the same per CPU second of
this process (``time.process_time``, both sides single-threaded) as a cross-check that is less moved by
other processes on a shared machine. Figures go to ``benchmarks/results/simulate.json``. A benchmark:
it asserts nothing.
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
from typing import Any, NamedTuple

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
SIDES = {
    "lane_keeping": "lane-keeping graph",
    "full": "full graph automated_driving()",
    "highway_env": "highway-env, like for like",
    "highway_env_default": "highway-env, its default rates",
}
"""What is measured, in the order shown."""
GOAL_SPEED_UP = 10.0
"""The full graph at least this many times highway-env's simulated seconds per wall second."""


class Rate(NamedTuple):
    """Simulated seconds per wall second, and per CPU second of this process (the cross-check)."""

    wall: float
    cpu: float


def ours_once(scenario: Scenario, seconds: float, full: bool = False) -> tuple[Rate, str]:
    """The rates of one run (the lane-keeping graph, or the paper's full one) and how it ended
    (``duration`` when it ran the whole time). CPU time is taken between the first and the last tick."""
    if full:
        from behaviors.graphs import automated_driving, situation

        graph, extract = automated_driving(), situation
    else:
        graph, extract = lane_keeping.lane_keeping_graph(), lane_keeping.situation
    cpu: list[float] = []
    result = simulate(
        scenario,
        graph,
        extract,
        duration=seconds,
        stop_at_goal=False,
        record_objects=False,
        on_tick=lambda record: cpu.append(time.process_time()),
    )
    wall = len(result.ticks) * result.dt / result.wall_time
    return Rate(wall, (len(cpu) - 1) * result.dt / (cpu[-1] - cpu[0])), result.outcome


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

    def once(self, seconds: float, seed: int) -> Rate:
        """The rates over ``seconds`` simulated time (resets untimed)."""
        self.env.reset(seed=seed)
        steps = max(1, round(seconds * self.policy_frequency))
        wall = cpu = 0.0
        for _ in range(steps):
            start, start_cpu = time.perf_counter(), time.process_time()
            _, _, terminated, truncated, _ = self.env.step(1)  # IDLE: keep lane and speed
            wall += time.perf_counter() - start
            cpu += time.process_time() - start_cpu
            if terminated or truncated:
                self.env.reset(seed=seed + 1000)
        simulated = steps / self.policy_frequency
        return Rate(simulated / wall, simulated / cpu)

    def close(self) -> None:
        self.env.close()


def parts(scenario: Scenario, seconds: float) -> dict[str, float]:
    """Milliseconds per step of the main parts of a full-graph step, by timing wrappers around them.

    The wrappers cost a little themselves; the figures say where the time goes, not the speed.
    """
    import importlib

    # By module path: the package faces re-export functions named like these modules.
    collision = importlib.import_module("behaviors.prediction.collision")
    extraction = importlib.import_module("behaviors.situation")
    run = importlib.import_module("simulation.closed_loop")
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
    samples: dict[str, list[Rate]] = {name: [] for name in SIDES}
    for trial in range(args.repeat):
        for name, full in (("lane_keeping", False), ("full", True)):
            rate, outcome = ours_once(scenario, args.seconds, full=full)
            samples[name].append(rate)
            outcomes.add(outcome)
        if like is not None and default is not None:
            samples["highway_env"].append(like.once(args.seconds, seed=trial))
            samples["highway_env_default"].append(default.once(args.seconds, seed=trial))
    wall = {name: statistics.median(r.wall for r in values) for name, values in samples.items() if values}
    cpu = {name: statistics.median(r.cpu for r in values) for name, values in samples.items() if values}
    print(
        f"simulated seconds per wall second (per CPU second), {args.seconds:g} s per trial, "
        f"median of {args.repeat}:"
    )
    print(f"  arbitration-harness highway_dense ({agents} IDM/MOBIL vehicles, 0.1 s step, 10 Hz decisions)")
    for name in ("lane_keeping", "full"):
        print(f"    {SIDES[name]:40} {wall[name]:8.1f}  ({cpu[name]:.1f})")
    print(f"    runs ended by: {', '.join(sorted(outcomes))}")
    figures: dict[str, Any] = {
        "scenario": "highway_dense",
        "vehicles": agents,
        "seconds": args.seconds,
        "repeat": args.repeat,
        "step": 0.1,
        "goal_speed_up": GOAL_SPEED_UP,
        "ours_outcomes": sorted(outcomes),
        "wall": wall,
        "cpu": cpu,
    }
    if like is not None and default is not None:
        like.close()
        default.close()
        print(f"  highway-env highway-fast-v0 ({VEHICLES} vehicles, no rendering, ego IDLE)")
        print(
            f"    {SIDES['highway_env']:40} {wall['highway_env']:8.1f}  "
            f"({cpu['highway_env']:.1f})  {like.label}"
        )
        print(
            f"    {SIDES['highway_env_default']:40} {wall['highway_env_default']:8.1f}  "
            f"({cpu['highway_env_default']:.1f})  {default.label}"
        )
        speed_up: dict[str, float] = {}
        for ours in ("full", "lane_keeping"):
            for theirs in ("highway_env", "highway_env_default"):
                for clock, rates in (("wall", wall), ("cpu", cpu)):
                    speed_up[f"{ours}/{theirs}/{clock}"] = rates[ours] / rates[theirs]
        for theirs, title in (
            ("highway_env", "like for like"),
            ("highway_env_default", "against highway-env's default rates (labelled, not like for like)"),
        ):
            print(f"  speed-up, {title}:")
            for ours in ("full", "lane_keeping"):
                print(
                    f"    {SIDES[ours]:40} {speed_up[f'{ours}/{theirs}/wall']:8.1f}x "
                    f"({speed_up[f'{ours}/{theirs}/cpu']:.1f}x per CPU second)"
                )
        verdict = "holds" if speed_up["full/highway_env/wall"] >= GOAL_SPEED_UP else "does not hold"
        print(f"  goal (full graph at least {GOAL_SPEED_UP:g}x highway-env like for like): {verdict}")
        figures.update(
            {
                "highway_env_version": importlib.metadata.version("highway-env"),
                "highway_env_rates": like.label,
                "highway_env_default_rates": default.label,
                "speed_up": speed_up,
            }
        )
    else:
        print("highway-env is not installed (test extra): no comparison")
    figures["load_average"] = [load_before, os.getloadavg()[0]]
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
