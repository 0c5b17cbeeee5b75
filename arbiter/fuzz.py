"""``arbiter fuzz``: a property campaign of generated traffic under a graph, stored in SQLite.

Runs ``--examples N`` seeded scenarios of the default ODD under ``--graph`` on ``--workers K`` local
processes, or on a Dask cluster with ``--scheduler tcp://HOST:PORT``; every finished run is committed
to ``--db`` at once, so the same command resumes a killed campaign. Prints the summary: failures
per property, failure rate per ODD cell with its Clopper-Pearson 95% interval, the worst runs with
their replay commands. Exit code 0 when every property held in every run, 1 when any failed, 2 for
bad options, 130 when interrupted (the runs finished so far stay in the database).

With ``--baseline MODULE:ATTR`` the same seeded scenarios run under both graphs instead, and the
command lists where their verdicts or behavior sequences differ; each difference is shrunk and kept
as a corpus entry under ``--keep DIR`` (replay it with ``arbiter replay``). Exit code 1 when a
property the baseline kept fails under the graph, else 0. A plain campaign given ``--keep DIR``
shrinks each failing property's first run the same way and keeps it there.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from arbiter.cli import add_command
from arbiter.errors import UsageError
from arbiter.simulate import DEFAULT_GRAPH

__all__ = ["DEFAULT_DB", "DEFAULT_KEEP", "register", "run"]

DEFAULT_DB = Path("artifacts") / "campaign.sqlite"
"""Where a campaign is stored unless ``--db`` says otherwise (git ignores ``artifacts/``)."""

DEFAULT_KEEP = Path("artifacts") / "differences"
"""Where ``--baseline`` keeps its shrunk differences unless ``--keep`` says otherwise; a plain campaign
shrinks and keeps failures only when ``--keep`` is given."""


def register(subparsers: Any) -> None:
    """Add the ``fuzz`` sub-command."""
    parser = add_command(
        subparsers, "fuzz", help="run a property campaign of generated traffic", doc=__doc__, run=run
    )
    parser.add_argument(
        "--graph", default=DEFAULT_GRAPH, metavar="MODULE:ATTR", help=f"default: {DEFAULT_GRAPH}"
    )
    parser.add_argument("--examples", type=int, default=50, metavar="N", help="runs (default 50)")
    parser.add_argument("--seed", type=int, default=0, metavar="S", help="base seed (default 0)")
    parser.add_argument("--duration", type=float, default=None, metavar="S", help="simulated seconds per run")
    parser.add_argument(
        "--workers", type=int, default=1, metavar="K", help="local worker processes (default 1)"
    )
    parser.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT", help="a Dask scheduler")
    parser.add_argument("--batch", type=int, default=4, metavar="B", help="runs per task (default 4)")
    parser.add_argument(
        "--db", type=Path, default=DEFAULT_DB, metavar="FILE.sqlite", help=f"default {DEFAULT_DB}"
    )
    parser.add_argument(
        "--baseline",
        default=None,
        metavar="MODULE:ATTR",
        help="compare with this graph on the same scenarios",
    )
    parser.add_argument(
        "--keep",
        type=Path,
        default=None,
        metavar="DIR",
        help=f"shrink each property's first failure (or difference) and keep it here"
        f" (with --baseline default {DEFAULT_KEEP})",
    )
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def _check(args: argparse.Namespace) -> None:
    if args.examples < 0:
        raise UsageError(f"--examples must be >= 0, got {args.examples}")
    if args.workers < 1 or args.batch < 1:
        raise UsageError(f"--workers and --batch must be >= 1, got {args.workers} and {args.batch}")
    if args.seed < 0:
        raise UsageError(f"--seed must be >= 0, got {args.seed}")
    if args.duration is not None and not (math.isfinite(args.duration) and args.duration > 0):
        raise UsageError(f"--duration must be finite and > 0, got {args.duration}")
    folder = args.db.parent
    if not folder.is_dir():
        raise UsageError(f"--db {args.db}: no directory {folder}")


def run(args: argparse.Namespace) -> int:
    """Run the campaign; see the module docstring for the exit codes."""
    from arbiter.simulate import load_experiment
    from property_tests import DEFAULT_ODD
    from property_tests.campaign import CampaignError, run_campaign

    try:
        if args.db == DEFAULT_DB:
            DEFAULT_DB.parent.mkdir(exist_ok=True)
        _check(args)
        load_experiment(args.graph)
        if args.baseline is not None:
            load_experiment(args.baseline)
    except UsageError as error:
        print(f"arbiter fuzz: {error}")
        return 2
    if args.baseline is not None:
        return _against_baseline(args)
    if args.keep is not None and not _made(args.keep):
        return 2  # checked before the run, so a bad --keep loses no campaign
    try:
        summary = run_campaign(
            args.graph,
            load_experiment,
            args.examples,
            args.db,
            seed=args.seed,
            duration=args.duration,
            workers=args.workers,
            scheduler=args.scheduler,
            batch=args.batch,
            progress=not args.quiet,
        )
    except CampaignError as error:
        print(f"arbiter fuzz: {error}")
        return 2
    print(summary.table(args.graph, DEFAULT_ODD))
    print(f"  database: {args.db}")
    if args.keep is not None and summary.failed:
        for path in _kept_failures(args):
            print(f"  kept {path}  (arbiter replay {path})")
    return 1 if summary.failed else 0


def _made(folder: Path) -> bool:
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        print(f"arbiter fuzz: --keep {folder}: {error.strerror or error}")
        return False
    return True


def _kept_failures(args: argparse.Namespace) -> list[Path]:
    """Each failing property's first run of the campaign, shrunk and kept under ``--keep``."""
    from arbiter.simulate import load_experiment
    from property_tests import DEFAULT_ODD
    from property_tests.campaign import read_records
    from property_tests.shrink import keep_failures

    duration = DEFAULT_ODD.duration if args.duration is None else args.duration
    records = [r for r in read_records(args.db) if r.infrastructure is None]
    return keep_failures(records, args.graph, load_experiment, DEFAULT_ODD, duration, args.keep)


def _against_baseline(args: argparse.Namespace) -> int:
    """``--baseline``: the same scenarios under both graphs; differences shrunk and kept."""
    from tqdm import tqdm

    from arbiter.simulate import load_experiment
    from property_tests.baseline import run_baseline

    if args.scheduler is not None or args.workers != 1:
        print("arbiter fuzz: --baseline runs in this process; drop --workers and --scheduler")
        return 2
    keep = DEFAULT_KEEP if args.keep is None else args.keep
    if not _made(keep):
        return 2
    report = run_baseline(
        args.graph,
        args.baseline,
        load_experiment,
        args.examples,
        seed=args.seed,
        duration=args.duration,
        keep=keep,
        progress=lambda seeds: tqdm(seeds, disable=args.quiet, unit="run", desc="baseline", leave=False),
    )
    print(report.table())
    return 1 if report.regressed else 0
