"""``arbiter replay``: re-run one kept failure and write its trace and plot.

``FILE`` is a regression-corpus entry (its ``.json`` or ``.xml``); ``--seed N`` instead regenerates
run ``N`` of a campaign of the default ODD. Prints every property's verdict. Exit code 0 when they
all hold, 1 when any fails, 2 for a file or option that is not usable.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from arbiter.cli import add_command
from arbiter.errors import UsageError
from arbiter.simulate import DEFAULT_GRAPH

__all__ = ["register", "run"]


def register(subparsers: Any) -> None:
    """Add the ``replay`` sub-command."""
    parser = add_command(
        subparsers,
        "replay",
        help="re-run a kept failure (corpus entry or campaign seed)",
        doc=__doc__,
        run=run,
    )
    parser.add_argument("file", nargs="?", type=Path, metavar="FILE", help="corpus entry (.json or .xml)")
    parser.add_argument(
        "--seed", type=int, default=None, metavar="N", help="campaign run seed instead of a file"
    )
    parser.add_argument(
        "--graph", default=None, metavar="MODULE:ATTR", help=f"default: the entry's, or {DEFAULT_GRAPH}"
    )
    parser.add_argument(
        "--trace", default=None, metavar="OUT.jsonl", help="per-tick JSON lines ('-': stdout)"
    )
    parser.add_argument("--plot", default=None, metavar="OUT.png", help="behavior and top-down plot")


def _target(args: argparse.Namespace) -> tuple[Any, str, float, int]:
    """The scenario, graph spec, duration and seed to replay."""
    from property_tests import DEFAULT_ODD
    from property_tests.corpus import CorpusError, read_entry
    from property_tests.strategies import seeded_scenario

    if (args.file is None) == (args.seed is None):
        raise UsageError("give a corpus FILE or --seed N, not both and not neither")
    if args.seed is not None:
        return (
            seeded_scenario(args.seed, DEFAULT_ODD).scenario,
            args.graph or DEFAULT_GRAPH,
            DEFAULT_ODD.duration,
            0,
        )
    path: Path = args.file
    meta = path.with_suffix(".json")
    if not meta.is_file():
        raise UsageError(f"no corpus entry {meta}")
    try:
        entry = read_entry(meta)
    except CorpusError as error:
        raise UsageError(str(error)) from None
    return entry.scenario(meta.parent), args.graph or entry.graph, entry.duration, entry.seed


def run(args: argparse.Namespace) -> int:
    """Re-run and judge; see the module docstring for the exit codes."""
    from arbiter.output import atomic_output, check_output, check_outputs
    from arbiter.simulate import load_experiment, trace_line
    from property_tests import check_all
    from scenario_library.commonroad import ScenarioFormatError
    from simulation import simulate

    try:
        scenario, spec, duration, seed = _target(args)
        experiment = load_experiment(spec)
        inputs = [args.file.with_suffix(".xml"), args.file.with_suffix(".json")] if args.file else []
        trace = (
            None
            if args.trace is None
            else check_output(args.trace, "--trace", suffixes=(".jsonl",), inputs=inputs)
        )
        plot = (
            None
            if args.plot is None
            else check_output(
                args.plot, "--plot", suffixes=(".png", ".svg", ".pdf"), inputs=inputs, allow_stdout=False
            )
        )
        check_outputs([target for target in (trace, plot) if target is not None])
    except (UsageError, ScenarioFormatError, OSError) as error:
        print(f"arbiter replay: {error}")
        return 2
    result = simulate(scenario, experiment.graph, experiment.situation, duration=duration, seed=seed)
    print(result.summary())
    verdicts = check_all(result)
    for verdict in verdicts:
        mark = "holds" if verdict.holds else f"FAILS at t={verdict.time} s"
        print(
            f"  {verdict.property:<24} {mark}: {verdict.actual}"
            f" (acceptable {verdict.acceptable} {verdict.unit})"
        )
    if trace is not None:
        with atomic_output(trace) as stream:
            for record in result.ticks:
                stream.write(trace_line(record))
        print(f"  trace: {args.trace}")
    if plot is not None:
        from simulation import save_run_plot

        save_run_plot(result, scenario, plot.path)
        print(f"  plot: {args.plot}")
    return 0 if all(v.holds for v in verdicts) else 1
