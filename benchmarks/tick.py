"""Median microseconds per tick of the arbitration core, beside the PyPI package ``arbitration-graphs``.

Each graph is built with both libraries and ticked in the same run, the loops interleaved:

(a) a priority root over a cost arbitrator of 10 invocable behaviors, plus a SafeStop fallback. Both
    sides check all 10 invocations, ask all 10 commands and cost them: the same checks (ours costs the
    candidates in one estimator call, arbitration-graphs' estimator API takes one call per option).
(b) a flat priority arbitrator of 100 uncommitted behaviors of which only the last is invocable.
    arbitration-graphs checks every option's invocation every tick (its ``applicableOptions``); ours
    stops at the first invocable option, which here is the last, so ours also evaluates all 100
    invocations before it asks the one command: the same checks.
(b) early exit: the same flat arbitrator with all 100 behaviors invocable. Ours stops after the
    first; arbitration-graphs still checks all 100. Not like for like: it shows what the early exit
    saves, and is labelled so.

Commands are trivial and every behavior's invocation reads the situation, so the figures measure the
arbitration itself. Ours builds a fresh ``Situation`` each tick and keeps the exact trace of every tick
available (it is evaluated lazily from the immutable situation); the column "with trace" also renders
that trace to a dict every tick. The ratio is ours over arbitration-graphs' time (goal: at most 0.5
on the like-for-like rows). Figures go to ``benchmarks/results/tick.json``.

Run: ``python benchmarks/tick.py [--ticks N] [--repeats R]``. A benchmark: it asserts nothing.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import os
import statistics
import sys
import time
from collections.abc import Callable, Sequence
from functools import partial
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from arbitration import (  # noqa: E402
    Behavior,
    Candidate,
    CostArbitrator,
    PriorityArbitrator,
    Situation,
    boolean,
    real,
)
from benchmarks._results import write_results  # noqa: E402

x_var = real("x", low=0.0, high=200.0)
COMMITTED = boolean("committed")
SITUATION = {"x": 50.0, "committed": False}
FLAT = 100
GOAL_RATIO = 0.5
"""Ours at most this fraction of arbitration-graphs' time per tick, on the like-for-like rows."""


def constant(value: int) -> Callable[[Any], int]:
    """A trivial command: the arbitration, not the command, is what is measured."""
    return lambda context: value


def cost_thresholds() -> list[float]:
    """Graph (a): all 10 behaviors of the cost arbitrator invocable at ``x = 50``."""
    return [float(index) for index in range(10)]


def last_only_thresholds() -> list[float]:
    """Graph (b): at ``x = 50`` only the last of the 100 behaviors is invocable (``x > threshold``)."""
    return [float(FLAT + 48 - index) for index in range(FLAT)]


def all_invocable_thresholds() -> list[float]:
    """Graph (b) early exit: every behavior invocable at ``x = 50``."""
    return [float(index % 50) for index in range(FLAT)]


def _numbered(index: int, threshold: float) -> Behavior:
    """Behavior ``B{index}``: invocable above ``threshold``, committed, commanding its index."""
    return Behavior(f"B{index}", invocation=x_var > threshold, commitment=COMMITTED, command=constant(index))


def ours_cost_graph() -> PriorityArbitrator:
    def costs(candidates: Sequence[Candidate], context: Any) -> list[float]:
        return [float(candidate.command) for candidate in candidates]

    urban = CostArbitrator("URBAN_DRIVING", costs, hysteresis=1.0)
    for index, threshold in enumerate(cost_thresholds()):
        urban.add(_numbered(index, threshold), interruptable=True)
    root = PriorityArbitrator("ROOT")
    root.add(urban)
    root.add(Behavior("SafeStop", invocation=True, command=lambda c: -1), fallback=True)
    return root


def ours_flat_graph(thresholds: list[float]) -> PriorityArbitrator:
    root = PriorityArbitrator("ROOT")
    for index, threshold in enumerate(thresholds):
        root.add(_numbered(index, threshold))
    return root


def ours_loop(root: PriorityArbitrator, ticks: int, trace: bool) -> float:
    start = time.perf_counter()
    for step in range(ticks):
        decision = root.tick(Situation(SITUATION), step)
        if trace:
            decision.trace.to_dict()
    return time.perf_counter() - start


_KEEP_ALIVE: list[Any] = []  # Python behaviors must outlive the C++ graph that refers to them


