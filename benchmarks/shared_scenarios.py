"""``automated_driving()`` on every shared CommonRoad file with a planning problem, traffic replayed.

Prints a Markdown table: outcome, whether the goal was reached, collision, minimum TTC to the object
ahead, the behaviors used and the wall time; the same rows go to
``benchmarks/results/shared_scenarios.json``, from which ``benchmarks/readme.py`` renders the README's
table. Run: ``python benchmarks/shared_scenarios.py [DIR]``.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from behaviors.graphs import automated_driving, situation  # noqa: E402
from benchmarks._results import write_results  # noqa: E402
from benchmarks.readme import shared_scenarios_table  # noqa: E402
from scenario_library.commonroad import ScenarioFormatError, read  # noqa: E402
from simulation.closed_loop import simulate  # noqa: E402

DEFAULT_DIR = REPO / "tests" / "data" / "commonroad"


def run_file(path: Path) -> dict[str, Any] | None:
    """One row: the run's outcome and metrics; ``None`` for a file without a planning problem."""
    try:
        scenario = read(path)
    except ScenarioFormatError as error:
        return {"file": path.name, "unreadable": str(error)}
    if not scenario.planning_problems:
        return None
    started = time.perf_counter()
    result = simulate(scenario, automated_driving(), situation)
    wall = time.perf_counter() - started
    ttc = min((tick.metrics.ttc for tick in result.ticks), default=math.inf)
    collision = next((tick.t for tick in result.ticks if tick.metrics.collision), None)
    return {
        "file": path.name,
        "outcome": result.outcome,
        "goal_reached": result.outcome == "goal",
        "collision_at": collision,
        "min_ttc": ttc if math.isfinite(ttc) else None,
        "behaviors": sorted(set(result.behaviors()) - {""}),
        "wall": wall,
    }


def main() -> None:
    folder = Path(sys.argv[1]) if len(sys.argv) > 1 else DEFAULT_DIR
    rows = [row for path in sorted(folder.glob("*.xml")) if (row := run_file(path)) is not None]
    print(shared_scenarios_table(rows))
    try:
        where = str(folder.resolve().relative_to(REPO))
    except ValueError:
        where = str(folder)
    path = write_results("shared_scenarios", {"folder": where, "rows": rows})
    print(f"figures written to {path.relative_to(REPO)}")


if __name__ == "__main__":
    main()
