"""``arbiter simulate``: run an arbitration graph in closed loop on a scenario.

``SCENARIO`` is a path when it contains a path separator or ends in ``.xml``, and the name of a
built-in scenario otherwise; ``--builtin NAME`` names a built-in explicitly. So a file called
``cut_in`` in the working directory never shadows the built-in (read it as ``./cut_in``). The
summary says which one was used. ``--graph module:attr`` names an `Experiment` (graph plus
situation function), a factory returning one (or a ``(graph, situation)`` pair), or a graph whose
module defines ``situation(world)``.

Nothing is lost: every output path is checked before the run starts (exit 2 and one line), the
trace streams to its target tick by tick, Ctrl-C or SIGTERM ends the run after the current tick
with the summary so far (exit 130 or 143; a second signal aborts at once), and a closed output
pipe ends the command quietly (exit 141).
"""

from __future__ import annotations

import argparse
import importlib
import json
import math
import os
import signal
import sys
from collections.abc import Callable, Iterator
from contextlib import ExitStack, contextmanager
from pathlib import Path
from types import FrameType
from typing import IO, Any, TextIO

from arbiter.errors import UsageError
from arbiter.output import (
    OutputTarget,
    atomic_output,
    check_output,
    check_outputs,
    silence_stdout,
    streaming_output,
)
from arbiter.resolve import call_factory, resolve

__all__ = [
    "DEFAULT_GRAPH",
    "DESCRIPTION",
    "EXIT_BROKEN_PIPE",
    "EXIT_USAGE",
    "KNOWN_GRAPHS",
    "TRACE_SUFFIXES",
    "is_path",
    "load_experiment",
    "load_scenario",
    "register",
    "run",
    "scenario_source",
    "trace_line",
]

DESCRIPTION = """Run an arbitration graph in closed loop on a scenario.

SCENARIO is a CommonRoad file when it contains a path separator or ends in .xml, and a built-in
scenario name otherwise (--builtin NAME says so explicitly; read a file named like a built-in as
./NAME). --graph MODULE:ATTR names an Experiment (graph plus situation function), a factory
returning one or a (graph, situation) pair, or a graph whose module defines situation(world).
--trace streams JSON lines tick by tick ('-' for stdout); Ctrl-C ends the run with the summary so
far. Exit code 0 when the run ends at the goal, the duration or a standstill, 1 at a collision,
an undefined state or an error, 2 for a scenario, graph, option or output path that is not usable,
130 when interrupted by Ctrl-C, 143 by SIGTERM."""

#: The graph a run uses unless ``--graph`` says otherwise: it drives every built-in scenario.
DEFAULT_GRAPH = "behaviors.graphs:automated_driving"

#: Graphs offered in error messages (those whose module imports are listed).
KNOWN_GRAPHS: tuple[str, ...] = (
    "behaviors.graphs:automated_driving",
    "behaviors.graphs:paper_experiment",
    "behaviors.lane_keeping:lane_keeping_graph",
)

#: Extensions ``--trace`` accepts for a file (streams and stdout take any name).
TRACE_SUFFIXES = frozenset({".jsonl", ".ndjson", ".json"})

EXIT_USAGE = 2
EXIT_BROKEN_PIPE = 141


def _duration(text: str) -> float:
    """``--duration``: a finite number of seconds above zero."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be finite and > 0, got {text!r}")
    return value


def _seed(text: str) -> int:
    """``--seed``: an integer >= 0."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text!r}")
    return value


def register(subparsers: Any) -> None:
    """Add the ``simulate`` sub-command."""
    parser = subparsers.add_parser(
        "simulate",
        help="run a graph in closed loop on a scenario",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "scenario", metavar="SCENARIO", nargs="?", default=None, help="CommonRoad XML file or built-in name"
    )
    parser.add_argument("--builtin", metavar="NAME", default=None, help="a built-in scenario by name")
    parser.add_argument(
        "--graph", default=DEFAULT_GRAPH, metavar="MODULE:ATTR", help=f"default: {DEFAULT_GRAPH}"
    )
    parser.add_argument(
        "--duration", type=_duration, default=None, metavar="S", help="simulated seconds (finite, > 0)"
    )
    parser.add_argument(
        "--trace", default=None, metavar="OUT.jsonl", help="per-tick JSON lines, '-' for stdout"
    )
    parser.add_argument("--plot", default=None, metavar="OUT.png", help="behavior and top-down plot")
    parser.add_argument(
        "--seed", type=_seed, default=0, metavar="N", help="seed of the traffic (>= 0, default 0)"
    )
    parser.add_argument("--ignore-goal", action="store_true", help="keep running after the goal is reached")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)


