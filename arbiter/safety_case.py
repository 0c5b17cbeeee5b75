"""``arbiter safety-case``: collect the evidence of a graph and write its safety-case report.

Proves the graph's properties with Z3, runs the built-in scenarios (all, or each ``--scenario
NAME``), every CommonRoad file given as ``--scenario FILE.xml`` (a path: it contains a separator or
ends in .xml; its sha256 goes into the bundle, so a changed file marks its evidence stale) and a
property campaign of ``--examples N`` generated scenarios (each replayed for its decision sequence;
raise N for a real assessment), then writes the report into ``-o OUT_DIR`` as ``arbiter report``
does, with the bundle as evidence.json. Progress goes to stderr with the elapsed time. Exit codes as
``arbiter report``: 0 top goal supported, 1 not, 2 bad input.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path
from typing import Any

from arbiter.cli import add_command
from arbiter.errors import UsageError
from arbiter.simulate import DEFAULT_GRAPH

__all__ = ["DEFAULT_EXAMPLES", "register", "run"]

DEFAULT_EXAMPLES = 32


def register(subparsers: Any) -> None:
    """Add the ``safety-case`` sub-command."""
    parser = add_command(
        subparsers,
        "safety-case",
        help="collect evidence (proofs, scenarios, campaign) and write the safety-case report",
        doc=__doc__,
        run=run,
    )
    parser.add_argument(
        "--graph", default=DEFAULT_GRAPH, metavar="MODULE:ATTR", help=f"default: {DEFAULT_GRAPH}"
    )
    parser.add_argument(
        "--examples",
        type=int,
        default=DEFAULT_EXAMPLES,
        metavar="N",
        help=f"campaign runs ({DEFAULT_EXAMPLES})",
    )
    parser.add_argument(
        "--scenario",
        action="append",
        default=None,
        metavar="NAME|FILE.xml",
        help="a built-in scenario or a CommonRoad file (repeatable; all built-ins when no NAME is given)",
    )
    parser.add_argument("--duration", type=float, default=None, metavar="S", help="simulated seconds per run")
    parser.add_argument("--seed", type=int, default=0, metavar="S", help="base seed (default 0)")
    parser.add_argument("--timeout", type=float, default=30.0, metavar="S", help="Z3 budget per property")
    parser.add_argument("-o", "--out", type=Path, required=True, metavar="OUT_DIR", help="output directory")


def _readable(path: Path) -> None:
    """Read a scenario file before the long steps start, so a broken one fails at once."""
    from scenario_library.commonroad import read
    from scenario_library.errors import ScenarioLibraryError

    try:
        read(path)
    except (ScenarioLibraryError, OSError) as error:
        raise UsageError(f"--scenario {path}: {error}") from None


def _check(args: argparse.Namespace) -> tuple[list[str] | None, list[Path]]:
    """The options, checked; the built-in scenarios to run (``None``: all) and the files."""
    from arbiter.simulate import scenario_source

    if args.examples < 0:
        raise UsageError(f"--examples must be >= 0, got {args.examples}")
    if args.duration is not None and not (math.isfinite(args.duration) and args.duration > 0):
        raise UsageError(f"--duration must be finite and > 0, got {args.duration}")
    if not (math.isfinite(args.timeout) and args.timeout > 0):
        raise UsageError(f"--timeout must be finite and > 0, got {args.timeout}")
    names: list[str] = []
    files: list[Path] = []
    for spec in args.scenario or ():
        try:
            kind, path = scenario_source(spec, None)
        except UsageError as error:
            raise UsageError(f"--scenario {spec}: {str(error).removeprefix('SCENARIO: ')}") from None
        if kind == "file":
            _readable(path)
            files.append(path)
        else:
            names.append(spec)
    return names or None, files


def run(args: argparse.Namespace) -> int:
    """Collect, then write the report."""
    from arbiter.report import write
    from arbiter.simulate import load_experiment
    from reports.evidence import EvidenceError, collect
    from reports.render import RenderError

    start = time.perf_counter()

    def say(step: str) -> None:
        print(f"  [{time.perf_counter() - start:6.1f} s] {step}", file=sys.stderr, flush=True)

    try:
        names, files = _check(args)
        load_experiment(args.graph)
        print(f"arbiter safety-case: collecting evidence for {args.graph}", file=sys.stderr)
        evidence = collect(
            args.graph,
            load_experiment,
            scenarios=names,
            files=files,
            examples=args.examples,
            duration=args.duration,
            seed=args.seed,
            timeout_s=args.timeout,
            progress=say,
        )
        say("writing the report")
        code = write(evidence, args.out)
        say("done")
        return code
    except (EvidenceError, RenderError, UsageError) as error:
        print(f"arbiter safety-case: {error}")
        return 2
