"""Median nanoseconds per evaluation of arithmetic atoms: the float-filtered fast path against the exact
reference (Fractions) and against a plain double evaluation, interleaved in one run.

The runtime's semantics is the exact one (``arbitration.conditions``); the plain double evaluation is
what the runtime did before and is shown only as the floor the filter is measured against. Situations
are random doubles far from and next to the atoms' boundaries (nextafter neighbours of the value the
atom compares with), so the figures show both the common path and the exact fallback.

Run: ``python benchmarks/exact_atoms.py [--evaluations N] [--repeats R]``.
"""

from __future__ import annotations

import argparse
import math
import random
import statistics
import sys
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from arbitration import real
from arbitration.conditions import (
    Condition,
    compile_condition,
    evaluate_term,
    evaluate_unchecked,
)
from benchmarks._results import write_results

GAP, SPEED, OTHER = real("lead.distance"), real("ego.velocity"), real("other.velocity")
# Each atom beside the same expression as a Python lambda in doubles (what the runtime compiled before).
ATOMS: dict[str, tuple[Condition, str]] = {
    "safe distance 0.1*v*v": (
        GAP >= 0.1 * SPEED * SPEED,
        "v['lead.distance'] >= 0.1 * v['ego.velocity'] * v['ego.velocity']",
    ),
    "RSS-like polynomial": (
        GAP >= SPEED * 1.0 + 1.75 + (SPEED + 3.5) * (SPEED + 3.5) * 0.125 - OTHER * OTHER * 0.0625,
        "v['lead.distance'] >= v['ego.velocity'] * 1.0 + 1.75 + (v['ego.velocity'] + 3.5)"
        " * (v['ego.velocity'] + 3.5) * 0.125 - v['other.velocity'] * v['other.velocity'] * 0.0625",
    ),
    "sum of three": (
        GAP + SPEED + OTHER < 100.0,
        "v['lead.distance'] + v['ego.velocity'] + v['other.velocity'] < 100.0",
    ),
}


def _situations(atom: Condition, near: bool, count: int, rng: random.Random) -> list[dict[str, float]]:
    found = []
    left = atom.left  # type: ignore[attr-defined]
    for _ in range(count):
        values = {"lead.distance": rng.uniform(0, 200), "ego.velocity": rng.uniform(0, 40)}
        values["other.velocity"] = rng.uniform(0, 40)
        if near:
            right = atom.right  # type: ignore[attr-defined]
            boundary = evaluate_term(right - left + GAP, values, exact=False)
            assert isinstance(boundary, float)
            for _ in range(rng.randint(0, 2)):
                boundary = math.nextafter(boundary, rng.choice([math.inf, -math.inf]))
            values["lead.distance"] = boundary
        found.append(values)
    return found


def _loop(function: Callable[[Mapping[str, Any]], bool], situations: list[dict[str, float]]) -> float:
    start = time.perf_counter()
    for values in situations:
        function(values)
    return (time.perf_counter() - start) / len(situations) * 1e9


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--evaluations", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=15)
    args = parser.parse_args()
    rng = random.Random(0)
    figures: dict[str, Any] = {"evaluations": args.evaluations, "repeats": args.repeats, "atoms": {}}
    print(
        f"{'atom':24} {'situations':>11} {'filtered ns':>12} {'exact ns':>9} {'doubles ns':>11} "
        f"{'exact/filtered':>15} {'filtered/doubles':>17}"
    )
    for label, (atom, doubles) in ATOMS.items():
        for near in (False, True):
            situations = _situations(atom, near, args.evaluations, rng)

            def exact(values: Mapping[str, Any], condition: Condition = atom) -> bool:
                return evaluate_unchecked(condition, values)

            sides: dict[str, Callable[[Mapping[str, Any]], bool]] = {
                "filtered": compile_condition(atom),
                "exact": exact,
                "doubles": eval(f"lambda v: {doubles}"),
            }
            samples: dict[str, list[float]] = {name: [] for name in sides}
            for _ in range(args.repeats):
                for name, function in sides.items():
                    samples[name].append(_loop(function, situations))
            medians = {name: statistics.median(values) for name, values in samples.items()}
            where = "at boundary" if near else "anywhere"
            print(
                f"{label:24} {where:>11} {medians['filtered']:12.0f} {medians['exact']:9.0f} "
                f"{medians['doubles']:11.0f} {medians['exact'] / medians['filtered']:14.1f}x "
                f"{medians['filtered'] / medians['doubles']:16.2f}x"
            )
            figures["atoms"][f"{label} ({where})"] = medians
    write_results("exact_atoms", figures)


if __name__ == "__main__":
    main()
