"""``arbiter simulate``: run an arbitration graph in closed loop on a scenario.

``SCENARIO`` is a CommonRoad file or the name of a built-in scenario. ``--graph module:attr`` names
an `Experiment` (graph plus situation function), a factory returning one (or a ``(graph,
situation)`` pair), or a graph whose module defines ``situation(world)``.
"""

from __future__ import annotations

import argparse
import importlib
import json
import math
import os
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any, TextIO

from arbiter.errors import UsageError
from arbiter.resolve import call_factory, resolve

__all__ = [
    "DEFAULT_GRAPH",
    "DESCRIPTION",
    "EXIT_USAGE",
    "KNOWN_GRAPHS",
    "load_experiment",
    "load_scenario",
    "register",
    "run",
    "write_trace",
]

DESCRIPTION = """Run an arbitration graph in closed loop on a scenario.

SCENARIO is a CommonRoad file or the name of a built-in scenario. --graph MODULE:ATTR names an
Experiment (graph plus situation function), a factory returning one or a (graph, situation) pair,
or a graph whose module defines situation(world). Exit code 0 when the run ends at the goal, the
duration or a standstill, 1 at a collision, an undefined state or an error, 2 for a scenario or
graph that does not exist."""

#: The graph a run uses unless ``--graph`` says otherwise.
DEFAULT_GRAPH = "behaviors.graphs:paper_experiment"

#: Graphs offered in error messages (those whose module imports are listed).
KNOWN_GRAPHS: tuple[str, ...] = (
    "behaviors.lane_keeping:lane_keeping_graph",
    "behaviors.graphs:paper_experiment",
)

EXIT_USAGE = 2


def register(subparsers: Any) -> None:
    """Add the ``simulate`` sub-command."""
    parser = subparsers.add_parser(
        "simulate",
        help="run a graph in closed loop on a scenario",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("scenario", metavar="SCENARIO", help="CommonRoad XML file or built-in name")
    parser.add_argument(
        "--graph", default=DEFAULT_GRAPH, metavar="MODULE:ATTR", help=f"default: {DEFAULT_GRAPH}"
    )
    parser.add_argument("--duration", type=float, default=None, metavar="S", help="simulated seconds")
    parser.add_argument("--trace", type=Path, default=None, metavar="OUT.jsonl", help="per-tick JSON lines")
    parser.add_argument(
        "--plot", type=Path, default=None, metavar="OUT.png", help="behavior and top-down plot"
    )
    parser.add_argument("--seed", type=int, default=0, metavar="N", help="seed of the traffic (default 0)")
    parser.add_argument("--ignore-goal", action="store_true", help="keep running after the goal is reached")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)


def _available_scenarios() -> str:
    from scenario_library import library

    return ", ".join(library.names())


def load_scenario(spec: str) -> Any:
    """A scenario from a file path or a built-in name; `UsageError` listing the names otherwise."""
    from scenario_library import library
    from scenario_library.commonroad import read

    path = Path(spec)
    if path.suffix.lower() == ".xml" or path.exists():
        if not path.is_file():
            raise UsageError(f"no scenario file {spec!r}; built-in scenarios: {_available_scenarios()}")
        return read(path)
    if spec not in library.names():
        raise UsageError(f"unknown scenario {spec!r}; built-in scenarios: {_available_scenarios()}")
    return library.load(spec)


def _importable_graphs() -> str:
    found = []
    for spec in KNOWN_GRAPHS:
        module_name, _, attr = spec.partition(":")
        try:
            module = importlib.import_module(module_name)
        except ImportError:
            continue
        if hasattr(module, attr):
            found.append(spec)
    return ", ".join(found) or "(none)"