def theirs_builders() -> tuple[Callable[[], Any], Callable[[list[float]], Any]] | None:
    """Builders of graphs (a) and (b) in arbitration-graphs; ``None`` when it is not installed."""
    try:
        import arbitration_graphs as ag
    except ImportError:
        return None

    class Threshold(ag.Behavior):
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

    class CommandCost(ag.CostEstimator):
        def estimate_cost(self, time: Any, environment_model: Any, command: Any, is_active: bool) -> float:
            return float(command)

    def cost_graph() -> Any:
        estimator = CommandCost()
        urban = ag.CostArbitrator("URBAN_DRIVING", estimator)
        for index, threshold in enumerate(cost_thresholds()):
            behavior = Threshold(f"B{index}", threshold, index)
            _KEEP_ALIVE.append(behavior)
            urban.add_option(behavior, ag.CostArbitrator.Option.Flags.INTERRUPTABLE)
        root = ag.PriorityArbitrator("ROOT")
        root.add_option(urban, ag.PriorityArbitrator.Option.Flags.NO_FLAGS)
        stop = Always("SafeStop", 0.0, -1)
        _KEEP_ALIVE.extend([urban, stop, estimator, root])
        root.add_option(stop, ag.PriorityArbitrator.Option.Flags.FALLBACK)
        return root

    def flat_graph(thresholds: list[float]) -> Any:
        root = ag.PriorityArbitrator("ROOT")
        for index, threshold in enumerate(thresholds):
            behavior = Threshold(f"B{index}", threshold, index)
            _KEEP_ALIVE.append(behavior)
            root.add_option(behavior, ag.PriorityArbitrator.Option.Flags.NO_FLAGS)
        _KEEP_ALIVE.append(root)
        return root

    return cost_graph, flat_graph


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


def _agree(ours: PriorityArbitrator, theirs: Any) -> None:
    """Both sides choose the same command on the benchmark's situation (so they do the same job)."""
    mine = ours.tick(Situation(SITUATION), 0).command
    other = theirs.get_command(0.0, dict(SITUATION))
    if mine != other:
        raise RuntimeError(f"the two graphs disagree: ours {mine!r}, arbitration-graphs {other!r}")
    ours.reset()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=15)
    args = parser.parse_args()
    theirs = theirs_builders()
    load_before = os.getloadavg()[0]
    cases: list[tuple[str, str, str, bool, Callable[[], PriorityArbitrator], Callable[[], Any] | None]] = [
        (
            "a",
            "(a) priority over cost(10) + fallback",
            "same: both check 10 invocations, ask and cost 10 commands",
            True,
            ours_cost_graph,
            None if theirs is None else theirs[0],
        ),
        (
            "b",
            "(b) flat priority of 100, only the last invocable",
            "same: both check 100 invocations, ask 1 command",
            True,
            lambda: ours_flat_graph(last_only_thresholds()),
            None if theirs is None else lambda: theirs[1](last_only_thresholds()),
        ),
        (
            "b_early_exit",
            "(b) early exit: flat priority of 100, all invocable",
            "not the same: ours checks 1 invocation, theirs 100",
            False,
            lambda: ours_flat_graph(all_invocable_thresholds()),
            None if theirs is None else lambda: theirs[1](all_invocable_thresholds()),
        ),
    ]
    print(f"{'graph':55} {'ours us':>9} {'with trace':>11} {'arb.-graphs us':>15} {'ours/theirs':>12}")
    rows: list[dict[str, Any]] = []
    for key, label, checks, like_for_like, build_ours, build_theirs in cases:
        root = build_ours()
        loops: dict[str, Callable[[int], float]] = {
            "lean": partial(ours_loop, root, trace=False),
            "traced": partial(ours_loop, root, trace=True),
        }
        if build_theirs is not None:
            other_root = build_theirs()
            _agree(root, other_root)
            loops["theirs"] = partial(theirs_loop, other_root)
        result = medians_us(loops, args.ticks, args.repeats)
        lean, traced = result["lean"], result["traced"]
        other = result.get("theirs")
        row: dict[str, Any] = {
            "key": key,
            "label": label,
            "checks": checks,
            "like_for_like": like_for_like,
            "ours_us": lean,
            "ours_with_trace_us": traced,
            "theirs_us": other,
            "ratio": None if other is None else lean / other,
        }
        rows.append(row)
        if other is None:
            print(f"{label:55} {lean:9.2f} {traced:11.2f} {'not installed':>15} {'-':>12}")
        else:
            print(f"{label:55} {lean:9.2f} {traced:11.2f} {other:15.2f} {lean / other:11.2f}x  ({checks})")
    try:
        version = importlib.metadata.version("arbitration-graphs")
    except importlib.metadata.PackageNotFoundError:
        version = None
    held = [row["ratio"] <= GOAL_RATIO for row in rows if row["like_for_like"] and row["ratio"] is not None]
    if held:
        verdict = "holds" if all(held) else "does not hold"
        print(f"goal (ours at most {GOAL_RATIO}x their time on (a) and (b), same checks): {verdict}")
    path = write_results(
        "tick",
        {
            "ticks": args.ticks,
            "repeats": args.repeats,
            "arbitration_graphs_version": version,
            "goal_ratio": GOAL_RATIO,
            "rows": rows,
            "load_average": [load_before, os.getloadavg()[0]],
        },
    )
    print(f"figures written to {path.relative_to(REPO)}")


if __name__ == "__main__":
    main()