def _available_scenarios() -> str:
    from scenario_library import library

    return ", ".join(library.names())


def is_path(spec: str) -> bool:
    """Whether ``SCENARIO`` names a file: it contains a path separator or ends in ``.xml``."""
    separators = {"/", os.sep, os.altsep or "/"}
    return any(sep in spec for sep in separators) or spec.lower().endswith(".xml")


def scenario_source(spec: str | None, builtin: str | None) -> tuple[str, Path]:
    """``("file" | "built-in", path)`` of the scenario to read; `UsageError` if it names nothing.

    Examples
    --------
    >>> scenario_source("cut_in", None)[0]
    'built-in'
    >>> scenario_source("./no_such_scenario.xml", None)
    Traceback (most recent call last):
    ...
    arbiter.errors.UsageError: scenario file './no_such_scenario.xml' does not exist
    """
    from scenario_library import library

    if (spec is None) == (builtin is None):
        raise UsageError("give either SCENARIO or --builtin NAME (one of them)")
    name = builtin if builtin is not None else spec
    assert name is not None
    if builtin is None and is_path(name):
        path = Path(name)
        if not path.is_file():
            what = "is a directory" if path.is_dir() else "does not exist"
            raise UsageError(f"scenario file {name!r} {what}")
        return "file", path
    if name in library.names():
        return "built-in", library.path(name)
    option = "--builtin" if builtin is not None else "SCENARIO"
    hint = f"; to read the file {name!r}, write ./{name}" if builtin is None and Path(name).exists() else ""
    raise UsageError(
        f"{option}: no built-in scenario {name!r}{hint}; built-in scenarios: {_available_scenarios()}"
    )


def load_scenario(spec: str) -> Any:
    """A scenario from a path or a built-in name (the rule of `scenario_source`)."""
    from scenario_library.commonroad import read

    _, path = scenario_source(spec, None)
    return read(path)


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


def trace_line(record: Any) -> str:
    """One tick as a line of JSON: non-finite numbers and unknown objects become strings."""
    return json.dumps(_finite(record.to_dict()), allow_nan=False, default=_plain) + "\n"


def _plain(value: Any) -> Any:
    """numpy scalars as numbers (finite) or strings; anything else by its ``str``."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        return str(value)
    return number if math.isfinite(number) else str(number)


def _finite(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    if isinstance(value, dict):
        return {key: _finite(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(item) for item in value]
    return value


class _Interrupt:
    """SIGINT or SIGTERM ends the run after the current tick; a second one ends it at once.

    At once means `KeyboardInterrupt` (SIGINT) or `SystemExit` with ``128 + signal`` (SIGTERM),
    so that every ``finally`` still runs and no temporary file is left behind.
    """

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self) -> None:
        self.signal: int | None = None

    @property
    def requested(self) -> bool:
        """Whether a signal asked the run to end."""
        return self.signal is not None

    @property
    def exit_code(self) -> int:
        """The shell's code for the signal that ended the run (130 for SIGINT)."""
        return 128 + (self.signal if self.signal is not None else signal.SIGINT)

    def __call__(self, signum: int, frame: FrameType | None) -> None:
        if self.signal is not None:
            if signum == signal.SIGINT:
                raise KeyboardInterrupt
            raise SystemExit(128 + signum)
        self.signal = signum

    @contextmanager
    def installed(self) -> Iterator[_Interrupt]:
        """While the block runs (main thread only; elsewhere the signals keep their handlers)."""
        previous: dict[int, Any] = {}
        try:
            for wanted in self.SIGNALS:
                previous[wanted] = signal.signal(wanted, self)
        except ValueError:  # not the main thread
            pass
        try:
            yield self
        finally:
            for number, handler in previous.items():
                signal.signal(number, handler)


