"""Median microseconds per tick of the arbitration core, beside the PyPI package ``arbitration-graphs``.

Two graphs, each built with both libraries and ticked in the same run:

(a) a priority root over a cost arbitrator of 10 behaviors, plus a SafeStop fallback;
(b) a flat priority arbitrator of 100 invocable, uncommitted behaviors.

Commands are trivial and every behavior's invocation reads the situation, so the figures measure the
arbitration itself. Ours builds a fresh ``Situation`` each tick and keeps the exact trace of every tick
available (it is evaluated lazily from the immutable situation); the column "with trace" also renders
that trace to a dict every tick.

Run: ``python benchmarks/tick.py [--ticks N] [--repeats R]``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable, Sequence
from typing import Any

from arbitration import Behavior, Candidate, CostArbitrator, PriorityArbitrator, Situation, boolean, real

x_var = real("x", low=0.0, high=100.0)
COMMITTED = boolean("committed")
SITUATION = {"x": 50.0, "committed": False}


def ours_cost_graph() -> PriorityArbitrator:
    def costs(candidates: Sequence[Candidate], context: Any) -> list[float]:
        return [float(candidate.command) for candidate in candidates]

    urban = CostArbitrator("URBAN_DRIVING", costs, hysteresis=1.0)
    for index in range(10):
        urban.add(
            Behavior(
                f"B{index}",
                invocation=x_var > float(index),
                commitment=COMMITTED,
                command=lambda c, i=index: i,
            ),
            interruptable=True,
        )
    root = PriorityArbitrator("ROOT")
    root.add(urban)
    root.add(Behavior("SafeStop", invocation=True, command=lambda c: -1), fallback=True)
    return root


def ours_flat_graph() -> PriorityArbitrator:
    root = PriorityArbitrator("ROOT")
    for index in range(100):
        root.add(
            Behavior(
                f"B{index}",
                invocation=x_var > float(index % 50),
                commitment=COMMITTED,
                command=lambda c, i=index: i,
            )
        )
    return root


def ours_loop(root: PriorityArbitrator, ticks: int, trace: bool) -> float:
    start = time.perf_counter()
    for step in range(ticks):
        decision = root.tick(Situation(SITUATION), step)
        if trace:
            decision.trace.to_dict()
    return time.perf_counter() - start


_KEEP_ALIVE: list[Any] = []  # Python behaviors must outlive the C++ graph that refers to them


def theirs_graphs() -> tuple[Any, Any] | None:
    try:
        import arbitration_graphs as ag
    except ImportError:
        return None

    class Threshold(ag.Behavior):  # type: ignore[misc]
        def __init__(self, name: str, threshold: float, command: int) -> None:
            super().__init__(name)
            self.threshold = threshold
            self.command = command

        def get_command(self, time: Any, environment_model: Any) -> int:
            return self.command

        def check_invocation_condition(self, time: Any, environment_model: Any) -> bool:
            return bool(environment_model["x"] > self.threshold)

        def check_commitment_condition(self, time: Any, environment_model: Any) -> bool:
            return bool(environment_model["committed"])

    class Always(Threshold):
        def check_invocation_condition(self, time: Any, environment_model: Any) -> bool:
            return True

    class CommandCost(ag.CostEstimator):  # type: ignore[misc]
        def estimate_cost(self, time: Any, environment_model: Any, command: Any, is_active: bool) -> float:
            return float(command)

    keep: list[Any] = []
    estimator = CommandCost()
    urban = ag.CostArbitrator("URBAN_DRIVING", estimator)
    for index in range(10):
        behavior = Threshold(f"B{index}", float(index), index)
        keep.append(behavior)
        urban.add_option(behavior, ag.CostArbitrator.Option.Flags.INTERRUPTABLE)
    root_a = ag.PriorityArbitrator("ROOT")
    root_a.add_option(urban, ag.PriorityArbitrator.Option.Flags.NO_FLAGS)
    stop = Always("SafeStop", 0.0, -1)
    keep.extend([urban, stop, estimator])
    root_a.add_option(stop, ag.PriorityArbitrator.Option.Flags.FALLBACK)

    root_b = ag.PriorityArbitrator("ROOT")
    for index in range(100):
        behavior = Threshold(f"B{index}", float(index % 50), index)
        keep.append(behavior)
        root_b.add_option(behavior, ag.PriorityArbitrator.Option.Flags.NO_FLAGS)
    _KEEP_ALIVE.extend(keep)
    return root_a, root_b


def theirs_loop(root: Any, ticks: int) -> float:
    start = time.perf_counter()
    for step in range(ticks):
        root.get_command(float(step), dict(SITUATION))
    return time.perf_counter() - start


def medians_us(loops: dict[str, Callable[[int], float]], ticks: int, repeats: int) -> dict[str, float]:
    """Median microseconds per tick of each loop, the loops interleaved so that load affects all alike."""
    for loop in loops.values():
        loop(max(ticks // 10, 10))
    samples: dict[str, list[float]] = {name: [] for name in loops}
    for _ in range(repeats):
        for name, loop in loops.items():
            samples[name].append(loop(ticks) / ticks * 1e6)
    return {name: statistics.median(values) for name, values in samples.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=15)
    args = parser.parse_args()
    theirs = theirs_graphs()
    print(f"{'graph':40} {'ours us':>9} {'with trace':>11} {'arbitration-graphs us':>22} {'speed-up':>9}")
    for label, build, index in (
        ("(a) priority over cost(10) + fallback", ours_cost_graph, 0),
        ("(b) flat priority of 100", ours_flat_graph, 1),
    ):
        root = build()
        loops: dict[str, Callable[[int], float]] = {
            "lean": lambda n, r=root: ours_loop(r, n, False),
            "traced": lambda n, r=root: ours_loop(r, n, True),
        }
        if theirs is not None:
            loops["theirs"] = lambda n, r=theirs[index]: theirs_loop(r, n)
        result = medians_us(loops, args.ticks, args.repeats)
        lean, traced = result["lean"], result["traced"]
        if "theirs" in result:
            other = result["theirs"]
            print(f"{label:40} {lean:9.2f} {traced:11.2f} {other:22.2f} {other / lean:8.1f}x")
        else:
            print(f"{label:40} {lean:9.2f} {traced:11.2f} {'not installed':>22} {'-':>9}")


if __name__ == "__main__":
    main()
