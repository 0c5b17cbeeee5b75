"""Campaign throughput: generated-scenario runs per minute on 1 and 2 worker processes.

Each run is a seeded scenario of the default ODD, 20 s simulated under the full
``automated_driving()`` graph, judged by every property, its coverage recorded and stored in SQLite:
exactly what ``arbiter fuzz`` does, including starting the worker processes (each pays its imports
once per campaign, not per run). Both pool sizes run the same seeds. Run
``python benchmarks/campaign.py [--runs N]``; the last line reads
``campaign: N runs per minute per core, speed-up S on 2 workers``. A benchmark: it asserts nothing.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from arbiter.simulate import load_experiment  # noqa: E402
from benchmarks._results import write_results  # noqa: E402
from property_tests.campaign import run_campaign  # noqa: E402

GRAPH = "behaviors.graphs:automated_driving"


def runs_per_minute(runs: int, workers: int, seed: int) -> float:
    """Stored runs per wall minute of a fresh campaign of ``runs`` runs on ``workers`` processes."""
    with tempfile.TemporaryDirectory() as folder:
        db = Path(folder) / "bench.sqlite"
        started = time.perf_counter()
        summary = run_campaign(
            GRAPH, load_experiment, runs, db, seed=seed, workers=workers, batch=2, progress=False
        )
        elapsed = time.perf_counter() - started
    return 60.0 * summary.runs / elapsed


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=24, help="runs per measurement (default 24)")
    parser.add_argument("--seed", type=int, default=1, help="base seed (default 1)")
    args = parser.parse_args(argv)
    one = runs_per_minute(args.runs, 1, args.seed)
    two = runs_per_minute(args.runs, 2, args.seed)
    speedup = two / one
    print(f"1 worker : {one:7.1f} runs per minute")
    print(f"2 workers: {two:7.1f} runs per minute ({os.cpu_count()} cores)")
    write_results(
        "campaign",
        {
            "runs": args.runs,
            "seconds_simulated": 20.0,
            "one_worker": one,
            "two_workers": two,
            "speedup": speedup,
        },
    )
    print(f"campaign: {one:.0f} runs per minute per core, speed-up {speedup:.2f} on 2 workers")
    return 0


if __name__ == "__main__":
    sys.exit(main())
