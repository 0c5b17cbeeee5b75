"""Campaign throughput: generated-scenario runs per minute on 1 and 2 worker processes.

Each run is a seeded scenario of the default ODD, 20 s simulated under the full
``automated_driving()`` graph, judged by every property, its coverage recorded and stored in SQLite:
exactly what ``arbiter fuzz`` does, including starting the worker processes (each pays its imports
once per campaign, not per run). Both pool sizes run the same seeds. Run
``python benchmarks/campaign.py [--runs N]``; the last line reads
``campaign: N runs per minute per core, speed-up S on 2 workers``. The 1-minute load average before
and after is recorded beside the figures (other processes share the machine). A benchmark: it
asserts nothing.
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from arbiter.simulate import load_experiment  # noqa: E402
from benchmarks._results import write_results  # noqa: E402
from property_tests.campaign import run_campaign  # noqa: E402

GRAPH = "behaviors.graphs:automated_driving"
GOAL_PER_CORE = 200.0
"""Generated-scenario runs per minute on one worker the campaign is meant to reach."""
GOAL_SPEEDUP = 1.8
"""Speed-up on 2 workers it is meant to keep."""


def runs_per_minute(runs: int, workers: int, seed: int) -> tuple[float, float]:
    """Stored runs per wall minute of a fresh campaign of ``runs`` runs on ``workers`` processes, and
    per CPU minute of this process and its workers together (the cross-check less moved by other
    processes on a shared machine; the workers' time counts once the pool has shut down)."""
    with tempfile.TemporaryDirectory() as folder:
        db = Path(folder) / "bench.sqlite"
        started, cpu = time.perf_counter(), _cpu()
        summary = run_campaign(
            GRAPH, load_experiment, runs, db, seed=seed, workers=workers, batch=2, progress=False
        )
        elapsed, used = time.perf_counter() - started, _cpu() - cpu
    return 60.0 * summary.runs / elapsed, 60.0 * summary.runs / used


def _cpu() -> float:
    """CPU seconds of this process and of its children that have ended."""
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + children.ru_utime + children.ru_stime


def readme_markdown(figures: dict[str, Any]) -> str:
    """The README table of these figures (``benchmarks/readme.py`` calls it)."""
    from benchmarks.readme import machine_line, number, table

    one, two, speedup = figures["one_worker"], figures["two_workers"], figures["speedup"]

    def verdict(holds: bool) -> str:
        return "holds" if holds else "does not hold"

    one_cpu, two_cpu = figures.get("one_worker_cpu"), figures.get("two_workers_cpu")
    rows = [
        ["1 worker", number(one), number(one_cpu), f"{GOAL_PER_CORE:g}", verdict(one >= GOAL_PER_CORE)],
        ["2 workers", number(two), number(two_cpu), "", ""],
        ["2-worker speed-up", f"{speedup:.2f}x", "", f"{GOAL_SPEEDUP:g}x", verdict(speedup >= GOAL_SPEEDUP)],
    ]
    header = ["campaign, full graph", "runs per wall minute", "per CPU minute", "goal (at least)", "verdict"]
    lines = [
        table(header, rows, [False, True, True, False, False]),
        "",
        f"{figures['runs']} generated runs of {figures['seconds_simulated']:g} simulated seconds each, "
        "every property judged, coverage recorded, stored in SQLite; worker start-up included. "
        "Per CPU minute: of the benchmark and its workers together.",
        "",
        machine_line(figures),
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=24, help="runs per measurement (default 24)")
    parser.add_argument("--seed", type=int, default=1, help="base seed (default 1)")
    args = parser.parse_args(argv)
    load_before = os.getloadavg()[0]
    one, one_cpu = runs_per_minute(args.runs, 1, args.seed)
    two, two_cpu = runs_per_minute(args.runs, 2, args.seed)
    speedup = two / one
    print(f"1 worker : {one:7.1f} runs per minute ({one_cpu:.1f} per CPU minute)")
    print(f"2 workers: {two:7.1f} runs per minute ({os.cpu_count()} cores; {two_cpu:.1f} per CPU minute)")
    write_results(
        "campaign",
        {
            "runs": args.runs,
            "seconds_simulated": 20.0,
            "one_worker": one,
            "two_workers": two,
            "speedup": speedup,
            "one_worker_cpu": one_cpu,
            "two_workers_cpu": two_cpu,
            "load_average": [load_before, os.getloadavg()[0]],
        },
    )
    print(f"campaign: {one:.0f} runs per minute per core, speed-up {speedup:.2f} on 2 workers")
    return 0


if __name__ == "__main__":
    sys.exit(main())