def _outputs(args: argparse.Namespace, inputs: list[Path]) -> tuple[OutputTarget | None, OutputTarget | None]:
    """``--trace`` and ``--plot`` checked before the run."""
    from simulation.plot import plot_formats

    trace = plot = None
    if args.trace is not None:
        trace = check_output(args.trace, "--trace", suffixes=TRACE_SUFFIXES, inputs=inputs)
    if args.plot is not None:
        plot = check_output(args.plot, "--plot", suffixes=plot_formats(), inputs=inputs, allow_stdout=False)
    check_outputs([t for t in (trace, plot) if t is not None])
    return trace, plot


def run(args: argparse.Namespace) -> int:
    """Run the sub-command; see `DESCRIPTION` for the exit codes."""
    from scenario_library.commonroad import ScenarioFormatError, read
    from simulation.closed_loop import default_duration, simulate

    try:
        kind, path = scenario_source(args.scenario, args.builtin)
        trace_target, plot_target = _outputs(args, [path])
        scenario = read(path)
        experiment = load_experiment(args.graph)
    except UsageError as error:
        print(f"arbiter simulate: {error}", file=sys.stderr)
        return EXIT_USAGE
    except (ScenarioFormatError, OSError) as error:
        print(f"arbiter simulate: {error}", file=sys.stderr)
        return EXIT_USAGE
    problem = next(iter(scenario.planning_problems.values()), None)
    try:
        total = args.duration if args.duration is not None else default_duration(scenario, problem)
    except Exception:  # a goal the run will refuse at set-up: the bar shows no share
        total = math.nan
    progress = None if args.quiet else _progress(total, sys.stderr)
    report: TextIO = sys.stderr if trace_target is not None and trace_target.kind == "stdout" else sys.stdout
    interrupt = _Interrupt()
    trace_failure: list[OSError] = []
    written = [0]
    with ExitStack() as stack:
        try:
            trace: IO[str] | None = (
                stack.enter_context(streaming_output(trace_target)) if trace_target is not None else None
            )
        except UsageError as error:
            print(f"arbiter simulate: {error}", file=sys.stderr)
            return EXIT_USAGE
        stack.enter_context(interrupt.installed())

        def on_tick(record: Any) -> None:
            if trace is not None and not trace_failure:
                try:
                    trace.write(trace_line(record))
                    trace.flush()
                    written[0] += 1
                except OSError as error:  # a reader that went away, a full disk: stop, keep the rest
                    trace_failure.append(error)
            if progress is not None:
                progress(record)

        result = simulate(
            scenario,
            experiment.graph,
            experiment.situation,
            duration=args.duration,
            seed=args.seed,
            stop_at_goal=not args.ignore_goal,
            record_objects=plot_target is not None,
            on_tick=on_tick,
            should_stop=lambda: interrupt.requested or bool(trace_failure),
        )
    if progress is not None:
        sys.stderr.write("\n")
    for warning in result.warnings:
        print(f"arbiter simulate: warning: {warning}", file=sys.stderr)
    print(result.summary(), file=report)
    print(f"  scenario: {kind} {path}", file=report)
    code = 0 if result.outcome in ("goal", "duration", "standstill") else 1
    if trace_target is not None:
        print(f"  trace: {trace_target.given} ({written[0]} ticks)", file=report)
        if trace_failure and isinstance(trace_failure[0], BrokenPipeError):
            if trace_target.kind == "stdout":
                silence_stdout()
            return EXIT_BROKEN_PIPE  # the reader of the trace had enough: end quietly
        if trace_failure:
            reason = trace_failure[0].strerror or trace_failure[0]
            print(f"arbiter simulate: --trace {trace_target.given!r}: {reason}", file=sys.stderr)
            code = 1
    if plot_target is not None:
        from simulation.plot import save_run_plot

        fmt = plot_target.suffix[1:] or "png"
        try:
            with atomic_output(plot_target, binary=True) as handle:
                save_run_plot(result, scenario, handle, format=fmt)
        except (OSError, UsageError) as error:  # the disk filled up, the FIFO's reader left
            why = error.strerror if isinstance(error, OSError) and error.strerror else str(error)
            print(f"arbiter simulate: --plot {plot_target.given!r}: {why}", file=sys.stderr)
            return interrupt.exit_code if interrupt.requested else 1
        print(f"  plot: {plot_target.given}", file=report)
    return interrupt.exit_code if interrupt.requested else code