def load_experiment(spec: str) -> Any:
    """The `Experiment` named by ``module:attr``; `UsageError` listing known graphs if it fails."""
    from simulation.closed_loop import Experiment

    try:
        target = resolve(spec)
    except UsageError as error:
        raise UsageError(f"{error}; known graphs: {_importable_graphs()}") from None
    module_name = spec.partition(":")[0]
    module = importlib.import_module(module_name)
    if callable(target) and not hasattr(target, "tick") and not isinstance(target, Experiment):
        target = call_factory(target, spec)
    if isinstance(target, Experiment):
        return target
    if isinstance(target, tuple) and len(target) == 2 and hasattr(target[0], "tick"):
        return Experiment(target[0], target[1], spec)
    if hasattr(target, "tick"):
        situation = getattr(module, "situation", None)
        if not callable(situation):
            raise UsageError(
                f"graph {spec!r} has no situation function: define situation(world) in {module_name}"
            )
        return Experiment(target, situation, spec)
    raise UsageError(
        f"{spec!r} is neither an Experiment, a graph nor a factory of one; "
        f"known graphs: {_importable_graphs()}"
    )


def _progress(total: float, stream: TextIO) -> Callable[[Any], None]:
    width = 30
    state = {"shown": -1}

    def show(record: Any) -> None:
        share = min(record.t / total, 1.0) if total > 0 and math.isfinite(total) else 0.0
        filled = int(share * width)
        if filled == state["shown"] and record.step % 50:
            return
        state["shown"] = filled
        bar = "#" * filled + "." * (width - filled)
        stream.write(f"\r[{bar}] {record.t:6.1f}/{total:.1f} s  {record.behavior:<24}")
        stream.flush()

    return show


def write_trace(result: Any, path: Path) -> None:
    """Per-tick JSON lines (``t``, ``path``, metrics, ego), written to a temp file then replaced."""
    target = path.resolve()
    handle, temporary = tempfile.mkstemp(dir=target.parent, prefix=target.name, suffix=".tmp")
    try:
        with os.fdopen(handle, "w", encoding="utf-8") as stream:
            for record in result.ticks:
                stream.write(json.dumps(record.to_dict(), allow_nan=False, default=float) + "\n")
        os.replace(temporary, target)
    finally:
        if os.path.exists(temporary):
            os.unlink(temporary)


def run(args: argparse.Namespace) -> int:
    """Run the sub-command; 0 when the run ends at goal, duration or standstill, 1 otherwise."""
    from scenario_library.commonroad import ScenarioFormatError
    from simulation import SimulationError
    from simulation.closed_loop import default_duration, simulate

    try:
        scenario = load_scenario(args.scenario)
        experiment = load_experiment(args.graph)
    except UsageError as error:
        print(f"arbiter simulate: {error}", file=sys.stderr)
        return EXIT_USAGE
    except (ScenarioFormatError, OSError) as error:
        print(f"arbiter simulate: {error}", file=sys.stderr)
        return EXIT_USAGE
    problem = next(iter(scenario.planning_problems.values()), None)
    total = args.duration if args.duration is not None else default_duration(scenario, problem)
    on_tick = None if args.quiet else _progress(total, sys.stderr)
    try:
        result = simulate(
            scenario,
            experiment.graph,
            experiment.situation,
            duration=args.duration,
            seed=args.seed,
            stop_at_goal=not args.ignore_goal,
            record_objects=args.plot is not None,
            on_tick=on_tick,
        )
    except SimulationError as error:
        print(f"\narbiter simulate: cannot simulate {args.scenario!r}: {error}", file=sys.stderr)
        return EXIT_USAGE
    if on_tick is not None:
        sys.stderr.write("\n")
    print(result.summary())
    if args.trace is not None:
        write_trace(result, args.trace)
        print(f"  trace: {args.trace} ({len(result.ticks)} ticks)")
    if args.plot is not None:
        from simulation.plot import save_run_plot

        save_run_plot(result, scenario, args.plot)
        print(f"  plot: {args.plot}")
    return 0 if result.outcome in ("goal", "duration", "standstill") else 1
