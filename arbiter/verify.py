"""``arbiter verify``: prove the standard properties of an arbitration graph, or show counterexamples.

Per property it prints the verdict, why it holds and what it rests on (the commands assumed to succeed,
the domain facts). Exit codes, the worst verdict deciding:

- 0 every property proved;
- 1 a counterexample;
- 2 bad input: a module that does not import (or has a syntax error), a factory that raises, an object
  that is not a graph or domain, a domain other than the root's own, an undeclared variable;
- 3 unknown: a property's budget (``--timeout``) ran out;
- 4 bounded: a property held only for the ticks searched (no inductive proof);
- 5 vacuous: nothing was checked at all (every property had nothing to check, or no situation satisfies
  the domain); a single property with nothing to check is listed as vacuous and does not lower the rest.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from arbiter.errors import UsageError
from arbiter.resolve import call_factory, resolve
from arbitration.arbitrator import Arbitrator
from arbitration.domain import Domain
from verification.errors import VerificationError
from verification.invariants import Invariant
from verification.summary import BAD_INPUT, check

__all__ = [
    "DEFAULT_GRAPH",
    "DEFAULT_K",
    "DEFAULT_TIMEOUT_S",
    "GraphSpecError",
    "Target",
    "load_target",
    "parse_steps",
    "register",
    "run",
]

DEFAULT_GRAPH = "verification.examples:safe_driving"
DEFAULT_TIMEOUT_S = 60.0
DEFAULT_K = 3


class GraphSpecError(UsageError, ValueError):
    """A ``--graph`` or ``--domain`` that names no graph or domain, or a bad ``--step`` or ``--timeout``
    (resolving ``module:attr`` itself fails with the shared resolver's `UsageError`)."""


@dataclass(frozen=True, slots=True)
class Target:
    """What to verify: the root, its domain (None: derived from the graph) and optional extras."""

    root: Arbitrator
    domain: Domain | None
    steps: Mapping[str, float]
    invariants: tuple[Invariant, ...]


def register(subparsers: Any) -> None:
    """Add the ``verify`` parser to the ``arbiter`` command line."""
    parser = subparsers.add_parser(
        "verify",
        help="prove properties of an arbitration graph with Z3",
        description=(
            "Prove no undefined state (plain and robust), fallback reachability, no dead behavior, the "
            "graph's invariants and bounded properties; print per property the verdict, what it rests "
            "on, and replayed counterexamples. Proofs hold under the root's own domain, the one its "
            "ticks monitor."
        ),
        epilog=(
            "exit codes: 0 all proved; 1 a counterexample; 2 bad input (module that does not import, "
            "factory that raises, not a graph, domain other than the root's own); 3 unknown (timeout); "
            "4 bounded (held only for the ticks searched); 5 vacuous (nothing checked at all, e.g. an "
            "unsatisfiable domain; a single property with nothing to check does not lower the rest)"
        ),
    )
    parser.add_argument(
        "--graph",
        default=DEFAULT_GRAPH,
        help="module:attr naming a root arbitrator, or a zero-argument function returning one, "
        f"(root, domain) or an object with .root and .domain (default {DEFAULT_GRAPH})",
    )
    parser.add_argument(
        "--domain",
        default=None,
        help="module:attr naming a Domain; must be the root's own (the one its ticks monitor), else exit 2 "
        "(default: the root's domain, or for a root without one the graph's variables and bounds, "
        "reported as not monitored)",
    )
    parser.add_argument("--json", default=None, metavar="OUT", help="also write the report as JSON to OUT")
    parser.add_argument(
        "--timeout",
        type=float,
        default=DEFAULT_TIMEOUT_S,
        metavar="S",
        help="wall-time budget of each property in seconds (inf: none); a property out of time is unknown",
    )
    parser.add_argument(
        "--k", type=int, default=DEFAULT_K, help="ticks for the bounded properties (0 leaves them out)"
    )
    parser.add_argument(
        "--step",
        action="append",
        default=[],
        metavar="NAME=MAX",
        help="largest change of a variable per tick for bounded properties (repeatable)",
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Verify the graph named by ``args`` and print the report; returns the exit code."""
    from arbiter.output import OutputError, atomic_output, check_output

    try:
        # The output is checked before the proofs, so an unusable --json path costs no run.
        output = None if not args.json else check_output(args.json, "--json", suffixes=(".json",))
    except OutputError as error:
        print(f"arbiter verify: {_one_line(error)}", file=sys.stderr)
        return BAD_INPUT
    try:
        target = load_target(args.graph, args.domain)
        steps = dict(target.steps)
        steps.update(parse_steps(args.step))
        if not args.timeout > 0:
            raise GraphSpecError(f"--timeout must be a positive number of seconds, got {args.timeout}")
        report = check(
            target.root,
            target.domain,
            timeout_s=args.timeout,
            invariants=target.invariants,
            k=args.k if args.k > 0 else None,
            steps=steps,
        )
    except (UsageError, VerificationError) as error:
        print(f"arbiter verify: {_one_line(error)}", file=sys.stderr)
        return BAD_INPUT
    print(report.table())
    if output is not None:
        try:
            with atomic_output(output) as handle:
                handle.write(report.to_json() + "\n")
        except OSError as error:
            print(f"arbiter verify: cannot write {args.json}: {error}", file=sys.stderr)
            return BAD_INPUT
    return report.exit_code


def load_target(graph: str, domain: str | None = None) -> Target:
    """Resolve ``--graph`` (and ``--domain``) into what to verify."""
    value = resolve(graph, "--graph")
    if callable(value) and not isinstance(value, Arbitrator):
        value = call_factory(value, graph, "--graph")
    root: Any
    found_domain: Any = None
    steps: Mapping[str, float] = {}
    invariants: tuple[Invariant, ...] = ()
    if isinstance(value, Arbitrator):
        root = value
    elif isinstance(value, tuple) and len(value) == 2:
        root, found_domain = value
    elif hasattr(value, "root") and hasattr(value, "domain"):
        root, found_domain = value.root, value.domain
        steps = dict(getattr(value, "steps", {}) or {})
        invariants = tuple(getattr(value, "invariants", ()) or ())
    else:
        raise GraphSpecError(f"{graph} is {type(value).__name__}, not a root arbitrator or (root, domain)")
    if not isinstance(root, Arbitrator):
        raise GraphSpecError(f"{graph} gives {type(root).__name__} as root, not an arbitrator")
    if domain is not None:
        found_domain = resolve(domain, "--domain")
        if callable(found_domain) and not isinstance(found_domain, Domain):
            found_domain = call_factory(found_domain, domain, "--domain")
    if found_domain is not None and not isinstance(found_domain, Domain):
        raise GraphSpecError(f"the domain is {type(found_domain).__name__}, not a Domain")
    if found_domain is None:
        found_domain = root.domain  # a root built with its domain proves under it
    return Target(root, found_domain, steps, invariants)


def _one_line(error: BaseException) -> str:
    return " ".join(str(error).split())


def parse_steps(items: Sequence[str]) -> dict[str, float]:
    """``NAME=MAX`` pairs as a mapping."""
    steps: dict[str, float] = {}
    for item in items:
        name, equals, text = item.rpartition("=")
        try:
            steps[name] = float(text)
        except ValueError:
            raise GraphSpecError(f"--step expects NAME=MAX, got {item!r}") from None
        if not equals or not name:
            raise GraphSpecError(f"--step expects NAME=MAX, got {item!r}")
    return steps
