"""Time the verifier: the standard check (no undefined state, also robust, fallback reachability, no dead
behavior) on synthetic graphs of 100 and 1,000 leaves over several seeds and two generator shapes (3-5
and 1-2 linear atoms per leaf), median and worst per size and shape; the example graphs; the bounded
properties at k = 3, 5, 8 on a 30-leaf graph. Prints figures and writes them to results/verify.json.

Every graph of a size gets the same check with the same budget, so the seeds and shapes are compared like
for like; the worst seed is what the goals (100 leaves < 1 s, 1,000 leaves < 30 s) are about.

Run: ``python benchmarks/verify.py [--sizes 100 1000] [--seeds 0 1 2] [--shapes 3-5 1-2]``
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections import Counter
from typing import Any

from _results import write_results  # benchmarks/ is on the path when this file runs as a script

from arbitration import CostArbitrator, iter_options
from arbitration.graph import leaves
from verification import bounded, check
from verification.examples import EXAMPLES, synthetic

GOALS_S = {100: 1.0, 1000: 30.0}
BUDGET_S = 600.0


def _examples() -> dict[str, Any]:
    print("example graphs (standard check with invariants, bounded at k = 3):")
    figures: dict[str, Any] = {}
    for name, build in EXAMPLES.items():
        example = build()
        started = time.perf_counter()
        report = check(example.root, example.domain, invariants=example.invariants, steps=example.steps)
        seconds = time.perf_counter() - started
        statuses = Counter(r.status for r in report.results)
        reproduced = all(c.reproduced for c in report.counterexamples())
        print(
            f"  {name:<20} {seconds:7.3f} s  {dict(statuses)}  "
            f"counterexamples reproduced: {'all' if reproduced else 'NOT ALL'}"
        )
        figures[name] = {"seconds": round(seconds, 4), "statuses": dict(statuses), "reproduced": reproduced}
    return figures


def _shape(text: str) -> tuple[int, int]:
    low, _, high = text.partition("-")
    return int(low), int(high or low)


def _synthetic(size: int, seed: int, atoms: tuple[int, int]) -> dict[str, Any]:
    root, domain = synthetic(size, seed=seed, atoms=atoms)
    started, cpu = time.perf_counter(), time.process_time()
    report = check(root, domain, timeout_s=BUDGET_S, k=None)
    seconds, cpu = time.perf_counter() - started, time.process_time() - cpu
    properties = {r.name: {"status": r.status, "seconds": round(r.seconds, 4)} for r in report.results}
    dead = report.result("no_dead_behavior").details
    print(
        f"  {len(leaves(root)):>5} leaves, {atoms[0]}-{atoms[1]} atoms, seed {seed}: {seconds:8.3f} s "
        f"(cpu {cpu:.3f} s)  "
        + ", ".join(f"{name} {p['status']} {p['seconds']:.2f} s" for name, p in properties.items())
        + f"  ({len(dead.get('dead', []))} dead, {len(dead.get('undecided', []))} undecided)"
    )
    return {"seed": seed, "seconds": round(seconds, 4), "cpu_s": round(cpu, 4), "properties": properties}


def _bounded(seed: int) -> dict[str, Any]:
    root, domain = synthetic(30, seed=seed, interruptable_top=False)
    while not any(isinstance(o, CostArbitrator) and len(o.options) > 1 for o in iter_options(root)):
        seed += 1
        root, domain = synthetic(30, seed=seed, interruptable_top=False)
    steps = {name: 0.5 for name in domain.variables}
    print(
        f"bounded properties on a synthetic graph of {len(leaves(root))} leaves with a cost arbitrator "
        f"(seed {seed}, steps 0.5 per tick):"
    )
    figures: dict[str, Any] = {}
    for k in (3, 5, 8):
        for induction in (False, True):
            started = time.perf_counter()
            results = bounded(root, domain, k, steps=steps, induction=induction)
            seconds = time.perf_counter() - started
            parts = []
            for result in results:
                scope = ""
                if result.counterexample is not None:
                    scope = " (replayed)" if result.counterexample.reproduced else " (NOT REPRODUCED)"
                parts.append(f"{result.name.removeprefix('bounded ')}={result.status}{scope}")
            mode = "k ticks + k-induction" if induction else "k ticks only        "
            print(f"  k = {k}, {mode}: {seconds:7.3f} s  " + ", ".join(parts))
            figures[f"k={k}{' induction' if induction else ''}"] = round(seconds, 4)
    return figures


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--sizes", type=int, nargs="*", default=[100, 1000])
    parser.add_argument("--seeds", type=int, nargs="*", default=[0, 1, 2])
    parser.add_argument("--shapes", nargs="*", default=["3-5", "1-2"], help="atoms per leaf, LOW-HIGH")
    parser.add_argument("--no-examples", action="store_true")
    parser.add_argument("--no-bounded", action="store_true")
    args = parser.parse_args()
    figures: dict[str, Any] = {"budget_s_per_property": BUDGET_S, "goals_s": GOALS_S}
    if not args.no_examples:
        figures["examples"] = _examples()
    print("standard check on synthetic graphs (budget per property", f"{BUDGET_S:g} s):")
    synthetic_figures: dict[str, Any] = {}
    # Seeds run innermost and shapes alternate per size, so load on the machine spreads over both shapes.
    # Wall time is what the goals are about; processor time is printed beside it because on a shared
    # machine the wall time also counts the other processes.
    for size in args.sizes:
        for shape in args.shapes:
            atoms = _shape(shape)
            runs = [_synthetic(size, seed, atoms) for seed in args.seeds]
            times = [run["seconds"] for run in runs]
            cpus = [run["cpu_s"] for run in runs]
            worst = max(times)
            goal = GOALS_S.get(size)
            verdict = (
                ""
                if goal is None
                else f" (goal < {goal:g} s at the worst seed: {'met' if worst < goal else 'missed'})"
            )
            median = statistics.median(times)
            print(f"  => {size} leaves, {shape} atoms: median {median:.3f} s, worst {worst:.3f} s{verdict}")
            synthetic_figures[f"{size} leaves, {shape} atoms"] = {
                "leaves": size,
                "atoms": shape,
                "median_s": round(statistics.median(times), 4),
                "worst_s": round(worst, 4),
                "median_cpu_s": round(statistics.median(cpus), 4),
                "worst_cpu_s": round(max(cpus), 4),
                "goal_s": goal,
                "runs": runs,
            }
            figures["synthetic"] = synthetic_figures
            write_results("verify", figures)  # after every group, so an interrupted run keeps its figures
    figures["synthetic"] = synthetic_figures
    if not args.no_bounded:
        figures["bounded"] = _bounded(args.seeds[0])
    path = write_results("verify", figures)
    print(f"figures written to {path}")


if __name__ == "__main__":
    main()
