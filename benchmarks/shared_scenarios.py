"""``automated_driving()`` on every shared CommonRoad file with a planning problem, traffic replayed.

Prints a Markdown table: outcome, whether the goal was reached, collision, minimum TTC to the object
ahead, the behaviors used and the wall time. Run: ``python benchmarks/shared_scenarios.py [DIR]``.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

from behaviors.graphs import automated_driving, situation
from scenario_library.commonroad import ScenarioFormatError, read
from simulation.closed_loop import simulate

DEFAULT_DIR = Path(__file__).resolve().parents[1] / "tests" / "data" / "commonroad"


def main() -> None:
    folder = Path(sys.argv[1]) if len(sys.argv) > 1 else DEFAULT_DIR
    print("| file | outcome | goal reached | collision | min TTC (s) | behaviors | wall (s) |")
    print("| --- | --- | --- | --- | ---: | --- | ---: |")
    for path in sorted(folder.glob("*.xml")):
        try:
            scenario = read(path)
        except ScenarioFormatError as error:
            print(f"| {path.name} | unreadable: {error} | | | | | |")
            continue
        if not scenario.planning_problems:
            continue
        started = time.perf_counter()
        result = simulate(scenario, automated_driving(), situation)
        wall = time.perf_counter() - started
        ttc = min((tick.metrics.ttc for tick in result.ticks), default=math.inf)
        collision = next((tick.t for tick in result.ticks if tick.metrics.collision), None)
        used = ", ".join(sorted(set(result.behaviors())))
        print(
            f"| {path.name} | {result.outcome} | {'yes' if result.outcome == 'goal' else 'no'} | "
            f"{'no' if collision is None else f'at {collision:.1f} s'} | "
            f"{'-' if not math.isfinite(ttc) else f'{ttc:.2f}'} | {used} | {wall:.1f} |"
        )


if __name__ == "__main__":
    main()
