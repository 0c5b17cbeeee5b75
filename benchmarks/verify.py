"""Time the verifier: the standard check on the example graphs and on synthetic graphs of 100 and 1,000
leaves, and the bounded properties at k = 3, 5, 8 on a 30-leaf graph. Prints figures; not a test.

Run: ``.venv/bin/python benchmarks/verify.py [--sizes 100 1000] [--seeds 0]``
"""

from __future__ import annotations

import argparse
import time
from collections import Counter

from arbitration import CostArbitrator, iter_options
from arbitration.graph import leaves
from verification import bounded, check
from verification.examples import EXAMPLES, synthetic

GOALS_S = {100: 1.0, 1000: 30.0}
BUDGET_S = 600.0


def _examples() -> None:
    print("example graphs (standard check with invariants, bounded at k = 3):")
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


def _synthetic(size: int, seed: int) -> None:
    root, domain = synthetic(size, seed=seed)
    started = time.perf_counter()
    report = check(root, domain, timeout_s=BUDGET_S, k=None)
    seconds = time.perf_counter() - started
    goal = GOALS_S.get(size)
    verdict = "" if goal is None else f" (goal < {goal:g} s: {'met' if seconds < goal else 'missed'})"
    print(f"synthetic graph, {len(leaves(root))} leaves, seed {seed}: check {seconds:.3f} s{verdict}")
    for result in report.results:
        extra = ""
        if result.name == "no_dead_behavior":
            extra = f", {len(result.details.get('dead', []))} dead"
        print(f"    {result.name:<28} {result.status:<15} {result.seconds:8.3f} s{extra}")


def _bounded(seed: int) -> None:
    root, domain = synthetic(30, seed=seed, interruptable_top=False)
    while not any(isinstance(o, CostArbitrator) and len(o.options) > 1 for o in iter_options(root)):
        seed += 1
        root, domain = synthetic(30, seed=seed, interruptable_top=False)
    steps = {name: 0.5 for name in domain.variables}
    print(
        f"bounded properties on a synthetic graph of {len(leaves(root))} leaves with a cost arbitrator "
        f"(seed {seed}, steps 0.5 per tick):"
    )
    for k in (3, 5, 8):
        for induction in (False, True):
            started = time.perf_counter()
            results = bounded(root, domain, k, steps=steps, induction=induction)
            seconds = time.perf_counter() - started
            parts = []
            for result in results:
                scope = " all ticks" if result.details.get("unbounded") else ""
                if result.counterexample is not None:
                    scope = " (replayed)" if result.counterexample.reproduced else " (NOT REPRODUCED)"
                parts.append(f"{result.name.removeprefix('bounded ')}={result.status}{scope}")
            mode = "k ticks + k-induction" if induction else "k ticks only        "
            print(f"  k = {k}, {mode}: {seconds:7.3f} s  " + ", ".join(parts))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--sizes", type=int, nargs="*", default=[100, 1000])
    parser.add_argument("--seeds", type=int, nargs="*", default=[0])
    parser.add_argument("--no-examples", action="store_true")
    parser.add_argument("--no-bounded", action="store_true")
    args = parser.parse_args()
    if not args.no_examples:
        _examples()
    for size in args.sizes:
        for seed in args.seeds:
            _synthetic(size, seed)
    if not args.no_bounded:
        _bounded(args.seeds[0])


if __name__ == "__main__":
    main()
